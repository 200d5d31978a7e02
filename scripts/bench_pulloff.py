"""Pull-off cost against a loaded case of the same lam, and the elastic pull-off against JKR.

For each (lam, k, V0) given, solves the loaded case W = 0.1 and the pull-off
in this process, one after the other, and prints their times, the ratio,
the pull-off load with its error estimate, and (for k = 1) its distance from
the JKR limit -(3/4)(4 pi)^(1/3) (docs/model.md §5), which the
Maugis-Tabor pull-off approaches as lam grows.  For a viscoelastic solid it
then solves the pull-off at the speed that one found, held
(``Problem(..., V=...)``, the SI entry points' pull-off): its time, its ratio
to the loaded case, and its load's distance from the first, against the two
error estimates.

    python scripts/bench_pulloff.py                      # lam 3, 10 for k = 1 and 1e-3 at V0 = 1
    python scripts/bench_pulloff.py --lam 3 10 30 --k 1  # the JKR column
    python scripts/bench_pulloff.py --lam 5 10 --k 1e-3 --V0 0.1 1 10 1000 --repeat 3
"""
from __future__ import annotations

import argparse
import itertools
import time

from rollsweep.model import JKR_PULLOFF_LOAD, Problem
from rollsweep.solvers.rolling import solve

#: each time is the shortest of this many solves (``--repeat``): the solves are deterministic, and the shortest
#: is the one least disturbed by whatever else the machine runs
REPEAT = 1


def timed(problem):
    times = []
    for _ in range(REPEAT):
        start = time.perf_counter()
        result = solve(problem)
        times.append(time.perf_counter() - start)
    return result, min(times)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--lam", type=float, nargs="+", default=[3.0, 10.0])
    ap.add_argument("--k", type=float, nargs="+", default=[1.0, 1e-3])
    ap.add_argument("--V0", type=float, nargs="+", default=[1.0])
    ap.add_argument("--repeat", type=int, default=1, help="time each solve as the shortest of this many")
    args = ap.parse_args()
    global REPEAT
    REPEAT = args.repeat
    print("| lam | k | V0 | loaded time (s) | pull-off time (s) | ratio | W_po | estimate | met | JKR error "
          "| held V: time (s), ratio, W_po - W_po(V0), estimates |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for k, lam, V0 in itertools.product(args.k, args.lam, args.V0):
        loaded, t_loaded = timed(Problem(lam=lam, k=k, W=0.1, V0=V0))
        pulloff, t_pulloff = timed(Problem(lam=lam, k=k, W="pulloff", V0=V0))
        if not pulloff.converged:
            print(f"| {lam:g} | {k:g} | {V0:g} | {t_loaded:.2f} | {t_pulloff:.2f} | | failed: {pulloff.reason} "
                  "| | | |", flush=True)
            continue
        jkr = f"{abs(pulloff.W / JKR_PULLOFF_LOAD - 1):.1e}" if k == 1 else ""
        status = "yes" if pulloff.accuracy_met else f"no ({pulloff.reason})"
        print(f"| {lam:g} | {k:g} | {V0:g} | {t_loaded:.2f} | {t_pulloff:.2f} | {t_pulloff / t_loaded:.1f} "
              f"| {pulloff.W:.6f} | {pulloff.W_error_estimate:.1e} | {status} | {jkr} "
              f"| {held_column(pulloff, t_loaded)} |", flush=True)


def held_column(pulloff, t_loaded):
    """The pull-off at the V ``pulloff`` found, held: time, ratio to the loaded case, load difference."""
    if pulloff.k == 1:
        return ""  # no speed dependence: the same solve
    held, t_held = timed(Problem(lam=pulloff.lam, k=pulloff.k, W="pulloff", V=pulloff.V))
    if not held.converged:
        return f"failed: {held.reason}"
    met = "" if held.accuracy_met else ", not met"
    return (f"{t_held:.2f}, {t_held / t_loaded:.1f}, {held.W - pulloff.W:+.1e}, "
            f"{pulloff.W_error_estimate + held.W_error_estimate:.1e}{met}")


if __name__ == "__main__":
    main()
