"""The pull-off of a rolling case: the fold of W on the physical branch, with V consistent with it.

Under load control the pull-off is where the stable branch ends: the minimum
of W(Delta) under displacement control, which is regular there.  Near a known
fold (a neighbouring mesh, lam or V) it is found directly, by Newton on the
extended system of :mod:`rollsweep.bem.fold`; from the physical branch far from
it, by load-controlled unloading (re-meshing as the contact edges move) until
a step fails, and then directly from the last state.  Where the direct solve
is not used (``direct=False``) or fails, a bracketing search on the slope of
W(Delta) refines it (:func:`rollsweep.bem.continuation.refine_pulloff`).
Above lam = 2 an elastic pull-off is the minimum of W(a) with the contact's
edges pinned at +-a instead (:mod:`rollsweep.solvers.pinned`), and above
lam = 10 one on the low-speed path is searched on meshes that move with the
edges (:mod:`rollsweep.solvers.comoving`); on both W has no lattice wiggles.
V = V0 a0(W_po)/beta depends on the answer and is made
consistent with it by a secant on ln V; a case given by V itself (a pull-off
at a given speed, as the SI entry points ask) holds it.

The fold reached by continuation is not always the branch's lowest load:
a viscoelastic branch at lam >~ 8 has shallow internal folds (a minimum and
a maximum of W 2e-4 |W| apart), through which a cylinder unloaded under load
control snaps to go on to a deeper minimum.  The cold start therefore
follows the branch past the fold it reached (:meth:`PulloffSearch.lowest_beyond`,
docs/model.md §4, "Internal folds").

:class:`PulloffSearch` is a part of the rolling solver
(:class:`rollsweep.solvers.rolling.CaseSolver` owns one); it uses only the
services of :class:`Owner`.  Its one piece of state is the current estimate
of the pull-off load, which sets V.
"""
from __future__ import annotations

import functools
import math
from typing import Protocol

import numpy as np

from ..bem.adapt import interpolate_state, peaks_moved
from ..bem.continuation import MAX_BRANCH_JUMP, ContinuationFailure, Trace, follow_curve, refine_pulloff, state_metric
from ..bem.equations import BemSystem, Constraint
from ..bem.fold import fold_near, solve_fold_either
from ..bem.mesh import graded_mesh
from ..bem.tracking import tracking_features
from ..errors import below_pulloff_reason
from ..model import speed_from_V0
from .comoving import MARCH_MULTIPLIERS, ComovingBranch
from .level import Level, SolveFailure, guess_measures, measure, measure_state
from .pinned import PinnedBranch

