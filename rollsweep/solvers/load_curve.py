"""The load-approach curve W(Delta) at fixed speed, through its folds, with friction and edges along it.

``load_curve`` follows the curve by pseudo-arclength (:func:`rollsweep.bem.continuation.follow_curve`)
from a separated state towards compression, through the jump-in and the
pull-off folds, and records at every point the load, the central gap, the
friction and the contact edges.  Along a curve the speed is the fixed
V = v tau/beta (V0 = V beta/a0 changes with |W|, and F_T* is undefined at
W = 0), so the friction is also given unscaled as F = -lam int P dU/dX dX
(F_T* = F sqrt(pi)/(2 sqrt|W|)).  Points after the minimum of W (the pull-off)
are marked as the physical branch, stable under load control.

The mesh is fixed for the whole curve: graded, with elements of the
cohesive-zone size over the whole region the contact edges travel (up to
the JKR half-width at the largest load), capped at MAX_CURVE_ELEMENTS.  At
large lam (above about 5) that cap leaves the edges under-resolved and the
curve carries small spurious folds as the edges advance element by element
("lattice trapping"); pass a finer uniform mesh (N, L) there.  Smaller
wiggles of that kind (below 1% of the load at lam = 3) remain on the default
mesh; ``solve`` resolves each point far better.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import ClassVar, Optional

import numpy as np

from ..bem.adapt import GROWTH, domain_half_length
from ..bem.contact import contact_measures
from ..bem.continuation import Trace, follow_curve, separated_state
from ..bem.equations import BemSystem
from ..bem.materials import Material
from ..bem.mesh import Feature, graded_mesh, uniform_mesh
from ..model import check_k, check_speed, check_tabor, gap_from_logy, hertz_half_width, jkr_half_width
from .base import CASE_FAILURES, SolverResult, settings_from

#: element size over the travel of the edges: this fraction of the tensile-peak
#: width, estimated as 1.1/lam^2 (measured: 0.12 at lam = 3, 0.016 at lam = 10).
PEAK_RESOLUTION = 0.25
#: largest number of elements of the curve's mesh.
MAX_CURVE_ELEMENTS = 800
#: the arrays along a traced curve, one entry per point.
CURVE_ARRAYS = ("Delta", "W", "H0", "friction", "friction_moment", "FT_star", "x_trailing", "x_leading",
                "stable")


@dataclass(kw_only=True)
class LoadCurve(SolverResult):
    """A traced load-approach curve; one entry per point along the arclength.

    ``accuracy_met`` is None: a traced curve has no error estimate (its
    points are as accurate as the mesh, which the caller chooses).
    """

    #: the scalars of a traced curve (as stored by a path sweep), in order.
    JSON_KEYS: ClassVar[tuple] = ("lam", "k", "V", "converged", "reason", "points", "W_pulloff", "N", "L",
                                  "iterations", "seconds")

    lam: float
    k: float
    V: float
    Delta: np.ndarray
    W: np.ndarray
    H0: np.ndarray
    friction: np.ndarray
    friction_moment: np.ndarray
    x_trailing: np.ndarray
    x_leading: np.ndarray
    stable: np.ndarray
    N: int = 0
    L: float = 0.0
    accuracy_met: Optional[bool] = None

    @property
    def FT_star(self):
        """F_T* = F sqrt(pi)/(2 sqrt|W|) (NaN where W = 0)."""
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(self.W != 0, 0.5 * math.sqrt(math.pi) * self.friction / np.sqrt(np.abs(self.W)), np.nan)

    @property
    def pulloff_load(self):
        """The smallest load on the traced curve (the pull-off, to the spacing of the points)."""
        return float(self.W.min()) if self.W.size else math.nan

    @property
    def W_pulloff(self):
        """:attr:`pulloff_load` under its JSON name."""
        return self.pulloff_load

    @property
    def points(self):
        """Number of traced points."""
        return int(self.W.size)

    def arrays(self):
        """The per-point arrays (:data:`CURVE_ARRAYS`)."""
        return {name: np.asarray(getattr(self, name)) for name in CURVE_ARRAYS}


def curve_mesh(tabor, load_max, half_length):
    """Graded mesh fine over the whole travel of the contact edges, [-A_max, A_max]."""
    a_max = 1.1 * max(jkr_half_width(max(load_max, 0.0)), hertz_half_width(max(load_max, 1e-3)))
    size = max(PEAK_RESOLUTION * 1.1 / tabor ** 2, a_max / 400.0)
    size = min(size, a_max / 40.0)
    mesh = graded_mesh([Feature(-a_max, a_max, size, GROWTH, "travel")], half_length, 1.0)
    if mesh.size > MAX_CURVE_ELEMENTS:
        mesh = graded_mesh([Feature(-a_max, a_max, size, GROWTH, "travel")], half_length,
                           MAX_CURVE_ELEMENTS / mesh.size)
    return mesh


def load_curve(tabor, k, speed, load_max=1.0, N=None, L=None, material=None, max_points=1000, settings=None):
    """Trace W(Delta) at fixed V from separation to W = load_max (docs/model.md §4).

    Parameters
    ----------
    tabor, k : float
        lam and E0/E_inf.
    speed : float
        V = v tau/beta >= 0, fixed along the curve.
    load_max : float
        The trace stops once W exceeds it on the physical branch.
    N, L : int, float, optional
        A uniform mesh instead of the default graded one.
    material : Material, optional
        A Prony material instead of the standard linear solid of k.
    max_points : int
        Largest number of points traced.
    settings : SolverSettings, optional
        N and L as one value (its tol and atol are not used: a curve has no
        error estimate).

    Returns
    -------
    LoadCurve
        ``converged`` is False (with ``reason``) when the trace could not reach
        ``load_max``; the points traced so far are kept.
    """
    t0 = time.perf_counter()
    tabor, k, speed = check_tabor(tabor), check_k(k), check_speed(speed)
    settings = settings_from(settings, N=N, L=L)
    half = 0.5 * settings.L if settings.L is not None else domain_half_length(tabor, max(abs(load_max), 1.0), 1e-3)
    mesh = uniform_mesh(settings.N, 2 * half) if settings.uniform else curve_mesh(tabor, load_max, half)
    system = BemSystem(mesh, tabor, material or Material(k), speed)
    rows, trace, reason = [], Trace(), ""
    try:
        start = separated_state(system)
        minimum = math.inf
        for point in follow_curve(system, start, trace, max_steps=max_points):
            minimum = min(minimum, point.load)
            rows.append(_observe(system, point))
            if point.t_load > 0 and point.load > minimum and point.load >= load_max:
                break
    except CASE_FAILURES as exc:
        reason = str(exc)
    arrays = [np.array(c, dtype=float) for c in (zip(*rows) if rows else [()] * len(_OBSERVED))]
    # the physical branch: everything after the curve's minimum of W (the pull-off); small
    # wiggles of W there are lattice trapping of an under-resolved edge, not a physical branch
    stable = np.arange(len(rows)) > (int(np.argmin(arrays[1])) if rows else 0)
    return LoadCurve(lam=tabor, k=k, V=speed, **dict(zip(_OBSERVED, arrays)),
                     stable=stable, converged=not reason, reason=reason, N=mesh.size, L=mesh.length,
                     iterations=trace.newton_iterations, seconds=time.perf_counter() - t0)


#: what :func:`_observe` measures at each point, in order.
_OBSERVED = ("Delta", "W", "H0", "friction", "friction_moment", "x_trailing", "x_leading")


def _observe(system, point):
    X, widths = system.mesh.nodes, system.mesh.widths
    P = system.pressure(point.s)
    H, _ = gap_from_logy(point.s, system.tabor)
    slope = system.coupling * (system.D @ P)
    m = contact_measures(X, P, H)
    return (point.approach, point.load, float(np.interp(0.0, X, H)),
            -system.tabor * float(widths @ (P * slope)), system.tabor * float(widths @ (P * X)),
            m["peak_left"], m["peak_right"])
