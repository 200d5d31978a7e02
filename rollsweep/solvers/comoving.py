"""The pull-off above lam = 10 on meshes that move with the contact edges (the low-speed path).

An elastic solid's pull-off pins its edges instead (:mod:`rollsweep.solvers.pinned`), which
these meshes could not do at lam = 100; the measurements below were made on elastic solids.

At large lam the cohesive zones at the contact edges are narrow, and on one
fixed mesh the load W(Delta) wiggles wherever an edge crosses an element
(lattice trapping).  Worse, the load itself depends on where the finest
elements lie relative to the edge: at lam = 20, k = 1, at the pull-off, moving
the mesh's zones by +-2 peak widths at a fixed Delta changes W by 4e-4 |W| at
multiplier 1 (1e-4 at 2).  A search that moves the edge across one mesh thus
sees another discretisation at every Delta.

Here every solve is made on its own mesh: the member of the solve's mesh
family (the solver's features, the same resolution multiplier, carried by
:class:`rollsweep.bem.mesh.Mesh`) about the edges this solve finds, rebuilt
until they lie within SETTLE_SLACK peak widths of where the mesh put them,
with the finest elements spread over CORE_WIDTHS peak widths either side of
each peak.  W_m(Delta) of multiplier m is then one smooth function, and its
minimum converges with m like any other observable of the Richardson levels
(order 2 measured at lam = 20 and 30).

:meth:`ComovingBranch.march` unloads under load control from the physical
branch (regular where the branch turns back in Delta) and
:meth:`ComovingBranch.march_near` brackets the minimum by pseudo-arclength
steps; :meth:`ComovingBranch.minimum` minimises W alone along the chord of
the bracket with :func:`scipy.optimize.minimize_scalar` (the slope on one mesh
would carry the wiggles).  docs/model.md §4 has the measurements.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

from scipy import optimize

from ..bem.adapt import interpolate_state
from ..bem.equations import Constraint
from ..bem.mesh import graded_mesh
from ..bem.tracking import EDGE_KEYS, misplacement, warp_nodes
from .level import Level, SolveFailure, measure, measure_state

#: the march from the physical branch finds the minimum on meshes of the first of these multipliers where it goes
#: through (it only guides the search on the Richardson levels' meshes, from its minimum; at lam = 100 the
#: coarse one has no solution at the start)
MARCH_MULTIPLIERS = (0.5, 1.0)
#: the march lowers the load from the physical branch by steps of this fraction of max(1, |W|) at first ...
UNLOAD_STEP = 0.1
#: ... until a step this small fails (the fold is then within it) ...
UNLOAD_RTOL = 1e-4
#: ... and brackets the minimum in Delta with steps of this fraction of 1 + |Delta|, growing by 1.5.
GUESS_STEP = 2e-3
#: the finest elements of the solver's meshes (at each tensile peak) reach this many peak widths either side of it
CORE_WIDTHS = 3.0
#: each solve's mesh is rebuilt about the edges it found until they lie within this many peak widths of those it
#: was built about, at most SETTLE_ROUNDS times: W depends on where the fine zones lie about the edges (lam = 20,
#: k = 1, at the pull-off: by 4e-4 |W| over +-2 peak widths at multiplier 1, 1e-4 at 2), so the zones must sit
#: at the same place on every mesh for W(Delta) to be one smooth function.  A rebuild whose Newton fails is made
#: again from the solve's first start, and a load that did not settle is not used (at lam = 30 one lay 2e-4 |W|
#: low, in the bracket it made, and the search on that level failed) ...
SETTLE_SLACK = 0.02
SETTLE_ROUNDS = 6
#: ... except in the march towards the fold, whose solves only guide the way: there this many, and the last
#: solve is kept
MARCH_SETTLE_SLACK = 0.5
#: a solve whose edges land farther than this many peak widths from where they were expected has left the branch
#: (a change of s = ln(h/eps) is no test here: it changes by O(1) at a crack tip that moves by one peak width)
BRANCH_SLACK = 4.0
#: the minimum of W(Delta) is located to within this fraction of |W| (W is stationary there: its error is of the
#: square of that of Delta)
MINIMUM_RTOL = 1e-9
#: extra Newton iterations of a solve that is still converging at the limit (it can be linear at a flat minimum)
NEWTON_PATIENCE = 40
#: the largest number of solves of one search.
MAX_SOLVES = 300


@dataclass
class Sample:
    """One solve of the branch on its own mesh: the level and its contact measures."""

    level: Level
    measures: dict

    @property
    def approach(self):
        return self.level.approach

    @property
    def load(self):
        return self.level.load


class ComovingBranch:
    """The branch W(Delta) of one lam and V, each solve on the mesh of one family about its own edges.

    Parameters
    ----------
    owner : rollsweep.solvers.pulloff.Owner
        The solver whose systems and mesh features are used.
    tabor, speed : float
        lam and V of the branch.
    half, multiplier : float
        The domain's half-length and the resolution multiplier of every mesh.
    """

    def __init__(self, owner, tabor, speed, half, multiplier):
        self.owner = owner
        self.tabor, self.speed = tabor, speed
        self.half, self.multiplier = half, multiplier
        self.samples = []
        #: the peak widths every mesh is built for: those of the first sample (a measured width is quantised by
        #: the elements, and meshes built for widths that jump would make W(Delta) jump with them)
        self.widths = None

    @classmethod
    def like(cls, owner, system, multiplier=None):
        """The branch of ``system``'s lam and V on the members of its mesh's family (or of another
        ``multiplier``)."""
        return cls(owner, system.tabor, system.speed, 0.5 * system.mesh.length,
                   system.mesh.multiplier if multiplier is None else multiplier)

    def features(self, measures):
        """The mesh features of this branch about ``measures`` (:func:`core_features`)."""
        return core_features(self.owner, measures, self.speed)

    def mesh_for(self, measures, size=None):
        """The mesh of this branch's family resolving ``measures``."""
        return graded_mesh(self.features(measures), self.half, self.multiplier, size=size)

    def add(self, level, measures=None):
        """Record a solved level (and its measures, measured here unless given) as a sample of the branch."""
        sample = Sample(level, measure(level) if measures is None else measures)
        if self.widths is None:
            self.widths = {key: sample.measures[key] for key in ("width_left", "width_right")}
        self.samples.append(sample)
        return sample

    def expected(self, where, samples):
        """(measures expected at the parameter ``where``, the nearest sample) from ``samples``, a list of
        (parameter, sample): linear between (or beyond) the two nearest."""
        near = sorted(samples, key=lambda pair: abs(pair[0] - where))
        nearest = near[0][1]
        below = [pair for pair in near if pair[0] < where]
        above = [pair for pair in near if pair[0] > where]
        two = (below[0], above[0]) if below and above else tuple(near[:2])
        out = dict(nearest.measures)
        if len(two) == 2 and two[0][0] != two[1][0]:
            (a, ma), (b, mb) = ((pair[0], pair[1].measures) for pair in two)
            t = (where - a) / (b - a)
            for key in EDGE_KEYS:
                if ma.get(key) is not None and mb.get(key) is not None:
                    out[key] = ma[key] + t * (mb[key] - ma[key])
        out.update(self.widths)
        return out, nearest

    def solve(self, point, normal, centre, nearest, size=None, settle=None, branch=True):
        """The sample where the curve crosses the line through ``point`` = (Delta, W) normal to ``normal`` =
        (nDelta, nW), or None when Newton fails or leaves the branch.

        Newton starts from the ``nearest`` sample warped onto the edges expected there (``centre``), on the
        mesh about them; the mesh is then rebuilt about the edges each solve finds, until they lie within
        SETTLE_SLACK peak widths of those it was built about (each round moves them by about a fifth of the
        mesh's shift, measured at lam = 20), or ``settle``; None too when they do not settle (a march's
        coarse ``settle`` accepts the last).  ``size`` fixes the number of elements.  Without
        ``branch`` the edges are not held to BRANCH_SLACK of the expected ones (nothing to extrapolate from).
        """
        settle = SETTLE_SLACK if settle is None else settle
        if len(self.samples) >= MAX_SOLVES:
            raise SolveFailure(f"pull-off: no minimum of W within {MAX_SOLVES} solves")
        constraint = Constraint(normal[1], normal[0], load=point[1], approach=point[0])
        old = nearest.level
        guess = (warp_nodes(old.mesh.nodes, nearest.measures, centre), old.s, point[0])
        expected, first = centre, guess
        level, settled = None, False
        for _ in range(SETTLE_ROUNDS):
            mesh = self.mesh_for(centre, size)
            new = self.solve_on(mesh, guess, constraint)
            if new is None and guess is not first:
                new = self.solve_on(mesh, first, constraint)  # from the warped start instead
            if new is None:
                break
            measured = measure(new)
            found = {**measured, **self.widths}
            if branch and misplacement(expected, found) > BRANCH_SLACK:  # another solution than the branch's
                break
            level, level_measures = new, measured
            settled = misplacement(centre, found) <= settle
            if settled:
                break
            centre, guess = found, level.guess()
        if level is None or not (settled or settle >= MARCH_SETTLE_SLACK):
            return None  # an unsettled load would bias a bracket (it lay 2e-4 |W| low at lam = 30)
        return self.add(level, level_measures)

    def solve_on(self, mesh, guess, constraint):
        """The Level of ``constraint`` on ``mesh`` from ``guess`` = (X, s, Delta), or None when Newton fails."""
        system = self.owner.system(self.tabor, mesh, self.speed)
        s0 = interpolate_state(mesh, self.tabor, *guess)
        out = system.newton(s0, guess[2], constraint, patience=NEWTON_PATIENCE)
        self.owner.count(out.iterations)
        if not out.converged:
            return None
        return Level(system, out.s, out.approach, out.load, out.iterations, out.det_sign)

    def march(self, start, rtol=UNLOAD_RTOL):
        """The bracketing triple of samples about the lowest load of the branch from ``start`` (a Level).

        The load is lowered under load control (regular where the branch turns back in Delta, as it does
        before its lowest load at V0 ~ 1, lam = 20, k = 1e-3), each solve on the mesh about its own edges with
        the edges extrapolated in W; the step grows by 1.5 after a success and halves after a failure, down to
        ``rtol`` |W|.  The fold then lies just below the last load reached, and :meth:`march_near` brackets
        it in Delta.
        """
        path = [self.add(start)]
        step = UNLOAD_STEP * max(1.0, abs(start.load))
        while step > rtol * max(1.0, abs(path[-1].load)):
            last = path[-1]
            load = last.load - step
            known = [(smp.load, smp) for smp in path[-2:]]
            centre, _ = self.expected(load, known)
            approach = self._extrapolated_approach(load, path)
            new = self.solve((approach, load), (0.0, 1.0), centre, last, settle=MARCH_SETTLE_SLACK,
                             branch=len(path) > 1)
            if new is None or new.level.det_sign <= 0:
                if new is not None:
                    self.samples.remove(new)
                step *= 0.5
                continue
            path.append(new)
            step *= 1.5
        if len(path) < 2:
            raise SolveFailure(f"pull-off: no load below W = {path[-1].load:.6g} on the branch")
        return self.march_near(path[-1].level, path=path[-2:])

    @staticmethod
    def _extrapolated_approach(load, path):
        """Delta expected at ``load``: linear in W through the last two samples of ``path``."""
        if len(path) < 2 or path[-1].load == path[-2].load:
            return path[-1].approach
        a, b = path[-2], path[-1]
        return b.approach + (load - b.load) * (b.approach - a.approach) / (b.load - a.load)

    def march_near(self, start, step=GUESS_STEP, tries=4, path=None):
        """The bracketing triple about the minimum of W next to ``start`` (a pull-off guess solved on this
        family's mesh, or the last of ``path``, samples towards decreasing W).

        From a lone start, a step in Delta either way finds the lower side.  Then pseudo-arclength steps along
        the chord of the last two samples (regular at the fold of W, and where the branch turns back in Delta
        close to it, at V0 ~ 1), growing by 1.5, until W rises; a failed step is halved, ``tries`` times at
        most.
        """
        h = step * (1.0 + abs(start.approach))
        if path is not None:  # steps of the size of the last one
            h = math.hypot(path[-1].approach - path[-2].approach, path[-1].load - path[-2].load)
        if path is None:
            path = self._lower_side(self.add(start), h, tries)
            if len(path) == 3:
                return tuple(path)
        failures = 0
        while failures < tries:
            new = self._chord_step(path, h)
            if new is None:
                failures += 1
                h *= 0.5
                continue
            if new.load > path[-1].load:
                return path[-2], path[-1], new
            path.append(new)
            h *= 1.5
        raise SolveFailure(f"pull-off: the branch could not be followed at Delta = {path[-1].approach:.6g}, "
                           f"W = {path[-1].load:.6g} near its lowest load")

    def _lower_side(self, first, h, tries):
        """[first, a sample below it] a step ``h`` in Delta either way (halved up to ``tries`` times), or the
        triple when both sides are higher."""
        for _ in range(tries):
            new = self._step_in_delta(first, h)
            if new is not None and new.load <= first.load:
                return [first, new]
            other = self._step_in_delta(first, -h)
            if other is not None and other.load <= first.load:
                return [first, other]
            if new is not None and other is not None:
                return sorted([new, first, other], key=lambda smp: smp.approach)
            h *= 0.5
        raise SolveFailure(f"pull-off: the branch could not be followed either side of Delta = "
                           f"{first.approach:.6g}")

    def _step_in_delta(self, last, step):
        """The sample at the approach of ``last`` plus ``step`` (displacement control)."""
        approach = last.approach + step
        return self.solve((approach, 0.0), (1.0, 0.0), dict(last.measures), last)

    def _chord_step(self, path, h):
        """The sample a pseudo-arclength step ``h`` beyond the last of ``path``, predicted by the tangent there
        (oriented along the chord of the last two samples); None when it fails or does not go forwards."""
        a, b = path[-2], path[-1]
        level = b.level
        ds, tD, tW = level.system.tangent(level.s, level.approach, (b.approach - a.approach, b.load - a.load))
        point = (b.approach + h * tD, b.load + h * tW)
        s_pred = level.s + h * ds
        centre = {**measure_state(level.system, s_pred), **self.widths}
        predicted = Sample(Level(level.system, s_pred, point[0], point[1], 0), centre)
        new = self.solve(point, (tD, tW), centre, predicted)
        if new is not None and (new.approach - b.approach) * tD + (new.load - b.load) * tW <= 0:
            self.samples.remove(new)
            return None
        return new

    def minimum(self, triple):
        """The Level at the minimum of W within a bracketing ``triple`` of samples.

        W alone is minimised (:func:`scipy.optimize.minimize_scalar`, bounded Brent): the slope on one mesh
        would carry the lattice wiggles.  The curve is parametrised by the distance along the chord of the
        triple's ends (it is a graph over it for a bracket as short as the march's last steps, whichever way it
        runs in Delta); each value is solved on the mesh about its own edges (:meth:`solve`) with as many
        elements as the middle's.  The tolerance keeps W within MINIMUM_RTOL of its minimum by the curvature
        of the triple's parabola.
        """
        a, b, c = triple
        chord = _unit(c.approach - a.approach, c.load - a.load)
        length = (c.approach - a.approach) * chord[0] + (c.load - a.load) * chord[1]

        def along(smp):
            return (smp.approach - a.approach) * chord[0] + (smp.load - a.load) * chord[1]

        solved = {}

        def load(where):
            point = (a.approach + where * chord[0], a.load + where * chord[1])
            known = [(along(smp), smp) for smp in (a, b, c, *solved.values())]
            centre, nearest = self.expected(where, known)
            sample = self.solve(point, chord, centre, nearest, size=b.level.mesh.size)
            if sample is None:
                raise SolveFailure(f"pull-off: the branch could not be followed at Delta = {point[0]:.6g} "
                                   "inside the bracket of its lowest load")
            solved[where] = sample
            return sample.load

        tol = minimum_tolerance([(along(smp), smp.load) for smp in triple], MINIMUM_RTOL)
        out = optimize.minimize_scalar(load, bounds=(0.0, length), method="bounded", options={"xatol": tol})
        best = solved[out.x] if out.x in solved else min(solved.items(), key=lambda kv: abs(kv[0] - out.x))[1]
        return best.level


