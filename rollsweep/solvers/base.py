"""The contract of a rollsweep solver: its settings, its result, its failures.

Every method in the registry (:data:`rollsweep.solvers.METHODS`) keeps it:

1. It takes its resolution settings as one :class:`SolverSettings`
   (``tol``, ``atol``, and optionally a uniform mesh ``N``, ``L``), validated
   once, where they enter: a bad value raises :class:`~rollsweep.errors.InputError`
   naming it, before any work.
2. It returns a result derived from :class:`SolverResult`: ``converged``,
   ``reason`` (why not, or a caveat), ``accuracy_met`` (the error estimate
   meets the settings, :meth:`SolverSettings.met`), ``iterations`` (its
   unit of work) and ``seconds``, plus its own scalars, listed in the
   result type's ``JSON_KEYS`` (what ``--json``, the archive and the export
   show).
3. It estimates its own error from a sequence of refined meshes
   (:mod:`rollsweep.solvers.richardson`): the measured order, never an
   assumed one.
4. Numerical failure -- Newton, a continuation or a refinement that does not
   get there -- is an answer, not an exception: the result has
   ``converged = False`` and the reason.  Such failures are raised inside
   the solver as :class:`~rollsweep.errors.NumericalFailure` (or LAPACK's
   :class:`~scipy.linalg.LinAlgError`) and caught by :func:`guarded` at the
   method's entry point; every other exception is a bug and propagates.
"""
from __future__ import annotations

import math
import time
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import ClassVar, Optional

import numpy as np
from scipy import linalg

from ..errors import InputError, NumericalFailure, TimeLimitExceeded
from ..model import require_finite

#: a uniform mesh needs this many elements, so that its estimate (meshes N/4, N/2, N) has three distinct levels.
MIN_UNIFORM_ELEMENTS = 32
#: the largest uniform mesh: the dense influence matrices then take about 2.4 GB.
MAX_UNIFORM_ELEMENTS = 10_000
#: what a solver catches as a numerical failure of the case (see the module docstring, item 4).
NUMERICAL_FAILURES = (NumericalFailure, linalg.LinAlgError)
#: what ends a case as failed at the solver's entry point: a numerical failure, or the time limit it was given
#: (:mod:`rollsweep.timelimit`), which nothing inside the solver catches
CASE_FAILURES = (*NUMERICAL_FAILURES, TimeLimitExceeded)


@dataclass(frozen=True)
class SolverSettings:
    """Resolution settings of a solve, checked on construction.

    Parameters
    ----------
    tol : float
        Relative accuracy asked of the main result, in (0, 1).
    atol : float
        Absolute floor of the accuracy (for results near 0), > 0.
    N : int, optional
        Elements of a uniform mesh instead of the automatic resolution,
        in [MIN_UNIFORM_ELEMENTS, MAX_UNIFORM_ELEMENTS].
    L : float, optional
        Length of the domain (default: chosen by the solver), > 0.
    names : dict, optional
        How the caller spells each setting in an error (``{"tol": "--tol"}``,
        ``{"tol": "solver.tol"}``); by default the plain names.
    """

    tol: float = 1e-3
    atol: float = 1e-6
    N: Optional[int] = None
    L: Optional[float] = None
    names: dict = field(default_factory=dict, repr=False, compare=False)

    def __post_init__(self):
        where = {name: self.names.get(name, name) for name in ("tol", "atol", "N", "L")}
        tol = require_finite(where["tol"], self.tol)
        if not 0 < tol < 1:
            raise InputError(where["tol"], f"must be in (0, 1), got {tol:g}")
        atol = require_finite(where["atol"], self.atol)
        if atol <= 0:
            raise InputError(where["atol"], f"must be > 0, got {atol:g}")
        object.__setattr__(self, "tol", tol)
        object.__setattr__(self, "atol", atol)
        if self.N is not None:
            n = require_finite(where["N"], self.N)
            if n != int(n) or isinstance(self.N, bool):
                raise InputError(where["N"], f"expected an integer, got {self.N!r}")
            if not MIN_UNIFORM_ELEMENTS <= n <= MAX_UNIFORM_ELEMENTS:
                raise InputError(where["N"], f"must be in [{MIN_UNIFORM_ELEMENTS}, {MAX_UNIFORM_ELEMENTS:,}] "
                                             f"elements, got {int(n)}")
            object.__setattr__(self, "N", int(n))
        if self.L is not None:
            length = require_finite(where["L"], self.L)
            if length <= 0:
                raise InputError(where["L"], f"must be > 0, got {length:g}")
            object.__setattr__(self, "L", length)

    @property
    def uniform(self):
        """True when the caller fixed a uniform mesh (N given)."""
        return self.N is not None

    def met(self, value, error):
        """True when ``error`` meets the settings: error <= max(tol |value|, atol)."""
        return error <= max(self.tol * abs(value), self.atol)

    def as_dict(self):
        return {"tol": self.tol, "atol": self.atol, "N": self.N, "L": self.L}


def settings_from(settings=None, names=None, **given):
    """A :class:`SolverSettings` from one, or from keyword values (None meaning the default)."""
    if settings is not None:
        if given and any(v is not None for v in given.values()):
            raise TypeError("give either settings or tol/atol/N/L, not both")
        return settings
    values = {k: v for k, v in given.items() if v is not None}
    return SolverSettings(**values, names=names or {})


@dataclass(kw_only=True)
class SolverResult:
    """What every solver returns besides its own scalars (item 2 of the contract).

    Attributes
    ----------
    converged : bool
        The method reached a solution.
    reason : str
        Why not, or a caveat (an estimate above tolerance); empty when all is well.
    accuracy_met : bool or None
        The error estimate meets the settings; None where the method has no
        estimate.
    iterations : int
        The method's unit of work (Newton iterations, linear solves).
    seconds : float
        Wall time.
    """

    #: the scalars shown by ``--json``, archived and exported, in order.
    JSON_KEYS: ClassVar[tuple] = ()

    converged: bool = False
    reason: str = ""
    accuracy_met: Optional[bool] = False
    iterations: int = 0
    seconds: float = 0.0

    def to_json_dict(self):
        """The scalars of :attr:`JSON_KEYS`, JSON-ready (NaN and infinities become None)."""
        return {key: json_value(getattr(self, key)) for key in self.JSON_KEYS}


def json_value(value):
    """A result's scalar as JSON takes it: NaN and infinities as None, numpy scalars as Python ones."""
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (float, np.floating)):
        value = float(value)
        return value if math.isfinite(value) else None
    if isinstance(value, np.integer):
        return int(value)
    return value


@contextmanager
def guarded(result):
    """Run a solve, turning a numerical failure into ``converged = False`` with its reason.

    Sets ``result.seconds`` at the end in every case.  Only
    :data:`CASE_FAILURES` are caught (item 4 of the contract, and the time limit).
    """
    t0 = time.perf_counter()
    try:
        yield result
    except CASE_FAILURES as exc:
        result.converged = False
        result.accuracy_met = False
        result.reason = str(exc) or type(exc).__name__
    finally:
        result.seconds = time.perf_counter() - t0