#: a pinned family built for a guess's peak widths is built again from its first state this many times
#: (:meth:`PulloffSearch._pinned_base_from`): each round measures the widths on a mesh finer for them
PINNED_BASE_ROUNDS = 2
#: a pull-off case is prepared on the physical branch at this load, then unloaded.
PULLOFF_REFERENCE_LOAD = 0.0
#: relative accuracy of the pull-off load.
PULLOFF_RTOL = 1e-7
#: the slopes of the secant on ln V that :meth:`PulloffSearch.solve` takes (else the fixed-point step)
SPEED_SECANT_SLOPES = (0.1, 10.0)
#: first unloading step, relative to max(1, |W|).
PULLOFF_FIRST_STEP = 0.1
#: a warm pull-off search starts this fraction above the expected pull-off load.
PULLOFF_MARGIN = 0.05
#: relative tolerance on Delta of the load minimum (W is stationary there: its error is of its square) ...
PULLOFF_XTOL = 1e-10
#: ... and in the steps of a continuation along the fold, which only guide the way.
FOLD_STEP_XTOL = 1e-5
#: the descent along the branch past a fold (:meth:`PulloffSearch.lowest_beyond`) ends once the load has risen
#: this fraction of |W| above the lowest load met: past the pull-off the branch rises towards separation, while
#: the internal folds measured are shallow (lam = 9, k = 1e-3, V = 2.574: a minimum at -5.20369 and a maximum at
#: -5.20281, 2e-4 |W| above it, then down to -5.867) ...
DESCENT_RISE = 0.02
#: ... or, when its continuation fails on the way even on finer zones (DESCENT_FINEST_ELEMENT), this fraction:
#: 25 times the depth of the internal pairs measured, so a walk that has risen that far is past the pull-off.  A
#: guard: the collapse measured (lam = 10, k = 1e-3, V = 2.66, at W = -6.278 by the lowest load -6.2792) went
#: through on the finer zones ...
DESCENT_MIN_RISE = 0.005
#: ... and the lowest load it finds replaces the fold it started from when it is deeper by this fraction of |W|:
#: the same fold met again on the descent's finer mesh is lower by its discretisation error (1.5e-4 to 5e-4 |W|
#: measured at lam = 8 and 10, k = 1e-3), the pull-offs beyond the internal folds 12-13 % (lam = 9 and 10).
#: Handing the descent's state of the same fold on to the Richardson levels, whose meshes are coarser, failed
#: the lam = 10, k = 1e-3, V0 = 1e-3 case (W(Delta) is flat there, and lattice wiggles on the coarser mesh held
#: the fold 0.09 in Delta away from the continuum one).
DESCENT_DEEPER = 5e-3
#: ... and it starts on the stable branch next to the fold, this step in Delta (relative to 1 + |Delta|) away from it
#: (or, where that fails, the next).  The small ones are for sharp folds: at lam = 10, k = 1e-3, V0 = 1 the fold's
#: d2W/dDelta2 is ~2e7, W changes by ~1e-3 |W| within 2.4e-5 of it, and with the steps from 0.001 on one of the
#: case's four folds had no stable side found (so it was not followed past); with these, none.
DESCENT_STEPS = (1e-5, 1e-4, 0.001, 0.003, 0.01)
#: ... and it re-meshes at most this many times: each mesh has a fine zone (elements of DESCENT_ZONE_ELEMENT peak
#: widths) DESCENT_ZONE_WIDTHS peak widths either side of each tensile peak, and is rebuilt when a peak has
#: travelled half of that (or, at the case's own speed, when V has moved DESCENT_SPEED_RTOL).  At lam = 100,
#: k = 1e-3, V0 = 1e-3 the descent from the end of the unloading (-2.304) had reached -2.850 of about -2.87 when it
#: met a cap of 200, after 5200 s (one re-mesh per 0.0045 in W, as its island of contact slid).
DESCENT_MAX_REMESH = 600
DESCENT_ZONE_WIDTHS = 20.0
DESCENT_ZONE_ELEMENT = 0.25
#: ... and its arclength counts the state as well as (Delta, W) (weights this times the element widths,
#: :func:`rollsweep.bem.continuation.state_metric`): at lam = 63.08, k = 1e-3, V = 5.29 (the lam = 100, V0 = 1
#: pull-off's continuation) Delta turns next to the fold of W, and the step measured in (Delta, W) alone collapsed
#: there, while with weights 1 and 0.01 the walk went through the fold and rose 2 % above it in 33 and 44 points.
#: Across a sharp fold it also takes fewer steps: at lam = 20, k = 1e-3, V0 = 1 the descent at the target took 18
#: points and 1.5 s with weight 1, 26 and 6.5 s with 0.1, 39 and 27 s in the (Delta, W) plane (56 of its 95
#: correctors failed), the same pull-off each time ...
DESCENT_STATE_WEIGHT = 1.0
#: ... and where the continuation collapses on a mesh, the walk goes on from its last point on zones with elements
#: half the size, down to this.
DESCENT_FINEST_ELEMENT = 0.0625
#: ... and a descent at the case's own speed (:meth:`PulloffSearch.descend_at_own_speed`) re-meshes, at the V of
#: the load it has reached, whenever that V has moved this much in ln V from the one its mesh was built at: a
#: quarter of the rounds' tolerance on V (WALK_SPEED_RTOL), so that a fold found from its lowest point is at its own
#: V within that tolerance
DESCENT_SPEED_RTOL = 5e-4
#: ... moving V by at most this in ln V per mesh at first (the walk starts at the V of the fold found at another V),
#: twice as far after each change of V that converged, up to DESCENT_MAX_SPEED_STEP, and half as far after one
#: that failed (at the end of an unloading at lam = 100, k = 1e-3, V0 = 1e-3 a change of 4e-3 took 28 Newton
#: iterations and one of 0.02 failed; from round 1's fold at V0 = 0.1, steps of 0.005 took 24 meshes to 0.12)
DESCENT_SPEED_STEP = 0.005
DESCENT_MAX_SPEED_STEP = 0.08
#: ... with this many more Newton iterations for a solve that is still converging (a change of 4e-3 took 28)
DESCENT_SPEED_PATIENCE = 40
#: most points of a walk to the fold on one mesh (:meth:`PulloffSearch.fold_walked_on_mesh`; 22-24 measured)
MESH_WALK_MAX_POINTS = 200


class Owner(Protocol):
    """What :class:`PulloffSearch` needs from the solver that owns it."""

    problem: object
    elastic: bool
    low_speed: bool

    def system(self, tabor, mesh, speed=None, speed_derivative=False) -> BemSystem:
        """The discrete equations at lam = ``tabor`` on ``mesh`` at V = ``speed`` (with their influence
        matrices' derivatives in ln V when ``speed_derivative``)."""

    def features(self, measures, speed) -> list:
        """Mesh features resolving a solution's ``measures`` at V = ``speed``."""

    def solve_load(self, system, target, guess, cold=True) -> Level:
        """A load-controlled solution at W = ``target`` (from ``guess``, or traced from separation)."""

    def count(self, iterations):
        """Add Newton iterations to the solve's work."""


def _left_zone(anchor, measures):
    """True when a tensile peak has travelled half the reach of the fine zone built about it at ``anchor``."""
    return any(abs(measures[f"peak_{side}"] - anchor[f"peak_{side}"])
               > 0.5 * DESCENT_ZONE_WIDTHS * anchor[f"width_{side}"] for side in ("left", "right"))


def speed_mismatch(problem, load, speed):
    """ln(V(W)/V): how far the V = ``speed`` a state was solved at lies from the V of its own load ``load``,
    V0 a0(W)/beta (eq. 16; zero at a V held)."""
    return math.log(problem.speed(load) / speed)


def _risen_past(lowest, load, rise=DESCENT_RISE):
    """True when the walk has risen ``rise`` |W| above the lowest (tensile) load it met: past the pull-off."""
    return lowest < 0 and load > lowest + rise * abs(lowest)


def guarded_secant_step(x, residual, slopes, fallback=1.0):
    """The next iterate of a root search for residual(x) = 0 whose fixed-point iteration has slope 1: the secant
    step through the last two iterates ``x`` with their ``residual`` when its slope lies strictly within
    ``slopes`` (low, high), else the step x - residual/``fallback`` (the fixed-point step, or one with a slope
    measured before)."""
    slope = secant_slope(x, residual, slopes)
    return x[-1] - residual[-1] / (fallback if slope is None else slope)


def secant_slope(x, residual, slopes):
    """The slope of ``residual`` through the last two iterates ``x`` when it lies strictly within ``slopes``
    (low, high), else None."""
    if len(x) < 2 or x[-1] == x[-2]:
        return None
    secant = (residual[-1] - residual[-2]) / (x[-1] - x[-2])
    low, high = slopes
    return secant if low < secant < high else None


