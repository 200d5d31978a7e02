"""The viscoelastic pull-off above lam = 3, with both tensile peaks pinned and the cylinder's axis free.

Steady rolling on a homogeneous half-plane does not change when the whole
solution is shifted along X, so the two tensile peaks of an asymmetric
contact can both be held at fixed points of the mesh, X = m -+ c/2, by two
equations s = ln(3)/6 (the gap of the Lennard-Jones law's largest tension),
if the cylinder's axis x0 becomes an unknown: the rigid gap is (X - x0)^2/2,
and the bordered Newton system (:func:`two_edge_newton`) is

    [[J, 1, X - x0], [r_left, 0, 0], [r_right, 0, 0]] (ds, dDelta, dx0) = -(F, pins).

The branch is then W(c) at one V, each solve on the member of one mesh family
built about the two pinned peaks (as the elastic pull-off's single pin,
:mod:`.pinned`, whose Brent minimum and bracketing this reuses): no edge
crosses an element, and Newton never moves one.

Why the route exists: the branch of a viscoelastic pull-off has internal
minima, and at low speed its lowest one lies far along it.  At lam = 20,
k = 1e-3, V = 0.2452 (V0 = 0.1) W(c) falls from the loaded state to -4.715 at
c = 2.48, rises to -4.40, and falls again to -4.9266 at c = 0.021, where the
contact has shrunk to a bridge of about one peak width held 3.9 behind the
axis; the descent in Delta of :mod:`.pulloff` stopped at the first minimum
(-4.7207 at V0 = 0.1), because W had risen past it by more than DESCENT_RISE.
The fold of W(Delta) found by the extended system on the solver's own graded
meshes, built from the bridge's measures with the axis fixed, gives -4.9672443
(m = 5.66 and 8, order 2) against -4.9672357 +- 2.1e-6 pinned
(``scripts/check_pulloff_state.py``).  It is not only large lam: of the 17
viscoelastic pull-offs above lam = 3 in the stress test's sample, one (lam = 4.40,
k = 2.37e-3, V0 = 0.437) has its lowest load at -3.0659234 against the descent's
-2.9456876 (the graded meshes' fold: -3.0659423), and the other 16 agree within the
estimates.  Up to lam = 3 the 7 sampled agree too, and the direct folds are 5-10
times cheaper there (TWO_EDGE_TABOR).  The march here therefore follows
W(c) from the loaded state until the contact is gone (MARCH_FLOOR of the
starting c) or has shrunk inside one tensile peak (MARCH_BRIDGE), and takes
the lowest load met.

:class:`TwoEdgeSearch` marches the branch on a coarse member of the family
(MARCH_MULTIPLIER), each step at the V of the lowest load met so far, then
finds the minimum of the first two Richardson levels' W_m(c), each next to the
one before, and solves each later level once at the minimum the two before
predict (:meth:`TwoEdgeSearch.predicted`); on every level V is made consistent
with the load (V = V0 a0/beta, eq. 16) by a secant on ln V (docs/model.md §4,
"Viscoelastic pull-offs above λ = 3, with both edges pinned").  F_T* is taken
on each level in the frame of the axis (:func:`axis_level`).
"""
from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import numpy as np
from scipy import linalg

from ..bem.adapt import interpolate_state
from ..bem.equations import CHORD_CONTRACTION, CHORD_STEP, MAX_LOG_STEP, STEP_TOL, BemSystem
from ..bem.mesh import Mesh
from ..bem.tracking import warp_nodes
from ..timelimit import check_time_limit
from .comoving import parabola_vertex
from .level import Level, SolveFailure, measure
from .pinned import (
    MARCH_GROWTH,
    MARCH_MIN_STEP,
    MARCH_STEP,
    PEAK_LOG_GAP,
    EdgeSample,
    PinnedBranch,
    interpolation_row,
)
from .pulloff import guarded_secant_step, secant_slope, speed_mismatch

log = logging.getLogger(__name__)

