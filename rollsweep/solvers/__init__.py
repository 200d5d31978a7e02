"""The solvers of rollsweep and their registry.

Each method keeps the contract of :mod:`rollsweep.solvers.base` (settings
validated once, a :class:`~rollsweep.solvers.base.SolverResult`, its own
error estimate, numerical failure as an answer).  :data:`METHODS` maps a
method's name to a :class:`Method`, which calls it from a case's parameters;
the CLI (``rollsweep solve``) and the sweep workers both go through it.
(The science layer builds methods of its own on the same :class:`Method`:
``rollsweep.science.incline.INCLINE_METHOD``, which an incline sweep runs.)

========================  =====================================  =====================================
name                      parameters                             result
========================  =====================================  =====================================
``rolling``               lam, k, W (or "pulloff"), V0 (or V)    :class:`~.result.SolveResult`
``adhesionless``          k, V0                                  :class:`~.adhesionless.AdhesionlessResult`
``load_curve``            lam, k, V                              :class:`~.load_curve.LoadCurve`
``low_speed_limit``       lam, k, W (or "pulloff")               :class:`~.lowspeed.LowSpeedLimit`
========================  =====================================  =====================================
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

from ..errors import InputError
from ..model import Problem
from .adhesionless import AdhesionlessResult
from .base import SolverResult, SolverSettings
from .load_curve import LoadCurve
from .lowspeed import LowSpeedLimit
from .result import SolveResult


@dataclass(frozen=True)
class Method:
    """One solver in the registry.

    Attributes
    ----------
    name : str
    parameters : tuple of str
        The case parameters it takes, by their spec and CLI names.
    result_type : type
        Its result class (``JSON_KEYS`` lists the scalars).
    run : callable(values, settings, **options) -> SolverResult
        Solves one case: ``values`` maps the parameters to their values,
        ``settings`` is a :class:`SolverSettings`; ``options`` are the
        method's own (``material``, ``initial``, ``fields``, ``load_max``,
        ``max_points``), each optional.
    summary : str
    alternatives : dict
        Parameters that another one can stand in for (``{"V0": "V"}``: the
        speed as V0 or as V); exactly one of the two is given.
    """

    name: str
    parameters: tuple
    result_type: type
    run: Callable
    summary: str
    alternatives: dict = field(default_factory=dict)

    def solve(self, values, settings=None, **options):
        """Run the method on one case (``values`` by parameter name); returns its result."""
        missing = [p for p in self.parameters if p not in values and self.alternatives.get(p) not in values]
        if missing:
            raise InputError(self.name, f"missing {', '.join(missing)}")
        return self.run(values, settings or SolverSettings(), **options)


def _run_rolling(values, settings, material=None, initial=None, fields=False):
    from .rolling import solve

    problem = Problem(values["lam"], values["k"], values["W"], values.get("V0"), values.get("V"))
    return solve(problem, settings=settings, initial=initial, fields=fields, material=material)


def _run_adhesionless(values, settings, material=None, fields=False):
    from .adhesionless import solve_adhesionless

    return solve_adhesionless(values["k"], values["V0"], settings=settings, material=material, fields=fields)


def _run_low_speed_limit(values, settings, material=None):
    from .lowspeed import low_speed_limit

    return low_speed_limit(values["lam"], values["k"], values["W"], material=material, settings=settings)


def _run_load_curve(values, settings, material=None, load_max=1.0, max_points=1000):
    from .load_curve import load_curve

    return load_curve(values["lam"], values["k"], values["V"], load_max=load_max, material=material,
                      max_points=max_points, settings=settings)


#: the solvers by name.
METHODS = {
    "rolling": Method("rolling", ("lam", "k", "W", "V0"), SolveResult, _run_rolling,
                      "adhesive rolling at a load or at pull-off (BEM, Richardson over graded meshes)",
                      alternatives={"V0": "V"}),
    "adhesionless": Method("adhesionless", ("k", "V0"), AdhesionlessResult, _run_adhesionless,
                           "hard contact without adhesion (Hunter's problem)"),
    "load_curve": Method("load_curve", ("lam", "k", "V"), LoadCurve, _run_load_curve,
                         "the load-approach curve W(Delta) at fixed V, through its folds"),
    "low_speed_limit": Method("low_speed_limit", ("lam", "k", "W"), LowSpeedLimit, _run_low_speed_limit,
                              "c = lim F_T*/V0 and the exact alpha of eq. 21, from one relaxed solve"),
}


def get_method(name):
    """The :class:`Method` called ``name``; :class:`InputError` naming the known ones otherwise."""
    try:
        return METHODS[name]
    except KeyError:
        raise InputError("method", f"unknown solver {name!r} (expected one of {', '.join(METHODS)})") from None


__all__ = ["METHODS", "Method", "SolverResult", "SolverSettings", "get_method"]
