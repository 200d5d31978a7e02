"""One rolling case with resolution control: ``solve(problem, tol=...)``.

Strategy (each step measured in ``scripts/bench_accuracy.py``):

1. cold start (:meth:`CaseSolver.cold_start`): follow the load-approach curve
   by pseudo-arclength from a separated state at lam0 = min(lam, 1) on a
   coarse graded mesh until the target load is crossed on the physical
   branch, then continue in lam under load control, re-meshing on the way;
2. adapt (:meth:`CaseSolver.adapt`): grade the mesh on the solution's own
   features (:mod:`rollsweep.adapt`) and re-solve from the interpolated state
   until the features settle;
3. Richardson: solve on the graded family at multipliers m = 0.5, 0.5 r,
   0.5 r^2, ... (r = sqrt 2), measure the order of F_T*, extrapolate, and stop
   once the error estimate meets ``tol`` (:func:`friction_estimate`).

A pull-off case finds the fold of W on each mesh (load-controlled unloading,
refined under displacement control) with V made consistent with the pull-off
load it defines (:mod:`rollsweep.pulloff`).  A warm start (``initial=`` a neighbouring
:class:`SolveResult` with fields) replaces step 1 by a Newton solve from the
interpolated neighbour, checked to be on the physical branch; it falls back
to the cold start.
"""
from __future__ import annotations

import math
import time

import numpy as np

from .adapt import domain_half_length, features_from_solution, features_settled, initial_features, interpolate_state
from .continuation import ContinuationFailure, Curve, trace_to_load
from .edges import contact_measures
from .kernel import Material
from .level import Level, SolveFailure, friction, measure
from .mesh import graded_mesh, uniform_mesh
from .model import JKR_PULLOFF_LOAD, PULLOFF, gap_from_logy, lj_pressure, logy_from_gap, speed_from_V0
from .newton import BemSystem, Constraint
from .pulloff import PULLOFF_REFERENCE_LOAD, PulloffSearch
from .result import Fields, SolveResult
from .richardson import extrapolate, richardson

