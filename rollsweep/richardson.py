"""Richardson extrapolation with a measured order, and error estimates from it."""
from __future__ import annotations

import math


def richardson(values, ratio):
    """Extrapolate three values on meshes refined by ``ratio``, with the measured order.

    Returns (extrapolated, |extrapolated - finest|, order or None).  The order
    p = ln(d1/d2)/ln(ratio) is accepted in [0.5, 4]; otherwise (oscillating or
    diverging differences) the finest value is returned with the largest
    level-to-level change as its error.
    """
    f1, f2, f3 = values
    d1, d2 = f2 - f1, f3 - f2
    if d2 == 0:
        return f3, 0.0, None
    if d1 * d2 > 0 and abs(d2) < abs(d1):
        p = math.log(d1 / d2) / math.log(ratio)
        if 0.5 <= p <= 4.0:
            err = abs(d2) / (ratio ** p - 1.0)
            return f3 + math.copysign(err, d2), err, p
    return f3, max(abs(d1), abs(d2)), None


def extrapolate(values, ratio):
    """Richardson value of a sequence of >= 3 levels and an estimate of *its* error.

    With four or more levels the error of the reported (extrapolated) value is
    estimated by the change between the last two extrapolations; with three,
    by the extrapolation's own correction (the error of the finest value).
    Returns (value, error estimate, order or None).
    """
    value, err, p = richardson(values[-3:], ratio)
    if len(values) >= 4:
        previous, _, _ = richardson(values[-4:-1], ratio)
        if p is not None:
            err = abs(value - previous)
    return value, err, p
