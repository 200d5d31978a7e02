"""A wall-clock limit on the solves made inside a ``with`` block.

``with time_limit(600): solve(problem)`` makes every Newton iteration inside
the block check the clock (:func:`check_time_limit`); once 600 s have passed
it raises :class:`~rollsweep.errors.TimeLimitExceeded`, which the solvers'
entry points (:func:`rollsweep.solvers.base.guarded`) turn into a failed
result with that reason.  ``solve --time-limit`` and ``run --time-limit``
(per case) use it; a sweep then records a case that would run for hours as
failed, and ``run --retry-failed`` with a larger limit tries it again.

The limit lives in a context variable, so it holds in the thread (or Dask
task) that set it and in everything called from there.  Limits nest: the
earlier deadline holds.
"""
from __future__ import annotations

import contextvars
import math
import time
from contextlib import contextmanager

from .errors import InputError, TimeLimitExceeded

#: (deadline on time.monotonic(), the limit in seconds) of the innermost limit, or None
_LIMIT = contextvars.ContextVar("rollsweep_time_limit", default=None)


@contextmanager
def time_limit(seconds, where="time limit"):
    """Limit the solves inside the block to ``seconds`` of wall-clock time (None: no limit).

    ``where`` names the setting in the error raised for a limit that is not a
    positive finite number (``"--time-limit"``).
    """
    if seconds is None:
        yield
        return
    if isinstance(seconds, bool) or not isinstance(seconds, (int, float)) or not (
            math.isfinite(seconds) and seconds > 0):
        raise InputError(where, f"must be a positive number of seconds, got {seconds!r}")
    limit = (time.monotonic() + float(seconds), float(seconds))
    outer = _LIMIT.get()
    token = _LIMIT.set(limit if outer is None or limit[0] < outer[0] else outer)
    try:
        yield
    finally:
        _LIMIT.reset(token)


def check_time_limit():
    """Raise :class:`~rollsweep.errors.TimeLimitExceeded` when the current limit has passed."""
    limit = _LIMIT.get()
    if limit is not None and time.monotonic() > limit[0]:
        raise TimeLimitExceeded(limit[1])
