"""Element meshes: uniform (the paper's) and graded by equidistribution.

A mesh is a set of contiguous elements [e_j, e_(j+1)] (``boundaries`` e) carrying uniform
pressure, collocated at their midpoints.  Graded meshes equidistribute a
density rho(X) = m * sum_f 1/(h_f + g_f d_f(X)) (each feature f asks for
elements of size h_f at distance d_f = 0, growing linearly away from it), so
that one density and a resolution multiplier m define a family of meshes
whose element sizes all scale as 1/m: the discretisation error then behaves
as C m^-p and Richardson extrapolation in m is meaningful.
"""
from __future__ import annotations

import functools
from dataclasses import dataclass, field

import numpy as np
from scipy import interpolate


@dataclass(frozen=True)
class Mesh:
    """Contiguous pressure elements.

    Attributes
    ----------
    boundaries : (N+1,) array
        Element boundaries, increasing.
    uniform : bool
        True for equal elements (Toeplitz influence matrices).
    multiplier : float
        The resolution multiplier of a graded mesh (:func:`graded_mesh`): the
        member of its family that a mesh built about other features should be.
    """

    boundaries: np.ndarray
    uniform: bool = False
    multiplier: float = 1.0
    nodes: np.ndarray = field(init=False, repr=False)
    widths: np.ndarray = field(init=False, repr=False)

    def __post_init__(self):
        e = np.asarray(self.boundaries, dtype=float)
        object.__setattr__(self, "boundaries", e)
        object.__setattr__(self, "nodes", 0.5 * (e[1:] + e[:-1]))
        object.__setattr__(self, "widths", np.diff(e))

    @property
    def size(self) -> int:
        """Number of elements N."""
        return self.boundaries.size - 1

    @property
    def length(self) -> float:
        """Domain length L."""
        return float(self.boundaries[-1] - self.boundaries[0])


def uniform_mesh(n, length, centre=0.0):
    """n equal elements of width 2B = L/n on [centre - L/2, centre + L/2] (paper, section 2)."""
    return Mesh(centre + np.linspace(-0.5 * length, 0.5 * length, n + 1), uniform=True)


@dataclass(frozen=True)
class Feature:
    """A region asking for fine elements: size `size` on [left, right], growing at rate `growth`."""

    left: float
    right: float
    size: float
    growth: float = 0.25
    #: what the feature resolves ("contact", "zone_left", ...), for whoever re-meshes
    name: str = ""

    def density(self, x):
        d = np.maximum(0.0, np.maximum(self.left - x, x - self.right))
        return 1.0 / (self.size + self.growth * d)

    def cumulative(self, x):
        """int_{-inf..x} relative: antiderivative of :meth:`density` (continuous, exact)."""
        g, h = self.growth, self.size
        inside = np.clip(x, self.left, self.right) - self.left
        left = -np.log1p(g * np.maximum(self.left - x, 0.0) / h) / g
        right = np.log1p(g * np.maximum(x - self.right, 0.0) / h) / g
        return left + inside / h + right


def graded_mesh(features, half_length, multiplier, centre=0.0, size=None):
    """Mesh of [centre - half_length, centre + half_length] equidistributing sum of feature densities.

    Parameters
    ----------
    features : sequence of Feature
    half_length : float
    multiplier : float
        Resolution m: the number of elements is about m * int rho dX.
    size : int, optional
        The number of elements instead (meshes of one family whose features move, kept from jumping by one
        element as int rho dX crosses an integer).
    """
    total, inverse = _equidistribution(tuple(features), float(half_length), float(centre))
    n = max(8, int(np.ceil(multiplier * total))) if size is None else int(size)
    boundaries = inverse(np.linspace(0.0, 1.0, n + 1))
    boundaries[0], boundaries[-1] = centre - half_length, centre + half_length
    return Mesh(boundaries, multiplier=float(multiplier))


def summed_cumulative(features, x):
    """sum_f of :meth:`Feature.cumulative` at the increasing ``x``, the same values to the last bit.

    For a feature with l <= r,

        C_f(x) = -ln(1 + g (l - x)/h)/g            for x < l,
                 (x - l)/h                         for l <= x <= r,
                 (r - l)/h + ln(1 + g (x - r)/h)/g  for x > r,

    each piece on its own slice of ``x`` (the whole formula's other terms are zeros there): a pinned pull-off
    builds a mesh for every solve, about 55 at lam = 5, and the logarithms of all three pieces at every point
    had taken a third of each build.  A feature with l > r (a contact whose measured ends cross) keeps the
    whole formula."""
    total = np.zeros_like(x)
    for f in features:
        if f.left > f.right:
            total += f.cumulative(x)
            continue
        g, h = f.growth, f.size
        i, j = np.searchsorted(x, f.left), np.searchsorted(x, f.right, side="right")
        total[:i] += -np.log1p(g * (f.left - x[:i]) / h) / g
        total[i:j] += (x[i:j] - f.left) / h
        total[j:] += (f.right - f.left) / h + np.log1p(g * (x[j:] - f.right) / h) / g
    return total


@functools.lru_cache(maxsize=16)
def _equidistribution(features, half_length, centre):
    """(int rho dX, the inverse of its normalised cumulative) on the domain.

    Shared by every multiplier of one family (the Richardson levels), hence cached.
    """
    a, b = centre - half_length, centre + half_length
    # invert the monotone cumulative on a grid fine near every feature (its ends are a and b); the geometric
    # offsets of all features come from one call (the same values as one call each, in a third of the time)
    offsets = np.geomspace(np.array([f.size for f in features]) * 1e-2, 2 * half_length, 400, axis=1)
    pts = [np.linspace(a, b, 2001)]
    for f, off in zip(features, offsets):
        pts += [f.left - off, f.right + off, np.linspace(f.left, f.right, 50)]
    x = np.unique(np.clip(np.concatenate(pts), a, b))
    S = summed_cumulative(features, x)
    total = S[-1] - S[0]
    S = (S - S[0]) / total
    keep = np.r_[True, np.diff(S) > 0]  # rounding can flatten S where rho is tiny
    return total, interpolate.PchipInterpolator(S[keep], x[keep])
