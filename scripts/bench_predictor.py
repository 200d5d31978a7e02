"""The continuation's second-order predictor against the tangent (Euler) predictor, case by case.

Each case is solved twice in this process, with ``follow_curve``'s
``curvature`` predictor (the default) and without it (its default switched
off for the whole solver), in alternating order, so that whatever the
second run of a case gains from the first (caches, a warm machine) falls
to each predictor in turn.  Printed: both times, their ratio, both
results with the larger of the two error estimates, and whether their
difference lies within it.  The predictor only moves the corrector's
starting point, so the results must agree to their error estimates.

    python scripts/bench_predictor.py                  # loaded and pull-off cases at lam = 10, 30, 50
    python scripts/bench_predictor.py --pulloff-only --lam 20 --V0 0.1
"""
from __future__ import annotations

import argparse
import itertools

from bench_pulloff import timed

from rollsweep.bem.continuation import follow_curve
from rollsweep.model import Problem


def solved_with(problem, curvature):
    """(result, seconds) of ``problem`` with the curvature predictor on or off."""
    follow_curve.__kwdefaults__["curvature"] = curvature
    try:
        return timed(problem)
    finally:
        follow_curve.__kwdefaults__["curvature"] = True


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--lam", type=float, nargs="+", default=[10.0, 30.0, 50.0])
    ap.add_argument("--k", type=float, default=1e-3)
    ap.add_argument("--V0", type=float, nargs="+", default=[1.0])
    ap.add_argument("--pulloff-only", action="store_true")
    args = ap.parse_args()
    loads = ["pulloff"] if args.pulloff_only else [0.1, "pulloff"]
    print("| lam | W | V0 | tangent predictor (s) | second-order (s) | ratio | W or F_T* (second-order) "
          "| difference | estimate | within |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for i, (lam, W, V0) in enumerate(itertools.product(args.lam, loads, args.V0)):
        problem = Problem(lam=lam, k=args.k, W=W, V0=V0)
        order = (False, True) if i % 2 == 0 else (True, False)
        runs = {curvature: solved_with(problem, curvature) for curvature in order}
        (old, t_old), (new, t_new) = runs[False], runs[True]
        if not (old.converged and new.converged):
            print(f"| {lam:g} | {W} | {V0:g} | {t_old:.1f} | {t_new:.1f} | | failed: {old.reason or new.reason} "
                  "| | | |", flush=True)
            continue
        if W == "pulloff":
            value, other = new.W, old.W
            estimate = max(new.W_error_estimate, old.W_error_estimate)
        else:
            value, other = new.FT_star, old.FT_star
            estimate = max(new.error_estimate, old.error_estimate)
        difference = abs(value - other)
        print(f"| {lam:g} | {W} | {V0:g} | {t_old:.1f} | {t_new:.1f} | {t_new / t_old:.2f} | {value:.6f} "
              f"| {difference:.1e} | {estimate:.1e} | {'yes' if difference <= estimate else 'NO'} |", flush=True)


if __name__ == "__main__":
    main()
