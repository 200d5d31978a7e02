"""Accuracy against cost over V0 = 1e-5 ... 1e5, against references converged by independent paths.

Cases: lam = 0.1, 1, 3; W = +-0.1; k = 1e-3; V0 = 10^-5 ... 10^5 (66 cases).
References (never the default path at a tighter tolerance):

- V0 <= 1e-4: the low-speed limit, F_T* = c V0 with c from one relaxed solve
  (``rollsweep.low_speed_limit`` at tol 1e-7), which never sees a speed;
- V0 = 1e-3 ... 1e-1: the solution on meshes graded on V (the previous
  release's path, forced by LOW_SPEED_RATIO = 0) converged at tol 1e-6, with
  the friction from the dissipation functional on its fields (the pressure
  slope -int P U' is not converged there: it has the h/V defect); its error
  is taken as the larger of that solve's own estimate and the gap between
  the two spline reconstructions;
- V0 >= 1: uniform meshes of N = 800, 1600, 3200 elements on the default
  solution's domain, Richardson-extrapolated with the measured order (the
  paper's mesh family, docs/model.md §5); its own estimate is reported.

Methods: the default (tol = 1e-3) and tol = 1e-4, cold starts.  Prints, per
decade of V0, the median and worst relative error and the median time, and
one line per case; saves the error-time plot.

    python scripts/bench_accuracy.py [--plot docs/bench_accuracy.png] [--jobs 2]
"""
from __future__ import annotations

import argparse
import itertools
import json
import math
import os
import time
from concurrent.futures import ProcessPoolExecutor

os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402

LAMS = (0.1, 1.0, 3.0)
LOADS = (0.1, -0.1)
K = 1e-3
SPEEDS = tuple(10.0 ** e for e in range(-5, 6))
METHODS = (("default (tol 1e-3)", 1e-3), ("tol 1e-4", 1e-4))
UNIFORM = 3200


def uniform_reference(lam, W, V0, length):
    """Richardson over uniform meshes N/4, N/2, N on the given length: (value, its estimate, order)."""
    from rollsweep import Problem, SolverSettings
    from rollsweep.bem.materials import Material
    from rollsweep.solvers.richardson import richardson
    from rollsweep.solvers.rolling import CaseSolver

    cs = CaseSolver(Problem(lam, K, W, V0), Material(K), SolverSettings(N=UNIFORM, L=length))
    levels = cs.uniform_levels(0.5 * length, None)
    value, err, order = richardson([lvl.friction[0] for lvl in levels], 2.0)
    return value, err, order


def graded_dissipation(lam, W, V0):
    """Meshes graded on V (the previous release's path) at tol 1e-6, friction by the dissipation functional.

    That path alone (``path="graded"``): by default ``solve`` falls back to the low-speed path where this one
    falls short of tol (at V0 <= 0.1 it does, at the element cap), and the reference was then the default
    path's own fields, whose mesh leaves V unresolved (their dissipation lay 7.7e-5 below this reference at
    lam = 1, W = 0.1, V0 = 1e-3, and the benchmark flagged errors that were the reference's).
    """
    from rollsweep import Material, Problem, solve
    from rollsweep.solvers.lowspeed import fields_friction

    material = Material(K)
    res = solve(Problem(lam, K, W, V0), tol=1e-6, fields=True, material=material, path="graded")
    from_gap, from_pressure = fields_friction(res.fields, lam, res.W, res.V, material)
    error = max(res.error_estimate / abs(res.FT_star) * abs(from_gap), abs(from_gap - from_pressure))
    return from_gap, error, res.order


def reference(case):
    lam, W, V0 = case
    from rollsweep import Problem, low_speed_limit, solve

    t0 = time.perf_counter()
    if V0 <= 1e-4:
        limit = low_speed_limit(lam, K, W, tol=1e-7)
        value, err, order, how = limit.FT_star_over_V0 * V0, limit.error_estimate * V0, limit.order, "limit c V0"
    elif V0 <= 1e-1:
        value, err, order = graded_dissipation(lam, W, V0)
        how = "V-graded, dissipation"
    else:
        length = solve(Problem(lam, K, W, V0)).L
        value, err, order = uniform_reference(lam, W, V0, length)
        how = f"uniform {UNIFORM // 4}-{UNIFORM}"
    return {"value": value, "error": err, "order": order, "how": how, "seconds": time.perf_counter() - t0}