#: a viscoelastic pull-off on automatic meshes takes this route above this lam (see the module docstring)
TWO_EDGE_TABOR = 3.0
#: the branch starts from the loaded state at this load and the search's first V (or, where that cold start
#: fails, at the first route load whose cold start succeeds: :meth:`TwoEdgeSearch.loaded_start`)
START_LOAD = 0.1
#: the march in c goes on until c falls below this fraction of its start (the contact is gone) or Newton fails
MARCH_FLOOR = 1e-4
#: ... or below this fraction of the state's widest tensile peak (its half-tension width, :func:`.level.measure`):
#: the pinned points then lie inside one bridge, and W only creeps along its plateau.  Of 33 pinned pull-offs
#: (the stress test's and bench_pulloff's grid) the lowest load lay at c = 0.24-114 widths; cut here, the march
#: took 16 % fewer solves and every result was the same to the last bit
MARCH_BRIDGE = 0.05
#: the march's largest step in c, a fraction of c (twice the elastic march's, :data:`.pinned.MARCH_MAX_STEP`) ...
MARCH_MAX_STEP = 0.1
#: ... and where W is flat, |dW/d ln c| below MARCH_FLAT_SLOPE |W| (the long tail of a shrinking contact); at
#: lam = 20, V0 = 0.1 W falls by 6-10 % |W| per unit ln c on the way into its deepest minimum, and by 2-3 % on the
#: plateau before it
MARCH_FLAT_STEP = 0.3
MARCH_FLAT_SLOPE = 0.05
#: the march is made on the family's mesh of this times the first multiplier of a loaded case's levels
#: (:attr:`rollsweep.solvers.rolling.CaseSolver.first_level`), m = 0.25 (on m = 0.175 or 0.125 it took as many
#: solves or more), wherever the pinned levels start
MARCH_MULTIPLIER = 0.5
#: the largest number of solves of one branch (a march from the loaded state takes about 45)
MAX_SOLVES = 400
#: V = V0 a0(W)/beta holds when |ln(V(W)/V)| is below this.  At 1e-6 each level's load could be off by about
#: 3e-7 |W| (W_po grows about like V^0.3), and the extrapolation over the levels carried that to 2.3e-6 at lam = 10,
#: k = 1e-3, V0 = 0.1 (7e-7 |W|), six times the estimate; at 1e-8 four cases at lam = 5-30 lay within 4e-8 of the
#: same levels settled to 1e-10 (docs/measurements.md)
SPEED_RTOL = 1e-8
#: the first level's parabolas start from samples this fraction of c either side of the march's vertex (which
#: lay 1-2 % of c from the level's minimum at lam = 5, k = 1e-3, V0 = 1)
FIRST_PARABOLA_STEP = 0.01
#: a round on V that moves it by more than this in ln V finds the minimum in c again
#: (:meth:`TwoEdgeSearch.at_own_speed`)
REMINIMISE_MISMATCH = 1e-4
#: the largest number of rounds on V
MAX_ROUNDS = 10
#: the secant on ln V is taken while its slope lies within these (else the fixed-point step)
SECANT_SLOPES = (0.25, 2.0)
#: a state is carried to another V in steps of at most this in ln V, halved while Newton fails
SPEED_STEP = 0.25
MIN_SPEED_STEP = 1e-3


@dataclass
class ShiftedSample(EdgeSample):
    """A solve with both peaks pinned (``edge`` is their distance c) and the cylinder's axis at ``shift``."""

    shift: float = 0.0

    def guess(self):
        return (*self.level.guess(), self.measures, self.shift)


