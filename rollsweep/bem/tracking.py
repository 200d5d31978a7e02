"""Following the contact edges along a continuation in lam (docs/model.md §4).

At large lam the tensile peaks at the contact edges are narrow, and a mesh
that is fine only where an edge *was* traps it where it lands (the edge
advances element by element, "lattice trapping"); the continuation then
drifts onto a wrong discrete state.  At V0 ~ 1 on a soft solid the trailing
edge travels a long way as lam grows (X = -2.7 at lam = 3, -5.8 at lam = 30,
-8.6 at lam = 100 for k = 1e-3, W = 0.1), hundreds of peak widths per step.

The remedy here is to know where the edges are going.  :class:`EdgePath`
extrapolates the edge positions, and the logarithms of the peak widths, from
the last two solutions (a secant in ln lam); the previous state is *warped*
onto the predicted edges (a piecewise-linear map of X that moves each edge
to its prediction, :func:`warp_nodes`) so that Newton starts with the crack
tips in place; and the mesh is fine over the predicted edge and the distance
it is predicted to travel (:func:`tracking_features`).
"""
from __future__ import annotations

import math

import numpy as np

from .adapt import GROWTH
from .mesh import Feature

#: the edge positions a path extrapolates, left to right.
EDGE_KEYS = ("peak_left", "gap_left", "gap_right", "peak_right")
#: the tracking zone extends this many peak widths on either side of the predicted peak ...
TRACK_WIDTHS = 10.0
#: ... with elements of this fraction of the peak width (the peak itself keeps its finer feature).
TRACK_ELEMENT = 1.0 / 8.0
#: the domain's half-length is at least this multiple of the farthest tensile peak.
DOMAIN_REACH = 1.6


class EdgePath:
    """The solutions of a continuation, as (parameter, measures, approach), and what they predict.

    The parameter is lam for the solver's continuation (any positive
    parameter whose logarithm the edges follow smoothly will do, e.g. V0).

    Parameters
    ----------
    parameter : float
        The parameter of the first solution.
    measures : dict
        Its :func:`rollsweep.bem.contact.contact_measures`.
    approach : float
        Its approach Delta.
    width_power : float
        From a single solution the peak widths are predicted to scale as
        parameter**width_power: -2 for lam (the narrowing of the cohesive
        zones at a fixed crack, docs/model.md §4), 0 for a parameter they do
        not follow.
    linear : bool
        Extrapolate in the parameter itself rather than in its logarithm (a
        load that goes through zero; the widths are then held).
    """

    def __init__(self, parameter, measures, approach, width_power=-2.0, linear=False):
        self.points = [(float(parameter), measures, float(approach))]
        self.width_power = width_power
        self.linear = linear

    def add(self, parameter, measures, approach):
        self.points.append((float(parameter), measures, float(approach)))

    @property
    def last(self):
        """The measures of the latest solution."""
        return self.points[-1][1]

    def step_ratio(self, parameter):
        """The step from the last solution to ``parameter`` as a multiple of the one before it (in ln parameter,
        or in the parameter when ``linear``)."""
        p1, p2 = self.points[-2][0], self.points[-1][0]
        if self.linear:
            return (parameter - p2) / (p2 - p1)
        return math.log(parameter / p2) / math.log(p2 / p1)

    def predict(self, parameter):
        """(measures, approach) expected at ``parameter``.

        A secant in ln(parameter) through the last two solutions for the edge
        positions and Delta; the peak widths follow the power law of the last
        two, its exponent held in [min(width_power, 0), 0] (a measured width is
        only as exact as the elements there).  From a single solution the
        edges stay and the widths scale as parameter**width_power.
        """
        p2, m2, d2 = self.points[-1]
        out = dict(m2)
        if len(self.points) < 2:
            if not self.linear:
                for side in ("left", "right"):
                    out[f"width_{side}"] = m2[f"width_{side}"] * (parameter / p2) ** self.width_power
            return out, d2
        p1, m1, d1 = self.points[-2]
        t = self.step_ratio(parameter)
        for key in EDGE_KEYS:
            if m1.get(key) is not None and m2.get(key) is not None:
                out[key] = m2[key] + t * (m2[key] - m1[key])
        if not self.linear:
            for side in ("left", "right"):
                # the measured widths are quantised by the elements: a secant through them is noisy, so its
                # power is held between the fixed-crack narrowing and none
                w1, w2 = m1[f"width_{side}"], m2[f"width_{side}"]
                power = float(np.clip(math.log(w2 / w1) / math.log(p2 / p1), min(self.width_power, 0.0), 0.0))
                out[f"width_{side}"] = w2 * (parameter / p2) ** power
        return out, d2 + t * (d2 - d1)


