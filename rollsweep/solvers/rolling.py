"""One rolling case with resolution control: ``solve(problem, tol=...)``.

Strategy (each step measured in ``scripts/bench_accuracy.py``):

1. cold start (:meth:`CaseSolver.cold_start`): follow the load-approach curve
   by pseudo-arclength from a separated state at lam0 = min(lam, 1) on a
   coarse graded mesh until the target load is crossed on the physical
   branch, then continue in lam under load control (a pull-off along the
   fold of W); above lam = 10 each step is meshed where the contact edges
   are predicted to go (:mod:`rollsweep.bem.tracking`);
2. adapt (:meth:`CaseSolver.adapt`): grade the mesh on the solution's own
   features (:mod:`rollsweep.bem.adapt`) and re-solve from the interpolated state
   until the features settle;
3. Richardson: solve on the graded family at multipliers m = 0.5, 0.5 r,
   0.5 r^2, ... (r = sqrt 2), measure the order of F_T*, extrapolate, and stop
   once the error estimate meets ``tol`` (:func:`friction_estimate`).

The state of a solve is explicit: a frozen :class:`Stage` (the lam being
solved at and the target: a load or :data:`PULLOFF_TARGET`) is passed to
each step; the continuation in lam makes new stages.  A pull-off case finds
the fold of W on each mesh (directly, by an extended system, up to lam = 10:
:mod:`rollsweep.bem.fold`) with V made consistent with the pull-off load it
defines; that search is a part of the solver (:mod:`rollsweep.solvers.pulloff`).
A warm start (``initial=`` a neighbouring :class:`SolveResult` with fields) replaces step 1 by a Newton solve from the
interpolated neighbour, checked to be on the physical branch; it falls back
to the cold start when it fails, and the whole case is solved again from a
cold start when its result falls short of the tolerance (at large lam a
neighbour at another speed can leave an edge trapped far from its place).
"""
from __future__ import annotations

import logging
import math
from dataclasses import dataclass, replace
from typing import Union

import numpy as np

from ..bem.adapt import (
    domain_half_length,
    features_from_solution,
    features_settled,
    initial_features,
    interpolate_state,
)
from ..bem.continuation import Trace, trace_to_load
from ..bem.equations import BemSystem, Constraint
from ..bem.materials import Material
from ..bem.mesh import graded_mesh, uniform_mesh
from ..bem.tracking import (
    EdgePath,
    half_length_for,
    misplacement,
    secant_state,
    tracking_features,
    travel,
    warp_nodes,
)
from ..errors import InputError, NumericalFailure
from ..model import JKR_PULLOFF_LOAD, gap_from_logy, logy_from_gap
from .base import guarded, settings_from
from .level import Level, RouteStall, SolveFailure, TaborStall, guess_measures, measure
from .lowspeed import SPACING_SHARE, spectral_friction
from .pulloff import PULLOFF_REFERENCE_LOAD, PulloffSearch, guarded_secant_step, speed_mismatch
from .result import Fields, SolveResult
from .richardson import RestartFiner, StopRefinement, estimate_with_check, extrapolate, refine
from .two_edge import TWO_EDGE_TABOR, TwoEdgeSearch

#: progress of a case (INFO: the route taken, each round of a pull-off search, each Richardson level; ``rollsweep -v``)
log = logging.getLogger(__name__)

#: refinement ratio between Richardson levels.
LEVEL_RATIO = math.sqrt(2.0)
#: resolution multiplier of the coarsest Richardson level (the adapted mesh has 1).
FIRST_LEVEL = 0.5
#: a level up to this multiplier that fails before any level is solved starts the sequence finer: the pull-off
#: walked down at lam = 50, k = 1e-3, V0 = 0.1 has a contact 0.12 wide and its trailing peak 3.3 behind it, and
#: the pull-off search failed on the family's mesh at m = 1 (743 elements) and converged at m = 1.41, 2, 2.83.
LATEST_FIRST_LEVEL = 2.0
#: the Richardson levels of a pull-off with both edges pinned (:meth:`CaseSolver.two_edge_levels`) start this many
#: levels coarser than a loaded case's: its family puts about 2.4 times a loaded case's elements on each level (a
#: uniform core about each pinned peak), and from m = 0.5 its estimates of F_T* lay 50-300 times inside the
#: tolerance.  At lam = 5 and 10, k = 1e-3, V0 = 0.1-1e3 the levels from m = 0.354 took 18-39 % less time, and
#: every load and F_T* lay within its estimate of a reference on the same domain with levels up to N = 3400 (from
#: m = 0.5 one load missed, by 5.8 times; from m = 0.25 four of the 16 values, by up to 1.6 times).  At lam = 20-50
#: three of 24 values missed from m = 0.354 (by 1.2-2.9 times, at most 3e-7 |W|) and three from m = 0.5 (1.25-2.8
#: times): estimates of 1e-7 |W| that the last two extrapolations can undercut either way (docs/measurements.md)
TWO_EDGE_COARSER_LEVELS = 1
#: the multipliers of the Richardson levels, coarsest first.
LEVEL_MULTIPLIERS = tuple(FIRST_LEVEL * LEVEL_RATIO ** i for i in range(64))
#: largest number of elements on the finest mesh: at lam = 30 and 50, k = 1e-3, W = 0.1, V0 = 1e-3 the levels up to
#: 2039 and 2103 elements (the cap was 2400) missed tol, and with one more level each (2884, 2970) met it, within
#: 8.2e-4 and 8.4e-4 (relative) of references on two other mesh families (a dense LU at 3000 elements: 0.75 s).
#: At lam = 50 and 100, W = 1, V0 = 1e-3 the levels up to 2194 and 2278 (the cap was 3000) missed tol, and with one
#: more level each (3112, 3222) met it; at lam = 50 within 4.4e-4 of the references.  At lam = 100, W = 0.1,
#: V0 = 1e-3 (reached from W = 1, :meth:`CaseSolver.down_from_route_load`) the levels converge at order 1.1 and
#: stopped at 2348 elements with 7.9057 +- 0.009 (tol 0.0079), the next level (3320) just above the cap of 3300.
#: The pull-off at lam = 30, k = 1e-3, V0 = 1e-3 (levels on moving meshes) missed at 2959 elements (F_T* =
#: 1.063431 +- 1.5e-3, the cap was 3400) and met at the next level, 4183 (1.063012 +- 4.2e-4; a dense LU at 4200
#: elements takes about 1.6 s, its matrices 0.4 GB).
MAX_ELEMENTS = 4200
#: the Richardson levels of a viscoelastic pull-off on fixed meshes wander (:func:`loads_wander`) when the step of
#: their load from one level to the next turns back, or grows more than WANDER_GROWTH times, by more than
#: WANDER_FRACTION of the tolerance on |W|: on one mesh W(Delta) has lattice minima about a flat bottom, and each
#: level may land on another.  They are then searched on meshes that move with the edges.  At lam = 10,
#: k = 1e-3, V0 = 1e-3 the fixed levels' loads went -1.7558348, -1.7581559, -1.7582274, -1.7604451, -1.7623388,
#: -1.7622291, -1.762224, -1.7622452 (m = 0.5 to 5.66; Delta moved by 0.1 among them) and the case reported
#: -1.762245 +- 2.1e-5 in 111 s; on moving meshes the loads fell at order 2 (steps 3.9e-4, 1.9e-4, ..., 1.1e-5,
#: Delta the same to 2e-5) to -1.7622803 +- 9e-7: 115 s with the moving levels forced from the start, 145 s through
#: this check (beside another solve).  The converging sequences measured step by 0.49-0.72 times the last (lam = 10,
#: V0 = 0.1, 1, 10; lam = 20, V0 = 1, 10; lam = 30, V0 = 1, 1e3; lam = 50, V0 = 1, 10; k = 1e-3).
WANDER_FRACTION = 0.02
WANDER_GROWTH = 2.0
#: a pull-off walked down the branch (:meth:`CaseSolver.walk_down`) is unloaded under load control
#: to this fraction of its expected load first (WALK_RESTART_FRACTION of the load the last walk found, when it
#: walks again at that load's V) ...
WALK_START_FRACTION = 0.25
WALK_RESTART_FRACTION = 0.8
#: ... until its V matches its load to this in ln V, at most WALK_MAX_ROUNDS times.
WALK_SPEED_RTOL = 2e-3
WALK_MAX_ROUNDS = 4
#: from the third round on, the secant on the rounds' mismatch is taken when its slope lies within these, so that
#: its step is 0.5-4 times the step to the last load found (:func:`next_expected_load`)
ROUND_SECANT_SLOPES = (0.25, 2.0)
#: the cold start traces the load-approach curve at lam = min(lam, TRACE_TABOR).
TRACE_TABOR = 1.0
#: largest factor on lam per step of the cold start's continuation in lam, with the edges tracked ...
TABOR_STEP = 1.3
#: ... along a fold found directly (a pull-off; a longer step can land on a shallower fold: at lam = 50,
#: k = 1e-3, V0 = 1, before the steps extrapolated the state (:meth:`CaseSolver.tracked_step`), a step by 1.11
#: from lam = 24.8 found one 0.35 % above the fold followed by steps of at most 1.03, and it ended at 27.8) ...
FOLD_TABOR_STEP = 1.05
#: ... and without (up to TRACKING_TABOR) ...
PLAIN_TABOR_STEP = 1.6
#: ... and the smallest before it gives up.
MIN_TABOR_STEP = 1.005
#: Newton iterations of a load-controlled solve from a neighbour, and the extra plain Newton iterations it gets
#: while still converging at that limit (:meth:`rollsweep.bem.equations.BemSystem.newton`)
NEWTON_ITERATIONS = 40
NEWTON_PATIENCE = 40
#: a loaded case's Richardson level whose solve fails is tried once more from the level before (or the adapted
#: one) with this many Newton iterations (:meth:`CaseSolver._patient_level`), and so are the steps
#: of a loaded continuation in lam from where it would stall with the state extrapolated
#: (:meth:`CaseSolver.continue_in_tabor`): at large lam Newton's updates stay at 0.1-0.4 for 20-35 iterations
#: before its quadratic phase (lam = 50, k = 1e-3, W = 1, V0 = 1e-3), as it moves a tensile peak by about one
#: element per iteration; at lam = 100, k = 1e-4, W = -1, V0 = 1e-5 the fifth level converged in 72
LEVEL_RETRY_ITERATIONS = 100
#: largest factor on lam of those patient steps: at lam = 100, k = 1e-4, W = 1, V0 = 1e-5 the patient steps from
#: lam = 82.35 that converged were by 1.102, 1.05, 1.025 and 1.025, and the first, by 1.21 from the largest
#: factor, failed after 131 s (the rest of the phase took 59 s)
PATIENT_TABOR_STEP = 1.1
#: resolution multiplier of the continuation's meshes (the adapted mesh of the target has 1)
TRACK_MULTIPLIER = 1.0
#: above this lam the continuation in lam tracks the contact edges (:meth:`CaseSolver.continue_in_tabor`), and every
#: case's levels are meshed with tracking zones at its tensile peaks (:meth:`CaseSolver.features`); up to it the
#: steps solve on the last adapted mesh.  Up to lam = 10 that is right and 3-4 times cheaper (lam = 3, k = 1e-3,
#: W = 0.1, V0 = 1: 0.30 s against 1.10 s); above it the edges are lost (lam = 30: 42 +- 5 against 74.56; its
#: k = 1 pull-off, when continued at W = 0 and unloaded, -0.145 against -1.7434)
TRACKING_TABOR = 10.0
#: up to this lam an elastic pull-off's folds are found directly (:mod:`rollsweep.bem.fold`); above it
#: W(Delta) wiggles near its minimum where the sharp edges cross elements, the extended system lands on the
#: wiggles' stationary points (at lam = 15, k = 1: on maxima in 10 of 18 solves and on a shallow minimum that
#: drifted to -1.7393 against -1.7424), and the minimum is searched on meshes that move with the edges
#: (:mod:`rollsweep.solvers.comoving`).  A viscoelastic pull-off off the low-speed path (where the solid is nearly
#: the relaxed one, with edges as sharp) finds its folds directly at any lam: its tensile peaks are wide against
#: their elements (lam = 20, k = 1e-3, V0 = 1: widths 0.07 and 0.23 on elements of 0.0014 and 0.0098), and the
#: bracketing search failed there: after a step of 0.3 % in V its displacement-controlled start at the last
#: fold's Delta had no solution, while the extended system converged from that state
DIRECT_FOLD_TABOR = 10.0
#: a pull-off case above this lam (and up to TRACKING_TABOR) is meshed with a zone of PULLOFF_ZONE_WIDTHS peak
#: widths either side of each tensile peak, with elements of PULLOFF_ZONE_ELEMENT widths (:meth:`CaseSolver.features`).
#: At lam = 10, k = 1 it gives -1.74145 +- 6e-4 in 6 s, against -1.7393 +- 1.5e-3 without zones and
#: -1.74159 +- 3e-4 with elements of 1/8 width (several times the cost); above TRACKING_TABOR these zones are too
#: narrow for the distance the fold search moves the edges (lam = 20: -1.73722 +- 7e-4 against -1.74307 +- 8e-4
#: with the continuation's zones)
PULLOFF_ZONE_TABOR = 3.0
PULLOFF_ZONE_WIDTHS = 3.0
PULLOFF_ZONE_ELEMENT = 0.25
#: an elastic pull-off above this lam is the minimum of W(a) with the contact's edges pinned at +-a
#: (:mod:`rollsweep.solvers.pinned`), on meshes built about them, and its folds are not found directly: its
#: levels converge at order 2 without the lattice noise of a fixed mesh (k = 1, V0 = 1, with against without:
#: lam = 3 -1.727178 +- 5e-6 against -1.72729 +- 1.5e-3; lam = 5 -1.737118 +- 3e-7 against -1.73789 +- 7e-4;
#: lam = 10 -1.741863 +- 2e-7 against -1.74145 +- 6e-4).  Up to it the direct folds are as accurate and cheaper
#: (lam = 1: -1.635372 +- 1.3e-6 in 0.8 s pinned, -1.635377 +- 2e-5 in 0.3 s directly)
PINNED_TABOR = 2.0
#: a continuation along the fold whose next factor would fall below this looks for a deeper fold first
#: (:meth:`CaseSolver.deeper_fold`): the fold followed may end there.  Looked for at the first failure at each
#: lam instead, the descents found nothing in most, and lam = 30, k = 1e-3, V0 = 1 took 1335 s against 609 s
FOLD_END_FACTOR = 1.02
#: a continuation along the fold takes quick steps from an extrapolated state (:meth:`CaseSolver.continue_in_tabor`)
#: from a V of at least this: at lam = 30, k = 1e-3, V0 = 0.1 (V = 0.20 at lam = 10) 21 of 33 quick steps
#: failed up to lam = 21, the short steps left to the fallbacks cost up to 34 s each, and the case took more
#: than 1200 s against 515 s with every step's fallbacks (leaving them after 8 failed, it stalled at lam =
#: 22.3); at V0 = 1 (V = 2.8 at lam = 10) two failed on the way to lam = 20, 30 and 50
FAST_FOLD_SPEED = 1.0
#: the factor grows after a step that Newton solved in at most this many iterations.
EASY_STEP_ITERATIONS = 15
#: a loaded case below this load whose continuation in lam stalls is continued in lam at this load instead, and
#: then in W down to its own load (:meth:`CaseSolver.down_from_route_load`): at lam = 100, k = 1e-3, W = 0.1,
#: V0 = 1e-3 the continuation in lam stalls at 54.77, and at W = 1 it reaches lam = 100.  A stalled pull-off is
#: unloaded from this load (:meth:`CaseSolver.unloaded_from_route_load`)
ROUTE_LOAD = 1.0
#: the loads a stalled loaded case is reached from, lowest first: the first above the case's own load, and from a
#: route load whose own continuation stalls, the next (at lam = 100, k = 0.1, V0 = 1e-3 the continuation in lam
#: stalls at W = 0.1 (lam = 73.08) and at W = 1 (44.89), and reaches lam = 100 at W = 3 and 10)
ROUTE_LOADS = (ROUTE_LOAD, 3.0, 10.0)
#: largest factor on W per step of the continuation in W, and the factor closest to 1 it tries before it gives up
#: (at lam = 100, k = 1e-3, V0 = 1e-3 from W = 1, 0.999 stalled at W = 0.985: steps of 0.1 % needed 12-20
#: Newton iterations there and some failed; with 0.9999 it reached W = 0.1)
LOAD_STEP = 0.8
MIN_LOAD_STEP = 0.9999
#: a pull-off unloaded from ROUTE_LOAD (:meth:`CaseSolver.unloaded_from_route_load`) is continued in ln W down to
#: this load, then in W (:meth:`CaseSolver.unload_tracked`) by steps of UNLOAD_STEP at first, at most
#: UNLOAD_MAX_STEP, until a step of UNLOAD_RTOL max(1, |W|) fails.
TENSION_START_LOAD = 0.05
UNLOAD_STEP = 0.05
UNLOAD_MAX_STEP = 0.2
UNLOAD_RTOL = 1e-5
#: a step of that continuation is re-meshed on its solution when an edge lands farther than this many
#: peak widths from where it was predicted.
PREDICTION_SLACK = 0.5
#: low-speed mode below this ratio of V to the peak element size (:func:`is_low_speed`).
LOW_SPEED_RATIO = 1.0
#: in low-speed mode above this lam the Richardson levels start at the adapted mesh (multiplier 1): coarser
#: levels are pre-asymptotic there (measured at lam = 10: the sequence turns at N ~ 350)
LOW_SPEED_FINE_START_TABOR = 5.0
#: the half-minimum width of the tensile peaks is about PEAK_WIDTH/lam^2 (measured 0.12 at lam = 3, 0.016 at 10).
PEAK_WIDTH = 1.1


