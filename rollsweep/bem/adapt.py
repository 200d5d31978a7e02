"""Mesh adaptation: which graded mesh resolves a solution, and when to rebuild it.

The features (:class:`rollsweep.bem.mesh.Feature`) are read off a solution's
contact measures (:mod:`rollsweep.bem.contact`); the domain is sized from the
Lennard-Jones tail.  Solutions move between meshes by interpolating
s = ln(h/eps).
"""
from __future__ import annotations

import math

import numpy as np

from ..model import ZETA, gap_from_logy, hertz_half_width, logy_from_gap
from .mesh import Feature

#: growth rate of element size away from a feature (size grows by g per unit distance).
GROWTH = 0.25


def domain_half_length(tabor, load, tol):
    """Half-length X_L of the domain so the LJ tail beyond it is negligible.

    For a rigid gap H ~ X^2/2 the attraction beyond X_L carries
    lam 3 sqrt(3) (2/(zeta lam))^3 / (5 X_L^5) of load (both sides); keep it
    below 1e-2 tol max(|W|, 0.1), and hold at least four contact half-widths.
    """
    scale = 1e-2 * tol * max(abs(load), 0.1)
    tail = tabor * 3.0 * math.sqrt(3.0) * (2.0 / (ZETA * tabor)) ** 3 / 5.0
    x_tail = (tail / scale) ** 0.2
    return max(x_tail, 4.0 * max(hertz_half_width(abs(load)), 1.0), 6.0)


def initial_features(load=None):
    """Features before anything is known: a contact of about the Hertz or JKR size (``load`` None: unknown)."""
    a = max(hertz_half_width(abs(load)) if load is not None else 0.0, 1.0)
    return [Feature(-a, a, a / 8.0, GROWTH), Feature(-a, -a, a / 30.0, GROWTH), Feature(a, a, a / 30.0, GROWTH)]


def features_from_solution(measures, speed, symmetric=False):
    """Mesh features that resolve a measured solution.

    - the compressive contact [gap_left, gap_right]: elements of 1/12 of its width;
    - each tensile zone, from the gap crossing out to the tensile peak (the
      crack tip, where the gap opens): elements of 1/12 of its length;
    - each tensile peak: elements of 1/20 of its half-minimum width, and of
      V/2 when the retardation length V is smaller than the contact.  A
      coarser peak lets the contact edge advance element by element
      ("lattice trapping"), which puts spurious folds on the load curve and
      leaves Newton without a solution near its guess.

    ``symmetric`` (an elastic solid, speed-independent) mirrors the features
    about X = 0 so the discrete problem keeps the mirror symmetry of the
    continuous one.
    """
    peaks = [measures["peak_left"], measures["peak_right"]]
    gaps = [measures["gap_left"], measures["gap_right"]]
    gaps = [p if g is None else g for g, p in zip(gaps, peaks)]
    widths = [measures["width_left"], measures["width_right"]]
    if symmetric:
        peaks = [-0.5 * (peaks[1] - peaks[0]), 0.5 * (peaks[1] - peaks[0])]
        gaps = [-0.5 * (gaps[1] - gaps[0]), 0.5 * (gaps[1] - gaps[0])]
        widths = [min(widths)] * 2
    contact = max(gaps[1] - gaps[0], 1e-3)
    feats = [Feature(gaps[0], gaps[1], contact / 12.0, GROWTH, "contact")]
    for side, peak, gap, width in zip(("left", "right"), peaks, gaps, widths):
        size = width / 20.0
        if not symmetric and speed < contact:
            size = min(size, 0.5 * speed)
        zone = abs(peak - gap)
        feats.append(Feature(min(peak, gap), max(peak, gap), max(zone / 12.0, size), GROWTH, f"zone_{side}"))
        feats.append(Feature(peak, peak, max(size, 1e-7), GROWTH, f"peak_{side}"))
    return feats


def interpolate_state(mesh, tabor, X_old, s_old, approach):
    """s on a new mesh from a solution on another one.

    Between the old nodes s is interpolated linearly.  Beyond the outermost
    old node the gap is continued from that node's gap by the rise of the
    rigid profile X^2/2 (the deflection held at its value there): the rigid
    gap X^2/2 - Delta itself, used before, ignores the deflection, which the
    viscoelastic kernel's datum makes as large as Delta (lam = 20, k = 1e-3,
    V0 = 10 pull-off: Delta = 20.2 on a domain of half-length 6, so the rigid
    gap put the outermost node of a finer mesh in contact, and Newton diverged
    from there).  ``approach`` is no longer needed, and kept for the callers.
    """
    X = mesh.nodes
    s = np.interp(X, X_old, s_old)
    for outside, end in ((X < X_old[0], 0), (X > X_old[-1], -1)):
        if outside.any():
            end_gap = gap_from_logy(s_old[end], tabor)[0]
            s[outside] = logy_from_gap(end_gap + 0.5 * (X[outside] ** 2 - X_old[end] ** 2), tabor)
    return s


def peaks_moved(feats, measures):
    """True when a tensile peak moved so far that the elements there have doubled in size.

    Elements grow as size + GROWTH d at distance d from the feature, so a
    peak that moved by more than size/GROWTH is resolved half as finely.
    """
    named = {f.name: f for f in feats}
    for side in ("left", "right"):
        peak = named[f"peak_{side}"]
        if abs(measures[f"peak_{side}"] - peak.left) > peak.size / GROWTH:
            return True
    return False


def features_settled(old, new, rtol=0.2):
    """True when two feature lists differ by less than rtol in size and two sizes in position."""
    if len(old) != len(new):
        return False
    for a, b in zip(old, new):
        scale = max(b.size, 1e-12)
        if abs(a.size - b.size) > rtol * scale:
            return False
        if abs(a.left - b.left) > 2 * scale or abs(a.right - b.right) > 2 * scale:
            return False
    return True