def travel(old, new):
    """How far each tensile peak moves from ``old`` to ``new`` measures: {"left": ..., "right": ...}."""
    return {side: abs(new[f"peak_{side}"] - old[f"peak_{side}"]) for side in ("left", "right")}


def misplacement(predicted, measures):
    """The largest distance between a predicted and a found tensile peak, in peak widths."""
    return max(abs(measures[f"peak_{side}"] - predicted[f"peak_{side}"]) / measures[f"width_{side}"]
               for side in ("left", "right"))


def tracking_features(features, measures, margins=None, widths=TRACK_WIDTHS, element=TRACK_ELEMENT):
    """``features`` plus a fine zone about each tensile peak of ``measures``.

    Each zone reaches ``widths`` peak widths beyond the peak, plus the
    peak's ``margins[side]`` (the distance it is predicted to travel), with
    elements of ``element`` peak widths: wherever the edge lands inside it,
    it is resolved finely enough not to be trapped.
    """
    margins = margins or {"left": 0.0, "right": 0.0}
    out = list(features)
    for side in ("left", "right"):
        width, peak = measures[f"width_{side}"], measures[f"peak_{side}"]
        reach = margins[side] + widths * width
        out.append(Feature(peak - reach, peak + reach, element * width, GROWTH, f"track_{side}"))
    return out


def warp_nodes(X, old, new):
    """Positions of the nodes ``X`` after moving the edges of ``old`` measures to those of ``new``.

    The map is piecewise linear with knots at the edges (those present in
    both) and fixed beyond the ends of X; interpolating a state from the
    warped nodes puts its crack tips where ``new`` expects them.  Edges out of
    order in either set leave X as it is.
    """
    keys = [key for key in EDGE_KEYS if old.get(key) is not None and new.get(key) is not None]
    knots_old = np.array([X[0] - 1.0] + [old[key] for key in keys] + [X[-1] + 1.0])
    knots_new = np.array([X[0] - 1.0] + [new[key] for key in keys] + [X[-1] + 1.0])
    if np.any(np.diff(knots_old) <= 0) or np.any(np.diff(knots_new) <= 0):
        return np.asarray(X, dtype=float)
    return np.interp(X, knots_old, knots_new)


def secant_state(last, before, predicted, t):
    """A state extrapolated along a continuation: s of ``last`` plus ``t`` times its change since ``before``,
    both warped onto the ``predicted`` edges (:func:`warp_nodes`), at the nodes of ``last`` so warped.

    ``last`` and ``before`` are (X, s, measures) of the last two solutions and ``t`` the step as a multiple of
    the one between them (:meth:`EdgePath.predict`).  Beyond the nodes of ``before`` (a domain that grew)
    the change is taken as zero.  Returns (X, s), the nodes and the state to interpolate from.
    """
    X2, s2, m2 = last
    X1, s1, m1 = before
    X2w, X1w = warp_nodes(X2, m2, predicted), warp_nodes(X1, m1, predicted)
    inside = (X2w >= X1w[0]) & (X2w <= X1w[-1])
    change = np.where(inside, s2 - np.interp(X2w, X1w, s1), 0.0)
    return X2w, s2 + t * change


def half_length_for(half, measures):
    """The domain half-length, grown to DOMAIN_REACH times the farthest tensile peak if that is larger."""
    reach = max(abs(measures["peak_left"]), abs(measures["peak_right"]))
    return max(half, DOMAIN_REACH * reach)