#: refinement ratio between Richardson levels.
LEVEL_RATIO = math.sqrt(2.0)
#: resolution multiplier of the coarsest Richardson level (the adapted mesh has 1).
FIRST_LEVEL = 0.5
#: largest number of elements on the finest mesh.
MAX_ELEMENTS = 2400
#: the cold start traces the load-approach curve at lam = min(lam, TRACE_TABOR).
TRACE_TABOR = 1.0
#: largest factor on lam per step of the cold start's continuation in lam.
TABOR_STEP = 1.6
class CaseSolver(PulloffSearch):
    """Solves one Problem on meshes of increasing resolution (see module docstring).

    Attributes that change during a solve: ``tabor`` (lower during the cold
    start's continuation in lam), ``target`` (the load, ``PULLOFF``, or the
    reference load while a pull-off case is being prepared) and ``speed_load``
    (the |W| that turns V0 into V: the load, or the current pull-off estimate).
    """

    def __init__(self, problem, material=None, tol=1e-3, atol=1e-6):
        self.problem = problem
        self.tabor = problem.tabor
        self.target = problem.load
        self.speed_load = problem.load if not problem.pulloff else JKR_PULLOFF_LOAD
        self.material = material or Material(problem.k)
        #: no retarded compliance: speed-independent and mirror-symmetric
        self.elastic = not self.material.terms(1.0)
        self.tol = tol
        self.atol = atol
        self.iterations = 0
        #: caveats for the result's reason (e.g. refinement stopped early)
        self.notes = []
        self._matrices = {}

    def system(self, mesh, speed=None):
        """The discrete equations on ``mesh`` at the current lam (V from the current load by default).

        The influence matrices do not depend on lam, so the last few are
        cached by (mesh, V) and reused along the continuation in lam.
        """
        speed = speed_from_V0(self.problem.V0, self.speed_load) if speed is None else speed
        key = (mesh.edges.tobytes(), speed)
        system = BemSystem(mesh, self.tabor, self.material, speed, self._matrices.get(key))
        if key not in self._matrices:
            if len(self._matrices) >= 4:
                self._matrices.pop(next(iter(self._matrices)))
            self._matrices[key] = (system.G, system.D)
        return system

    def solve_level(self, mesh, guess=None, cold=True, near_pulloff=True):
        """Solve on ``mesh``; ``guess`` = (X, s, Delta) of a neighbouring solution or None.

        With ``cold`` the curve is traced from a separated state when there is
        no guess or the warm start fails; otherwise that failure is raised.
        For a pull-off target, ``near_pulloff=False`` says the guess is a state
        on the physical branch but not near its load minimum: it is unloaded
        by continuation instead of refined locally.
        """
        if self.target == PULLOFF:
            return self._solve_pulloff(mesh, guess, cold, near_pulloff)
        return self._solve_load(self.system(mesh), self.target, guess, cold)

    def _solve_load(self, system, target, guess, cold=True):
        if guess is not None:
            s0 = interpolate_state(system.mesh, system.tabor, *guess)
            out = system.newton(s0, guess[2], Constraint.load_control(target))
            self.iterations += out.iterations
            if out.converged and out.det_sign > 0:
                return Level(system, out.s, out.approach, out.load, out.iterations)
            if not cold:
                raise SolveFailure(out.reason or "warm start reached an unstable branch")
        curve = Curve()
        try:
            before, after = trace_to_load(system, target, curve)
        finally:
            self.iterations += curve.newton_iterations
        frac = (target - before.load) / (after.load - before.load)
        s0 = before.s + frac * (after.s - before.s)
        D0 = before.approach + frac * (after.approach - before.approach)
        out = system.newton(s0, D0, Constraint.load_control(target))
        self.iterations += out.iterations
        if not out.converged:
            raise SolveFailure(f"load control after continuation: {out.reason}")
        return Level(system, out.s, out.approach, out.load, out.iterations)

    def adapt(self, level, half, rounds=4):
        """Re-mesh on the solution's own features until they settle; returns (level, features).

        Each re-solve starts from the previous mesh's solution and never falls
        back to a cold trace.  When a re-solve fails, the last solved level is
        kept with the features that describe it.
        """
        feats = features_from_solution(measure(level), level.system.speed, self.elastic)
        for _ in range(rounds):
            try:
                new_level = self.solve_level(graded_mesh(feats, half, 1.0), level.guess(), cold=False)
            except (SolveFailure, ContinuationFailure):
                break
            new_feats = features_from_solution(measure(new_level), new_level.system.speed, self.elastic)
            level, settled = new_level, features_settled(feats, new_feats)
            if settled:
                break
            feats = new_feats
        return level, feats

    def cold_start(self, half):
        """Trace the curve at lam0 = min(lam, TRACE_TABOR), then continue in lam under load control.

        At large lam the cohesive zones are narrow and a coarse mesh traps the
        contact edges element by element (the traced curve zig-zags through
        many small folds); at lam <= 1 the trace is smooth on a coarse mesh,
        and from there a load-controlled continuation in lam, re-meshing on the
        way, reaches the target on the same physical branch.  A pull-off case
        is continued at the reference load W = 0 and unloaded at the end.
        """
        goal = self.problem.tabor
        self.tabor = min(goal, TRACE_TABOR)
        if self.problem.pulloff and self.tabor < goal:
            self.target = PULLOFF_REFERENCE_LOAD
        try:
            level = self.solve_level(graded_mesh(initial_features(self.target), half, 1.0))
        except (SolveFailure, ContinuationFailure):
            # a tensile load beyond the pull-off of the trace's lam (but maybe not of lam itself):
            # continue in lam at the reference load, then unload to the target at the end
            if self.problem.pulloff or self.tabor >= goal or self.target >= PULLOFF_REFERENCE_LOAD:
                raise
            self.target = PULLOFF_REFERENCE_LOAD
            level = self.solve_level(graded_mesh(initial_features(self.target), half, 1.0))
        level, _ = self.adapt(level, half, rounds=2)
        factor = TABOR_STEP
        while self.tabor < goal:
            lam_prev = self.tabor
            self.tabor = min(goal, lam_prev * factor)
            try:
                level = self.solve_level(level.mesh, level.guess(), cold=False)
                level, _ = self.adapt(level, half, rounds=1)
                factor = min(factor * 1.2, TABOR_STEP)
            except (SolveFailure, ContinuationFailure):
                self.tabor = lam_prev
                factor = math.sqrt(factor)
                if factor < 1.01:
                    raise SolveFailure(f"continuation in lam stalled at lam = {lam_prev:.4g}") from None
        if self.target != self.problem.load:
            self.target = self.problem.load
            if self.problem.pulloff:
                level = self.solve_level(level.mesh, level.guess(), near_pulloff=False)
            else:
                level = self._unload_to_pulloff(level, remesh=True, stop_at=self.target)
        return level


