"""The Persson-Brener estimate beyond lam = 100 against the BEM where both run (issue 10, item 3).

Fits alpha of the full PB curve to the BEM at the largest lam of an alpha-lam
archive (configs/alpha-lam.yaml: W = 0.1, k = 1e-3) over V0 <= V0_MAX, then
compares the estimate of rollsweep.science.asymptotic (with that alpha) with
every converged BEM case of the archive at lam >= 30 and V0 <= V0_MAX, and
with extra BEM solves at another load (W = 1 by default).  Prints the table
(lam, W, V0, u, BEM, PB, relative error) and the error envelope against u
(the largest error at or below each decade of u), the numbers behind
LARGE_LAM_ALPHA and RELATIVE_ERROR_BY_U.

    rollsweep run configs/alpha-lam.yaml -j 2
    python scripts/check_asymptotic.py results/alpha-lam.h5 --W 1 --lam 50 100
"""
from __future__ import annotations

import argparse
import math
import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from rollsweep import Problem, solve  # noqa: E402
from rollsweep.science.asymptotic import LARGE_LAM_ALPHA, V0_MAX, persson_brener_estimate  # noqa: E402
from rollsweep.science.fits import fit_full_curve  # noqa: E402
from rollsweep.solvers.lowspeed import low_speed_limit  # noqa: E402
from rollsweep.sweeps.archive import read_table  # noqa: E402

MIN_LAM = 30.0


def archive_cases(path):
    """(lam, W, V0, F_T*, estimate) of the loaded cases at lam >= MIN_LAM and V0 <= V0_MAX that met the tolerance."""
    t = read_table(path, "point")
    ok = ((t["status"] == "ok") & t["accuracy_met"] & ~t["pulloff"].astype(bool) & (t["lam"] >= MIN_LAM)
          & (t["V0"] <= V0_MAX * (1 + 1e-9)))
    return [(float(t["lam"][i]), float(t["W"][i]), float(t["V0"][i]), float(t["FT_star"][i]),
             float(t["error_estimate"][i])) for i in np.flatnonzero(ok)]


def extra_cases(lams, load, speeds, k):
    out = []
    for lam in lams:
        previous = None
        for V0 in speeds:
            r = solve(Problem(lam, k, load, V0), initial=previous, fields=True)
            status = "ok" if r.converged else f"failed: {r.reason}"
            print(f"  BEM lam = {lam:g}, W = {load:g}, V0 = {V0:g}: {r.FT_star:.6g} +- {r.error_estimate:.2g} "
                  f"({status}, {r.seconds:.1f} s)", flush=True)
            if r.converged and r.accuracy_met:
                out.append((lam, load, V0, r.FT_star, r.error_estimate))
                previous = r
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("archive")
    ap.add_argument("--W", type=float, default=1.0, help="the load of the extra BEM solves")
    ap.add_argument("--lam", type=float, nargs="*", default=[50.0, 100.0], help="lam of the extra solves")
    ap.add_argument("--V0", type=float, nargs="*", default=[0.01, 0.1, 1.0], help="V0 of the extra solves")
    ap.add_argument("--k", type=float, default=1e-3)
    args = ap.parse_args()
    cases = archive_cases(args.archive)
    top = max(c[0] for c in cases)
    fit_on = [c for c in cases if c[0] == top]
    V0, F, W = (np.array([c[i] for c in fit_on]) for i in (2, 3, 1))
    alpha, rms = fit_full_curve(V0, F, W, top, args.k)
    print(f"alpha of the full PB curve at lam = {top:g} over V0 = {V0.min():g} .. {V0.max():g} "
          f"({len(fit_on)} cases): {alpha:.4f}, rms of ln F_T* {rms:.3f} (LARGE_LAM_ALPHA = {LARGE_LAM_ALPHA})")
    if args.lam and args.V0:
        print(f"extra BEM solves at W = {args.W:g}:")
        cases += extra_cases(args.lam, args.W, args.V0, args.k)
    rows = []
    print("\n| lam | W | V0 | u | BEM F_T* | PB F_T* | PB/BEM - 1 |\n|---|---|---|---|---|---|---|")
    for lam, load, speed, bem, err in sorted(cases):
        pb = persson_brener_estimate(lam, args.k, load, speed, alpha=alpha)
        rel = pb.FT_star / bem - 1.0
        rows.append((pb.u, abs(rel), lam))
        print(f"| {lam:g} | {load:g} | {speed:.3g} | {pb.u:.3g} | {bem:.5g} ± {err:.1g} | {pb.FT_star:.5g} | "
              f"{rel:+.3f} |")
    print("\nthe low-speed limit (u -> 0): c = lim F_T*/V0 of one relaxed BEM solve against the estimate's")
    for lam in sorted({c[0] for c in cases}):
        for load in sorted({c[1] for c in cases if c[0] == lam}):
            limit = low_speed_limit(lam, args.k, load)
            pb = persson_brener_estimate(lam, args.k, load, 1e-9, alpha=alpha).FT_star / 1e-9
            print(f"  lam = {lam:g}, W = {load:g}: c = {limit.FT_star_over_V0:.6g} +- {limit.error_estimate:.2g} "
                  f"(alpha_exact {limit.alpha_low:.4f}), PB {pb:.6g}: {pb / limit.FT_star_over_V0 - 1:+.3f}")
    print("\nthe largest |PB/BEM - 1| per decade of u, over every lam and W (RELATIVE_ERROR_BY_U):")
    for d in range(int(math.floor(math.log10(min(r[0] for r in rows)))),
                   int(math.floor(math.log10(max(r[0] for r in rows)))) + 1):
        inside = [(e, lam) for u, e, lam in rows if 10.0 ** d <= u < 10.0 ** (d + 1)]
        if inside:
            worst = max(inside)
            print(f"  1e{d} <= u < 1e{d + 1}: {worst[0]:.3f} (at lam = {worst[1]:g}; {len(inside)} cases)")

if __name__ == "__main__":
    main()
