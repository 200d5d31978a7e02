"""Two routes to the viscoelastic pull-off at lam ~ 10, and the pull-off at a held V between them.

The default solve continues the pull-off from lam = 1 by searching for each
next fold from the last one (bracketing, unloading) and then follows the
branch past that fold to its lowest load (docs/model.md §4, "Internal
folds").  The route here follows the fold itself by its tangent in ln lam
(:func:`rollsweep.bem.fold.fold_tabor_tangent`), factor FOLD_STEP per step, on
the solver's adapted meshes, at the V of each last fold, and then refines the
fold it reaches with ``rollsweep.solve`` started from it.  Where the two
pull-offs differ, the pull-off at a held V (not tied to W) is solved for V
between theirs (:func:`pulloff_at_speed`), to show which of them satisfies
V = V0 a0(W_po(V))/beta.

    python scripts/pulloff_branches.py --lam 7 --lam 9 --lam 10 --k 1e-3 --V0 1

One line per lam and route: W_po +- estimate, V, seconds; then the held-V pull-offs.
"""
from __future__ import annotations

import math
import time

import click
import numpy as np

from rollsweep.bem.adapt import domain_half_length, initial_features
from rollsweep.bem.fold import fold_tabor_tangent, solve_fold
from rollsweep.bem.materials import Material
from rollsweep.bem.mesh import graded_mesh
from rollsweep.model import Problem, gap_from_logy, speed_from_V0
from rollsweep.solvers.base import settings_from
from rollsweep.solvers.level import Level
from rollsweep.solvers.result import Fields, SolveResult
from rollsweep.solvers.rolling import PULLOFF_TARGET, CaseSolver, Stage, solve

#: factor on lam per step of the fold followed by its tangent (the extended system converges in 3-6 iterations
#: from the tangent's prediction up to 1.25 at lam = 1, k = 1e-3, V0 = 1, not at 1.6)
FOLD_STEP = 1.25
#: ... and the smallest factor tried after failures
MIN_FOLD_STEP = 1.005


def fitted_approach(system, s):
    """The Delta that fits F(s, Delta) = F(s, 0) + Delta = 0 best in least squares (the datum of Delta moves with V)."""
    return -float(np.mean(system.residual(s, 0.0)[0]))


def fold_by_tangent(problem, settings):
    """The fold at problem.tabor followed from lam = 1 by its tangent, as a Level."""
    material = Material(problem.k)
    cs = CaseSolver(problem, material, settings)
    half = domain_half_length(problem.tabor, cs.speed_load, settings.tol)
    tabor = 1.0
    stage = Stage(tabor, PULLOFF_TARGET)
    level = cs.solve_level(stage, graded_mesh(initial_features(None), half, 1.0))
    level, _ = cs.adapt(stage, level, half, rounds=2)
    factor = FOLD_STEP
    while tabor < problem.tabor:
        new = min(problem.tabor, tabor * factor)
        ds, _ = fold_tabor_tangent(level.system, level.s, level.approach)
        system = cs.system(new, level.mesh)  # at the V of the last fold's load
        s0 = level.s + math.log(new / tabor) * ds
        out = solve_fold(system, s0, fitted_approach(system, s0))
        if not out.converged:
            factor = math.sqrt(factor)
            if factor < MIN_FOLD_STEP:
                raise click.ClickException(f"the fold by its tangent failed at lam = {new:.4g}: {out.reason}")
            continue
        factor = min(FOLD_STEP, factor * 1.2)
        cs.pulloff.estimate = out.load
        stage = Stage(new, PULLOFF_TARGET)
        level, _ = cs.adapt(stage, Level(system, out.s, out.approach, out.load, out.iterations), half,
                            rounds=1, step=True)
        tabor = new
    return level


def as_initial(level, problem):
    """A converged SolveResult with the fields of ``level``, to start ``rollsweep.solve`` from."""
    system = level.system
    H, _ = gap_from_logy(level.s, system.tabor)
    return SolveResult(lam=problem.tabor, k=problem.k, W=level.load, V0=problem.V0, V=system.speed, pulloff=True,
                       Delta=level.approach, converged=True,
                       fields=Fields(system.mesh.nodes.copy(), system.pressure(level.s), system.deflection(level.s),
                                     H, system.mesh.widths.copy()))


def pulloff_at_speed(tabor, k, speed, settings):
    """The pull-off at a held V: the branch's lowest load (``Problem(..., V=speed)``, past internal folds)."""
    return solve(Problem(tabor, k, "pulloff", V=speed), settings=settings)


def line(route, res, seconds, problem):
    if not res.converged:
        return f"lam = {problem.tabor:g}, {route}: failed ({res.reason})"
    return (f"lam = {problem.tabor:g}, {route}: W_po = {res.W:.6f} +- {res.W_error_estimate:.1e}, V = {res.V:.4f}, "
            f"{seconds:.1f} s" + (f" [{res.reason}]" if res.reason else ""))


@click.command()
@click.option("--lam", type=float, multiple=True, default=(7.0, 9.0, 10.0), show_default=True)
@click.option("--k", type=float, default=1e-3, show_default=True)
@click.option("--V0", "V0", type=float, default=1.0, show_default=True)
@click.option("--tol", type=float, default=1e-3, show_default=True)
def main(lam, k, V0, tol):
    """Pull-off by the default solve and by the fold followed by its tangent, and the held-V pull-offs between."""
    settings = settings_from(None, tol=tol)
    for tabor in lam:
        problem = Problem(tabor, k, "pulloff", V0)
        t0 = time.perf_counter()
        default = solve(problem, settings=settings, fields=True)
        click.echo(line("default", default, time.perf_counter() - t0, problem))
        t0 = time.perf_counter()
        try:
            level = fold_by_tangent(problem, settings)
        except click.ClickException as exc:
            click.echo(f"lam = {tabor:g}, tangent: {exc.message}")
            continue
        refined = solve(problem, settings=settings, fields=True, initial=as_initial(level, problem))
        click.echo(line("tangent", refined, time.perf_counter() - t0, problem))
        if default.converged and refined.converged and abs(default.W - refined.W) > 1e-3 * abs(default.W):
            speeds = np.linspace(min(default.V, refined.V), max(default.V, refined.V), 8)
            click.echo(f"  pull-off at a held V (and V0 a0(W)/beta, the V it implies at V0 = {V0:g}):")
            for speed in speeds:
                held = pulloff_at_speed(tabor, k, speed, settings)
                if not held.converged:
                    click.echo(f"    V = {speed:.4f}: failed ({held.reason})")
                    continue
                click.echo(f"    V = {speed:.4f}: W = {held.W:.5f} +- {held.W_error_estimate:.1e} "
                           f"({speed_from_V0(V0, held.W):.4f})")


if __name__ == "__main__":
    main()