class PulloffTarget:
    """The target of a pull-off case: the minimum load of the physical branch (use :data:`PULLOFF_TARGET`)."""

    def __repr__(self):
        return "PULLOFF_TARGET"


PULLOFF_TARGET = PulloffTarget()
Target = Union[float, PulloffTarget]


@dataclass(frozen=True)
class Stage:
    """What one step of a solve aims at: the Maugis-Tabor parameter lam and the target load.

    The problem's own stage is (lam, W) or (lam, PULLOFF_TARGET); the cold
    start passes through stages at lower lam, and at the reference load
    W = 0 when the target cannot be reached there directly.
    """

    tabor: float
    target: Target

    @property
    def pulloff(self):
        return self.target is PULLOFF_TARGET


class CaseSolver:
    """Solves one Problem on meshes of increasing resolution (see module docstring).

    Parameters
    ----------
    problem : Problem
    material : Material
    settings : SolverSettings
    observable : callable(levels) -> Estimate, optional
        What the Richardson levels converge (default: F_T*, :meth:`estimate`).
    low_speed : bool, optional
        Take the friction from the dissipation form on meshes that leave V
        unresolved (default: :func:`is_low_speed`).
    dissipation : bool, optional
        Take F_T* from the dissipation form (:func:`~rollsweep.solvers.lowspeed.spectral_friction`) rather
        than from the pressure (default: ``low_speed``).  The automatic retry of a low-speed case on meshes
        graded on V keeps it (:func:`_solve_by_either_path`).
    require_order : bool, optional
        Stop refining only on a measured order over a monotone sequence, with
        the levels starting at :func:`low_speed_first_level` (default: ``dissipation``).
    pulloff_estimate : float, optional
        The first estimate of the pull-off load (default: JKR's).

    Attributes
    ----------
    stage : Stage
        The problem's own stage.
    pulloff : PulloffSearch
        The pull-off search; its ``estimate`` is the |W| that sets V for a pull-off case.
    iterations : int
        Newton iterations so far.
    notes : list of str
        Caveats for the result's reason (e.g. refinement stopped early).
    """

    def __init__(self, problem, material, settings, observable=None, low_speed=None, require_order=None,
                 pulloff_estimate=None, dissipation=None):
        self.problem = problem
        self.settings = settings
        self.stage = Stage(problem.tabor, PULLOFF_TARGET if problem.pulloff else problem.load)
        self.material = material
        #: no retarded compliance: speed-independent and mirror-symmetric
        self.elastic = not self.material.terms(1.0)
        self.pulloff = PulloffSearch(self, JKR_PULLOFF_LOAD if pulloff_estimate is None else pulloff_estimate)
        self.low_speed = is_low_speed(problem, material, self.speed_load, settings) if low_speed is None else low_speed
        # folds found directly (PINNED_TABOR, DIRECT_FOLD_TABOR); the low-speed test needs the search's load
        # estimate first.  On a user's uniform mesh an elastic pull-off up to DIRECT_FOLD_TABOR is searched on
        # it by the direct folds, as before the edges were pinned; above it on the pinned meshes, as it was on the
        # moving ones (the bracketing search on the uniform mesh took over 600 s at lam = 20, N = 3000, L = 8)
        pinned = self.elastic and not settings.uniform
        self.pulloff.direct = problem.tabor <= (PINNED_TABOR if pinned else DIRECT_FOLD_TABOR) or not (
            self.elastic or self.low_speed)
        #: a viscoelastic pull-off above TWO_EDGE_TABOR on automatic meshes is searched with both edges pinned
        #: (:mod:`.two_edge`), and by the descent in Delta only where that fails
        self.two_edge = takes_two_edge_route(problem, self.material, settings)
        #: refine until the observable shows a measured order on a monotone sequence (the low-speed
        #: functionals, whose coarse levels can be pre-asymptotic at large lam, :meth:`accepts`)
        #: F_T* by the dissipation form (the low-speed functionals), else from the pressure
        self.dissipation = self.low_speed if dissipation is None else dissipation
        self.require_order = self.dissipation if require_order is None else require_order
        #: the share of the tolerance left to the dissipation form's integral over s (one object: the levels
        #: cache the form by its arguments)
        self.spacing_rtol = SPACING_SHARE * settings.tol
        #: the coarsest Richardson multiplier (the low-speed functionals start at the adapted mesh)
        self.first_level = low_speed_first_level(problem.tabor) if self.require_order else FIRST_LEVEL
        #: levels -> Estimate of what the refinement converges: F_T* (:meth:`estimate`) unless told otherwise
        self.observable = observable or self.estimate
        self.iterations = 0
        self.notes = []
        self._matrices = {}
        #: False once the levels that wandered on fixed meshes have failed on moving ones (:attr:`checks_wander`)
        self.wander_check = True

    @property
    def speed_load(self):
        """The |W| that turns V0 into V: the load, or the current pull-off estimate."""
        return self.pulloff.estimate if self.problem.pulloff else self.problem.load

    @property
    def speed(self):
        """V = v tau/beta of the current solve: the V held fixed, else V0 a0/beta at the speed load."""
        return self.problem.speed(self.speed_load)

    def count(self, iterations):
        self.iterations += iterations

    def note(self, text):
        """Keep a caveat for the result's reason, and log it (INFO) as it happens."""
        self.notes.append(text)
        log.info("lam = %.4g: %s", self.problem.tabor, text)

    def system(self, tabor, mesh, speed=None, speed_derivative=False):
        """The discrete equations on ``mesh`` at lam = ``tabor`` (V from the speed load by default).

        The influence matrices do not depend on lam, so the last few are
        cached by (mesh, V) and reused along the continuation in lam.  With
        ``speed_derivative`` the system also carries their derivatives in ln V
        (:meth:`rollsweep.bem.equations.BemSystem.at_nearby_speed`), and is built afresh.
        """
        speed = self.speed if speed is None else speed
        if speed_derivative:
            return BemSystem(mesh, tabor, self.material, speed, speed_derivative=True)
        key = (mesh.boundaries.tobytes(), speed)
        system = BemSystem(mesh, tabor, self.material, speed, self._matrices.get(key))
        if key not in self._matrices:
            if len(self._matrices) >= 4:
                self._matrices.pop(next(iter(self._matrices)))
            self._matrices[key] = (system.G, system.D)
        return system

    def solve_level(self, stage, mesh, guess=None, cold=True, max_iter=NEWTON_ITERATIONS):
        """Solve ``stage`` on ``mesh``; ``guess`` = (X, s, Delta) of a neighbouring solution or None.

        With ``cold`` the curve is traced from a separated state when there is
        no guess or the warm start fails; otherwise that failure is raised.
        A loaded target's warm start gets ``max_iter`` Newton iterations
        (:meth:`solve_load`); for a pull-off target, see :meth:`PulloffSearch.solve`.
        """
        if stage.pulloff:
            return self.pulloff.solve(stage.tabor, mesh, guess, cold)
        return self.solve_load(self.system(stage.tabor, mesh), stage.target, guess, cold, max_iter)

    def solve_load(self, system, target, guess, cold=True, max_iter=NEWTON_ITERATIONS):
        """Load control at W = ``target``: Newton from ``guess`` (``max_iter`` iterations and NEWTON_PATIENCE),
        else (``cold``) a trace from separation."""
        if guess is not None:
            s0 = interpolate_state(system.mesh, system.tabor, *guess)
            out = system.newton(s0, guess[2], Constraint.load_control(target),
                                max_iter=max_iter, patience=NEWTON_PATIENCE)
            self.iterations += out.iterations
            if out.converged and out.det_sign > 0:
                return Level(system, out.s, out.approach, out.load, out.iterations)
            if not cold:
                raise SolveFailure(out.reason or "warm start reached an unstable branch")
        trace = Trace()
        try:
            before, after = trace_to_load(system, target, trace)
        finally:
            self.iterations += trace.newton_iterations
        frac = (target - before.load) / (after.load - before.load)
        s0 = before.s + frac * (after.s - before.s)
        D0 = before.approach + frac * (after.approach - before.approach)
        out = system.newton(s0, D0, Constraint.load_control(target))
        self.iterations += out.iterations
        if not out.converged:
            raise SolveFailure(f"load control after continuation: {out.reason}")
        return Level(system, out.s, out.approach, out.load, out.iterations)

    def features(self, measures, speed, continuation=False):
        """Mesh features resolving a solution's ``measures`` (:func:`rollsweep.bem.adapt.features_from_solution`).

        At low speed V is left unresolved: the friction then comes from the
        dissipation form, which does not need it (:mod:`rollsweep.solvers.lowspeed`).
        Above TRACKING_TABOR every case adds the continuation's fine zone
        about each tensile peak (:func:`rollsweep.bem.tracking.tracking_features`),
        and a pull-off case above PULLOFF_ZONE_TABOR a narrower one.  A
        loaded case adds them to the levels at its target lam only, not to the
        meshes of its ``continuation`` below it (the trace at lam = 1 and the
        steps, :meth:`tracked_step`, which add their own zones over the peaks'
        travel), so its continuation is meshed as before they were added.  So
        does an elastic pull-off, whose continuation at W = 0 only starts the
        search with the edges pinned, which meshes on its own (lam = 30: 6.6 s
        against 11.8 s with the zones, lam = 100: 13.0 s against 21.3 s, the
        same loads to 3e-7).

        A pull-off needs it because the search for the minimum of W(Delta)
        moves the edges, and where they cross coarse elements W(Delta) wiggles
        (lattice trapping) and has spurious minima, which made the pull-off
        noisy at the 0.2 % level (lam = 10, k = 1: levels -1.805, -1.755,
        -1.739, -1.742 without, -1.7401, -1.7411, -1.7416, -1.7416 with).

        A loaded case needs it because the peaks move as the levels refine
        and leave the adapted mesh's fine elements: at lam = 100, k = 1e-3,
        W = 0.1, V0 = 1 the trailing peak moved 1.7 widths, the levels converged
        at order 0.85, and the solve missed (237.05 +- 0.86; with the zones
        236.66 +- 0.16 against a reference of 236.73).  At lam = 20-100 the
        errors against references on two other mesh families exceeded the
        estimates by 1.3-2.9 times without them (lam = 30, V0 = 0.1: 24.2191 +-
        0.020 against 24.1622; with them 24.1594 +- 0.022), at about the same
        cost (docs/model.md §4).
        """
        feats = features_from_solution(measures, math.inf if self.low_speed else speed, self.elastic)
        if self.stage.tabor > TRACKING_TABOR and (self.problem.pulloff and not self.elastic or not continuation):
            feats = tracking_features(feats, measures)
        elif self.problem.pulloff and self.stage.tabor > PULLOFF_ZONE_TABOR:
            feats = tracking_features(feats, measures, widths=PULLOFF_ZONE_WIDTHS, element=PULLOFF_ZONE_ELEMENT)
        return feats

    def level_features(self, level):
        return self.features(measure(level), level.system.speed, continuation=level.system.tabor < self.stage.tabor)

    def accepts(self, est):
        """True when an estimate ends the refinement: it meets the settings, and (where
        :attr:`require_order`) it comes from a measured order on a monotone sequence."""
        regular = est.order is not None and est.monotone
        return self.settings.met(est.value, est.error) and (regular or not self.require_order)

    def estimate(self, levels):
        """F_T* of the levels and its error estimate, by the friction functional of this case."""
        if self.dissipation:
            return self.dissipation_estimate(levels)
        return friction_estimate(levels, extrapolated=not self.settings.uniform)

    def dissipation_estimate(self, levels):
        """F_T* of the levels by the dissipation form, the spline of H against the spline of P as its check."""
        pairs = [level.observed(spectral_friction, self.material, self.spacing_rtol) for level in levels]
        return estimate_with_check([p[0] for p in pairs], [p[1] for p in pairs], LEVEL_RATIO)

    def final_estimate(self, levels):
        """(estimate, note): :meth:`estimate`, or where the pressure's friction misses the tolerance on
        automatic meshes, the dissipation form on the same levels when it meets it with a measured order on a
        monotone sequence and lies within the two estimates of the pressure's value (no solve more).

        At lam = 100, k = 0.1, V0 = 1e5 the pull-off's pressure friction converges at order 0.99 to the
        element cap, 2.25485e-4 +- 1.1e-6 against the floor of 1e-6; the dissipation form on the same seven
        levels gives 2.256232e-4 +- 6.0e-8 at order 1.95 (its moment: 2.256405e-4).
        """
        est = self.estimate(levels)
        if self.dissipation or self.elastic or self.settings.uniform or self.settings.met(est.value, est.error):
            return est, None
        other = self.dissipation_estimate(levels)
        regular = other.order is not None and other.monotone
        if not (regular and self.settings.met(other.value, other.error)
                and abs(other.value - est.value) <= est.error + other.error):
            return est, None
        return other, (f"F_T* by the dissipation form on the same levels (from the pressure "
                       f"{est.value:.6g} +- {est.error:.2e}, above tolerance)")

    def adapt(self, stage, level, half, rounds=4, step=False):
        """Re-mesh on the solution's own features until they settle; returns (level, features).

        Each re-solve starts from the previous mesh's solution and never falls
        back to a cold trace.  When a re-solve fails, the last solved level is
        kept with the features that describe it.  With ``step`` the re-solves
        are those of a continuation step (:meth:`step_level`: a pull-off at the
        current V estimate, not made consistent with V).
        """
        feats = self.level_features(level)
        for _ in range(rounds):
            try:
                mesh = graded_mesh(feats, half, 1.0)
                new_level = (self.step_level(stage, mesh, level.guess()) if step
                             else self.solve_level(stage, mesh, level.guess(), cold=False))
            except NumericalFailure:
                break
            new_feats = self.level_features(new_level)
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
        and from there a continuation in lam that follows the edges
        (:meth:`continue_in_tabor`) reaches the target on the same physical
        branch: under load control, or for a pull-off case along the fold
        of W itself (at large lam, unloading meets the spurious folds of a
        trapped edge first; with the folds found directly the fold path is
        also the cheaper one at small lam: lam = 3, k = 1e-3, V0 = 1 in 1.5 s
        against 3.9 s continued at W = 0 and unloaded).  The fold it reaches is
        then followed past, to the branch's lowest load
        (:meth:`rollsweep.solvers.pulloff.PulloffSearch.lowest_beyond`).
        An elastic pull-off above PINNED_TABOR is continued at W = 0 and its contact
        shrunk with the edges pinned, one on the low-speed path above DIRECT_FOLD_TABOR
        unloaded on meshes that move with the edges
        (:meth:`rollsweep.solvers.pulloff.PulloffSearch.march_from`); where that
        fails, the start is made again along the fold.  Any other viscoelastic
        pull-off above TRACKING_TABOR starts from the pull-off at that lam
        (:meth:`pulloff_below`), whose fold is the branch's lowest there.
        A loaded case below the largest of ROUTE_LOADS whose continuation in lam stalls is
        continued in lam at the next of them and then in W (:meth:`down_from_route_load`).
        """
        goal = self.stage
        comoving = goal.pulloff and self.pulloff.comoving
        if goal.pulloff and not comoving and not self.elastic and goal.tabor > TRACKING_TABOR:
            stage = replace(goal, tabor=TRACKING_TABOR)
            level = self.pulloff_below(stage.tabor, half)
        else:
            stage, level = self.traced_start(goal, comoving, half)
        if stage.tabor < goal.tabor:
            try:
                level = self.continue_in_tabor(stage, level, goal.tabor, half)
            except TaborStall as stall:
                log.info("lam = %.4g: %s", goal.tabor, stall)
                if stage.pulloff and self.pulloff.descends:  # (a viscoelastic pull-off off the low-speed path)
                    return self.pulloff_at_goal_tabor(goal, (stage.tabor, level.load), stall, half)
                if stage.pulloff or not 0.0 < goal.target < ROUTE_LOADS[-1]:
                    raise
                return self.down_from_route_load(goal, stall, half)
        if comoving:
            try:
                level = self.pulloff.march_from(level)
            except SolveFailure as exc:  # measured at lam = 100, k = 1: no solution on the moving meshes
                self._leave_moving_meshes(exc)
                return self.cold_start(half)
            self.pulloff.estimate = level.load
        elif goal.pulloff:
            # above TRACKING_TABOR a failed descent keeps the fold the continuation along it reached
            level = self.pulloff.lowest_beyond(level, keep=goal.tabor > TRACKING_TABOR)
            self.pulloff.estimate = level.load
            if self.pulloff.unchecked is not None:
                self.note(f"pull-off: {self.pulloff.unchecked}, so the branch was not followed past it "
                          "(the pull-off may be an internal fold)")
        elif stage.target != goal.target:  # a tensile load traced at the reference load
            level = self.pulloff.unload(level, remesh=True, stop_at=goal.target)
        return level

    def traced_start(self, goal, reference, half):
        """(stage, level): the curve traced at lam0 = min(lam, TRACE_TABOR) and solved at the goal's target, or
        with ``reference`` at the reference load (a pull-off on moving meshes or walked down,
        :meth:`pulloff_at_goal_tabor`; or a tensile load beyond lam0's pull-off), adapted."""
        stage = replace(goal, tabor=min(goal.tabor, TRACE_TABOR),
                        target=PULLOFF_REFERENCE_LOAD if reference else goal.target)
        try:
            level = self.solve_level(stage, graded_mesh(_initial_features(stage), half, 1.0))
        except NumericalFailure:
            # a tensile load beyond the pull-off of the trace's lam (but maybe not of lam itself):
            # continue in lam at the reference load, then unload to the target at the end
            if goal.pulloff or stage.tabor >= goal.tabor or stage.target >= PULLOFF_REFERENCE_LOAD:
                raise
            stage = replace(stage, target=PULLOFF_REFERENCE_LOAD)
            level = self.solve_level(stage, graded_mesh(_initial_features(stage), half, 1.0))
        level, _ = self.adapt(stage, level, half, rounds=2)
        return stage, level

    def pulloff_below(self, tabor, half):
        """The pull-off at lam = ``tabor`` (TRACKING_TABOR): the cold start of that case, whose steps solve on the
        last mesh and find the folds directly, and which follows the branch past internal folds to its lowest
        load (V follows the estimate as in any continuation along the fold, :meth:`PulloffSearch.fold`).

        A viscoelastic pull-off above TRACKING_TABOR continues along the fold from there, with tracked edges.
        Continued along the fold with tracked edges from lam = 1 instead, it followed an internal fold
        (lam = 20, k = 1e-3, V0 = 1: -5.306 at lam = 9.3 after -5.493 at 8.2, against the lowest load -6.35
        at lam = 10), and most of those cases failed.
        """
        problem = replace(self.problem, lam=tabor)
        below = CaseSolver(problem, self.material, self.settings, low_speed=self.low_speed,
                           pulloff_estimate=self.pulloff.estimate)
        try:
            level = below.cold_start(half)
        finally:
            self.count(below.iterations)
        self.notes.extend(below.notes)
        self.pulloff.estimate = level.load
        log.info("lam = %.4g: pull-off at lam = %.4g: %.7g (N = %d)", self.problem.tabor, tabor, level.load,
                 level.mesh.size)
        return level

    def pulloff_at_goal_tabor(self, goal, first, stall, half):
        """The pull-off at the goal's lam where the continuation along the fold stalled (``stall``), searched at
        that lam itself: the branch at W = ROUTE_LOAD unloaded to its lowest load (:meth:`unloaded_from_route_load`),
        at the V of an expected pull-off load, then again at the V of the next expected load until V = V0 a0(W)/beta
        holds to WALK_SPEED_RTOL (:meth:`_at_its_own_speed`).  Where that fails, the same rounds walk the branch down
        from W = 0 instead (:meth:`walk_down`).

        The first expected load is the power of lam through the continuation's first fold ``first`` =
        (lam, W) and its last (:func:`power_law_load`).  V is made consistent by searching again, not by continuing
        the fold in V: the folds here are near-cusps, and from the walked fold at lam = 30 and 50, k = 1e-3,
        V0 = 0.1 the extended system failed at every step in ln V down to 1e-4.  Each round divides the mismatch in
        ln V by about seven (W_po grows like V^0.28 there, and a0 like |W|^0.5), and the Richardson levels'
        secant on V then starts close to its answer (:meth:`PulloffSearch.solve`).

        The unloading comes first because it was the faster and the surer of the two at the lam where the
        continuation stalls (k = 1e-3): at lam = 50, V0 = 0.1 its three rounds took 485 s against 913 s for the
        three walks, to the same pull-off (-8.774707 +- 3.6e-5 against -8.774695 +- 1.4e-4); at lam = 30 and 50,
        V0 = 1e-3 and at lam = 100, V0 = 0.1 the walk failed after 1056, 190-200 and 1147 s, and the unloading
        found the fold.  (At lam = 9, V0 = 1, with the stall forced in the tests, the walks are the quicker: 20 s
        against 28 s.)
        Not on the low-speed path, where the branch is not followed past its folds (:attr:`PulloffSearch.descends`).
        """
        expected = power_law_load(first, (stall.tabor, stall.level.load), goal.tabor)
        try:
            lowest = self._at_its_own_speed(expected, lambda load, again: self.unloaded_from_route_load(goal, half))
            how = f"unloaded from W = {ROUTE_LOAD:g} at the case's lam"
        except NumericalFailure as exc:
            log.info("lam = %.4g: pull-off unloaded from W = %g failed (%s): walked down from W = 0 instead",
                     goal.tabor, ROUTE_LOAD, exc)
            lowest = self._at_its_own_speed(expected, lambda load, again: self.walk_down(
                goal, (WALK_RESTART_FRACTION if again else WALK_START_FRACTION) * load, stall, half))
            how = f"walked down from W = 0 at the case's lam (unloading it from W = {ROUTE_LOAD:g} failed: {exc})"
        self.note(f"pull-off: the continuation along the fold stalled at lam = {stall.tabor:.4g}, so the "
                  f"branch was {how}")
        return lowest

    def _at_its_own_speed(self, expected, lowest_at):
        """The lowest load that ``lowest_at(expected, again)`` finds at the V of the ``expected`` load, walked from
        there to its own V (:meth:`~rollsweep.solvers.pulloff.PulloffSearch.at_own_speed`), and found again
        (``again`` True) at the V of the next expected load (:func:`next_expected_load`) until V = V0 a0(W)/beta
        holds to WALK_SPEED_RTOL in ln V, at most WALK_MAX_ROUNDS times."""
        rounds = []
        for again in range(WALK_MAX_ROUNDS):
            self.pulloff.estimate = expected
            found = lowest_at(expected, again > 0)
            settled = abs(speed_mismatch(self.problem, found.load, found.system.speed)) < WALK_SPEED_RTOL
            lowest = found if settled else self.pulloff.at_own_speed(found)
            if lowest is not found:
                log.info("lam = %.4g: pull-off round %d: from W = %.7g at V = %.6g walked at its own speed to "
                         "W = %.7g at V = %.6g", self.problem.tabor, again + 1, found.load, found.system.speed,
                         lowest.load, lowest.system.speed)
            rounds.append((expected, lowest.load))
            self.pulloff.estimate = lowest.load
            mismatch = speed_mismatch(self.problem, lowest.load, lowest.system.speed)
            log.info("lam = %.4g: pull-off round %d at V = %.6g (expected W = %.7g): lowest load %.7g, "
                     "mismatch %.2e in ln V", self.problem.tabor, again + 1, lowest.system.speed, expected,
                     lowest.load, mismatch)
            if abs(mismatch) < WALK_SPEED_RTOL:
                return lowest
            expected = next_expected_load(rounds)
        raise SolveFailure(f"pull-off: searched {WALK_MAX_ROUNDS} times, V = V0 a0(W)/beta did not settle (last "
                           f"W = {lowest.load:.6g})")

    def unloaded_from_route_load(self, goal, half):
        """The pull-off at the goal's lam and the current V, found as a cylinder finds it: the branch at
        W = ROUTE_LOAD (its cold start at this V, held), unloaded under load control at the goal's lam
        (:meth:`continue_in_load` to TENSION_START_LOAD, then :meth:`unload_tracked`) to where it ends; the fold
        there is solved directly and followed past to the branch's lowest load
        (:meth:`~rollsweep.solvers.pulloff.PulloffSearch.lowest_beyond`); where no fold is found from the last
        state, the branch is followed on from that state (:meth:`~rollsweep.solvers.pulloff.PulloffSearch.descend`:
        at lam = 100, k = 1e-3, V0 = 0.1 every fold search failed in the second round on V).

        At lam = 30, k = 1e-3, V0 = 1e-3 (the continuation along the fold stalls at 26.75) the walk down from
        W = 0 found -2.0166 in 1056 s, and walked again at that load's V its unloading met a fold at W = -0.167
        and failed; unloaded from W = 1 at that V, the branch ended at W = -2.01722 after 165 s.
        """
        route = CaseSolver(self.problem.at_load(ROUTE_LOAD, speed=self.speed), self.material, self.settings,
                           low_speed=self.low_speed)
        try:
            level = route.cold_start(half)
            level = route.continue_in_load(level, TENSION_START_LOAD, 0.5 * level.mesh.length)
            level = route.unload_tracked(level, 0.5 * level.mesh.length)
        finally:
            self.count(route.iterations)
        self.route_notes(route)
        try:
            fold = self.pulloff.fold(goal.tabor, level.mesh, level.guess())
        except NumericalFailure:
            # no fold found from the last state unloaded: the branch is followed on from that state instead
            return self.pulloff.descend(level)
        return self.pulloff.lowest_beyond(fold, keep=True)

    def route_notes(self, route, load=ROUTE_LOAD):
        """Keep the notes of a ``route`` solver at W = ``load``, said to be its own; once each (the pull-off
        unloaded from there makes one route per round on V)."""
        for note in route.notes:
            note = f"at W = {load:g}: {note}"
            if note not in self.notes:  # (logged by the route solver as it happened)
                self.notes.append(note)

    def walk_down(self, goal, start, stall, half):
        """The lowest load of the branch at the goal's lam and the current V: the branch solved at W = 0 by the
        loaded continuation in lam, unloaded under load control to ``start`` (a tensile load: the descent ends once
        W has risen a fraction of |W| above the lowest load met, which from W = 0 is at once), then followed
        through its folds (:meth:`PulloffSearch.descend`).

        At lam = 50, k = 1e-3, V0 = 0.1 (the continuation along the fold stalled at lam = 28.71) the walk from
        -2.13 passed 960 points in 290 s to the lowest load, -8.7286; unloading under load control on the same
        meshes failed after 1000 steps.
        """
        stage, level = self.traced_start(goal, True, half)
        try:
            level = self.continue_in_tabor(stage, level, goal.tabor, half)
        except TaborStall as again:
            raise SolveFailure(f"pull-off: the continuation along the fold stalled at lam = {stall.tabor:.4g}, "
                               f"and at W = 0 at lam = {again.tabor:.4g}") from None
        level = self.pulloff.unload(level, remesh=True, stop_at=start)
        return self.pulloff.descend(level)

    def down_from_route_load(self, goal, stall, half):
        """The loaded case at the goal's lam where its continuation in lam stalled (``stall``): the same case at
        the first of ROUTE_LOADS above the goal's load, from its own cold start (itself reached from the next
        route load where its continuation stalls too), continued in W down to the goal's load
        (:meth:`continue_in_load`).

        At lam = 100, k = 1e-3, W = 0.1, V0 = 1e-3 the continuation in lam stalls at 54.77, where the surfaces
        behind the leading edge come into contact over a bead about one peak width wide (docs/model.md §4); at
        W = 1 it reaches lam = 100, and the branch followed down from there has the bead in contact (the leading
        gap's zero at X = 1.929, at the bead).  At k = 0.1 the continuation stalls at W = 1 as well (lam =
        44.89) and reaches lam = 100 at W = 3 and 10.

        A failure after a route load's cold start has succeeded is a :class:`RouteStall` that carries the
        state reached there (the deepest one, when the route is itself reached from the next route load).
        """
        load = next(w for w in ROUTE_LOADS if w > goal.target)
        route = CaseSolver(self.problem.at_load(load), self.material, self.settings, low_speed=self.low_speed)
        try:
            level = route.cold_start(half)
        except TaborStall as again:
            raise SolveFailure(f"{stall}, and at W = {load:g} at lam = {again.tabor:.4g}") from None
        except SolveFailure as failed:  # (its own route from the next route load failed)
            raise RouteStall(f"{stall}, and at W = {load:g}: {failed}", getattr(failed, "reached", None)) from None
        finally:
            self.count(route.iterations)
        self.route_notes(route, load)
        try:
            level = self.continue_in_load(level, goal.target, 0.5 * level.mesh.length)
        except SolveFailure as failed:
            raise RouteStall(f"{stall}, and from W = {load:g}: {failed}", (load, level)) from None
        self.note(f"{stall}: continued in lam at W = {load:g} instead, then in W at lam = {goal.tabor:.4g}")
        return level

    def continue_in_load(self, level, target, half):
        """Continuation of the loaded ``level`` in W at its lam, down to W = ``target`` < its load.

        V follows W (V0 a0(W)/beta, or the V held).  Each step is a tracked step in ln W
        (:meth:`_tracked_solve`, the widths held), and a failed step is retried with the square root of its
        factor, down to MIN_LOAD_STEP; a step solved in at most EASY_STEP_ITERATIONS iterations lets the
        factor grow back towards LOAD_STEP.  At lam = 100, k = 1e-3, V0 = 1e-3 from W = 1 to 0.1 it took 209
        steps (35 of them failed, six in the first from W = 1) in 135 s, on meshes of 800-1600 elements.
        """
        tabor = level.system.tabor
        path = EdgePath(level.load, measure(level), level.approach, width_power=0.0)
        load, factor = level.load, LOAD_STEP
        while load > target:
            trial = max(target, load * factor)
            speed = self.problem.speed(trial)
            try:
                level = self._tracked_solve(trial, level, path, half, speed, self._load_control(tabor, trial, speed))
            except NumericalFailure:
                factor = math.sqrt(factor)
                if factor > MIN_LOAD_STEP:
                    raise SolveFailure(f"continuation in W at lam = {tabor:.4g} stalled at W = {load:.4g}") from None
                continue
            load = trial
            path.add(load, measure(level), level.approach)
            half = 0.5 * level.mesh.length
            if level.iterations <= EASY_STEP_ITERATIONS:
                factor = max(LOAD_STEP, factor ** 1.25)
        return level

    def unload_tracked(self, level, half):
        """The loaded ``level`` unloaded under load control at its lam and V, by tracked steps in W
        (:meth:`_tracked_solve`, linear in W), until a step of UNLOAD_RTOL max(1, |W|) fails: the last level,
        within that step of the fold where the branch ends.

        A step starts at UNLOAD_STEP, grows by 1.5 (up to UNLOAD_MAX_STEP) after a step solved in at most
        EASY_STEP_ITERATIONS iterations and is halved after a failure.
        """
        tabor, speed = level.system.tabor, level.system.speed
        path = EdgePath(level.load, measure(level), level.approach, linear=True)
        step = UNLOAD_STEP
        while step > UNLOAD_RTOL * max(1.0, abs(level.load)):
            trial = level.load - step
            try:
                level = self._tracked_solve(trial, level, path, half, speed, self._load_control(tabor, trial, speed))
            except NumericalFailure:
                step *= 0.5
                continue
            path.add(trial, measure(level), level.approach)
            log.debug("unloading at lam = %.4g: W = %.7g, N = %d, %d iterations", tabor, trial,
                      level.mesh.size, level.iterations)
            half = 0.5 * level.mesh.length
            if level.iterations <= EASY_STEP_ITERATIONS:
                step = min(1.5 * step, UNLOAD_MAX_STEP)
        return level

    def _load_control(self, tabor, load, speed):
        """``solve(mesh, guess)`` for :meth:`_tracked_solve`: Newton under load control at W = ``load``, lam =
        ``tabor`` and V = ``speed`` from the guess alone."""
        return lambda mesh, guess: self.solve_load(self.system(tabor, mesh, speed), load, guess, cold=False)

    def _leave_moving_meshes(self, exc):
        """Search the pull-off by the bracketing search from here on, saying why in the notes."""
        self.note(f"pull-off on meshes built about the edges failed ({exc}): found by the "
                  "bracketing search instead, whose estimate need not cover the lattice trapping of the "
                  "edges (at lam = 100, k = 1 it lay 1.2e-3 from JKR under an estimate of 1.5e-5)")
        self.pulloff.moving_meshes = False

    def continue_in_tabor(self, stage, level, tabor, half):
        """Continuation of ``level`` (solved at ``stage``) up to lam = ``tabor``, at the stage's target.

        For a target lam up to TRACKING_TABOR each step solves on the last
        mesh and adapts once (factors up to PLAIN_TABOR_STEP).  Above it each step
        predicts the edges (:class:`rollsweep.bem.tracking.EdgePath`), meshes
        finely where they are expected, warps the last state onto them and
        solves (:meth:`tracked_step`, factors up to TABOR_STEP); the domain
        grows with the farthest edge (:func:`rollsweep.bem.tracking.half_length_for`).
        A failed step is retried with the square root of the factor it tried on lam
        (the last step, cut at the target, tries less than the factor); a
        tracked step that Newton solved in at most EASY_STEP_ITERATIONS
        iterations lets the factor grow back (a step that needed more keeps
        it: growing it would fail the next step).  Along a fold found directly
        (a viscoelastic pull-off, from V >= FAST_FOLD_SPEED) the factors go up to FOLD_TABOR_STEP, and a
        step by at least FOLD_END_FACTOR tries the extended system alone
        (``quick``): lam = 20, k = 1e-3, V0 = 1 took 41 s against 230 s with
        every step's fallbacks, whose unloading from above the estimate cost
        12-60 s where the extended system failed.

        A loaded continuation that would stall (its factor below MIN_TABOR_STEP)
        goes on from there with the state extrapolated from its last two steps
        as well (:meth:`tracked_step`), from the largest factor again: at k = 1e-3,
        V0 = 1e-3, W = 1 the steps from the last state alone failed at every factor
        down to 1.004 past lam = 30.29, and so extrapolated they reached lam = 50
        and 100.  Along a pull-off's fold at low speed it did not help (lam = 30,
        V0 = 1e-3: every step past lam = 26.75 still failed), so a stalled fold
        stops as before (:class:`~rollsweep.solvers.level.TaborStall`).

        Where the extrapolated steps would stall too, the steps go on with
        LEVEL_RETRY_ITERATIONS Newton iterations each and factors of at most
        PATIENT_TABOR_STEP.  At lam = 100, k = 1e-4, W = 1, V0 = 1e-5 one run's
        extrapolated steps stalled at lam = 95.39: there Newton moves the leading
        tensile peak by about one element (1.6e-5, a tenth of the peak's width)
        per iteration, and a change of W by 1e-3 on the same mesh took 115
        iterations, the tip moving 1.1e-3.  The low-speed path of that corner
        stalls at 82.35 and reaches lam = 100 this way in 42 s, and lam = 100,
        k = 1e-3, W = 0.1, V0 = 1e-3 from its stall at 54.77 (docs/model.md §4).
        """
        tracked = tabor > TRACKING_TABOR
        # along a fold found directly (PulloffSearch.fold), from V >= FAST_FOLD_SPEED: quick steps from an
        # extrapolated state
        fast = (tracked and stage.pulloff and self.pulloff.direct and not self.pulloff.comoving
                and self.speed >= FAST_FOLD_SPEED)
        largest = PLAIN_TABOR_STEP if not tracked else FOLD_TABOR_STEP if fast else TABOR_STEP
        path = EdgePath(stage.tabor, measure(level), level.approach) if tracked else None
        factor = largest
        # the state is extrapolated from the last two steps along a fast fold, and (from where it would stall)
        # along a loaded continuation
        extrapolated = fast
        # ... and (from where the extrapolated steps would stall) solved with more Newton iterations
        max_iter = NEWTON_ITERATIONS
        descended = previous = None
        while stage.tabor < tabor:
            trial = replace(stage, tabor=min(tabor, stage.tabor * factor))
            # a step along a fold found directly this long only tries the extended system (cheap to retry)
            quick = fast and trial.tabor >= FOLD_END_FACTOR * stage.tabor
            try:
                if tracked:
                    step = self.tracked_step(trial, level, path, half, quick, previous if extrapolated else None,
                                             max_iter)
                    level, previous = step, level
                else:
                    level = self.step_level(trial, level.mesh, level.guess())
                    level, _ = self.adapt(trial, level, half, rounds=1, step=True)
            except NumericalFailure:
                # the square root of the step tried (the last step to the target is shorter than the factor)
                retry = math.sqrt(trial.tabor / stage.tabor)
                if tracked and stage.pulloff and not quick and retry < FOLD_END_FACTOR and descended != stage.tabor:
                    descended = stage.tabor  # once per lam: the fold followed may end here
                    deeper = self.deeper_fold(level)
                    if deeper is not None:  # the same step again, from the deeper fold
                        level, previous = deeper, None
                        path = EdgePath(stage.tabor, measure(level), level.approach)
                        continue
                factor = retry
                log.debug("continuation in lam: the step from %.6g to %.6g failed; factor %.4g next",
                          stage.tabor, trial.tabor, factor)
                if factor < MIN_TABOR_STEP:
                    if not tracked or stage.pulloff or previous is None or max_iter > NEWTON_ITERATIONS:
                        raise TaborStall(stage.tabor, level) from None
                    # a loaded continuation: go on from the state extrapolated from its last two steps, and
                    # where that would stall too, with more Newton iterations per step
                    if not extrapolated:
                        extrapolated = True
                        self.note(f"continuation in lam: the state extrapolated from lam = {stage.tabor:.4g} on")
                    else:
                        max_iter, largest = LEVEL_RETRY_ITERATIONS, PATIENT_TABOR_STEP
                        self.note(f"continuation in lam: {max_iter} Newton iterations per step from lam = "
                                  f"{stage.tabor:.4g} on")
                    factor = largest
                continue
            stage = trial
            log.debug("continuation in lam: lam = %.6g, W = %.7g, N = %d, %d iterations", stage.tabor,
                      level.load, level.mesh.size, level.iterations)
            if not tracked:
                factor = min(factor * 1.2, largest)
                continue
            path.add(stage.tabor, measure(level), level.approach)
            half = 0.5 * level.mesh.length
            if level.iterations <= EASY_STEP_ITERATIONS:
                factor = min(factor * 1.2, largest)
        return level

    def deeper_fold(self, level):
        """A fold of W below the one at ``level`` on the same branch (:meth:`PulloffSearch.lowest_beyond`), or
        None.

        Where a step of the continuation along the fold fails, the fold followed can be one that ends: at
        lam = 20, k = 1e-3, V = 3.60 the branch has a minimum at -8.8326, a maximum at -8.7591 and its lowest
        load at -10.1898 (traced on one fine mesh); the fold continued from the lowest one at lam = 10 is the
        first of these, and with the target at lam = 30 its continuation stalled past lam = 21.
        """
        try:
            lowest = self.pulloff.lowest_beyond(level)
        except NumericalFailure:
            return None
        if lowest is level:
            return None
        self.pulloff.estimate = lowest.load
        return lowest

    def tracked_step(self, stage, level, path, half, quick=False, previous=None, max_iter=NEWTON_ITERATIONS):
        """One step of :meth:`continue_in_tabor`: the solution at ``stage`` from ``level``, the last on ``path``
        (a pull-off's fold: ``quick``, by the extended system from the guess only, :meth:`PulloffSearch.fold`).

        Given the ``previous`` level (along a fold found directly), the state itself is extrapolated from it too
        (:func:`rollsweep.bem.tracking.secant_state`, a secant in ln lam in coordinates that move with the
        edges): at lam = 50, k = 1e-3, V0 = 1 every step from lam = 10.1 converged at the largest factor,
        FOLD_TABOR_STEP, in 5-10 iterations, where from the last state alone the steps failed above
        factors of 1.01-1.03 and the continuation stalled at lam = 27.8.
        """
        return self._tracked_solve(stage.tabor, level, path, half, level.system.speed,
                                   lambda mesh, guess: self.step_level(stage, mesh, guess, quick, max_iter), previous)

    def _tracked_solve(self, parameter, level, path, half, speed, solve, previous=None):
        """The solution at ``parameter`` of a continuation from ``level``, the last on ``path``: the edges
        predicted, a mesh fine over them and their travel, the last state warped onto them (or extrapolated
        from ``previous`` too), ``solve(mesh, guess)``; re-meshed on the edges found and solved again when they
        land more than PREDICTION_SLACK peak widths from the prediction.
        """
        predicted, approach = path.predict(parameter)
        half = half_length_for(half, predicted)
        feats = tracking_features(self.features(predicted, speed, continuation=True), predicted,
                                  travel(path.last, predicted))
        if previous is not None:
            (_, m1, _), (_, m2, _) = path.points[-2:]
            t = path.step_ratio(parameter)
            X, s = secant_state((level.mesh.nodes, level.s, m2), (previous.mesh.nodes, previous.s, m1), predicted, t)
            guess = (X, s, approach)
        else:
            guess = (warp_nodes(level.mesh.nodes, path.last, predicted), level.s, approach)
        level = solve(graded_mesh(feats, half, TRACK_MULTIPLIER), guess)
        found = measure(level)
        if misplacement(predicted, found) > PREDICTION_SLACK:
            feats = tracking_features(self.features(found, speed, continuation=True), found)
            level = solve(graded_mesh(feats, half, TRACK_MULTIPLIER), level.guess())
        return level

    def step_level(self, stage, mesh, guess, quick=False, max_iter=NEWTON_ITERATIONS):
        """A continuation step's solve: load control (Newton with ``max_iter`` iterations), or the fold of W at
        the current V estimate."""
        if stage.pulloff:
            return self.pulloff.fold(stage.tabor, mesh, guess, quick)
        return self.solve_level(stage, mesh, guess, cold=False, max_iter=max_iter)

    def uniform_levels(self, half, guess):
        """The levels on uniform meshes of N/4, N/2 and N elements (a mesh fixed by the user)."""
        n_finest = self.settings.N
        if guess is None and self.stage.tabor > TRACE_TABOR:
            guess = self.cold_start(half).guess()
        levels = []
        for n in (n_finest // 4, n_finest // 2, n_finest):
            level = self.solve_level(self.stage, uniform_mesh(n, 2 * half), guess)
            guess = level.guess()
            levels.append(level)
        return levels

    def graded_levels(self, half, guess):
        """Richardson levels on the graded family of the adapted mesh, until the estimate meets tol.

        A viscoelastic pull-off above TWO_EDGE_TABOR is found with both edges pinned (:meth:`two_edge_levels`,
        from its own loaded start: neither a neighbour's state ``guess`` nor its load is used, see
        :func:`_solve_once`); what follows is its fallback, and the route of every other case.

        A pull-off whose levels fail on meshes that move with the edges is solved again by the bracketing
        search, from a cold start (at lam = 50, k = 1 the second level failed, and the case with it).  A
        viscoelastic one whose levels fail with its folds found directly is solved again on meshes that move
        with the edges, from the same start: at lam = 30, k = 1e-3, V0 = 1e-3 the contact at the pull-off is an
        island 5e-4 wide that slides as Delta falls, over a bottom of W(Delta) flat to 1e-3 |W|; on one mesh W
        has minima there 1.3e-3 |W| deep wherever the island leaves its fine elements, each level landed on
        another, and the m = 1 level failed; on the moving meshes the levels converge at order 2.  Levels that do
        not fail but wander (:func:`loads_wander`, WANDER_FRACTION) are searched again on the moving
        meshes the same way (:meth:`_levels_moving_after_wander`).
        """
        if self.two_edge:
            try:
                return self.two_edge_levels(half)
            except NumericalFailure as exc:
                log.info("lam = %.4g: %s", self.problem.tabor, exc)
                self.note(f"the search with both edges pinned failed ({exc}), so the branch was descended in "
                          "Delta (the pull-off may be an internal fold)")
        comoving = self.problem.pulloff and self.pulloff.comoving
        start = None
        try:
            start = self._first_level(half, guess)
            if self.problem.pulloff:
                self.pulloff.found = start.load
            return self._levels_from(start)
        except LevelsWander as exc:
            return self._levels_moving_after_wander(start, exc)
        except NumericalFailure as exc:
            if comoving and self.pulloff.comoving:  # (or left in the cold start, and failed after it)
                self._leave_moving_meshes(exc)
                return self._levels_from(self._first_level(half, None))
            if start is None or not self.problem.pulloff or self.elastic or not self.pulloff.moving_meshes:
                raise
            self.note(f"pull-off: the levels with the folds found directly failed ({exc}), so they were "
                      "searched on meshes that move with the edges")
            self.pulloff.levels_moving = True
            return self._levels_from(start)

    def two_edge_levels(self, half):
        """The Richardson levels of a viscoelastic pull-off found with both edges pinned
        (:class:`rollsweep.solvers.two_edge.TwoEdgeSearch`), from TWO_EDGE_COARSER_LEVELS below the solver's first
        level on to where F_T*'s estimate and the pull-off load's meet the settings over at least four levels, or
        the size cap."""
        multipliers = [self.first_level * LEVEL_RATIO ** (i - TWO_EDGE_COARSER_LEVELS) for i in range(64)]
        levels = refine(multipliers, TwoEdgeSearch(self, half).level, self.observable, self.accepts, min_levels=4,
                        last=at_size_cap, also_met=self.pulloff_load_met)
        if len(levels) < 3:
            raise SolveFailure(f"pull-off: only {len(levels)} levels with both edges pinned below the size cap")
        self.pulloff.found = levels[0].load
        return levels

    @property
    def checks_wander(self):
        """True when the levels are watched for wandering (:func:`loads_wander`): those of a viscoelastic
        pull-off on fixed meshes (its folds found directly), on the graded family, before they have moved."""
        return (self.problem.pulloff and not self.elastic and not self.settings.uniform and self.wander_check
                and self.pulloff.moving_meshes and not self.pulloff.comoving)

    def _levels_moving_after_wander(self, start, exc):
        """The levels from ``start`` on meshes that move with the edges, after those on fixed meshes wandered
        (``exc``); where the moving ones fail, the fixed ones again, to their end, with a caveat."""
        log.info("lam = %.4g: %s, so they are searched on meshes that move with the edges", self.problem.tabor, exc)
        self.pulloff.levels_moving = True
        try:
            return self._levels_from(start)
        except NumericalFailure as moving:
            self.pulloff.levels_moving, self.wander_check = False, False
            self.note(f"pull-off: {exc}, and on meshes that move with the edges they failed ({moving}): the "
                      "fixed ones are kept, and their estimate may not cover the wandering")
            return self._levels_from(start)

    def _first_level(self, half, guess):
        """The level the refinement starts from: solved from ``guess`` on the mesh about it, else the cold
        start."""
        if guess is not None:
            measures = guess_measures(guess, self.stage.tabor)
            feats = self.features(measures, self.speed)
            half = half_length_for(half, measures)
            try:
                return self.solve_level(self.stage, graded_mesh(feats, half, 1.0), guess, cold=False)
            except NumericalFailure:
                pass
        return self.cold_start(half)

    def _levels_from(self, level):
        half = 0.5 * level.mesh.length  # the continuation in lam grows the domain with the edges
        # a pull-off on meshes that move with the edges re-meshes about them in every solve: one round
        rounds = 1 if self.problem.pulloff and self.pulloff.comoving else 4
        adapted, feats = self.adapt(self.stage, level, half, rounds=rounds)

        # the adapted level is the family's m = 1 only on the family's own mesh: a re-solve that failed in adapt,
        # or its last round, leaves a mesh built from other features, and the level is then solved below
        family_mesh = graded_mesh(feats, half, 1.0)

        def solve_multiplier(mult, levels):
            level = family_level(mult, levels)
            log.info("lam = %.4g: Richardson level m = %.3g: N = %d, W = %.8g, Delta = %.8g", self.problem.tabor,
                     mult, level.mesh.size, level.load, level.approach)
            if self.checks_wander and loads_wander([lvl.load for lvl in levels + [level]],
                                                   WANDER_FRACTION * self.settings.tol):
                raise LevelsWander(f"the loads of the levels on fixed meshes wandered (m = {mult:.3g})")
            return level

        def family_level(mult, levels):
            if mult < self.first_level - 1e-9:
                raise RestartFiner
            if abs(mult - 1.0) < 1e-9 and np.array_equal(adapted.mesh.boundaries, family_mesh.boundaries):
                return adapted
            mesh = graded_mesh(feats, half, mult)
            try:
                return self._family_level(mesh, levels[-1] if levels else adapted, adapted)
            except NumericalFailure as exc:
                if mult < 1.0 or (not levels and mult < LATEST_FIRST_LEVEL):  # too coarse: start the sequence finer
                    raise RestartFiner from None
                patient = self._patient_level(mesh, levels[-1] if levels else adapted)
                if patient is not None:
                    return patient
                if len(levels) < 3:
                    raise
                self.note(f"refinement stopped at N = {levels[-1].mesh.size}: {exc}")
                raise StopRefinement from None

        return refine(LEVEL_MULTIPLIERS, solve_multiplier, self.observable, self.accepts, min_levels=4,
                      last=at_size_cap, also_met=self.pulloff_load_met if self.problem.pulloff else None)

    def _family_level(self, mesh, previous, adapted):
        """A Richardson level on ``mesh`` from the ``previous`` level, else from the ``adapted`` one.

        The second start is for a level after the family's own m = 1 where the adapted level lay on another
        mesh: at lam = 10, k = 1e-3, W = 1, V0 = 1e-3 Newton failed at m = 1.41 from the m = 1 level and
        converged from the adapted one.
        """
        try:
            return self.solve_level(self.stage, mesh, previous.guess(), cold=False)
        except NumericalFailure:
            if previous is adapted:
                raise
        return self.solve_level(self.stage, mesh, adapted.guess(), cold=False)

    def _patient_level(self, mesh, previous):
        """The loaded case's level on ``mesh`` from the ``previous`` one with LEVEL_RETRY_ITERATIONS Newton
        iterations, or None (a pull-off's levels, or Newton fails again): the last try before the refinement
        stops, or (with fewer than three levels) before the path fails.  At lam = 100, k = 1e-4, W = -1,
        V0 = 1e-5 the refinement had stopped at four levels, F_T* = 0.2501 +- 0.0094 at order 0.61, because
        Newton failed on the fifth (N = 1605) from the fourth; at W = 1 the low-speed path's first level failed
        in 40 iterations from the adapted level, and with this retry the case meets (docs/model.md §4)."""
        if self.stage.pulloff:
            return None
        try:
            level = self.solve_level(self.stage, mesh, previous.guess(), cold=False, max_iter=LEVEL_RETRY_ITERATIONS)
        except NumericalFailure as exc:
            log.debug("lam = %.4g: the level at N = %d failed with %d Newton iterations too (%s)",
                      self.stage.tabor, mesh.size, LEVEL_RETRY_ITERATIONS, exc)
            return None
        log.debug("lam = %.4g: the level at N = %d converged in %d Newton iterations", self.stage.tabor, mesh.size,
                  level.iterations)
        return level

    def pulloff_load_met(self, levels):
        """True when the pull-off load extrapolated over ``levels`` meets the settings."""
        value, error, _ = extrapolate([level.load for level in levels], LEVEL_RATIO)
        return self.settings.met(value, error)


class LevelsWander(Exception):
    """Raised inside the Richardson levels when their loads wander (:func:`loads_wander`); caught in
    :meth:`CaseSolver.graded_levels`, never out of the solver."""


def loads_wander(loads, fraction):
    """True when a sequence of level loads (coarsest first) wanders rather than converges: a step between
    neighbouring levels larger than ``fraction`` |W| that turns back against the step before it, or is more than
    WANDER_GROWTH times as large.  A sequence converging at order p on the graded family steps by ratio^-p times
    the last (1/2 at order 2)."""
    steps = np.diff(loads)
    floor = fraction * abs(loads[-1]) if len(loads) else 0.0
    return any(abs(b) > floor and (a * b < 0 or abs(b) > WANDER_GROWTH * abs(a)) for a, b in zip(steps, steps[1:]))


def is_low_speed(problem, material, speed_load, settings):
    """True when the friction is to come from the dissipation form on meshes that leave V unresolved.

    That is when every retardation length V_m is below LOW_SPEED_RATIO times the
    size of the elements at the tensile peaks (a twentieth of their width,
    estimated as PEAK_WIDTH/lam^2 and at most 1/20): resolving V there would
    refine the mesh beyond what the pressure needs, and the pressure-slope
    friction loses its order.  Not on a user's uniform mesh, nor for an
    elastic solid (no friction).
    """
    terms = material.terms(problem.speed(speed_load))
    if settings.uniform or not terms:
        return False
    peak_element = min(PEAK_WIDTH / problem.tabor ** 2, 1.0) / 20.0
    return max(V for _, V in terms) < LOW_SPEED_RATIO * peak_element


def power_law_load(first, last, tabor):
    """The load at lam = ``tabor`` on the power of lam through ``first`` and ``last`` = (lam, W) (same sign),
    with the exponent held in [0, 1]; ``last``'s load where the two lam are the same."""
    (lam1, load1), (lam2, load2) = first, last
    if lam2 == lam1 or load1 * load2 <= 0:
        return load2
    exponent = min(max(math.log(load2 / load1) / math.log(lam2 / lam1), 0.0), 1.0)
    return load2 * (tabor / lam2) ** exponent


def next_expected_load(rounds):
    """The load whose V the next round of a pull-off search at a given V0 runs at, from its ``rounds`` so far,
    pairs (expected load, lowest load found at its V).

    After one round, the load found (the fixed point of the rounds).  After more, the secant on the mismatch
    r(y) = y - ln|W(y)|, with y = ln|expected| (V0 a0(W)/beta goes as |W|^(1/2), so r is twice the mismatch in
    ln V), through the last two rounds, when its slope lies within ROUND_SECANT_SLOPES, so that its step from the
    last expected load is 0.5-4 times the step to the load found (a contraction of slope dW/dy in (-1, 3/4));
    else the load found (:func:`~rollsweep.solvers.pulloff.guarded_secant_step`).  At
    lam = 100, k = 1e-3, V0 = 0.1 (unloaded from W = 1, about 600 s a round) the rounds at the loads found ran at
    V = 0.3995, 0.4509, 0.4594, 0.4607, mismatches of 0.121, 0.0187 and 2.9e-3 in ln V, each 0.154 times the last;
    the secant through the first two rounds gives V = 0.46095, where that ratio puts the settled V (4e-6 in ln V).
    Run with the secant, the third round (at the secant's -16.6881) found -16.688434 and met WALK_SPEED_RTOL,
    where the rounds at the loads found had needed a fourth.
    """
    if len(rounds) < 2:
        return rounds[-1][1]
    y = [math.log(abs(expected)) for expected, _ in rounds[-2:]]
    mismatch = [y_i - math.log(abs(found)) for y_i, (_, found) in zip(y, rounds[-2:])]
    return math.copysign(math.exp(guarded_secant_step(y, mismatch, ROUND_SECANT_SLOPES)), rounds[-1][1])


def low_speed_first_level(tabor):
    """The coarsest Richardson multiplier of the low-speed functionals at this lam."""
    return 1.0 if tabor > LOW_SPEED_FINE_START_TABOR else FIRST_LEVEL


def _initial_features(stage):
    return initial_features(None if stage.pulloff else stage.target)


def friction_estimate(levels, extrapolated=True):
    """F_T* of a sequence of levels (:func:`~rollsweep.solvers.richardson.estimate_with_check`).

    The primary formula is -int P U' (eq. 14), the check the moment form
    int P X; on the graded family (ratio sqrt 2) the values are
    extrapolated, on a user's uniform mesh (ratio 2) the finest is reported.
    """
    return estimate_with_check([lvl.friction[0] for lvl in levels], [lvl.friction[1] for lvl in levels],
                               LEVEL_RATIO if extrapolated else 2.0, extrapolated)


#: the friction paths :func:`solve` can be held to (``path``): the automatic choice with its retry of the other, the
#: meshes graded on V (friction from the pressure), the low-speed path (friction from the dissipation form).
FRICTION_PATHS = {"auto": None, "graded": False, "low-speed": True}


def solve(problem, tol=None, atol=None, N=None, L=None, initial=None, fields=False, material=None, settings=None,
          path="auto"):
    """Solve one steady rolling case (docs/model.md §4) to a requested accuracy.

    Parameters
    ----------
    problem : Problem
    tol : float
        Relative accuracy asked of F_T* (default 1e-3).
    atol : float
        Absolute floor of the accuracy, for F_T* near 0 (elastic, extreme speeds); default 1e-6.
    N, L : int, float, optional
        A uniform mesh of N elements on length L (both, or either: the other is
        chosen); the error estimate then comes from the same mesh at N/4 and N/2.
    initial : SolveResult, optional
        A neighbouring solution with fields, used as warm start.
    fields : bool
        Keep the fields X, P, U, H of the finest mesh in the result.
    material : Material, optional
        A Prony-series material instead of the standard linear solid of k.
    settings : SolverSettings, optional
        tol, atol, N and L as one value (instead of the four keywords).
    path : {"auto", "graded", "low-speed"}
        The friction path: by default :func:`is_low_speed` chooses, and the
        other path is tried where the first falls short; ``"graded"`` (meshes
        graded on V) or ``"low-speed"`` hold the solve to that path alone, with
        no retry (a reference computed by one path, as in
        ``scripts/bench_accuracy.py``).

    Returns
    -------
    SolveResult
        A case that cannot be solved numerically is returned with
        ``converged`` False and ``reason`` saying why.

    Raises
    ------
    InputError
        A setting out of its domain (before any work).
    """
    settings = settings_from(settings, tol=tol, atol=atol, N=N, L=L)
    if path not in FRICTION_PATHS:
        raise InputError("path", f"expected one of {', '.join(FRICTION_PATHS)}, got {path!r}")
    material = material or Material(problem.k)
    if path != "auto":
        return _solve_once(problem, settings, initial if _usable_warm_start(initial) else None, fields, material,
                           low_speed=FRICTION_PATHS[path])[0]
    if not _usable_warm_start(initial):
        return _solve_by_either_path(problem, settings, None, fields, material)
    res, _ = _solve_once(problem, settings, initial, fields, material, low_speed=None)
    if res.converged and res.accuracy_met:
        return res
    # a neighbour's state can put Newton on a wrong discrete state at large lam (an edge trapped far from
    # where it belongs, when the neighbour's speed moved it a long way): the case from a cold start
    cold = _solve_by_either_path(problem, settings, None, fields, material)
    return _better(res, cold, "warm start fell short", "cold start")


def _better(first, second, failed, instead):
    """``second`` if it converged and met the accuracy ``first`` did not (or ``first`` failed, or neither met it
    and ``second``'s relative error estimate is the smaller), else ``first``; the work of both is counted in the
    one returned, and the reason says what happened (when ``first`` is kept, that ``second`` was tried too and
    why it was not kept, unless it failed for the same reason).

    Neither meeting the accuracy happens at lam = 100: a warm start from V0 = 0.32 put V0 = 0.56 on a family
    of N = 300 that gave F_T* = 147.6 +- 1.0, the cold start 180.8 +- 0.9 on N = 2293 (its neighbours say ~180).
    """
    second.iterations += first.iterations
    second.seconds += first.seconds
    if second.converged and (second.accuracy_met or not first.converged
                             or (not first.accuracy_met and _relative_error(second) < _relative_error(first))):
        second.reason = "; ".join(filter(None, [f"{failed} ({_shortfall(first)}): {instead}", second.reason]))
        return second
    first.iterations, first.seconds = second.iterations, second.seconds
    if _shortfall(second) != first.reason:  # (the same failure twice, a time limit say, is said once)
        first.reason = "; ".join(filter(None, [first.reason, f"{instead} tried too ({_shortfall(second)})"]))
    return first


def _shortfall(result):
    """Why a result fell short: its reason where it failed, else its error estimate."""
    return result.reason if not result.converged else f"error estimate {result.error_estimate:.2e}"


def _relative_error(result):
    return result.error_estimate / max(abs(result.FT_star), 1e-300)


def _solve_by_either_path(problem, settings, initial, fields, material):
    """:func:`_solve_once` by the path :func:`is_low_speed` picks, and by the other if it falls short.

    Either retry takes F_T* from the dissipation form.  A low-speed case retried on meshes graded on V keeps
    it because the pressure's own friction converges there far more slowly: at lam = 100, k = 0.1, W = 0.1,
    V0 = 1e-5 (the low-speed path's continuation in lam stalls) the five levels N = 818-3272 gave -int P U' =
    0.2317, 0.2449, 0.2399, 0.2374, 0.2360 (0.2341 +- 7.9e-4 extrapolated, above tol) and the dissipation
    form on the same levels 0.233952, 0.233650, 0.233711, 0.233767, 0.233796, steps halving (order 2),
    with the spline of P within 3e-7 of the spline of H at the finest.
    """
    res, cs = _solve_once(problem, settings, initial, fields, material, low_speed=None)
    low_speed = cs.low_speed
    if _retry_other_path(problem, res, low_speed, material, settings):
        # the dissipation path failed numerically (a mesh that leaves V unresolved was too coarse for
        # Newton near a tensile fold at large lam), or the pressure-slope path on meshes graded on a
        # small V fell short of tol (at large lam its levels are pre-asymptotic): the other one
        retry, _ = _solve_once(problem, settings, initial, fields, material, low_speed=not low_speed,
                               dissipation=True)
        if problem.pulloff and not low_speed:
            _check_against_lowest_found(retry, cs.pulloff.found, settings)
        first = "low-speed path" if low_speed else "path on meshes graded on V"
        instead = "meshes graded on V, F_T* by the dissipation form" if low_speed else "the low-speed path"
        res = _better(res, retry, f"{first} fell short", instead)
    return res


def _check_against_lowest_found(retry, lowest, settings):
    """Mark a pull-off ``retry`` on the low-speed path as inaccurate when it lies above the ``lowest`` load that
    the failed path on meshes graded on V had found (its cold start's, past the internal folds; None: it found
    none) by more than the tolerance.

    The low-speed path does not follow the branch past its first fold (nearly the relaxed solid, it has no
    internal ones), but as a retry it also runs where the solid is not: at lam = 12, k = 1e-3, V0 = 1, with the
    levels on meshes graded on V made to fail after the cold start had found -7.1640, it gave -6.22523 +-
    3.4e-5, an internal fold, and met the tolerance.  At lam = 20, V0 = 1e-3, where it is the right answer, it
    agrees with what the failed path had found.
    """
    if lowest is None or not retry.converged:
        return
    error = retry.W_error_estimate
    error = error if error is not None and math.isfinite(error) else 0.0
    if retry.W > lowest + max(settings.tol * abs(lowest), settings.atol) + error:
        retry.accuracy_met = False
        retry.reason = "; ".join(filter(None, [
            retry.reason, f"pull-off {retry.W:.6g} above the lowest load {lowest:.6g} found on meshes graded on V: "
            "the low-speed path may have stopped at an internal fold"]))


def _retry_other_path(problem, res, low_speed, material, settings):
    """True when a case is worth solving by the other friction path (:func:`solve`).

    After a failed or inaccurate solve of a viscoelastic case on automatic
    meshes, by either path (the low-speed path is valid at any speed).  A
    pull-off case only after a failed solve: its other path costs as much
    again and, where measured after an inaccurate one (lam = 10, k = 1e-4,
    V0 = 1e-5), missed the tolerance too.  After a failure it can succeed: at
    lam = 20, k = 1e-3, V0 = 1e-3 the levels on meshes graded on V failed, and
    on the low-speed path (on meshes that move with the edges,
    :attr:`~rollsweep.solvers.pulloff.PulloffSearch.comoving`) it met the tolerance.
    """
    if settings.uniform or not material.terms(1.0):
        return False
    if problem.pulloff:
        return not res.converged
    return not (res.converged and res.accuracy_met)


def _solve_once(problem, settings, initial, fields, material, low_speed, dissipation=None):
    """(result, the CaseSolver that made it); ``low_speed`` None: the path by :func:`is_low_speed`;
    ``dissipation``: the friction functional (:class:`CaseSolver`)."""
    guess, load_guess = _guess_from(initial, problem)
    if takes_two_edge_route(problem, material, settings):
        # the route starts from its own loaded state (a neighbour's state is left to its fallback): a neighbour's
        # load would set the domain, the low-speed test and the first V, and the family built with them, so that
        # a sweep's answer moved from the case's own by up to 6e-6 |W| (lam = 10, k = 1e-3, V0 = 1)
        load_guess = None
    cs = CaseSolver(problem, material, settings, low_speed=low_speed, dissipation=dissipation,
                    pulloff_estimate=load_guess if problem.pulloff else None)
    numeric_load = None if problem.pulloff else problem.load
    res = SolveResult(lam=problem.tabor, k=problem.k, W=numeric_load,
                      V0=math.nan if problem.V0 is None else problem.V0,
                      V=problem.V if numeric_load is None else problem.speed(numeric_load), pulloff=problem.pulloff)
    with guarded(res):
        half = 0.5 * settings.L if settings.L is not None else domain_half_length(problem.tabor, cs.speed_load,
                                                                                   settings.tol)
        levels = cs.uniform_levels(half, guess) if settings.uniform else cs.graded_levels(half, guess)
        _fill(res, cs, levels, fields=fields)
    res.iterations = cs.iterations
    return res, cs


def _usable_warm_start(initial):
    """True for a neighbouring result that can start a solve: converged, with its fields."""
    return initial is not None and initial.fields is not None and initial.converged


def at_size_cap(level):
    """True when the next Richardson level after ``level`` would have more than MAX_ELEMENTS elements."""
    return level.mesh.size * LEVEL_RATIO > MAX_ELEMENTS


def takes_two_edge_route(problem, material, settings):
    """True for a viscoelastic pull-off above TWO_EDGE_TABOR on automatic meshes, which is searched with both
    edges pinned (:mod:`.two_edge`), and by the descent in Delta only where that fails."""
    return (problem.pulloff and bool(material.terms(1.0)) and not settings.uniform
            and problem.tabor > TWO_EDGE_TABOR)


def _guess_from(initial, problem):
    if not _usable_warm_start(initial):
        return None, None
    X = initial.fields.X
    s = logy_from_gap(initial.fields.H, problem.tabor)
    return (X, s, initial.Delta), initial.W


def _fill(res, cs, levels, fields):
    """The result from the levels: F_T* and its estimate, the finest level's measures, the caveats."""
    explicit = cs.settings.uniform
    finest = levels[-1]
    system = finest.system
    est, note = cs.final_estimate(levels)
    moment = est.check if not (cs.dissipation or note) else friction_estimate(levels).check
    m = measure(finest)
    P = system.pressure(finest.s)
    H, _ = gap_from_logy(finest.s, system.tabor)
    res.W = finest.load
    if cs.problem.pulloff and not explicit:
        res.W, res.W_error_estimate, _ = extrapolate([lvl.load for lvl in levels], LEVEL_RATIO)
    # at the load found (a pull-off's is extrapolated over levels each at the V of its own load): the V0 given
    # and its V, or the V held and its V0
    res.V, res.V0 = cs.problem.speed(res.W), cs.problem.V0_at(res.W)
    res.FT_star, res.FT_star_moment = est.value, moment
    res.error_estimate = est.error
    res.order = est.order
    res.Delta = finest.approach
    res.H0 = float(np.interp(0.0, system.mesh.nodes, H))
    res.x_trailing, res.x_leading = m["peak_left"], m["peak_right"]
    res.x_trailing_gap, res.x_leading_gap = m["gap_left"], m["gap_right"]
    res.P_max, res.P_min = float(P.max()), float(P.min())
    res.residual = float(np.max(np.abs(system.residual(finest.s, finest.approach)[0])))
    res.converged = True
    accepted = cs.accepts(est)
    res.accuracy_met = accepted
    notes = list(cs.notes) + ([note] if note else [])
    if cs.problem.pulloff and not explicit and not cs.pulloff_load_met(levels):
        # the pull-off load is a result of its own: its estimate counts as F_T*'s does
        res.accuracy_met = False
        notes.append(f"pull-off load error estimate {res.W_error_estimate:.2e} above tolerance")
    if not cs.settings.met(est.value, est.error):
        if not explicit:
            notes.append(f"error estimate {est.error:.2e} above tolerance at N = {system.mesh.size}")
        elif est.order is None:
            notes.append(f"hand-set mesh N = {system.mesh.size}: no convergence order between N/4, N/2 and N, "
                         f"so the estimate {est.error:.2e} is not reliable")
        else:
            notes.append(f"hand-set mesh N = {system.mesh.size}: the estimate {est.error:.2e} (from N/4, N/2, N) "
                         "is above the tolerance")
    elif not explicit and not accepted:  # asked of the low-speed functionals (CaseSolver.require_order)
        why = "has no measured order" if est.order is None else "comes from levels that do not change monotonically"
        notes.append(f"irregular convergence up to N = {system.mesh.size}: the estimate {est.error:.2e} {why}")
    res.reason = "; ".join(notes)
    res.N = system.mesh.size
    res.L = system.mesh.length
    if fields:
        res.fields = Fields(system.mesh.nodes.copy(), P, system.deflection(finest.s), H, system.mesh.widths.copy())