def measure(args):
    (lam, W, V0), tol = args
    from rollsweep import Problem, solve

    t0 = time.perf_counter()
    res = solve(Problem(lam, K, W, V0), tol=tol)
    return {"FT_star": res.FT_star, "estimate": res.error_estimate, "converged": res.converged,
            "accuracy_met": res.accuracy_met, "N": res.N, "seconds": time.perf_counter() - t0}


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--plot", default="docs/bench_accuracy.png")
    parser.add_argument("--jobs", type=int, default=os.cpu_count())
    parser.add_argument("--json", default=None)
    args = parser.parse_args()
    cases = list(itertools.product(LAMS, LOADS, SPEEDS))
    with ProcessPoolExecutor(args.jobs) as pool:
        refs = list(pool.map(reference, cases))
        runs = {name: list(pool.map(measure, [(c, tol) for c in cases])) for name, tol in METHODS}
    print(f"{'lam':>4} {'W':>5} {'V0':>7} {'reference F_T*':>16} {'ref. est.':>9} {'how':>22} | "
          + " | ".join(f"{name:>24}" for name, _ in METHODS))
    rows = []
    for i, (lam, W, V0) in enumerate(cases):
        ref = refs[i]
        cells, row = [], {"lam": lam, "W": W, "V0": V0, "reference": ref}
        for name, _ in METHODS:
            r = runs[name][i]
            err = abs(r["FT_star"] - ref["value"]) / abs(ref["value"]) if r["converged"] else math.nan
            honest = r["converged"] and abs(r["FT_star"] - ref["value"]) <= 2 * r["estimate"] + ref["error"]
            row[name] = dict(r, error=err, honest=bool(honest))
            cells.append(f"{err:8.1e} est {r['estimate'] / abs(r['FT_star']):7.1e} {r['seconds']:5.2f}s"
                         + ("" if honest else " !"))
        rows.append(row)
        print(f"{lam:4g} {W:5g} {V0:7.0e} {ref['value']:16.9g} {ref['error'] / abs(ref['value']):9.1e} "
              f"{ref['how']:>22} | " + " | ".join(cells), flush=True)
    print("\n(! = the real error exceeds twice the estimate plus the reference's own)")
    print(f"\n{'V0':>7} | " + " | ".join(f"{name + ': median, worst err, median s':>44}" for name, _ in METHODS))
    for V0 in SPEEDS:
        cells = []
        for name, _ in METHODS:
            sel = [r[name] for r in rows if r["V0"] == V0]
            err = np.array([s["error"] for s in sel])
            sec = np.array([s["seconds"] for s in sel])
            cells.append(f"{np.nanmedian(err):12.1e} {np.nanmax(err):10.1e} {np.median(sec):8.2f} s"
                         f" ({sum(not s['honest'] for s in sel)} !)")
        print(f"{V0:7.0e} | " + " | ".join(f"{c:>44}" for c in cells))
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(rows, fh, indent=1)
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(7, 5))
        for (name, _), marker in zip(METHODS, "os"):
            sec = [r[name]["seconds"] for r in rows]
            err = [max(r[name]["error"], 1e-12) for r in rows]
            ax.loglog(sec, err, marker, label=name, alpha=0.7)
        ax.set_xlabel("wall time per case [s]")
        ax.set_ylabel(r"relative error of $F_T^*$")
        ax.set_title(r"$\lambda$ = 0.1, 1, 3; W = $\pm$0.1; $V_0 = 10^{-5} \ldots 10^{5}$; k = $10^{-3}$")
        ax.legend(fontsize=8)
        ax.grid(True, which="both", alpha=0.3)
        fig.tight_layout()
        fig.savefig(args.plot, dpi=120)
        print(f"plot saved to {args.plot}")
    except ImportError:  # pragma: no cover
        print("matplotlib missing: no plot")


if __name__ == "__main__":
    main()
