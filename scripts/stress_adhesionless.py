"""Stress test of the adhesion-free solver (Hunter's problem) over its whole range.

k in {1e-4, 1e-3, 1e-2, 0.1, 0.5, 0.9, 1} x V0 in 10^-5 ... 10^5 (21 speeds):
counts converged cases and cases that met the tolerance, the worst error
estimates, times, and checks the limits a/a0 -> 1 (V0 -> 0) and sqrt k (V0 -> inf).

Usage: python scripts/stress_adhesionless.py [--tol 1e-3]
"""
import argparse
import math
import time

import numpy as np

from rollsweep.solvers.adhesionless import solve_adhesionless


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tol", type=float, default=1e-3)
    args = parser.parse_args()
    ks = [1e-4, 1e-3, 1e-2, 0.1, 0.5, 0.9, 1.0]
    speeds = np.logspace(-5, 5, 21)
    rows, t0 = [], time.perf_counter()
    for k in ks:
        for V0 in speeds:
            r = solve_adhesionless(k, float(V0), tol=args.tol)
            rows.append(r)
            if not r.converged or not r.accuracy_met:
                print(f"k = {k:g}, V0 = {V0:.3g}: converged = {r.converged}, {r.reason}")
    converged = [r for r in rows if r.converged]
    met = [r for r in converged if r.accuracy_met]
    seconds = np.array([r.seconds for r in rows])
    print(f"{len(rows)} cases: {len(converged)} converged, {len(met)} met tol {args.tol:g}; "
          f"median {np.median(seconds):.3f} s, max {seconds.max():.2f} s, total {time.perf_counter() - t0:.1f} s")
    for k in ks:
        low = next(r for r in rows if r.k == k and r.V0 == speeds[0])
        high = next(r for r in rows if r.k == k and r.V0 == speeds[-1])
        peak = max((r for r in rows if r.k == k and r.converged), key=lambda r: r.mu_R_over_a0)
        width = "failed" if high.half_width is None else f"{high.half_width:.4f}"
        print(f"k = {k:<6g} a/a0 at V0 = 1e-5: {low.half_width:.4f}, at 1e5: {width} "
              f"(sqrt k = {math.sqrt(k):.4f}); max mu R/a0 = {peak.mu_R_over_a0:.4f} at V0 = {peak.V0:.3g}")


if __name__ == "__main__":
    main()