class TwoEdgeBranch(PinnedBranch):
    """The branch W(c) of one lam and V, both tensile peaks pinned about the centre of the ``base`` contact.

    Parameters are those of :class:`rollsweep.solvers.pinned.PinnedBranch`; every mesh is centred on the
    ``base`` contact, and the axis moves instead.
    """

    def __init__(self, owner, tabor, speed, half, multiplier, base):
        super().__init__(owner, tabor, speed, half, multiplier, base)
        self.centre = 0.5 * (base["peak_left"] + base["peak_right"])
        self.span = base["peak_right"] - base["peak_left"]
        #: None, or (after :meth:`linearise`) the last solve's system, with its matrices' derivatives in ln V,
        #: and the factorisation Newton ended with, by mesh (shared by the branches of other V, :meth:`at_speed`)
        self.nearby = None

    def at_speed(self, speed, multiplier=None):
        """The same family (base, centre, size, and what :meth:`linearise` keeps) at another V, or another
        ``multiplier``."""
        other = TwoEdgeBranch(self.owner, self.tabor, speed, self.half,
                              self.multiplier if multiplier is None else multiplier, self.base)
        if multiplier is None:
            other.size, other.nearby = self.size, self.nearby
        return other

    def linearise(self):
        """From now on, keep each solve's system with its matrices' derivatives in ln V, and Newton's last
        factorisation: a later solve on the same mesh at a V within LINEAR_SPEED_STEP of it (a round on V of a
        level that is all but settled) takes the matrices to first order from them, and starts from that
        factorisation (:meth:`system_on`).  Returns the branch."""
        self.nearby = {}
        return self

    def system_on(self, mesh):
        """(system, factorisation or None) of this branch's lam and V on ``mesh``: from the solve kept on that
        mesh (:meth:`linearise`) where its V is within LINEAR_SPEED_STEP, else assembled."""
        if self.nearby is None:
            return self.owner.system(self.tabor, mesh, self.speed), None
        kept = self.nearby.get(mesh.boundaries.tobytes())
        system = None if kept is None else kept[0].at_nearby_speed(self.speed)
        if system is not None:
            return system, kept[1]
        return self.owner.system(self.tabor, mesh, self.speed, speed_derivative=True), None

    def measures_at(self, edge):
        """The base measures with the peaks at centre -+ ``edge``/2 and the compressive contact scaled with
        them."""
        b, m = self.base, self.centre
        out = {**b, "peak_left": m - 0.5 * edge, "peak_right": m + 0.5 * edge}
        if b["gap_left"] is not None and b["gap_right"] is not None:
            scale = edge / self.span
            out["gap_left"], out["gap_right"] = m + (b["gap_left"] - m) * scale, m + (b["gap_right"] - m) * scale
        return out

    def march(self, start, speed_of):
        """(the lowest sample of the branch from ``start``, the c of the parabola's vertex through it and its
        neighbours, :func:`march_vertex`): c shrinks by steps of MARCH_STEP c (growing by
        MARCH_GROWTH up to MARCH_MAX_STEP, or MARCH_FLAT_STEP where W is flat, halved after a failure) until
        Newton fails, or c falls below MARCH_FLOOR of its start or MARCH_BRIDGE of the widest tensile peak
        (:func:`bridged`), past every internal minimum.  Each step is
        solved at V = ``speed_of(W)`` of the lowest load W met so far (a V that follows the deepest minimum, so
        that the lowest one at the march's last V is the one found)."""
        path, step = [start], MARCH_STEP
        lowest = start
        while step >= MARCH_MIN_STEP and path[-1].edge > MARCH_FLOOR * start.edge and not bridged(path[-1]):
            self.speed = speed_of(lowest.load)
            new = self.solve(path[-1].edge * (1.0 - step), path[-1].guess())
            if new is None:
                step *= 0.5
                continue
            flat = abs(new.load - path[-1].load) < MARCH_FLAT_SLOPE * abs(path[-1].load) * -math.log1p(-step)
            path.append(new)
            lowest = min(lowest, new, key=lambda smp: smp.load)
            step = min(MARCH_GROWTH * step, MARCH_FLAT_STEP if flat else MARCH_MAX_STEP)
        if lowest is start or lowest is path[-1]:
            raise SolveFailure(f"pull-off: no minimum of W(c) with both edges pinned between c = {start.edge:.6g} "
                               f"and {path[-1].edge:.6g}")
        log.info("lam = %.4g: march with both edges pinned, %d solves: lowest W = %.7g at c = %.6g, V = %.6g",
                 self.tabor, len(path), lowest.load, lowest.edge, lowest.level.system.speed)
        return lowest, march_vertex(path, path.index(lowest))

    def first(self, guess):
        """The sample pinned at the peaks of ``guess`` = (X, s, Delta, measures, shift), or None."""
        measures = guess[3]
        return self.solve(measures["peak_right"] - measures["peak_left"], guess)

    def solve(self, edge, guess):
        """The sample with the peaks pinned ``edge`` apart, from ``guess`` warped onto them, or None."""
        if len(self.samples) >= MAX_SOLVES:
            raise SolveFailure(f"pull-off: no minimum of W within {MAX_SOLVES} solves with both edges pinned")
        mesh = self.mesh_at(edge)
        system, factors = self.system_on(mesh)
        measures = self.measures_at(edge)
        X, s, approach, old, shift = guess
        s0 = interpolate_state(mesh, self.tabor, warp_nodes(X, old, measures), s, approach)
        rows = [interpolation_row(mesh.nodes, measures[key]) for key in ("peak_left", "peak_right")]
        out = two_edge_newton(system, s0, approach, shift, rows, factors=factors)
        if out is None:
            return None
        s, approach, shift, its, factors = out
        if self.nearby is not None:
            self.nearby.clear()  # (only the last: the rounds on V solve again at the same c)
            self.nearby[mesh.boundaries.tobytes()] = (system, factors)
        self.owner.count(its)
        sample = ShiftedSample(edge, Level(system, s, approach, system.load(s), its), measures, shift)
        self.samples.append(sample)
        return sample