class PulloffSearch:
    """Pull-off search and load stepping on the physical branch.

    Parameters
    ----------
    owner : Owner
        The solver whose systems and load-controlled solves it uses.
    estimate : float
        The first estimate of the pull-off load (sets V = V0 a0(W)/beta).
    direct : bool
        Find the folds by the extended system first (the bracketing search
        only when it fails).

    Attributes
    ----------
    estimate : float
        The pull-off load of the latest solve on the way (it moves with each
        iterate of the secant in V, also one that ends in failure).
    unchecked : str or None
        Why the latest :meth:`lowest_beyond` returned its fold without
        following the branch past it (no stable state was found next to it,
        or the descent failed), with the fold's load; else None.
    """

    def __init__(self, owner: Owner, estimate, direct=True):
        self.owner = owner
        self.estimate = estimate
        self.direct = direct
        self.unchecked = None
        #: False once the search on moving meshes has failed for this case (:attr:`comoving`)
        self.moving_meshes = True
        #: True once the levels of a viscoelastic pull-off have failed with its folds found directly: they are
        #: then searched on moving meshes (:attr:`comoving`, :meth:`rollsweep.solvers.rolling.CaseSolver.graded_levels`)
        self.levels_moving = False
        #: the load the levels start from (the cold start's lowest, past the internal folds), once found
        self.found = None
        #: the contact measures every mesh of an elastic pull-off with its edges pinned is built from (:mod:`.pinned`)
        self.edge_base = None

    def _pulloff_on(self, system, guess, cold=True, xtol=PULLOFF_XTOL, quick=False):
        """Pull-off at fixed V on the given mesh; returns the Level at the load minimum.

        From a pull-off guess: the minimum of W(Delta) under displacement
        control around the guess (regular at the fold, where load control is
        singular; directly, else by the bracketing search), or else
        load-controlled unloading from just above the expected pull-off.
        Otherwise, and as the last resort: from the physical branch at the
        reference load W = 0, unloaded and descended past internal folds.
        With ``quick`` (and folds found directly) only the extended system from
        the guess is tried, and its failure raised (:meth:`fold`).
        """
        if self.comoving:
            return self._comoving(system, guess, cold)
        if guess is not None and self.estimate < 0:
            s0 = interpolate_state(system.mesh, system.tabor, *guess)
            if quick and self.direct:
                fold = self._fold_from(system, s0, guess[2])
                if fold is None:
                    raise SolveFailure("pull-off: the extended system found no fold near the step's guess")
                return fold
            fold = self._direct_fold(system, s0, guess) if self.direct else None
            if fold is not None:
                return fold
            try:
                out, its = refine_pulloff(system, s0, guess[2], xtol=xtol)
                self.owner.count(its)
                return Level(system, out.s, out.approach, out.load, its)
            except ContinuationFailure:
                pass
            try:
                start = self.owner.solve_load(system, (1.0 - PULLOFF_MARGIN) * self.estimate, guess, cold=False)
                return self.unload(start, remesh=False)
            except (SolveFailure, ContinuationFailure):
                pass
        try:
            start = self.owner.solve_load(system, PULLOFF_REFERENCE_LOAD, guess, cold)
        except SolveFailure:
            walked = (self.fold_walked_on_mesh(system, guess)
                      if guess is not None and self.estimate < 0 and self.descends else None)
            if walked is None:
                raise
            return walked
        return self.lowest_beyond(self.unload(start, remesh=True))

    def fold_walked_on_mesh(self, system, guess):
        """The fold of W next to a pull-off ``guess`` on this mesh, reached by walking the branch on it: the
        state at the guess's Delta (displacement control), descended on this mesh (:meth:`descend` by
        :meth:`_walk_on_mesh`) until W has risen DESCENT_MIN_RISE |W| above the lowest load met, the fold then
        solved from the lowest point; None where the walk does not start or fails.  The mesh is kept, so the fold
        is the level's own (a Richardson level needs it on its family's mesh; :meth:`_walk` re-meshes).

        For a fold at the tip of a near-cusp, where the extended system from the guess and the bracketing search
        on Delta both fail: at lam = 100, k = 1e-3, V0 = 0.1 the contact at the pull-off is an island 0.006 wide
        at X = -7.47, and on each mesh of the Richardson family W(Delta) falls with slope -0.69 up to where Delta
        turns, comes back along the same line, and has its lowest load at the turn (4e-3 in Delta from the
        fold of the continuation's mesh).  The walks took 22-24 points (1-6 s) on N = 542-1080.
        """
        s0 = interpolate_state(system.mesh, system.tabor, *guess)
        out = system.newton(s0, guess[2], Constraint.displacement_control(guess[2]))
        self.owner.count(out.iterations)
        if not out.converged:
            return None
        try:
            return self.descend(Level(system, out.s, out.approach, out.load, out.iterations),
                                walk=self._walk_on_mesh, rise=DESCENT_MIN_RISE)
        except SolveFailure:
            return None

    def _walk_on_mesh(self, level):
        """Yield (system, CurvePoint) along the branch from ``level`` towards decreasing W on ``level``'s own
        mesh, in the descent's arclength (:func:`~rollsweep.bem.continuation.follow_curve`, the state counted), at
        most MESH_WALK_MAX_POINTS points; its failure is raised as a SolveFailure."""
        trace = Trace()
        try:
            for point in follow_curve(level.system, level, trace, unload=True, max_steps=MESH_WALK_MAX_POINTS,
                                      metric=state_metric(level.mesh, DESCENT_STATE_WEIGHT)):
                yield level.system, point
        except ContinuationFailure as exc:  # (also when it has not risen within MESH_WALK_MAX_POINTS)
            raise SolveFailure(f"pull-off: the walk on one mesh failed ({exc})") from None
        finally:
            self.owner.count(trace.newton_iterations)

    @property
    def comoving(self):
        """True when the pull-off is searched on meshes built about the edges: above PINNED_TABOR for an elastic
        solid, with its edges pinned (:mod:`.pinned`), and above DIRECT_FOLD_TABOR on meshes that move with the
        edges (:mod:`.comoving`) for a viscoelastic one on the low-speed path (nearly the
        relaxed solid, its edges as sharp; lam = 20, k = 1e-3, V0 = 1e-3: -1.869616 +- 4e-6 in 190 s, where
        on meshes graded on V the levels failed).  A viscoelastic one off the low-speed path finds its folds
        directly (on the moving meshes the march failed at lam = 20, k = 1e-3, V0 = 0.1, 1 and 1e3,
        docs/model.md §4), and its levels are searched on them only once they have failed that way
        (:attr:`levels_moving`)."""
        return self.moving_meshes and (self.levels_moving or not self.direct and (self.owner.elastic
                                                                                   or self.owner.low_speed))

    def _comoving(self, system, guess, cold):
        """Pull-off above DIRECT_FOLD_TABOR on meshes that move with the edges (:mod:`.comoving`).

        From a guess, the minimum of W next to it (from the guess's Delta, else from PULLOFF_MARGIN above
        the current estimate of the load: at another V the datum of Delta moves); else, and where those fail,
        from the physical branch at the reference load (:meth:`march_from`).
        """
        if self.owner.elastic:
            return self._pinned(system, guess, cold)
        branch = ComovingBranch.like(self.owner, system)
        if guess is not None and self.estimate < 0:
            mesh = branch.mesh_for(guess_measures(guess, system.tabor))  # the family's mesh about the guess
            start = branch.solve_on(mesh, guess, Constraint.displacement_control(guess[2]))
            try:
                if start is not None:
                    return branch.minimum(branch.march_near(start))
            except SolveFailure:
                pass
            start = branch.solve_on(mesh, guess, Constraint.load_control((1.0 - PULLOFF_MARGIN) * self.estimate))
            try:
                if start is not None and start.det_sign > 0:  # on the stable branch
                    return branch.minimum(branch.march(start))
            except SolveFailure:
                pass
        return self.march_from(self.owner.solve_load(system, PULLOFF_REFERENCE_LOAD, guess, cold))

    def _pinned(self, system, guess, cold):
        """Elastic pull-off above PINNED_TABOR with the edges pinned (:mod:`.pinned`): from a guess, the
        minimum of W(a) next to its half-width a; else, and where that fails, from the physical branch at the
        reference load (:meth:`march_from`).  Every mesh of the case is built from the contact measures of the
        first state the search starts from (:attr:`edge_base`)."""
        if guess is not None and self.estimate < 0:
            measures = guess_measures(guess, system.tabor)
            branch = PinnedBranch.like(self.owner, system, self.edge_base or measures)
            try:
                first = branch.first((*guess, measures))
                if first is not None and self.edge_base is None:
                    first, branch = self._pinned_base_from(first, system)
                if first is not None:
                    return branch.minimum_near(first)
            except SolveFailure:
                pass
        return self.march_from(self.owner.solve_load(system, PULLOFF_REFERENCE_LOAD, guess, cold))

    def _pinned_base_from(self, first, system):
        """(the first sample, its branch) again on a family built from ``first``'s own measures, which become
        :attr:`edge_base`: a guess from a neighbour at another lam (a warm start) has its peak widths, and a
        family built for them left the levels under-resolved (lam = 25 from lam = 15: -1.743458 +- 6e-4,
        against -1.743359 +- 9e-7 from a cold start)."""
        for _ in range(PINNED_BASE_ROUNDS):
            self.edge_base = measure(first.level)
            branch = PinnedBranch.like(self.owner, system, self.edge_base)
            first = branch.first(first.guess())
            if first is None:
                break
        return first, branch

    def march_from(self, level):
        """The pull-off from a state on the physical branch, on the family of the first of MARCH_MULTIPLIERS
        where it goes through (the coarse one only guides the Richardson levels): for an elastic solid by
        shrinking the contact with its edges pinned (:meth:`rollsweep.solvers.pinned.PinnedBranch.march`),
        else by unloading on meshes that move with the edges
        (:meth:`rollsweep.solvers.comoving.ComovingBranch.march`)."""
        if self.owner.elastic and self.edge_base is None:
            self.edge_base = measure(level)
        for multiplier in MARCH_MULTIPLIERS[:-1]:
            try:
                return self._march_on(level, multiplier)
            except SolveFailure:
                pass
        return self._march_on(level, MARCH_MULTIPLIERS[-1])

    def _march_on(self, level, multiplier):
        if self.owner.elastic:
            branch = PinnedBranch.like(self.owner, level.system, self.edge_base, multiplier)
            first = branch.first((*level.guess(), measure(level)))
            if first is None:
                raise SolveFailure(f"pull-off: no state with its edges pinned next to W = {level.load:.6g}")
            return branch.minimum(branch.march(first))
        branch = ComovingBranch.like(self.owner, level.system, multiplier)
        return branch.minimum(branch.march(level))

    def unload(self, level, remesh=True, rtol=PULLOFF_RTOL, stop_at=None):
        """Lower the load under load control until the physical branch ends (the pull-off).

        With ``stop_at`` the unloading ends at that load instead; a fold met
        before it is followed past, to the load beyond an internal fold, and
        "load below pull-off" when the branch's lowest load is above it
        (:meth:`descend_to`).

        The pull-off is the fold of W on the branch: load-controlled Newton
        converges (det B > 0, no jump of the state) above it and fails below.
        The step grows by 1.5 after a success and is halved after a failure, so
        near the fold it shrinks geometrically and the last converged load
        approaches the fold from above to ``rtol``.  In ``direct`` mode a failed
        step is first followed by the extended system from the last converged
        state; a fold it finds between the failed load and that state's is the
        branch's end, and no halving is needed.
        With ``remesh``, after each converged step the mesh is rebuilt around
        the current edges when they have left their refined zones (the state
        is carried over under displacement control, which is regular at the
        fold of W): at large lam a mesh refined at the starting edges would
        trap the shrinking contact element by element and put spurious folds
        on the branch.  Without it the mesh stays fixed, so that W_po is a
        smooth function of V for the secant iteration on V.
        """
        half = 0.5 * level.mesh.length
        feats = self.owner.features(measure(level), level.system.speed)
        max_step = PULLOFF_FIRST_STEP * max(1.0, abs(level.load))
        step = max_step
        direct = self.direct and stop_at is None  # one direct try per unloading: it fails far from the fold
        for _ in range(1000):
            if stop_at is not None and level.load <= stop_at:
                return level
            if step <= rtol * abs(level.load):
                if stop_at is None:
                    return level
                return self._past_internal_fold(level, stop_at)
            load = level.load - step if stop_at is None else max(level.load - step, stop_at)
            trial = self._try_load(level, load)
            if trial is None:
                if direct:
                    # past the end of the branch: its fold lies in (load, level.load], found directly from here
                    fold = self._fold_from(level.system, level.s, level.approach, below=load, above=level.load,
                                           on_branch=True)
                    if fold is not None:
                        return fold
                    direct = False
                step *= 0.5
                continue
            level = trial
            step = min(1.5 * step, max_step)
            m = measure(level)
            if remesh and peaks_moved(feats, m):
                new_feats = self.owner.features(m, level.system.speed)
                moved = self._carry_over(level, graded_mesh(new_feats, half, 1.0))
                if moved is not None:  # else stay on this mesh and try again after the next step
                    level, feats = moved, new_feats
        raise SolveFailure("pull-off search did not converge")

    def lowest_beyond(self, fold, keep=False):
        """The pull-off from a fold of W on the physical branch: the branch's lowest load beyond it.

        A fold found by continuation (in lam, or by unloading) is a minimum of
        W, but not always the branch's lowest: at lam >~ 8 (viscoelastic) the
        branch has shallow internal folds, a minimum and a maximum 2e-4 |W|
        apart, and a cylinder unloaded under load control snaps through them
        to the stable state beyond, at the same load, and goes on to a deeper
        minimum (lam = 9, k = 1e-3, V = 2.574: from -5.2037 to -5.8668).  So the
        branch is followed from just above the fold, through it, until the
        load has risen DESCENT_RISE |W| above the lowest it met
        (:meth:`descend`); a fold found on the way deeper than ``fold`` by
        DESCENT_DEEPER |W| replaces it (the same fold met again on the
        descent's finer mesh does not).

        Not for an elastic solid: where measured (lam = 2, 3, 5, 10, k = 1)
        its branch has no internal folds, and the descent through the
        lattice wiggles of W cost 72 s against 9 s for the whole solve at
        lam = 10.  Nor on the low-speed path, where the solid is nearly the
        relaxed elastic one (lam = 10, k = 1e-4, V0 = 1e-5: the descent found
        nothing deeper, in 205 of the solve's 229 s).

        With ``keep`` a descent that fails returns ``fold`` (saying so in
        :attr:`unchecked`) instead of raising: at lam = 50, k = 1e-3, V0 = 1,
        before the descent counted the state in its arclength, it collapsed at
        its first step from the fold the continuation in lam reached, and where
        it ran at the target (lam = 20 and 30 there) it found nothing deeper.
        """
        self.unchecked = None
        if not self.descends:
            return fold
        above = self._stable_side(fold)
        if above is None:
            self.unchecked = f"no stable state found next to the fold at W = {fold.load:.6g}"
            return fold
        try:
            lowest = self.descend(above)
        except SolveFailure as exc:
            if not keep:
                raise
            why = str(exc).removeprefix("pull-off: ")
            self.unchecked = f"the descent from the fold at W = {fold.load:.6g} failed ({why})"
            return fold
        return lowest if lowest.load < fold.load - DESCENT_DEEPER * abs(fold.load) else fold

    def _past_internal_fold(self, level, target):
        """The state at ``target`` when unloading from ``level`` met a fold above it: if that fold is an internal
        one (:meth:`lowest_beyond`), the branch goes on below it (:meth:`descend_to`); else "load below pull-off"."""
        if not self.descends:
            raise SolveFailure(below_pulloff_reason(target, level.load))
        return self.descend_to(level, target)

    @property
    def descends(self):
        """True when the branch is followed past its folds: a viscoelastic solid off the low-speed path (whose
        retardation lengths are below the elements at the edges: it is nearly the relaxed, elastic solid)."""
        return not (self.owner.elastic or self.owner.low_speed)

    def _stable_side(self, fold):
        """A state on the physical branch next to a fold: displacement control a step either side of its Delta
        (regular there), the side where load control is stable (det B > 0); where neither step finds one, the
        first point of a walk from the fold itself (:meth:`_stable_side_walked`); None when that fails too."""
        system = fold.system
        for step in DESCENT_STEPS:
            for sign in (1.0, -1.0):
                D = fold.approach + sign * step * (1.0 + abs(fold.approach))
                out = system.newton(fold.s, D, Constraint.displacement_control(D))
                self.owner.count(out.iterations)
                if not out.converged or np.max(np.abs(out.s - fold.s)) > MAX_BRANCH_JUMP:
                    continue
                check = system.newton(out.s, D, Constraint.load_control(out.load), max_iter=3)
                self.owner.count(check.iterations)
                if check.converged and check.det_sign > 0:
                    return Level(system, check.s, check.approach, check.load, out.iterations + check.iterations)
        return self._stable_side_walked(fold)

    def _stable_side_walked(self, fold):
        """The first point of a walk along the branch from a fold (in the descent's arclength, either way along
        the tangent) on which load control is stable (det B > 0), solved under displacement control; or None.

        Near a near-cusp the steps in Delta do not leave the fold: at lam = 30, k = 1e-3, V0 = 0.1 (the fold at
        W = -6.121299, the smallest singular value of J 1.3e-5) steps of 1e-5 and 1e-4 came back to it and
        longer ones jumped off the branch, while the walk's first point, 0.36 away in s and 3e-6 |W| above it,
        was stable one way (det B > 0 at each of its first eight points) and unstable the other.
        """
        system = fold.system
        metric = state_metric(system.mesh, DESCENT_STATE_WEIGHT)
        ds, tD, tW = system.tangent(fold.s, fold.approach, None, metric)
        for sign in (1.0, -1.0):
            trace = Trace()
            try:
                walk = follow_curve(system, fold, trace, orientation=(sign * tD, sign * tW, sign * ds), metric=metric)
                next(walk)  # the fold itself
                point = next(walk)
            except ContinuationFailure:
                continue
            finally:
                self.owner.count(trace.newton_iterations)
            if not system.stable_under_load(point.s, point.approach):
                continue
            out = system.newton(point.s, point.approach, Constraint.displacement_control(point.approach))
            self.owner.count(out.iterations)
            if out.converged:
                return Level(system, out.s, out.approach, out.load, out.iterations)
        return None

    def descend(self, level, walk=None, rise=DESCENT_RISE):
        """The lowest load of the branch from ``level`` on, followed towards decreasing W through internal folds
        (:meth:`_descent`, by ``walk``, :meth:`_walk` by default, until W has risen ``rise`` |W|); the fold is then
        solved from the lowest point (directly, else by the bracketing search)."""
        lowest = None
        for system, point in self._descent(level, walk, rise):
            if lowest is None or point.load < lowest[1].load:
                lowest = (system, point)
        return self._fold_at_lowest(*lowest)

    def at_own_speed(self, fold):
        """The pull-off at its own V, V0 a0(W)/beta, walked to from the ``fold`` of W found at another V: the
        branch is followed from the stable side next to it (:meth:`_stable_side`) with V kept at that of the load
        the walk reaches (:meth:`descend_at_own_speed`); ``fold`` itself where that fails, at a V held fixed, and
        where the branch is not followed past its folds (:attr:`descends`).

        It settles V in one walk where the rounds on V of a stalled pull-off
        (:meth:`rollsweep.solvers.rolling.CaseSolver.pulloff_at_goal_tabor`) took two or three searches: at
        lam = 100, k = 1e-3, V0 = 0.1, from round 1's fold (-15.96662 at V = 0.3995, 0.12 from its own V in ln V)
        it found -16.69177 at V = 0.46093 in 85 s, where rounds 2 and 3 took 1280 s to -16.68843 at 0.460955.
        The walk starts from the deepest fold the search at the round's V found, not from the branch before it:
        on the curve with V = V(W) an internal pair of folds is much deeper than at a V held (where W rises, its V
        falls, and the branch at that V lies higher still), and from the internal fold at -14.018 of that case the
        walk at its own speed was 1.5 % above its lowest load and still rising at the internal maximum, where at
        the V held it had gone on past it to -15.9666.
        """
        if self.owner.problem.fixed_speed or not self.descends:
            return fold
        above = self._stable_side(fold)
        if above is None:
            return fold
        try:
            return self.descend_at_own_speed(above)
        except SolveFailure:
            return fold

    def descend_at_own_speed(self, level):
        """:meth:`descend` with V kept at V0 a0(W)/beta of the load the walk has reached (to DESCENT_SPEED_RTOL in
        ln V, by re-meshing at the new V): the lowest load of that walk is the pull-off at its own V, because on
        the curve W(Delta) with V = V(W), dW/dDelta = (dW/dDelta at fixed V) / (1 - dW/dV dV/dW) vanishes where
        the fold at fixed V is (:meth:`at_own_speed`)."""
        return self.descend(level, walk=functools.partial(self._walk, own_speed=True))

    def descend_to(self, level, target):
        """The state at the tensile load ``target`` beyond an internal fold, reached from ``level`` by
        :meth:`_descent` (load control from the first point at or below it); "load below pull-off" when the
        branch's lowest load is above it."""
        lowest = None
        for system, point in self._descent(level):
            if point.load <= target:
                out = system.newton(point.s, point.approach, Constraint.load_control(target))
                self.owner.count(out.iterations)
                if out.converged and out.det_sign > 0:
                    return Level(system, out.s, out.approach, out.load, out.iterations)
                raise SolveFailure(f"load control at W = {target:g} past an internal fold: "
                                   f"{out.reason or 'an unstable state'}")
            lowest = point.load if lowest is None else min(lowest, point.load)
        raise SolveFailure(below_pulloff_reason(target, lowest))

    def _descent(self, level, walk=None, rise=DESCENT_RISE):
        """Yield the points of ``walk`` (:meth:`_walk` by default) from ``level`` until W has risen ``rise`` |W|
        above the lowest load met (past the pull-off); a walk that fails ends there once it has risen
        DESCENT_MIN_RISE |W|, and before that its failure is raised."""
        lowest = last = None
        try:
            for system, point in (walk or self._walk)(level):
                yield system, point
                last = point.load
                lowest = point.load if lowest is None else min(lowest, point.load)
                if _risen_past(lowest, point.load, rise):
                    return
        except SolveFailure:
            if lowest is None or not _risen_past(lowest, last, DESCENT_MIN_RISE):
                raise

    def _walk(self, level, own_speed=False):
        """Yield (system, CurvePoint) along the branch from ``level`` towards decreasing W, through its folds.

        The branch is followed by pseudo-arclength continuation
        (:func:`rollsweep.bem.continuation.follow_curve`), on meshes with fine
        zones about the tensile peaks that are rebuilt as the peaks move (the
        state is carried over on the hyperplane normal to the curve, regular
        at the folds of W and of Delta; the first is built
        at the first point, ``level``'s mesh having narrower zones).  The
        arclength counts the state (DESCENT_STATE_WEIGHT), which passes a point
        where Delta turns together with W and takes a sharp fold in a few
        steps.  Where a step collapses anyway, the walk goes on from the last
        point on finer zones.  With ``own_speed`` each new mesh is built at the V of the load reached
        (:meth:`descend_at_own_speed`), and V moving by DESCENT_SPEED_RTOL in ln V also rebuilds it.  The caller
        ends the walk.
        """
        system, half = level.system, 0.5 * level.mesh.length
        anchor = measure(level)
        start, orientation = level, None
        element, speed_step = DESCENT_ZONE_ELEMENT, DESCENT_SPEED_STEP
        for _ in range(DESCENT_MAX_REMESH):
            moved = last = None
            trace = Trace()
            try:
                for point in follow_curve(system, start, trace, unload=orientation is None, orientation=orientation,
                                          metric=state_metric(system.mesh, DESCENT_STATE_WEIGHT)):
                    yield system, point
                    measures = measure_state(system, point.s)
                    last = (point, measures)
                    speed = self._walk_speed(system, point, speed_step) if own_speed else system.speed
                    if (_left_zone(anchor, measures) or start is level
                            or abs(math.log(speed / system.speed)) > DESCENT_SPEED_RTOL):
                        moved = self._carry_point_over(system, point, measures, half, element, speed)
                        if moved is not None:
                            if speed != system.speed:
                                speed_step = (min(2.0 * speed_step, DESCENT_MAX_SPEED_STEP) if moved[0].speed == speed
                                              else 0.5 * speed_step)
                            break
            except ContinuationFailure as exc:
                # the continuation collapsed on this mesh: go on from its last point on finer zones, twice at most
                element *= 0.5
                if last is not None and element >= DESCENT_FINEST_ELEMENT:
                    moved = self._carry_point_over(system, *last, half, element, system.speed)
                if moved is None:
                    raise SolveFailure(f"pull-off: the descent along the branch failed ({exc})") from None
            finally:
                self.owner.count(trace.newton_iterations)
            if moved is None:  # follow_curve raises before it runs out, so only a re-mesh ends its loop
                return
            system, anchor, start, orientation = moved
        raise SolveFailure("pull-off: the descent along the branch re-meshed too often")

    def _walk_speed(self, system, point, step):
        """The V of a walk at its own speed at ``point``: V0 a0(W)/beta of its load, reached from the V of
        ``system`` by at most ``step`` in ln V."""
        change = speed_mismatch(self.owner.problem, point.load, system.speed)
        return system.speed * math.exp(max(-step, min(step, change)))

    def _carry_point_over(self, system, point, measures, half, element, speed):
        """(system, measures, state, orientation) of a curve point on a mesh with fine zones (elements of
        ``element`` peak widths) about its tensile peaks, then at V = ``speed``, or None.  The state is solved on
        the hyperplane normal to the curve at the point in the descent's arclength (DESCENT_STATE_WEIGHT), its ds
        interpolated; a new V is a second solve on the same hyperplane from that one (both at once failed at
        lam = 100, k = 1e-3, V0 = 1e-3 for a change of 4e-3 in ln V, which alone took 28 iterations).  Where
        only the change of V fails, the point is carried over at the old V."""
        feats = tracking_features(self.owner.features(measures, speed), measures, widths=DESCENT_ZONE_WIDTHS,
                                  element=element)
        new = self.owner.system(system.tabor, graded_mesh(feats, half, 1.0), system.speed)
        s0 = interpolate_state(new.mesh, new.tabor, system.mesh.nodes, point.s, point.approach)
        ds = np.interp(new.mesh.nodes, system.mesh.nodes, point.t_state)
        row = state_metric(new.mesh, DESCENT_STATE_WEIGHT) * ds
        out = new.newton(s0, point.approach, Constraint(point.t_load, point.t_approach, load=point.load,
                                                        approach=point.approach, row=row, state=s0))
        self.owner.count(out.iterations)
        if not out.converged:
            return None
        if speed != system.speed:
            faster = self.owner.system(system.tabor, new.mesh, speed)
            sped = faster.newton(out.s, out.approach, Constraint(point.t_load, point.t_approach, load=out.load,
                                                                 approach=out.approach, row=row, state=out.s),
                                 patience=DESCENT_SPEED_PATIENCE)
            self.owner.count(sped.iterations)
            if sped.converged:
                new, out = faster, sped
        return new, measures, out, (point.t_approach, point.t_load, ds)

    def _fold_at_lowest(self, system, point):
        """The fold of W from the lowest point of a descent: directly, else by the bracketing search."""
        fold = self._fold_from(system, point.s, point.approach, on_branch=True)
        if fold is not None:
            return fold
        try:
            out, its = refine_pulloff(system, point.s, point.approach)
        except ContinuationFailure as exc:
            raise SolveFailure(f"pull-off: no fold at the lowest load of the branch ({exc})") from None
        self.owner.count(its)
        return Level(system, out.s, out.approach, out.load, its)

    def _direct_fold(self, system, s0, guess):
        """The fold near a pull-off guess by the extended system, or None.

        From F = 0 at the guess's Delta; when there is no solution there (at
        another V or lam the datum of Delta moves, and the guess's Delta can
        lie beyond the end of the new branch), from the physical branch at
        PULLOFF_MARGIN above the current estimate of the pull-off load.
        """
        fold = self._fold_from(system, s0, guess[2])
        if fold is not None or self.estimate >= 0:
            return fold
        try:
            start = self.owner.solve_load(system, (1.0 - PULLOFF_MARGIN) * self.estimate, guess, cold=False)
        except SolveFailure:
            return None
        return self._fold_from(system, start.s, start.approach, above=start.load, on_branch=True)

    def _fold_from(self, system, s0, approach0, below=-math.inf, above=math.inf, on_branch=False):
        """The fold of W by the extended system (:func:`rollsweep.bem.fold.fold_near`; from a solved state,
        ``on_branch``, :func:`rollsweep.bem.fold.solve_fold_either`) from (s0, Delta0), as a Level; None when it
        fails or its load lies outside (``below``, ``above``].

        The arclength form backs up the Delta form for a viscoelastic solid only.  An elastic pull-off's
        misses come from the lattice wiggles of W near lam = 10, whose stationary points the extended system
        lands on in either form.  With the arclength form, lam = 10, k = 1, V0 = 1e5 landed on another fold
        (-1.741850 +- 1.8e-4 against -1.741451 +- 6e-4) and took 13.9 s against 5.8 s."""
        arclength = not self.owner.elastic
        out = (solve_fold_either(system, s0, approach0, arclength=arclength) if on_branch
               else fold_near(system, s0, approach0, arclength=arclength))
        self.owner.count(out.iterations)
        if not out.converged or not below <= out.load <= above:
            return None
        return Level(system, out.s, out.approach, out.load, out.iterations)

    def _try_load(self, level, load):
        """Load-controlled Newton from ``level`` to ``load``; None unless it stays on the stable branch."""
        system = level.system
        out = system.newton(level.s, level.approach, Constraint.load_control(load), max_iter=15)
        self.owner.count(out.iterations)
        if not out.converged or out.det_sign <= 0 or np.max(np.abs(out.s - level.s)) > MAX_BRANCH_JUMP:
            return None
        return Level(system, out.s, out.approach, out.load, out.iterations)

    def _carry_over(self, level, mesh):
        """The state of ``level`` on a new mesh at the same approach (displacement control), or None."""
        system = self.owner.system(level.system.tabor, mesh, level.system.speed)
        s0 = interpolate_state(mesh, system.tabor, *level.guess())
        out = system.newton(s0, level.approach, Constraint.displacement_control(level.approach))
        self.owner.count(out.iterations)
        if not out.converged:
            return None
        return Level(system, out.s, out.approach, out.load, out.iterations)

    def fold(self, tabor, mesh, guess, quick=False):
        """The fold of W at lam = ``tabor`` on ``mesh`` near ``guess``, at the V of the current estimate.

        A step of the solver's continuation in lam along the pull-off: V is
        only made consistent with the pull-off load at the target lam
        (:meth:`solve`); the estimate follows the fold found.  A ``quick``
        step tries the extended system from the guess only (where folds are
        found directly): a failed step is then retried shorter at the cost
        of one fold solve, not of the fallbacks (unloading from above the
        estimate took 12-60 s a step at lam = 10-20, k = 1e-3, V0 = 1).
        """
        out = self._pulloff_on(self.owner.system(tabor, mesh), guess, cold=False, xtol=FOLD_STEP_XTOL, quick=quick)
        self.estimate = out.load
        return out

    def solve(self, tabor, mesh, guess, cold=True):
        """Pull-off at lam = ``tabor`` with V consistent with it: V = V0 a0(W_po(V))/beta, secant on ln V
        (at the V of a case given by V, :attr:`rollsweep.model.Problem.V`, held fixed).

        ``guess`` = (X, s, Delta) of a neighbouring solution or None; with
        ``cold`` the physical branch is traced from separation when there is
        no guess or the warm start fails.

        Each solve starts from the state of the best iterate so far, so that
        on a mesh with slight lattice trapping the same local minimum of W is
        followed from one V to the next and W_po(V) stays smooth.
        """
        problem = self.owner.problem
        if problem.fixed_speed:  # the pull-off at the V given: one search, no secant
            out = self._pulloff_on(self.owner.system(tabor, mesh, problem.V), guess, cold)
            self.estimate = out.load
            return out
        V0 = problem.V0
        lnV = [math.log(speed_from_V0(V0, self.estimate))]
        resid = []
        best = best_resid = None
        for _ in range(30):
            out = self._pulloff_on(self.owner.system(tabor, mesh, math.exp(lnV[-1])), guess, cold)
            mesh, cold = out.mesh, False  # later V are a small step away: no trace from separation
            resid.append(lnV[-1] - math.log(speed_from_V0(V0, out.load)))
            if best is None or abs(resid[-1]) < best_resid:
                best, best_resid = out, abs(resid[-1])
            guess = best.guess()
            self.estimate = out.load
            if abs(resid[-1]) < 10 * PULLOFF_RTOL or self.owner.elastic:
                return out
            # the fixed-point step V <- V0 a0(W_po(V))/beta until a secant is available
            lnV.append(guarded_secant_step(lnV, resid, SPEED_SECANT_SLOPES))
        raise SolveFailure(f"pull-off: V = V0 a0(W)/beta did not settle (ln V residual {best_resid:.1e})")
