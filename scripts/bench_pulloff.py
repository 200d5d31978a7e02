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
    python scripts/bench_pulloff.py --lam 5 10 --k 1e-3 --V0 0.1 1 10 1000 --reference

With ``--reference`` each pull-off is also set against the same case solved to
tol = 1e-7 on the same domain (the domain's length held at the one the case's
own tol gives, so that only the discretisation differs: the levels go on to
N of about 3000): the distances of W and F_T* from it, in units of the
pull-off's own estimates (a value above 1 is an estimate that missed).
"""
from __future__ import annotations

import argparse
import itertools
import time

from rollsweep.model import JKR_PULLOFF_LOAD, Problem
from rollsweep.solvers import rolling
from rollsweep.solvers.base import SolverSettings
from rollsweep.solvers.rolling import solve

#: each time is the shortest of this many solves (``--repeat``): the solves are deterministic, and the shortest
#: is the one least disturbed by whatever else the machine runs
REPEAT = 1
#: the tolerance of the ``--reference`` solve
REFERENCE_TOL = 1e-7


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
    ap.add_argument("--reference", action="store_true",
                    help="instead of the held-V column, the distance from the case solved to tol 1e-7 on its domain")
    args = ap.parse_args()
    global REPEAT
    REPEAT = args.repeat
    last = ("reference W_po, F_T*; |dW|/estimate, |dF_T*|/estimate" if args.reference
            else "held V: time (s), ratio, W_po - W_po(V0), estimates")
    print(f"| lam | k | V0 | loaded time (s) | pull-off time (s) | ratio | W_po | estimate | met | JKR error "
          f"| {last} |")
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
              f"| {reference_column(pulloff) if args.reference else held_column(pulloff, t_loaded)} |", flush=True)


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


def reference_column(pulloff):
    """The pull-off solved to REFERENCE_TOL on the domain of the default tol it was solved to, and the distances
    from it."""
    own_domain, default_tol = rolling.domain_half_length, SolverSettings().tol
    rolling.domain_half_length = lambda tabor, load, tol: own_domain(tabor, load, default_tol)
    try:
        ref = solve(Problem(lam=pulloff.lam, k=pulloff.k, W="pulloff", V0=pulloff.V0), tol=REFERENCE_TOL, atol=1e-12)
    finally:
        rolling.domain_half_length = own_domain
    if not ref.converged:
        return f"failed: {ref.reason}"
    dW = abs(pulloff.W - ref.W) / pulloff.W_error_estimate
    dF = abs(pulloff.FT_star - ref.FT_star) / pulloff.error_estimate
    return (f"{ref.W:.9f} ± {ref.W_error_estimate:.1e}, {ref.FT_star:.9g} ± {ref.error_estimate:.1e} (N = {ref.N}); "
            f"{dW:.2f}, {dF:.2f}")


if __name__ == "__main__":
    main()
