"""Pseudo-arclength continuation of the load-approach curve W(Delta), branch selection, pull-off.

The curve is followed from a separated state (weak attraction, small
deflection) towards compression.  Arclength is measured in the (Delta, W)
plane (or, with a ``metric``, with the state added to it); the bordered
tangent stays regular at the folds of Delta (jump-in, displacement-controlled
pull-off) and of W (load-controlled pull-off), and with the state in the
arclength also where both turn together.

Along the curve, as the contact grows, W falls (approach, jump-in, unstable
small contacts) to its minimum -- the pull-off load under load control --
and then rises.  The physical branch under load control is the rising part
after that minimum: it is what unloading from compression reaches.  Only the
sign of dW along the curve is used to tell the branches apart, never the
sign of dDelta: Delta depends on the datum of the deflection, and the
viscoelastic kernel's datum carries a constant that grows like ln V and
shears the W(Delta) curve (at large V the contact branch runs towards
decreasing Delta).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Optional

import numpy as np

from ..errors import NumericalFailure, below_pulloff_reason
from ..model import ZETA, logy_from_gap
from .equations import Constraint

#: Newton tolerance on the points of a traced curve: they only guide the way to
#: the solution, which is then converged to the full tolerance.
PATH_TOL = 1e-7
#: largest change of s = ln(h/eps) between neighbouring states of one branch.
MAX_BRANCH_JUMP = 0.5
#: Newton iterations of one displacement-controlled solve in the pull-off refinement: from the nearest state
#: solved it converges in a few, and a step past the end of the branch (halved and retried) should fail fast.
#: With 100 the failures dominated (lam = 10, k = 1e-3, V0 = 10 pull-off: 56 s against 28 s with 40, same W);
#: with 20 or 30 a level of the V0 = 1e-3 pull-off failed.
REFINE_MAX_ITER = 40


class ContinuationFailure(NumericalFailure):
    """The curve could not be followed (carries the reason)."""


@dataclass
class CurvePoint:
    """One converged point of the load-approach curve."""

    s: np.ndarray
    approach: float
    load: float
    t_approach: float = 0.0
    t_load: float = 0.0
    #: ds along the same unit tangent
    t_state: Optional[np.ndarray] = None


@dataclass
class Trace:
    """The traced load-approach curve and the cost of tracing it."""

    points: list = field(default_factory=list)
    newton_iterations: int = 0



def separated_state(system, gap_ratios=(6.0, 12.0, 30.0)):
    """Solution at an approach where the closest rigid gap is h = 6 eps (weak interaction).

    Farther starts are tried when Newton does not converge there.
    """
    for ratio in gap_ratios:
        approach = -(ratio - 1.0) / (ZETA * system.tabor)
        s0 = logy_from_gap(system.rigid_gap - approach, system.tabor)
        out = system.newton(s0, approach, Constraint.displacement_control(approach))
        if out.converged:
            return out
    raise ContinuationFailure(f"no separated start: {out.reason}")


def follow_curve(system, start, trace, step=0.05, max_step=None, max_steps=2000, max_log_change=0.7,
                 unload=False, orientation=None, metric=None, *, curvature=True):
    """Yield CurvePoints along W(Delta) from ``start``, recording them (and the Newton work) in ``trace``.

    The curve is followed towards increasing Delta (approach), or with
    ``unload`` towards decreasing W, or along ``orientation`` = (dDelta, dW)
    (the direction it had when a walk resumes on another mesh).

    Predictor: the tangent step, with ``curvature`` (from the second step
    on) plus (h^2/2) times the turn of the unit tangent per unit arclength over
    the last step, x + h t + (h^2/2) (t - t_prev)/h_prev: a second-order
    predictor, which starts the corrector O(h^3) from the curve instead of
    O(h^2).  The corrector solves on the hyperplane normal to t through
    x + h t, as without it.  On the lam = 100, k = 1e-3, V0 = 1e-3 pull-off's
    descent (a wiggling branch followed through thousands of short steps),
    in two pairs of 300 s runs from the same state at W = -2.3043, it went
    32 % and 41 % farther down in W (0.070 against 0.053, 0.086 against
    0.061); on the loaded and pull-off cases of scripts/bench_predictor.py,
    whose curves are short, the times are the same and so are the results.

    Step control: the step grows by 1.5 after an easy corrector (<= 4 Newton
    iterations), halves after a failed one; the predicted change of s = ln(h/eps)
    is capped at ``max_log_change`` so the jump-in is walked, not jumped.

    With ``metric`` (weights of the state, :func:`state_metric`) the
    arclength counts the state as well as (Delta, W)
    (:meth:`rollsweep.bem.equations.BemSystem.tangent`), and ``orientation``
    may be (dDelta, dW, ds).  That goes through a near-cusp of the curve,
    where Delta and W turn together and the step measured in the (Delta, W)
    plane alone collapses (lam = 50 and 100, k = 1e-3, V0 = 1 pull-offs).
    """
    if max_step is None:
        max_step = 0.5
    s, approach = start.s, start.approach
    load = system.load(s)
    direction = (1.0, 0.0) if orientation is None else orientation
    ds, tD, tW = system.tangent(s, approach, direction, metric)
    if orientation is not None:
        flip = _along(metric, (tD, tW, ds), orientation) < 0
    else:
        flip = (tW > 0) if unload else (tD < 0)
    if flip:
        ds, tD, tW = -ds, -tD, -tW
    point = CurvePoint(s, approach, load, tD, tW, ds)
    trace.points.append(point)
    yield point
    h = step
    turn = None
    for _ in range(max_steps):
        h = min(h, max_log_change / max(float(np.max(np.abs(ds))), 1e-300))
        while True:
            if h < 1e-9:
                raise ContinuationFailure(f"continuation step collapsed near Delta = {approach:.4g}, W = {load:.4g}")
            pred_s, pred_D, pred_W = s + h * ds, approach + h * tD, load + h * tW
            constraint = Constraint(tW, tD, load=pred_W, approach=pred_D,
                                    row=None if metric is None else metric * ds, state=pred_s)
            guess_s, guess_D = pred_s, pred_D
            if turn is not None:
                guess_s, guess_D = pred_s + 0.5 * h * h * turn[0], pred_D + 0.5 * h * h * turn[1]
            out = system.newton(guess_s, guess_D, constraint, max_iter=12, tol=PATH_TOL)
            trace.newton_iterations += out.iterations
            if out.converged and _distance(metric, out, (pred_s, pred_D, pred_W)) < 0.5 * h + 1e-12:
                break
            h *= 0.5
        new_ds, new_tD, new_tW = system.tangent(out.s, out.approach, (tD, tW, ds), metric)
        if _along(metric, (new_tD, new_tW, new_ds), (tD, tW, ds)) < 0:
            new_ds, new_tD, new_tW = -new_ds, -new_tD, -new_tW
        if curvature:
            turn = ((new_ds - ds) / h, (new_tD - tD) / h)
        s, approach, load = out.s, out.approach, out.load
        ds, tD, tW = new_ds, new_tD, new_tW
        point = CurvePoint(s, approach, load, tD, tW, ds)
        trace.points.append(point)
        yield point
        if out.iterations <= 4:
            h = min(1.5 * h, max_step)
    raise ContinuationFailure(f"no target reached in {max_steps} continuation steps")


def state_metric(mesh, weight=1.0):
    """Weights ``weight`` w_i (the element widths) of the state in the arclength of :func:`follow_curve`: the
    state's part of the arclength is then the continuum integral of ds^2 over X, the same on any mesh."""
    return weight * mesh.widths


