"""The elastic pull-off above lam = 2 on meshes built about its pinned contact edges.

An elastic contact is symmetric, and its branch W(Delta) can be followed in
the half-width a of the contact instead of in Delta or W: the state is held
to the tensile peak at X = +-a by one equation, s(a) = ln(3)/6 (the gap of the
Lennard-Jones law's largest tension, y^6 = 3), which takes the place of load
or displacement control, and Delta and W are what the solve finds.  Each
solve is made on the member of the level's mesh family built about the edges
at +-a, so the edge never moves across the elements and the discrete load
W_m(a) of multiplier m is one smooth function of a, with no lattice wiggles;
its minimum is the pull-off, and converges with m like any observable of the
Richardson levels.

Why it replaces the meshes that move with the edges (:mod:`.comoving`) for an
elastic solid: there each solve's mesh is rebuilt about the edges it finds
until they settle, and Newton must move the edge itself.  At lam = 100 the
peak is 1.6e-4 wide and Newton follows an edge only about half a width, so the
march from W = 0 failed, and the case fell back to the bracketing search
(1414 s, 1.2e-3 from JKR under an estimate of 1.5e-5).  With the edge pinned,
the previous state warped onto the new edges is an O(step) guess wherever the
edge goes: steps of 2-5 % of a converge in about 4 Newton iterations, and the
m = 1 pull-off at lam = 100 takes 4 s (docs/model.md §4, "Elastic pull-offs
above λ = 2, with the edges pinned").  Up to lam = 2 the direct folds are as
accurate and cheaper (rollsweep.solvers.rolling.PINNED_TABOR).

:meth:`PinnedBranch.march` shrinks a from a state on the physical branch
until W rises, :meth:`PinnedBranch.bracket_near` brackets the minimum next
to a guess, and :meth:`PinnedBranch.minimum` minimises W(a) in the bracket
with :func:`scipy.optimize.minimize_scalar`.  Next to a neighbouring level's
minimum, :meth:`PinnedBranch.minimum_near` tries successive parabolas first
(3-4 solves, against about 9 for the bracket and Brent).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import optimize

from ..bem.adapt import interpolate_state
from ..bem.equations import Constraint
from ..bem.mesh import graded_mesh
from ..bem.tracking import warp_nodes
from .comoving import MINIMUM_RTOL, NEWTON_PATIENCE, core_features, minimum_tolerance, parabola_vertex
from .level import Level, SolveFailure

#: the state is pinned at the edge to the gap of the LJ law's largest tension, y^6 = 3 (s = ln y)
PEAK_LOG_GAP = math.log(3.0) / 6.0
#: the march from the physical branch shrinks a by this fraction of it at first, growing by MARCH_GROWTH after a
#: success up to MARCH_MAX_STEP, halved after a failure down to MARCH_MIN_STEP (measured at lam = 3-100: every step
#: of 2-5 % converged in 3-7 Newton iterations)
MARCH_STEP = 0.02
MARCH_GROWTH = 1.5
MARCH_MAX_STEP = 0.05
MARCH_MIN_STEP = 1e-4
#: from a guess (the pull-off of a neighbouring level) the minimum is bracketed by steps of this fraction of a,
#: growing by MARCH_GROWTH (the levels' minima at lam = 100 lie within 1e-4 a of each other)
GUESS_STEP = 2e-3
#: next to a neighbouring minimum, the parabola through samples this fraction of c either side
#: (:meth:`PinnedBranch.parabola_minimum`), whose vertex is trusted up to PARABOLA_REACH times their span away,
#: for at most PARABOLA_SOLVES solves of vertices
PARABOLA_STEP = 1e-4
PARABOLA_REACH = 10.0
PARABOLA_SOLVES = 6
#: the largest number of solves of one search
MAX_SOLVES = 200


@dataclass
class EdgeSample:
    """One solve of the branch with its edges pinned at +-``edge``."""

    edge: float
    level: Level
    #: the edge positions of the state (those of the mesh it was solved on)
    measures: dict

    @property
    def load(self):
        return self.level.load

    def guess(self):
        """(X, s, Delta, measures): what a neighbouring solve warps and interpolates from."""
        return (*self.level.guess(), self.measures)


def half_width(measures):
    """The half-distance between the tensile peaks of ``measures``: a of a symmetric contact."""
    return 0.5 * (measures["peak_right"] - measures["peak_left"])


class PinnedBranch:
    """The branch W(a) of one lam and V of an elastic solid, each solve on the mesh of one family about +-a.

    Parameters
    ----------
    owner : rollsweep.solvers.pulloff.Owner
        The solver whose systems and mesh features are used.
    tabor, speed : float
        lam and V of the branch (V does not matter to an elastic solid; it is kept for the systems).
    half, multiplier : float
        The domain's half-length and the resolution multiplier of every mesh.
    base : dict
        The contact measures every mesh is built from (:meth:`measures_at`): those of one state of the
        case, so that every level's family is the same function of a.
    """

    #: the gap s = ln(h/eps) the state is pinned to at the edges (a reference family pins another one)
    pin = PEAK_LOG_GAP
    #: the centre of every mesh's domain
    centre = 0.0

    def __init__(self, owner, tabor, speed, half, multiplier, base):
        self.owner = owner
        self.tabor, self.speed = tabor, speed
        self.half, self.multiplier = half, multiplier
        self.base = base
        #: the number of elements of every mesh, that of the first (so it does not jump by one as a moves)
        self.size = None
        self.samples = []

    @classmethod
    def like(cls, owner, system, base, multiplier=None):
        """The branch of ``system``'s lam and V on the members of its mesh's family (or of another
        ``multiplier``)."""
        return cls(owner, system.tabor, system.speed, 0.5 * system.mesh.length,
                   system.mesh.multiplier if multiplier is None else multiplier, base)

    def measures_at(self, edge):
        """The contact measures the mesh about edges at +-``edge`` is built for: those of :attr:`base`, made
        symmetric, with its peaks moved to +-``edge`` and its compressive contact scaled with them."""
        b = self.base
        scale = edge / half_width(b)
        gap = 0.5 * (b["gap_right"] - b["gap_left"]) * scale if b["gap_right"] is not None else None
        width = min(b["width_left"], b["width_right"])
        return {**b, "peak_left": -edge, "peak_right": edge, "gap_left": None if gap is None else -gap,
                "gap_right": gap, "width_left": width, "width_right": width, "centre": 0.0}

    def features_at(self, edge):
        """The mesh features about edges at +-``edge``: the solver's, with a uniform core about each peak
        (:func:`rollsweep.solvers.comoving.core_features`)."""
        return core_features(self.owner, self.measures_at(edge), self.speed)

    def mesh_at(self, edge):
        """The mesh of this branch's family about edges at +-``edge``."""
        mesh = graded_mesh(self.features_at(edge), self.half, self.multiplier, centre=self.centre, size=self.size)
        if self.size is None:
            self.size = mesh.size
        return mesh

    def solve(self, edge, guess):
        """The sample with edges pinned at +-``edge``, or None when Newton fails.

        Newton starts from ``guess`` = (X, s, Delta, measures of X), a neighbouring state, warped onto the new
        edges (:func:`rollsweep.bem.tracking.warp_nodes`)."""
        if len(self.samples) >= MAX_SOLVES:
            raise SolveFailure(f"pull-off: no minimum of W within {MAX_SOLVES} solves with the edges pinned")
        mesh = self.mesh_at(edge)
        system = self.owner.system(self.tabor, mesh, self.speed)
        measures = self.measures_at(edge)
        X, s, approach, old = guess
        s0 = interpolate_state(mesh, self.tabor, warp_nodes(X, old, measures), s, approach)
        out = system.newton(s0, approach, pinned_edge(mesh, edge, self.pin), patience=NEWTON_PATIENCE)
        self.owner.count(out.iterations)
        if not out.converged:
            return None
        sample = EdgeSample(edge, Level(system, out.s, out.approach, out.load, out.iterations), measures)
        self.samples.append(sample)
        return sample

    def first(self, guess):
        """The sample pinned at the half-width of ``guess`` = (X, s, Delta, measures of X), or None."""
        return self.solve(half_width(guess[3]), guess)

    def march(self, start):
        """The bracketing triple of samples about the lowest load below ``start`` (an EdgeSample on the
        physical branch above the pull-off): a shrinks by steps of MARCH_STEP a, until W rises."""
        path, step = [start], MARCH_STEP
        while step >= MARCH_MIN_STEP:
            new = self.solve(path[-1].edge * (1.0 - step), path[-1].guess())
            if new is None:
                step *= 0.5
                continue
            path.append(new)
            if len(path) >= 3 and new.load > path[-2].load:
                return path[-3], path[-2], path[-1]
            step = min(MARCH_GROWTH * step, MARCH_MAX_STEP)
        raise SolveFailure(f"pull-off: the branch with its edges pinned could not be followed below "
                           f"a = {path[-1].edge:.6g}, W = {path[-1].load:.6g}")

    def bracket_near(self, start):
        """The bracketing triple about the minimum of W next to ``start`` (an EdgeSample near it): a step of
        GUESS_STEP a either way finds the lower side, and steps growing by MARCH_GROWTH go on until W rises."""
        step = GUESS_STEP * start.edge
        sides = [self.solve(start.edge + sign * step, start.guess()) for sign in (-1.0, 1.0)]
        if any(side is None for side in sides):
            raise SolveFailure(f"pull-off: the branch with its edges pinned could not be followed next to "
                               f"a = {start.edge:.6g}")
        lower, upper = sides
        if lower.load >= start.load and upper.load >= start.load:
            return lower, start, upper
        path = [start, lower] if lower.load < start.load else [start, upper]
        direction = math.copysign(1.0, path[1].edge - start.edge)
        while True:
            step *= MARCH_GROWTH
            new = self.solve(path[-1].edge + direction * step, path[-1].guess())
            if new is None:
                raise SolveFailure(f"pull-off: the branch with its edges pinned could not be followed at "
                                   f"a = {path[-1].edge + direction * step:.6g}")
            if new.load > path[-1].load:
                return tuple(sorted((path[-2], path[-1], new), key=lambda smp: smp.edge))
            path.append(new)

    def minimum(self, triple):
        """The Level at the minimum of W(a) within a bracketing ``triple`` of samples (bounded Brent, to
        within MINIMUM_RTOL |W| by the curvature of the triple's parabola), each solve from the nearest
        sample in a."""
        ends = sorted(triple, key=lambda smp: smp.edge)

        def load(edge):
            nearest = min(self.samples, key=lambda smp: abs(smp.edge - edge))
            sample = self.solve(edge, nearest.guess())
            if sample is None:
                raise SolveFailure(f"pull-off: the branch with its edges pinned could not be followed at "
                                   f"a = {edge:.6g} inside the bracket of its lowest load")
            return sample.load

        tol = minimum_tolerance([(smp.edge, smp.load) for smp in ends], MINIMUM_RTOL)
        optimize.minimize_scalar(load, bounds=(ends[0].edge, ends[-1].edge), method="bounded",
                                 options={"xatol": tol})
        return self.lowest().level

    def minimum_near(self, start, step=PARABOLA_STEP):
        """The Level at the minimum of W next to ``start`` (an EdgeSample within a few ``step`` c of it, as
        the minimum of a neighbouring level or V is): by successive parabolas (:meth:`parabola_minimum`) where
        they settle, else bracketed (:meth:`bracket_near`) and by Brent (:meth:`minimum`)."""
        found = self.parabola_minimum(start, step)
        return found if found is not None else self.minimum(self.bracket_near(self.lowest()))

    def parabola_minimum(self, start, step=PARABOLA_STEP):
        """The Level at the minimum of W next to ``start`` by successive parabolic interpolation, or None.

        Samples at c -+ ``step`` c about ``start`` give the parabola through three; its vertex is solved
        and replaces the farthest of them, until the vertex lies within the Brent tolerance of :meth:`minimum`
        (MINIMUM_RTOL |W| by the parabola's curvature) of the lowest sample, which is returned.  None (the
        samples kept for the bracket) when the parabola is not convex, its vertex lies beyond PARABOLA_REACH
        times the three's span, a solve fails, or PARABOLA_SOLVES are spent.  It replaces bracket and Brent
        between Richardson levels, whose minima lie within about 1e-4 c of each other: 3-4 solves against 9
        (lam = 20, k = 1e-3, V0 = 1e3)."""
        step = step * start.edge
        three = [start]
        for sign in (-1.0, 1.0):
            side = self.solve(start.edge + sign * step, start.guess())
            if side is None:
                return None
            three.append(side)
        for _ in range(PARABOLA_SOLVES):
            three.sort(key=lambda smp: smp.edge)
            points = [(smp.edge, smp.load) for smp in three]
            vertex, curvature = parabola_vertex(points)
            best = min(three, key=lambda smp: smp.load)
            if not curvature > 0 or abs(vertex - best.edge) > PARABOLA_REACH * (three[-1].edge - three[0].edge):
                return None
            if abs(vertex - best.edge) <= minimum_tolerance(points, MINIMUM_RTOL):
                return best.level
            new = self.solve(vertex, min(three, key=lambda smp: abs(smp.edge - vertex)).guess())
            if new is None:
                return None
            three = sorted(three + [new], key=lambda smp: abs(smp.edge - vertex))[:3]
        return None

    def lowest(self):
        """The sample of the lowest load solved on this branch."""
        return min(self.samples, key=lambda smp: smp.load)


def interpolation_row(X, where):
    """The row that interpolates values at the nodes ``X`` linearly at ``where`` (between the two nodes about it)."""
    i = int(np.clip(np.searchsorted(X, where), 1, X.size - 1))
    t = (where - X[i - 1]) / (X[i] - X[i - 1])
    row = np.zeros(X.size)
    row[i - 1], row[i] = 1.0 - t, t
    return row


def pinned_edge(mesh, edge, log_gap=PEAK_LOG_GAP):
    """The constraint s(edge) = ``log_gap``, s interpolated linearly between the two nodes about ``edge``."""
    return Constraint(0.0, 0.0, row=interpolation_row(mesh.nodes, edge), state=np.full(mesh.size, log_gap))