def friction_estimate(values):
    """F_T* (Richardson), its error estimate and its order from the (F_T*, F_T* moment) pairs of the levels.

    The estimate is the larger of the Richardson estimate (see
    :func:`extrapolate`) and the gap between the two extrapolated friction
    formulas, which agree in the continuum: a free check that catches an
    over-optimistic extrapolation.
    """
    ft, err, order = extrapolate([v[0] for v in values], LEVEL_RATIO)
    fm, _, _ = extrapolate([v[1] for v in values], LEVEL_RATIO)
    return ft, max(err, abs(ft - fm)), order


def solve(problem, tol=1e-3, atol=1e-6, N=None, L=None, initial=None, fields=False, material=None):
    """Solve one steady rolling case (THEORY.md section 4) to a requested accuracy.

    Parameters
    ----------
    problem : Problem
    tol : float
        Relative accuracy asked of F_T* (default 1e-3).
    atol : float
        Absolute floor of the accuracy, for F_T* near 0 (elastic, extreme speeds).
    N, L : int, float, optional
        A uniform mesh of N elements on length L (both, or either: the other is
        chosen); the error estimate then comes from the same mesh at N/4 and N/2.
    initial : SolveResult, optional
        A neighbouring solution with fields, used as warm start.
    fields : bool
        Keep the fields X, P, U, H of the finest mesh in the result.
    material : Material, optional
        A Prony-series material instead of the standard linear solid of k.

    Returns
    -------
    SolveResult
        Never raises for a non-converging case: ``converged`` is False and
        ``reason`` says why.
    """
    t0 = time.perf_counter()
    cs = CaseSolver(problem, material, tol, atol)
    numeric_load = None if problem.pulloff else problem.load
    res = SolveResult(lam=problem.tabor, k=problem.k, W=numeric_load, V0=problem.V0,
                      V=None if numeric_load is None else speed_from_V0(problem.V0, numeric_load),
                      pulloff=problem.pulloff)
    try:
        levels, values = _run(cs, problem, tol, atol, N, L, initial)
    except Exception as exc:  # a failed case, a bug or a numerical breakdown: never raise
        expected = isinstance(exc, (SolveFailure, ContinuationFailure))
        res.reason = str(exc) if expected else f"internal failure ({type(exc).__name__}): {exc}"
        res.iterations = cs.iterations
        res.seconds = time.perf_counter() - t0
        return res
    _fill(res, cs, levels, values, explicit=N is not None, fields=fields)
    res.seconds = time.perf_counter() - t0
    return res


def _guess_from(initial, problem):
    if initial is None or initial.fields is None or not initial.converged:
        return None, None
    X = initial.fields.X
    s = logy_from_gap(initial.fields.H, problem.tabor)
    return (X, s, initial.Delta), initial.W


