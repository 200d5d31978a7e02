"""Richardson extrapolation with a measured order, the error estimate of a result, and the refinement loop.

Every solver estimates its error the same way (item 3 of the contract in
:mod:`rollsweep.solvers.base`): it solves on a family of meshes whose
element sizes all scale as 1/m, fits value(m) = value + C m^-p to the last
three levels with the *measured* order p, and compares two formulas for the
result that agree in the continuum (:func:`estimate_with_check`).
:func:`refine` is the loop that adds levels until that estimate meets the
settings.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional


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


@dataclass(frozen=True)
class Estimate:
    """A result, its error estimate and observed order, and the second formula's value.

    ``monotone`` says that the last four levels of the result change in one
    direction: the sign that the sequence is in its asymptotic range (a
    pre-asymptotic sequence turns, and three levels before the turn can fit a
    spurious order).
    """

    value: float
    error: float
    order: Optional[float]
    check: float
    monotone: bool = False


def estimate_with_check(primary, check, ratio, extrapolated=True):
    """The estimate of a result computed two ways that agree in the continuum.

    Parameters
    ----------
    primary, check : sequence of float
        The two formulas on each level, coarsest first (the friction from
        -int P U' and from the pressure's moment, say).
    ratio : float
        Refinement ratio between levels.
    extrapolated : bool
        Report the Richardson values (True), or the finest level's values
        with the Richardson correction as their error (False: a mesh fixed
        by the user, whose own answer is what was asked for).

    Returns
    -------
    Estimate
        ``error`` is the larger of the Richardson estimate and the gap between
        the two formulas: a free check that catches an over-optimistic
        extrapolation.
    """
    if extrapolated:
        value, err, order = extrapolate(list(primary), ratio)
        other, _, _ = extrapolate(list(check), ratio)
    else:
        _, err, order = richardson(list(primary)[-3:], ratio)
        value, other = primary[-1], check[-1]
    steps = [b - a for a, b in zip(list(primary)[-4:-1], list(primary)[-3:])]
    monotone = len(steps) == 3 and (all(d > 0 for d in steps) or all(d < 0 for d in steps))
    return Estimate(value, max(err, abs(value - other)), order, other, monotone)


class RestartFiner(Exception):
    """Raised by a level's solve in :func:`refine`: too coarse to start from; drop the levels so far."""


class StopRefinement(Exception):
    """Raised by a level's solve in :func:`refine`: no finer level can be had; keep those so far."""


def refine(schedule, solve_level, estimate, met, min_levels, last=None, also_met=None):
    """Solve on the levels of ``schedule`` in turn until the estimate meets the settings.

    Parameters
    ----------
    schedule : iterable
        Level descriptions (multipliers, element counts), coarsest first.
    solve_level : callable(item, levels) -> level
        Solves one level (``levels`` are those kept so far); may raise
        :class:`RestartFiner` or :class:`StopRefinement`.
    estimate : callable(levels) -> Estimate
    met : callable(Estimate) -> bool
    min_levels : int
        Levels needed before an estimate is tried.
    last : callable(level) -> bool, optional
        True when no finer level may follow this one (a size cap); checked
        together with the estimate.

    Returns
    -------
    list
        The levels, coarsest first; the caller checks that there are enough.
    """
    levels = []
    for item in schedule:
        try:
            level = solve_level(item, levels)
        except RestartFiner:
            levels.clear()
            continue
        except StopRefinement:
            break
        levels.append(level)
        if len(levels) < min_levels:
            continue
        if (met(estimate(levels)) and (also_met is None or also_met(levels))) or (last is not None and last(level)):
            break
    return levels
