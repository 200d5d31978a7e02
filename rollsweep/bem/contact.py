"""Contact edges of a pressure distribution: gap crossings, tensile peaks and their widths.

The cylinder moves towards +X, so the trailing edge is at X < 0 and the
leading edge at X > 0 (docs/model.md §3).  Two definitions are reported:
the tensile-pressure peaks (the crack tips, where the gap opens) and the
outermost zero crossings of the gap H (the compressive contact, absent when
the pressure is tensile everywhere, as at pull-off).
"""
from __future__ import annotations

import numpy as np


def contact_measures(X, P, H):
    """Edge positions and widths of a pressure distribution.

    Returns a dict with the outermost zero crossings of H (``gap_left``,
    ``gap_right``; None without contact), the tensile-peak positions behind
    (``peak_left``) and ahead (``peak_right``) of the contact centre, refined by a
    parabola through the three nodes around the discrete minimum, and the
    widths of the regions where P is below half of each peak.
    """
    out = {"gap_left": None, "gap_right": None}
    neg = H < 0
    if neg.any():
        i0, i1 = np.flatnonzero(neg)[[0, -1]]
        if i0 > 0:
            out["gap_left"] = float(X[i0 - 1] + (X[i0] - X[i0 - 1]) * H[i0 - 1] / (H[i0 - 1] - H[i0]))
        if i1 < X.size - 1:
            out["gap_right"] = float(X[i1] + (X[i1 + 1] - X[i1]) * H[i1] / (H[i1] - H[i1 + 1]))
    if out["gap_left"] is not None and out["gap_right"] is not None:
        centre = 0.5 * (out["gap_left"] + out["gap_right"])
    else:
        centre = _tension_centre(X, P)
    for side, mask in (("left", X <= centre), ("right", X >= centre)):
        idx = np.flatnonzero(mask)
        i = idx[np.argmin(P[idx])]
        out[f"peak_{side}"] = _parabolic_minimum(X, P, i)
        out[f"pmin_{side}"] = float(P[i])
        half = P < 0.5 * P[i]
        lo = hi = i
        while lo > 0 and half[lo - 1]:
            lo -= 1
        while hi < X.size - 1 and half[hi + 1]:
            hi += 1
        out[f"width_{side}"] = float(X[hi] - X[lo] + 0.5 * (X[min(hi + 1, X.size - 1)] - X[max(lo - 1, 0)]) * 0.5)
    out["centre"] = centre
    return out


def _tension_centre(X, P):
    """Centre of a contact without compression: between the outermost strong tensile minima.

    Without compressive contact the pressure may still have two tensile peaks
    (at pull-off) with a weaker tension between them, or a single well (out of
    contact); the centre is the midpoint of the outermost local minima deeper
    than half the deepest one.
    """
    deep = P < 0.5 * P.min()
    interior = np.r_[False, (P[1:-1] <= P[:-2]) & (P[1:-1] <= P[2:]), False]
    minima = np.flatnonzero(deep & interior)
    if minima.size == 0:
        return float(X[np.argmin(P)])
    return float(0.5 * (X[minima[0]] + X[minima[-1]]))


def _parabolic_minimum(X, P, i):
    if i == 0 or i == X.size - 1:
        return float(X[i])
    x0, x1, x2 = X[i - 1:i + 2]
    p0, p1, p2 = P[i - 1:i + 2]
    denom = (x0 - x1) * (x0 - x2) * (x1 - x2)
    a = (x2 * (p1 - p0) + x1 * (p0 - p2) + x0 * (p2 - p1)) / denom
    b = (x2 ** 2 * (p0 - p1) + x1 ** 2 * (p2 - p0) + x0 ** 2 * (p1 - p2)) / denom
    if a <= 0:
        return float(x1)
    return float(np.clip(-b / (2 * a), x0, x2))