def _along(metric, tangent, other):
    """Inner product of two tangents (dDelta, dW[, ds]), with the state's part when ``metric`` and both ds are
    given."""
    product = tangent[0] * other[0] + tangent[1] * other[1]
    if metric is None or len(tangent) < 3 or len(other) < 3:
        return product
    return product + float(metric @ (tangent[2] * other[2]))


def _distance(metric, out, predicted):
    """Distance of a corrected point from the predicted one, in the arclength's metric."""
    pred_s, pred_D, pred_W = predicted
    if metric is None:
        return math.hypot(out.approach - pred_D, out.load - pred_W)
    return math.sqrt((out.approach - pred_D) ** 2 + (out.load - pred_W) ** 2 + float(metric @ (out.s - pred_s) ** 2))


def trace_to_load(system, target, trace=None, max_step=None):
    """Follow the curve until it crosses W = target on the stable rising branch.

    Returns the bracketing pair of CurvePoints (before, after).  Raises
    ContinuationFailure with reason ``"load below pull-off"`` when the curve turns
    upward at a minimum above the target.
    """
    trace = trace if trace is not None else Trace()
    start = separated_state(system)
    prev = None
    minimum = math.inf
    for point in follow_curve(system, start, trace, max_step=max_step):
        if prev is not None:
            minimum = min(minimum, prev.load)
            rising = point.t_load > 0 and prev.t_load > 0
            if rising and prev.load < target <= point.load:
                return prev, point
            if rising and target < minimum:
                raise ContinuationFailure(below_pulloff_reason(target, minimum))
        prev = point
    raise ContinuationFailure("curve ended")  # pragma: no cover - follow_curve raises first