def _run(cs, problem, tol, atol, N, L, initial):
    """Levels of increasing resolution; returns (the levels, their (F_T*, F_T* moment) pairs)."""
    guess, load_guess = _guess_from(initial, problem)
    if problem.pulloff and load_guess is not None:
        cs.speed_load = load_guess
    ref_load = problem.load if not problem.pulloff else cs.speed_load
    half = 0.5 * L if L is not None else domain_half_length(problem.tabor, ref_load, tol)
    if N is not None:
        levels = []
        if guess is None and problem.tabor > TRACE_TABOR:
            guess = cs.cold_start(half).guess()
        for n in (max(N // 4, 8), max(N // 2, 8), N):
            lvl = cs.solve_level(uniform_mesh(n, 2 * half), guess)
            guess = lvl.guess()
            levels.append(lvl)
        return levels, [friction(l) for l in levels]

    level = None
    if guess is not None:
        H_old, _ = gap_from_logy(guess[1], problem.tabor)
        feats = features_from_solution(contact_measures(guess[0], lj_pressure(np.exp(guess[1])), H_old),
                                       speed_from_V0(problem.V0, cs.speed_load), cs.elastic)
        try:
            level = cs.solve_level(graded_mesh(feats, half, 1.0), guess, cold=False)
        except (SolveFailure, ContinuationFailure):
            level = None
    if level is None:
        level = cs.cold_start(half)
    adapted, feats = cs.adapt(level, half)
    levels, values = [], []
    for k in range(64):
        mult = FIRST_LEVEL * LEVEL_RATIO ** k
        if abs(mult - 1.0) < 1e-9:
            level = adapted
        else:
            prev = levels[-1] if levels else adapted
            try:
                level = cs.solve_level(graded_mesh(feats, half, mult), prev.guess(), cold=False)
            except (SolveFailure, ContinuationFailure) as exc:
                if mult < 1.0:  # too coarse for this case: start the sequence finer
                    levels.clear()
                    values.clear()
                    continue
                if len(levels) < 3:
                    raise
                cs.notes.append(f"refinement stopped at N = {levels[-1].mesh.size}: {exc}")
                break
        levels.append(level)
        values.append(friction(level))
        if len(levels) >= 4:
            ext, err, _ = friction_estimate(values)
            met = err <= max(tol * abs(ext), atol)
            if met or level.mesh.size * LEVEL_RATIO > MAX_ELEMENTS:
                break
    return levels, values


def _fill(res, cs, levels, values, explicit, fields):
    finest = levels[-1]
    system = finest.system
    ft = [v[0] for v in values]
    fm = [v[1] for v in values]
    if explicit:
        _, err_ft, p = richardson(ft, 2.0)
        ext_ft, ext_fm = ft[-1], fm[-1]
        err_ft = max(err_ft, abs(ext_ft - ext_fm))
    else:
        ext_ft, err_ft, p = friction_estimate(values)
        ext_fm, _, _ = extrapolate(fm, LEVEL_RATIO)
    m = measure(finest)
    P = system.pressure(finest.s)
    H, _ = gap_from_logy(finest.s, system.tabor)
    res.W = finest.load
    if cs.problem.pulloff and not explicit:
        res.W, res.W_error_estimate, _ = extrapolate([l.load for l in levels], LEVEL_RATIO)
    res.V = system.speed
    res.FT_star, res.FT_star_moment = ext_ft, ext_fm
    res.error_estimate = err_ft
    res.order = p
    res.Delta = finest.approach
    res.H0 = float(np.interp(0.0, system.mesh.nodes, H))
    res.x_trailing, res.x_leading = m["peak_left"], m["peak_right"]
    res.x_trailing_gap, res.x_leading_gap = m["gap_left"], m["gap_right"]
    res.P_max, res.P_min = float(P.max()), float(P.min())
    res.residual = float(np.max(np.abs(system.residual(finest.s, finest.approach)[0])))
    res.converged = True
    res.accuracy_met = err_ft <= max(cs.tol * abs(ext_ft), cs.atol)
    notes = list(cs.notes)
    if not res.accuracy_met and not explicit:
        notes.append(f"error estimate {err_ft:.2e} above tolerance at N = {system.mesh.size}")
    res.reason = "; ".join(notes)
    res.iterations = cs.iterations
    res.N = system.mesh.size
    res.L = system.mesh.length
    if fields:
        res.fields = Fields(system.mesh.nodes.copy(), P, system.deflection(finest.s), H, system.mesh.widths.copy())