def march_vertex(path, i):
    """The c of the vertex of the parabola through the march's samples ``i`` - 1, ``i``, ``i`` + 1 in (c, W)
    (their V differ a little), or that of sample ``i`` where the three loads leave the parabola without
    curvature (the lowest of three is otherwise the middle one, and the vertex lies between the others)."""
    points = sorted((smp.edge, smp.load) for smp in path[i - 1:i + 2])
    vertex, curvature = parabola_vertex(points)
    return vertex if curvature > 0 and points[0][0] < vertex < points[2][0] else path[i].edge


def bridged(sample):
    """Whether the pinned peaks of ``sample`` lie closer than MARCH_BRIDGE of its widest tensile peak."""
    found = measure(sample.level)
    return sample.edge < MARCH_BRIDGE * max(found["width_left"], found["width_right"])


def two_edge_newton(system, s, approach, shift, rows, max_iter=40, factors=None):
    """Newton on F = 0 with the rigid gap about X = ``shift`` and both ``rows`` pinned at PEAK_LOG_GAP.

    The bordered matrix (:func:`two_edge_matrix`) is factorised afresh until an update falls below
    CHORD_STEP, and then kept for as long as each update shrinks by CHORD_CONTRACTION (chord steps, as in
    :meth:`rollsweep.bem.equations.BemSystem.newton`).  Given ``factors`` (the LU factorisation of a nearby
    solve's matrix), the first step is a chord step with them.

    Returns
    -------
    tuple or None
        (s, Delta, x0, iterations, the factorisation last used), or None when it does not converge.
    """
    X, n = system.mesh.nodes, system.size
    step = math.inf
    for it in range(1, max_iter + 1):
        check_time_limit()
        F, _, dP, dH = system.residual(s, approach)
        F = F + 0.5 * X ** 2 - 0.5 * (X - shift) ** 2  # the system's rigid gap is about X = 0
        rhs = -np.concatenate([F, [rows[0] @ s - PEAK_LOG_GAP, rows[1] @ s - PEAK_LOG_GAP]])
        frozen = factors is not None and (step < CHORD_STEP or it == 1)
        try:
            if not frozen:
                factors = linalg.lu_factor(two_edge_matrix(system, dP, dH, shift, rows), check_finite=False)
            delta = linalg.lu_solve(factors, rhs, check_finite=False)
        except (linalg.LinAlgError, ValueError):
            return None
        previous, step = step, float(np.max(np.abs(delta[:n])))
        if not math.isfinite(step):
            return None
        if frozen and step > CHORD_CONTRACTION * previous:
            factors = None  # the frozen matrix has stopped contracting: refactorise next time
        alpha = min(1.0, MAX_LOG_STEP / step) if step > 0 else 1.0
        s, approach, shift = s + alpha * delta[:n], approach + alpha * delta[n], shift + alpha * delta[n + 1]
        if step < STEP_TOL:
            return s, approach, shift, it, factors
    return None


def two_edge_matrix(system, dP, dH, shift, rows):
    """[[J, 1, X - x0], [r_left, 0, 0], [r_right, 0, 0]]: the Jacobian of (F, pins) in (s, Delta, x0)."""
    n = system.size
    A = np.zeros((n + 2, n + 2))
    system.gap_jacobian(dP, dH, out=A[:n, :n])
    A[:n, n], A[:n, n + 1] = 1.0, system.mesh.nodes - shift
    A[n, :n], A[n + 1, :n] = rows
    return A


