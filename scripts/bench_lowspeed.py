"""Low speed: F_T*/V0 against its exact limit, and the cost of a slow case against a case at V0 = 1.

For lam = 0.1, 1, 3, 10, W = +-0.1, k = 1e-3:

- the limit c = lim F_T*/V0 from one relaxed solve (``rollsweep.low_speed_limit``,
  tol 1e-6): the independent path, which never solves at a finite speed;
- F_T*/V0 of the default solve at V0 = 1e-3, 1e-4, 1e-5, its relative
  distance from c, its own relative error estimate, and its time;
- at V0 = 1e-2, a second independent reference: the pressure-slope path of
  the previous release (meshes graded on V, Richardson at tol 1e-5, forced
  here by LOW_SPEED_RATIO = 0) with the dissipation functional evaluated on
  its converged fields, against the default solve;
- the time of the default solve at V0 = 1.

    python scripts/bench_lowspeed.py [--jobs 2] [--json out.json]
"""
from __future__ import annotations

import argparse
import itertools
import json
import os
import time
from concurrent.futures import ProcessPoolExecutor

os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402

LAMS = (0.1, 1.0, 3.0, 10.0)
LOADS = (0.1, -0.1)
K = 1e-3
SPEEDS = (1e-3, 1e-4, 1e-5)


def timed(fn, *args, **kwargs):
    t0 = time.perf_counter()
    out = fn(*args, **kwargs)
    return out, time.perf_counter() - t0


def group(args):
    """Every measurement of one (lam, W)."""
    lam, W = args
    from rollsweep import Problem, low_speed_limit, solve
    from rollsweep.bem.materials import Material
    from rollsweep.solvers import rolling
    from rollsweep.solvers.lowspeed import fields_friction

    limit, t_limit = timed(low_speed_limit, lam, K, W, tol=1e-6)
    c = limit.FT_star_over_V0
    out = {"lam": lam, "W": W, "c": c, "c_error": limit.error_estimate / c, "c_N": limit.N, "c_seconds": t_limit,
           "alpha_low": limit.alpha_low, "speeds": []}
    for V0 in SPEEDS:
        res, seconds = timed(solve, Problem(lam, K, W, V0))
        out["speeds"].append({"V0": V0, "converged": res.converged, "seconds": seconds,
                              "ratio": res.FT_star / V0 if res.converged else None,
                              "deviation": abs(res.FT_star / V0 / c - 1.0) if res.converged else None,
                              "estimate": res.error_estimate / abs(res.FT_star) if res.converged else None,
                              "accuracy_met": res.accuracy_met, "N": res.N, "reason": res.reason})
    default, t_default = timed(solve, Problem(lam, K, W, 1e-2))
    saved = rolling.LOW_SPEED_RATIO
    rolling.LOW_SPEED_RATIO = 0.0  # the previous release's path: meshes graded on V, -int P U'
    try:
        old = solve(Problem(lam, K, W, 1e-2), tol=1e-5, fields=True)
    finally:
        rolling.LOW_SPEED_RATIO = saved
    reference = None
    if old.converged:
        reference = fields_friction(old.fields, lam, old.W, old.V, Material(K))[0]
    out["V0_0.01"] = {"default": default.FT_star, "default_estimate": default.error_estimate,
                      "default_seconds": t_default, "old_pressure_slope": old.FT_star,
                      "old_estimate": old.error_estimate, "reference_dissipation": reference}
    one, out["seconds_V0_1"] = timed(solve, Problem(lam, K, W, 1.0))
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--jobs", type=int, default=os.cpu_count())
    parser.add_argument("--json", default=None)
    args = parser.parse_args()
    with ProcessPoolExecutor(args.jobs) as pool:
        rows = list(pool.map(group, itertools.product(LAMS, LOADS)))
    print(f"{'lam':>4} {'W':>5} | {'c = lim F/V0':>13} {'est.':>7} {'alpha_low':>9} | "
          + " | ".join(f"V0={v:g}: |F/V0/c-1|  est.  s" for v in SPEEDS) + " | V0=1 s")
    slow_times, one_times, worst = [], [], 0.0
    for r in rows:
        cells = []
        for s in r["speeds"]:
            if s["converged"]:
                cells.append(f"{s['deviation']:9.1e} {s['estimate']:6.1e} {s['seconds']:4.2f}")
                worst = max(worst, s["deviation"]) if s["V0"] <= 1e-4 else worst
            else:
                cells.append(f"{'failed':>26}")
            slow_times.append(s["seconds"])
        one_times.append(r["seconds_V0_1"])
        print(f"{r['lam']:4g} {r['W']:5g} | {r['c']:13.7g} {r['c_error']:7.1e} {r['alpha_low']:9.5f} | "
              + " | ".join(cells) + f" | {r['seconds_V0_1']:.2f}")
    print(f"\nmedian time at V0 <= 1e-3: {np.median(slow_times):.2f} s; at V0 = 1: {np.median(one_times):.2f} s")
    print("\nV0 = 1e-2: default (dissipation functional) against the previous release's path")
    for r in rows:
        d = r["V0_0.01"]
        ref = d["reference_dissipation"]
        if d["default"] is None or ref is None:
            print(f"  lam {r['lam']:4g} W {r['W']:5g}: default {d['default']}, reference {ref} (a solve failed)")
            continue
        print(f"  lam {r['lam']:4g} W {r['W']:5g}: default {d['default']:.7g} (est {d['default_estimate']:.1e}, "
              f"{d['default_seconds']:.2f} s); old pressure-slope {d['old_pressure_slope']:.7g} "
              f"(est {d['old_estimate']:.1e}); dissipation on the old fields {ref:.7g}: "
              f"|default/ref - 1| = {abs(d['default'] / ref - 1):.1e}")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(rows, fh, indent=1)


if __name__ == "__main__":
    main()
