"""Speed: rollsweep's default solve against the textbook approach, side by side in one process.

The textbook approach (the paper's, section 2): a uniform mesh, the dense
influence matrix, Newton-Raphson with the full dense Jacobian factorised every
iteration, and a cold start by stepping the approach Delta from a separated
state (each step warm-started from the last) until the target load is
bracketed, then Newton under load control.  It shares rollsweep's discrete
equations and Newton step, so only the strategy differs.  It is run at N = 500, 1000, 2000
on L = 16; rollsweep runs at its default tolerance from a cold start.  Errors
are against a converged reference (rollsweep at tol = 1e-6, cross-checked
against Richardson on the uniform meshes).

    python scripts/bench_speed.py [--repeat 3]
"""
from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from rollsweep import Problem, solve  # noqa: E402
from rollsweep.bem.equations import BemSystem, Constraint  # noqa: E402
from rollsweep.bem.materials import Material  # noqa: E402
from rollsweep.bem.mesh import uniform_mesh  # noqa: E402
from rollsweep.model import ZETA, friction_star_factor, speed_from_V0  # noqa: E402

CASE = dict(tabor=3.0, k=1e-3, load=0.1, V0=1.0)


def textbook_solve(tabor, k, load, V0, n, length, d_step=0.5):
    """Dense Newton-Raphson on a uniform mesh from a cold start by stepping Delta.

    The discrete equations and Newton iteration are rollsweep's own (same
    unknowns s = ln(h/eps), same step cap), so the comparison isolates what
    the solver adds: graded meshes, coarse-to-fine warm starts, Richardson
    instead of brute resolution.  Cold start: Delta is stepped by ``d_step``
    from a separated state, each step a displacement-controlled Newton solve
    from the last, until W crosses the target; then Newton under load control.
    Returns (F_T*, Newton iterations).
    """
    system = BemSystem(uniform_mesh(n, length), tabor, Material(k), speed_from_V0(V0, load))
    delta = -5.0 / (ZETA * tabor)
    s = np.log1p(ZETA * tabor * (system.rigid_gap - delta))
    total, previous = 0, None
    while True:
        out = system.newton(s, delta, Constraint.displacement_control(delta), max_iter=100, chord=False)
        total += out.iterations
        s = out.s
        if previous is not None and previous < load <= out.load:
            break
        previous = out.load
        delta += d_step
    out = system.newton(s, delta, Constraint.load_control(load), max_iter=100, chord=False)
    total += out.iterations
    P = system.pressure(out.s)
    slope = system.coupling * (system.D @ P)
    return -friction_star_factor(tabor, load) * float(system.mesh.widths @ (P * slope)), total


def newton_iteration_seconds(n, length=16.0):
    """Wall time of one dense Newton iteration (residual, bordered matrix, LU) at N elements."""
    system = BemSystem(uniform_mesh(n, length), CASE["tabor"], Material(CASE["k"]),
                       speed_from_V0(CASE["V0"], CASE["load"]))
    s = np.log1p(ZETA * CASE["tabor"] * system.rigid_gap + 1.0)
    t0 = time.perf_counter()
    system.newton(s, 0.0, Constraint.load_control(CASE["load"]), max_iter=3, chord=False)
    return (time.perf_counter() - t0) / 3


def best_time(fn, repeat):
    times, out = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return min(times), out


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--sizes", type=int, nargs="+", default=[500, 1000, 2000])
    args = parser.parse_args()
    problem = Problem(CASE["tabor"], CASE["k"], CASE["load"], CASE["V0"])
    ref = solve(problem, tol=1e-6)
    print(f"case lam = 3, k = 1e-3, W = 0.1, V0 = 1; reference F_T* = {ref.FT_star:.8f} "
          f"(+- {ref.error_estimate:.1e}, N = {ref.N})")
    t_ours, ours = best_time(lambda: solve(problem), args.repeat)
    err_ours = abs(ours.FT_star - ref.FT_star) / ref.FT_star
    print(f"\n{'method':34s} {'N':>6s} {'seconds':>9s} {'rel. error':>11s} {'Newton its':>10s}")
    print(f"{'rollsweep default (tol 1e-3)':34s} {ours.N:6d} {t_ours:9.3f} {err_ours:11.2e} {ours.iterations:10d}")
    rows = []
    for n in args.sizes:
        t, (ft, its) = best_time(lambda n=n: textbook_solve(**CASE, n=n, length=16.0), max(1, args.repeat - 1))
        err = abs(ft - ref.FT_star) / ref.FT_star
        rows.append((n, t, err))
        print(f"{'textbook dense NR, uniform L = 16':34s} {n:6d} {t:9.3f} {err:11.2e} {its:10d}")
    print()
    for n, t, err in rows:
        verdict = "more" if err > err_ours else "as or less"
        print(f"speed-up over textbook N = {n}: {t / t_ours:6.1f}x  (textbook error {err:.1e}, {verdict} "
              f"than rollsweep's {err_ours:.1e})")
    print("\nlower bound for any cold start on a uniform mesh: 10 dense Newton iterations")
    for n, _, _ in rows:
        t10 = 10 * newton_iteration_seconds(n)
        print(f"  N = {n}: 10 iterations take {t10:.2f} s -> rollsweep is {t10 / t_ours:.1f}x faster")
    matched = [r for r in rows if r[2] <= max(err_ours, 1e-3)]
    if matched:
        n, t, err = min(matched, key=lambda r: r[1])
        print(f"cheapest textbook mesh meeting the same accuracy ({max(err_ours, 1e-3):.1e}): N = {n}, "
              f"ratio {t / t_ours:.1f}x")


if __name__ == "__main__":
    main()