def axis_level(sample):
    """The sample's Level on its mesh moved so that the cylinder's axis is at X = 0 (the frame of F_T*, eq. 25,
    and of every measure of a result)."""
    level = sample.level
    mesh = Mesh(level.mesh.boundaries - sample.shift, multiplier=level.mesh.multiplier)
    system = BemSystem(mesh, level.system.tabor, level.system.material, level.system.speed,
                       (level.system.G, level.system.D))
    return Level(system, level.s, level.approach, level.load, level.iterations)


class TwoEdgeSearch:
    """The pull-off of a viscoelastic case as the lowest load of W(c) with both edges pinned.

    Parameters
    ----------
    owner : rollsweep.solvers.rolling.CaseSolver
        The case's solver (its problem, systems, mesh features and Richardson settings).
    half : float
        The half-length of the loaded start's domain before the continuation in lam grows it.
    """

    def __init__(self, owner, half):
        self.owner = owner
        self.problem = owner.problem
        self.half = half
        #: the last level's branch and its lowest sample (None before the first level)
        self.branch = self.best = None
        #: (multiplier, c, W) of each level so far
        self.minima = []
        #: the slope of the mismatch in ln V against ln V last measured by a secant (:meth:`settled`): a
        #: level's first round takes it instead of the fixed-point step's 1
        self.speed_slope = 1.0

    def level(self, multiplier, levels=None):
        """The Richardson level of ``multiplier`` in the axis frame (:func:`axis_level`), at the minimum of its
        W_m(c) and at its own V: the first marched from the loaded start (:meth:`first_minimum`), each later one
        found next to the last one's and carried to its own V (:meth:`at_own_speed`).

        The ``solve_level`` of :func:`rollsweep.solvers.richardson.refine`, which stops the levels once the
        estimates of F_T* and of the pull-off load meet the settings (``levels``, those so far, is not used:
        the search keeps the last level's branch and sample itself)."""
        found = self.predicted(multiplier) if len(self.minima) >= 2 else None
        if found is not None:
            self.branch, self.best = found
        elif self.best is None:
            self.branch, self.best = self.first_minimum(multiplier)
        else:
            self.branch, self.best = self.at_own_speed(self.branch.at_speed(self.branch.speed, multiplier),
                                                       self.best)
        best = self.best
        self.minima.append((multiplier, best.edge, best.load))
        log.info("lam = %.4g: Richardson level m = %.3g with both edges pinned: N = %d, W = %.8g, c = %.6g, "
                 "x0 = %.6g", self.problem.tabor, multiplier, best.level.mesh.size, best.load, best.edge, best.shift)
        return axis_level(best)

    def predicted(self, multiplier):
        """(branch, sample) of the level of ``multiplier`` solved once, at the c and V that the last two levels
        predict for it, and settled in V (:meth:`settled`); None when that solve fails.

        Why one solve is enough.  The minimum's c and load converge like h^2 (h = 1/multiplier), so the last
        two levels predict both to O(h^4) (:func:`predicted_at`).  W is stationary in c at the minimum: the
        prediction's error in c changes W by its square, far inside W's estimate.  F_T* is not stationary,
        but its error from c is then O(h^4), which the extrapolation in h^2 does not see (the parabolas of
        :meth:`at_own_speed` locate c only to their tolerance, MINIMUM_RTOL |W| by the curvature).  The
        predicted load gives V = V0 a0(W)/beta to within 1e-8-1e-6 in ln V, so that one round of the secant,
        or none, is left; the branch is linearised (:meth:`TwoEdgeBranch.linearise`), so that a round within
        LINEAR_SPEED_STEP costs no assembly.  At lam = 5, k = 1e-3, V0 = 1 the levels m = 1 and 1.41 had taken
        6 and 5 solves each (parabola and rounds in V); their minima moved by 3.5e-5 and 1.7e-5 in c, and the
        prediction from the levels before missed them by 1.2e-6 and 5e-7 (docs/measurements.md)."""
        (m2, c2, w2), (m1, c1, w1) = self.minima[-2:]
        edge = predicted_at(multiplier, (m2, c2), (m1, c1))
        load = predicted_at(multiplier, (m2, w2), (m1, w1))
        branch = self.branch.at_speed(self.problem.speed(load), multiplier).linearise()
        sample = branch.solve(edge, self.best.guess())
        if sample is None:
            return None
        return self.settled(branch, sample)

    def first_minimum(self, multiplier):
        """(branch, its lowest sample) of the first level: the loaded start pinned at its peaks, marched on the
        family's member of MARCH_MULTIPLIER times the solver's ``first_level`` (:meth:`TwoEdgeBranch.march`), and
        its lowest load found again at ``multiplier`` and at its own V.

        The march's vertex is solved on the level's mesh and carried to the V of its own load at that c
        (:meth:`settled`, without finding the minimum again: W is stationary in c there, so a c a few % off
        changes that V by the square of it); the minimum is then found by parabolas from a spacing of
        FIRST_PARABOLA_STEP c, and again from PARABOLA_STEP c about the lowest sample
        (:meth:`rollsweep.solvers.pinned.PinnedBranch.minimum_near`), and settled in V once more.  At lam = 5,
        k = 1e-3, V0 = 1 this took 12 solves where bracket, Brent and the rounds in V with a minimisation after
        the first had taken 18.  The second, narrow round is needed: the wide parabolas stop with their lowest
        sample within the tolerance of the vertex, up to 2e-5 c off, and F_T* (not stationary in c) then moved
        by up to 0.74 of its estimate against the same levels minimised to 1e-13 |W|; with it, within 0.006."""
        speed = self.speed_of(math.inf)
        start, half = self.loaded_start(speed)
        branch = TwoEdgeBranch(self.owner, self.problem.tabor, speed, half, MARCH_MULTIPLIER * self.owner.first_level,
                               start[3])
        first = branch.first(start)
        if first is None:
            raise SolveFailure("pull-off: the loaded start could not be pinned at its peaks")
        lowest, vertex = branch.march(first, self.speed_of)
        branch = branch.at_speed(self.speed_of(lowest.load), multiplier)
        start = branch.solve(vertex, lowest.guess())
        if start is None:  # (one solve from the march's lowest state was not enough: carried in V at its c)
            start = carry(lowest, branch)
        branch, start = self.settled(branch, start, reminimise=False)
        branch.minimum_near(start, FIRST_PARABOLA_STEP)
        branch.minimum_near(branch.lowest())
        return self.settled(branch, branch.lowest())

    def speed_of(self, lowest):
        """The V a march solves at once the ``lowest`` load met is known: that of the lower of it and the
        search's estimate (the V held, for a case at a held V)."""
        return self.problem.speed(min(lowest, self.owner.pulloff.estimate))

    def loaded_start(self, speed):
        """((X, s, Delta, measures, 0), half): the state at W = START_LOAD and V = ``speed``, held (the solver's
        cold start of that case), and the half-length of its domain, which the continuation in lam grows with
        the edges (every mesh of the branch has that domain).

        Where that cold start fails, the state its route reached at a route load before failing
        (:class:`rollsweep.solvers.level.RouteStall`), else the state at the first of the route loads
        (:data:`rollsweep.solvers.rolling.ROUTE_LOADS`) whose own cold start succeeds: the march needs a loaded
        state on the branch, not one at a given load, so the continuation in W down from a route load that a
        stalled cold start makes (and that can fail, as at lam = 100, k = 0.1, V0 = 1e-5, where it stalled at
        once from W = 1) is not needed, and the route load's state is not solved again."""
        from .rolling import ROUTE_LOADS  # (rolling imports this module)

        owner = self.owner
        failures = []
        for load in (START_LOAD, *ROUTE_LOADS):
            problem = self.problem.at_load(load, speed=speed)
            route = type(owner)(problem, owner.material, owner.settings, low_speed=owner.low_speed)
            reached = None
            try:
                level = route.cold_start(self.half)
            except SolveFailure as exc:
                failures.append(f"at W = {load:g}: {exc}")
                reached = getattr(exc, "reached", None)
                if reached is None:
                    continue
                load, level = reached
            finally:
                owner.count(route.iterations)
            if failures:
                where = ", the state its route had reached there" if reached is not None else ""
                owner.note(f"pull-off: the loaded start of the search with both edges pinned failed "
                           f"({'; '.join(failures)}), so it was made at W = {load:g}{where}")
            return (*level.guess(), measure(level), 0.0), 0.5 * level.mesh.length
        raise SolveFailure(f"pull-off: no loaded start for the search with both edges pinned ({'; '.join(failures)})")

    def at_own_speed(self, branch, near):
        """(branch, its lowest sample): the member of ``branch``'s family at V = V0 a0(W)/beta of that sample's
        own load, from ``near`` (a sample next to the minimum, of another V or multiplier).

        The minimum at the V of ``branch`` is found next to ``near`` carried to it (:func:`carry`) by
        parabolas (:meth:`rollsweep.solvers.pinned.PinnedBranch.minimum_near`); then a secant on ln V.  A round
        that moves V by less than REMINIMISE_MISMATCH in ln V only carries the minimum to the new V at the same
        c: W is stationary in c there, so that c's move, about 0.07 c per unit of ln V (measured at lam = 20,
        V0 = 0.1), changes W by its square; a larger move finds the minimum again."""
        branch.minimum_near(carry(near, branch))
        return self.settled(branch, branch.lowest())

    def settled(self, branch, best, reminimise=True):
        """(branch, sample): ``best`` of ``branch``, carried to the V = V0 a0(W)/beta of its own load by a
        secant on ln V (:meth:`at_own_speed`), its minimum in c found again after a round that moves V by more
        than REMINIMISE_MISMATCH (unless not ``reminimise``: then at the same c throughout)."""
        speeds, residuals = [], []
        for _ in range(MAX_ROUNDS):
            mismatch = speed_mismatch(self.problem, best.load, branch.speed)
            log.info("lam = %.4g: pull-off with both edges pinned at V = %.7g: W = %.8g, c = %.6g, mismatch "
                     "%.2e in ln V", self.problem.tabor, branch.speed, best.load, best.edge, mismatch)
            self.owner.pulloff.estimate = best.load
            if abs(mismatch) < SPEED_RTOL:
                return branch, best
            speeds.append(math.log(branch.speed))
            residuals.append(-mismatch)
            measured = secant_slope(speeds, residuals, SECANT_SLOPES)
            self.speed_slope = self.speed_slope if measured is None else measured
            branch = branch.at_speed(math.exp(guarded_secant_step(speeds, residuals, SECANT_SLOPES,
                                                                  self.speed_slope)))
            if reminimise and abs(mismatch) > REMINIMISE_MISMATCH:
                branch.minimum_near(carry(best, branch))
                best = branch.lowest()
            else:
                best = carry(best, branch)
        raise SolveFailure(f"pull-off: V = V0 a0(W)/beta did not settle in {MAX_ROUNDS} rounds with both edges "
                           f"pinned (last W = {best.load:.6g})")


