"""The physical branch at a fixed V traced on one fine mesh: every fold of W on the way to pull-off.

An independent check of the pull-off search (rollsweep.solvers.pulloff): the
case is continued in lam at W = 0 (as the solver's cold start does), carried
over to a single mesh whose elements are ``--element`` wide over the whole
region the contact edges cross (from 0.3 outside the W = 0 tensile peaks
inwards), and then followed by pseudo-arclength continuation in the
(Delta, W) plane towards decreasing W, with no re-meshing, until W has risen
back to ``--stop`` times its lowest value.  It prints every fold of W it
passes and the lowest load, which is the pull-off of a cylinder unloaded
under load control (it snaps through the shallow internal folds).

    python scripts/trace_branch.py --lam 9 --V 2.574      # folds at -5.2037/-5.2028, lowest -5.8667
    python scripts/trace_branch.py --lam 10 --V 2.844     # folds at -5.6046/-5.6034, lowest -6.352
"""
from __future__ import annotations

import time
from types import SimpleNamespace

import click

from rollsweep.bem.adapt import interpolate_state
from rollsweep.bem.continuation import ContinuationFailure, Trace, follow_curve, state_metric
from rollsweep.bem.equations import Constraint
from rollsweep.bem.materials import Material
from rollsweep.bem.mesh import Feature, graded_mesh
from rollsweep.model import JKR_PULLOFF_LOAD, Problem
from rollsweep.solvers.base import settings_from
from rollsweep.solvers.level import measure
from rollsweep.solvers.rolling import CaseSolver, Stage, domain_half_length, initial_features


def compressed_state(tabor, k, speed):
    """The Level at W = 0 and lam = ``tabor``, V = ``speed``, by the solver's continuation in lam."""
    cs = CaseSolver(Problem(tabor, k, "pulloff", V=speed), Material(k), settings_from(None, tol=1e-3))
    half = domain_half_length(tabor, abs(JKR_PULLOFF_LOAD), 1e-3)
    stage = Stage(min(tabor, 1.0), 0.0)
    level = cs.solve_level(stage, graded_mesh(initial_features(0.0), half, 1.0))
    level, _ = cs.adapt(stage, level, half, rounds=2)
    if tabor > 1.0:
        level = cs.continue_in_tabor(stage, level, tabor, half)
    return cs, level


@click.command()
@click.option("--lam", "tabor", type=float, default=9.0, show_default=True)
@click.option("--k", type=float, default=1e-3, show_default=True)
@click.option("--V", "speed", type=float, default=2.574, show_default=True, help="V = v tau/beta, held.")
@click.option("--element", type=float, default=0.004, show_default=True,
              help="Element width over the region the edges cross.")
@click.option("--stop", type=float, default=0.75, show_default=True,
              help="Stop once W has risen back to this fraction of its lowest value.")
@click.option("--state-weight", type=float, default=1.0, show_default=True,
              help="Where a step collapses, go on with the state in the arclength, weighted so (0: stop there).")
def main(tabor, k, speed, element, stop, state_weight):
    """Trace W(Delta) at fixed V on one fine mesh from W = 0 to past the pull-off."""
    cs, level = compressed_state(tabor, k, speed)
    m = measure(level)
    fine = Feature(m["peak_left"] - 0.3, m["peak_right"] + 0.3, element, 0.1, "edges")
    mesh = graded_mesh([fine], 0.5 * level.mesh.length, 1.0)
    system = cs.system(tabor, mesh, speed)
    out = system.newton(interpolate_state(mesh, tabor, *level.guess()), level.approach, Constraint.load_control(0.0))
    if not out.converged:
        raise click.ClickException(f"no W = 0 state on the fine mesh: {out.reason}")
    click.echo(f"lam = {tabor:g}, k = {k:g}, V = {speed:g}: N = {mesh.size} (elements of {element:g} on "
               f"[{fine.left:.3f}, {fine.right:.3f}])")
    start = SimpleNamespace(s=out.s, approach=out.approach)
    prev = lowest = None
    t0 = time.perf_counter()
    ended = ""
    metric = orientation = None
    while True:
        try:
            for point in follow_curve(system, start, Trace(), unload=orientation is None, orientation=orientation,
                                      max_step=0.05, max_log_change=0.3, metric=metric):
                if prev is not None and (point.t_load >= 0) != (prev.t_load >= 0):
                    kind, value = ("minimum", min(prev.load, point.load)) if point.t_load >= 0 else \
                        ("maximum", max(prev.load, point.load))
                    click.echo(f"fold ({kind}) of W at {value:.6f}, Delta = {point.approach:.5f}  "
                               f"[{time.perf_counter() - t0:.0f} s]")
                lowest = point if lowest is None or point.load < lowest.load else lowest
                prev = point
                if lowest.load < 0 and point.load > stop * lowest.load:
                    break
            break
        except ContinuationFailure as exc:  # the lowest load met so far is still worth reporting
            if lowest is None:
                raise click.ClickException(f"the trace failed at its first step: {exc}") from None
            if metric is None and state_weight > 0:
                # Delta and W turn together here: on from the last point with the state in the arclength
                click.echo(f"{exc}: on with the state in the arclength  [{time.perf_counter() - t0:.0f} s]")
                metric = state_metric(mesh, state_weight)
                start, orientation = prev, (prev.t_approach, prev.t_load, prev.t_state)
                continue
            ended = f", where the trace stopped ({exc}), not past the pull-off"
            break
    click.echo(f"lowest load {lowest.load:.6f} (Delta = {lowest.approach:.5f}){ended}; "
               f"{time.perf_counter() - t0:.0f} s")


if __name__ == "__main__":
    main()