def _unit(x, y):
    norm = math.hypot(x, y)
    return x / norm, y / norm


def core_features(owner, measures, speed):
    """The mesh features of ``owner`` (the solver) about ``measures`` at V = ``speed``, with the finest elements
    at each peak spread uniformly over CORE_WIDTHS peak widths either side of it, so that where the edge lies in
    that core matters only through the lattice of its elements (a single fine point at the peak made W change by
    4e-4 |W| per peak width the edge lay away from it, lam = 20, k = 1, multiplier 1)."""
    out = []
    for feat in owner.features(measures, speed):
        if feat.name.startswith("peak_"):
            reach = CORE_WIDTHS * measures[f"width_{feat.name[5:]}"]
            feat = replace(feat, left=feat.left - reach, right=feat.right + reach)
        out.append(feat)
    return out


def minimum_tolerance(points, rtol):
    """The tolerance on the abscissa that keeps W within ``rtol`` |W| of its minimum, by the curvature of the
    parabola through three (x, W) ``points`` (1e-6 of their span when it has none)."""
    _, curvature = parabola_vertex(points)
    span = abs(points[2][0] - points[0][0])
    if not curvature > 0:
        return 1e-6 * span
    return min(math.sqrt(2.0 * rtol * abs(points[1][1]) / curvature), 1e-2 * span)


def parabola_vertex(points):
    """(abscissa of the vertex, second derivative) of the parabola through three (x, W) ``points``."""
    (x0, y0), (x1, y1), (x2, y2) = points
    d01, d12 = (y1 - y0) / (x1 - x0), (y2 - y1) / (x2 - x1)
    curvature = 2.0 * (d12 - d01) / (x2 - x0)
    if curvature == 0.0:
        return math.nan, curvature
    # the slope at the midpoint of [x0, x1] is d01; the vertex is where it has fallen to zero
    return 0.5 * (x0 + x1) - d01 / curvature, curvature