def refine_pulloff(system, s, approach, width=None, xtol=1e-10, max_solves=80):
    """Locate the minimum of W(Delta) (the pull-off load) near a given state.

    The root of the slope g(Delta) = dW/dDelta is bracketed by walking downhill
    from ``approach`` and then found by the Illinois variant of regula falsi.
    Each evaluation is a displacement-controlled Newton solve warm-started
    from the nearest state already solved, so the branch is kept; a failed
    solve (a step past the end of the branch) halves the step.  W is
    stationary there, so W is located far more precisely than Delta.

    Returns the NewtonOutcome at the minimum and the Newton iterations spent.
    """
    solved = []
    iterations = 0

    def solve_at(D):
        nonlocal iterations
        s0 = min(solved, key=lambda o: abs(o.approach - D)).s if solved else s
        out = system.newton(s0, D, Constraint.displacement_control(D), max_iter=REFINE_MAX_ITER)
        iterations += out.iterations
        # a large change of the state means Newton left the branch (past its end)
        if not out.converged or (solved and np.max(np.abs(out.s - s0)) > MAX_BRANCH_JUMP):
            return None, None
        solved.append(out)
        return out, system.load_slope(out.s, out.approach)

    out, g = solve_at(approach)
    if out is None:
        raise ContinuationFailure("pull-off refinement: no solution at the starting approach")
    step = width if width is not None else 0.05 * (1.0 + abs(approach))
    step = -math.copysign(step, g)
    a, ga, oa = approach, g, out
    b = gb = ob = None
    while len(solved) < max_solves:
        out, g = solve_at(a + step)
        if out is None:
            step *= 0.5
            if abs(step) < xtol:
                raise ContinuationFailure("pull-off refinement: the branch ends before the load minimum")
            continue
        if g * ga <= 0:
            b, gb, ob = a + step, g, out
            break
        if abs(g) > abs(ga):  # walking uphill on the slope: the minimum is behind
            step = -step
        a, ga, oa = a + step, g, out
        step *= 1.5
    if b is None:
        raise ContinuationFailure("pull-off refinement: no bracket of the load minimum")
    side = 0
    best = oa if abs(ga) < abs(gb) else ob
    while len(solved) < max_solves and abs(b - a) > xtol * (1.0 + abs(a)):
        c = (a * gb - b * ga) / (gb - ga)
        out, g = solve_at(c)
        if out is None:
            c = 0.5 * (a + b)
            out, g = solve_at(c)
            if out is None:
                raise ContinuationFailure("pull-off refinement: Newton failed inside the bracket")
        best = out
        if g * ga > 0:
            a, ga = c, g
            if side == -1:
                gb *= 0.5
            side = -1
        else:
            b, gb = c, g
            if side == 1:
                ga *= 0.5
            side = 1
        if g == 0:
            break
    return best, iterations
