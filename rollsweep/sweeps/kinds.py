"""The kinds of sweep: what a case is, which solver runs it, and how it is archived.

A *point* sweep solves rolling cases (lam, k, W, V0) with the ``rolling``
method and stores per case the fields along X; a *path* sweep traces
load-approach curves (lam, k, V) with the ``load_curve`` method and stores
the arrays along the curve's points; an *incline* sweep finds the steady
speed of a cylinder (weight f, on or under the plane, inclination theta)
with the ``incline`` method and stores its scalars only.  Everything that differs between the
kinds lives in one :class:`SweepKind` of :data:`KINDS`; the spec, the workers,
the archive and the reports ask it instead of branching on the kind's name.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

from ..model import PULLOFF
from ..science.incline import INCLINE_METHOD
from ..solvers import get_method

#: relative cost of a pull-off case, of a load-approach path and of an incline case, for load balancing.
PULLOFF_COST = 4.0
PATH_COST = 20.0
INCLINE_COST = 15.0   # about 15 BEM solves a case


@dataclass(frozen=True)
class SweepKind:
    """One kind of sweep.

    Attributes
    ----------
    name : str
        ``"point"`` or ``"path"``, as stored in an archive's ``kind`` attribute.
    description : str
        What a sweep of this kind is, for messages.
    parameters : tuple of str
        A case's parameters, in order; the last is the speed along which
        warm-start chains run.
    method : str or rollsweep.solvers.Method
        The solver that runs a case: a name in :data:`rollsweep.solvers.METHODS`, or a
        method of the science layer (the incline's).
    solver_keys : tuple of str
        The keys a spec's ``solver:`` block may give.
    arrays_group, arrays_dimension : str
        Where a case's arrays go in the archive (``/fields/<key>``, dimension
        X; ``/paths/<key>``, dimension point).
    stores_fields : bool
        A spec may choose the fields to store (``store.fields``).
    warm_starts : bool
        A chain's case starts from its solved neighbour.
    cost : callable(params) -> float
        A rough relative cost of a case, for balancing work only.
    options : callable(settings) -> dict
        Keyword options of the method that come from the sweep's settings.
    arrays : callable(result, settings) -> dict
        What the archive keeps of a converged result besides its scalars.
    """

    name: str
    description: str
    parameters: tuple
    method: object
    solver_keys: tuple
    arrays_group: str
    arrays_dimension: str
    stores_fields: bool
    warm_starts: bool
    cost: Callable
    options: Callable
    arrays: Callable

    @property
    def solver(self):
        """The :class:`rollsweep.solvers.Method` that runs a case."""
        return get_method(self.method) if isinstance(self.method, str) else self.method

    @property
    def result_keys(self):
        """The scalars of the method's result (its ``JSON_KEYS``)."""
        return self.solver.result_type.JSON_KEYS

    def table_values(self, values, scalars):
        """The parameter columns of a case's row: a pull-off case shows its computed load and ``pulloff``, and
        the V0 it was solved at (which a pull-off at a held speed finds with the load)."""
        row = dict(values)
        if values.get("W") == PULLOFF:
            row["W"] = scalars.get("W")
            row["pulloff"] = True
            V0 = scalars.get("V0")
            if isinstance(V0, float) and math.isfinite(V0):
                row["V0"] = V0
        return row

    def failed_scalars(self, values):
        """The scalars of a case whose solver never answered (a bug, a dead worker)."""
        scalars = dict(values)
        if "W" in self.parameters:
            scalars["pulloff"] = scalars["W"] == PULLOFF
            if scalars["pulloff"]:
                scalars["W"] = None
        return scalars


def _point_cost(params):
    lam, _, W, V0 = params
    cost = (1.0 + lam ** 1.5) * (PULLOFF_COST if W == PULLOFF else 1.0)
    return cost * (1.0 + 0.5 * max(0.0, -math.log10(V0)))


def _path_cost(params):
    return PATH_COST * (1.0 + params[0] ** 2)


def _point_options(settings):
    return {"fields": True}  # the fields are the next case's warm start, stored or not


def _path_options(settings):
    return {"load_max": settings.path["W_max"], "max_points": settings.path["max_points"]}


def _incline_options(settings):
    return {"system": settings.system, **settings.incline}


def _no_arrays(result, settings):
    return {}


def _point_arrays(result, settings):
    if not result.converged or not settings.fields:
        return {}
    return {"X": result.fields.X, **{name: getattr(result.fields, name) for name in settings.fields}}


def _path_arrays(result, settings):
    return result.arrays()  # a failed trace keeps the points it reached


POINT = SweepKind("point", "point sweep (rolling cases)", ("lam", "k", "W", "V0"), "rolling",
                  solver_keys=("tol", "atol", "N", "L"), arrays_group="fields", arrays_dimension="X",
                  stores_fields=True, warm_starts=True, cost=_point_cost, options=_point_options, arrays=_point_arrays)
PATH = SweepKind("path", "load-approach (path) sweep", ("lam", "k", "V"), "load_curve",
                 solver_keys=("N", "L"), arrays_group="paths", arrays_dimension="point",
                 stores_fields=False, warm_starts=False, cost=_path_cost, options=_path_options, arrays=_path_arrays)
INCLINE = SweepKind("incline", "inclined-plane sweep (steady rolling speeds)", ("weight", "under", "angle"),
                    INCLINE_METHOD, solver_keys=("tol",), arrays_group="fields", arrays_dimension="X",
                    stores_fields=False, warm_starts=True, cost=lambda params: INCLINE_COST,
                    options=_incline_options, arrays=_no_arrays)
#: the sweep kinds by name.
KINDS = {kind.name: kind for kind in (POINT, PATH, INCLINE)}