def predicted_at(multiplier, older, newer):
    """The value at ``multiplier`` of a quantity that converges like h^2 = multiplier^-2, from its
    (multiplier, value) on the two levels before."""
    (m2, x2), (m1, x1) = older, newer
    return x1 + (x1 - x2) * (multiplier ** -2 - m1 ** -2) / (m1 ** -2 - m2 ** -2)


def carry(sample, branch):
    """``sample`` (of another V of the same family) solved on ``branch`` at the same c, in steps of at most
    SPEED_STEP in ln V (on branches of their own, so that ``branch`` keeps only samples of its V), the step
    halved while Newton fails."""
    current, x, goal = sample, math.log(sample.level.system.speed), math.log(branch.speed)
    step = SPEED_STEP
    while True:
        last = abs(goal - x) <= step
        nxt = goal if last else x + math.copysign(step, goal - x)
        new = (branch if last else branch.at_speed(math.exp(nxt))).solve(current.edge, current.guess())
        if new is not None and last:
            return new
        if new is None:
            step *= 0.5
            if step < MIN_SPEED_STEP:
                raise SolveFailure(f"pull-off: the state with both edges pinned could not be carried from "
                                   f"V = {math.exp(x):.6g} to {branch.speed:.6g}")
            continue
        current, x = new, nxt
