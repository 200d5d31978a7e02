"""The data model of a sweep: its cases, its settings and the validated spec.

A :class:`Case` is a point of the parameter space with a canonical identity
(:attr:`Case.key`, parameters rounded to 12 significant digits so that a case
written by hand and the same point of a logspace coincide); its kind
(:mod:`rollsweep.sweeps.kinds`) says which parameters it has.
:class:`Settings` is everything besides the cases that determines the
results, and :class:`SweepSpec` is a whole validated sweep, as
:func:`rollsweep.sweeps.spec.parse_spec` builds it from YAML.
"""
from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, field
from typing import Optional

from ..model import JKR_PULLOFF_LOAD, PULLOFF, V0_from_speed, speed_from_V0
from .kinds import INCLINE, KINDS, PATH, POINT

#: the parameters of a case, by sweep kind.
POINT_PARAMETERS = POINT.parameters
PATH_PARAMETERS = PATH.parameters
INCLINE_PARAMETERS = INCLINE.parameters
#: the fields a point case can store.
FIELD_NAMES = ("P", "U", "H")
DEFAULT_FIELDS = ("P", "U")
SIGNIFICANT_DIGITS = 12


@dataclass(frozen=True, order=True)
class Case:
    """One case of a sweep: a point (lam, k, W, V0), a load-approach path (lam, k, V) or an
    incline (weight, under, angle; ``under`` is 1.0 under the plane and 0.0 on it).

    Ordered as the archive and the export list cases: by lam, k, load (numbers
    before pull-off), speed.
    """

    sort_key: tuple = field(repr=False)
    kind: str
    params: tuple

    @property
    def values(self):
        """The parameters as a dict (W is a float or ``"pulloff"``)."""
        return dict(zip(KINDS[self.kind].parameters, self.params))

    @property
    def key(self):
        """Canonical identity, e.g. ``lam=3;k=0.001;W=pulloff;V0=1``."""
        return ";".join(f"{n}={_format(v)}" for n, v in self.values.items())

    @property
    def sweep_kind(self):
        """The :class:`~rollsweep.sweeps.kinds.SweepKind` of this case."""
        return KINDS[self.kind]

    @property
    def chain(self):
        """Cases sharing this tuple (all but the speed) form one warm-start chain."""
        return self.params[:-1]

    @property
    def speed(self):
        return self.params[-1]


def point_case(lam, k, W, V0):
    """A point case from validated parameters."""
    lam, k, V0 = (_canonical(v) for v in (lam, k, V0))
    W = W if W == PULLOFF else _canonical(W)
    load_order = (1, 0.0) if W == PULLOFF else (0, W)
    return Case((lam, k, *load_order, V0), POINT.name, (lam, k, W, V0))


def path_case(lam, k, V):
    """A path case from validated parameters."""
    lam, k, V = (_canonical(v) for v in (lam, k, V))
    return Case((lam, k, V), PATH.name, (lam, k, V))


def incline_case(weight, under, angle):
    """An incline case from validated parameters (weight in N/m, under a bool, angle in degrees)."""
    weight, angle = _canonical(weight), _canonical(angle)
    under = 1.0 if under else 0.0
    return Case((weight, under, angle), INCLINE.name, (weight, under, angle))


def held_speed_key(V):
    """The V0 a pull-off case at the held speed V is keyed under in a sweep in physical units.

    Its true V0 depends on the pull-off load still to be found, so the key
    carries V beta/a0 of the relaxed JKR pull-off load: a fixed label of the
    speed v, ordered as v is (:func:`held_speed_from_key` inverts it).
    """
    return V0_from_speed(V, JKR_PULLOFF_LOAD)


def held_speed_from_key(V0):
    """The held speed V of a pull-off case keyed as :func:`held_speed_key`."""
    return speed_from_V0(V0, JKR_PULLOFF_LOAD)


def case_from_key(key):
    """Inverse of :attr:`Case.key`."""
    values = dict(item.split("=", 1) for item in key.split(";"))
    if set(values) == set(POINT_PARAMETERS):
        W = values["W"] if values["W"] == PULLOFF else float(values["W"])
        return point_case(float(values["lam"]), float(values["k"]), W, float(values["V0"]))
    if set(values) == set(INCLINE_PARAMETERS):
        return incline_case(float(values["weight"]), float(values["under"]) == 1.0, float(values["angle"]))
    return path_case(*(float(values[n]) for n in PATH_PARAMETERS))


@dataclass(frozen=True)
class Settings:
    """Everything besides the case list that determines a sweep's results.

    Two runs into one archive must agree on these (``fingerprint``).
    """

    kind: str
    solver: dict
    fields: tuple
    path: Optional[dict] = None
    physical: Optional[dict] = None
    material: Optional[dict] = None
    incline: Optional[dict] = None
    #: True for a point sweep given by the speed V in place of V0 (its pull-off cases hold V)
    held_speed: Optional[bool] = None

    @property
    def sweep_kind(self):
        """The :class:`~rollsweep.sweeps.kinds.SweepKind` of the sweep."""
        return KINDS[self.kind]

    def as_dict(self):
        out = {"kind": self.kind, "solver": dict(self.solver), "fields": list(self.fields),
               "path": None if self.path is None else dict(self.path)}
        for name in ("physical", "material", "incline", "held_speed"):  # only when given: older archives keep
            value = getattr(self, name)                                   # their fingerprint
            if value is not None:
                out[name] = dict(value) if isinstance(value, dict) else value
        return out

    @property
    def fingerprint(self):
        return sha256(self.as_dict())

    @property
    def system(self):
        """The :class:`rollsweep.science.physical.PhysicalSystem` of the ``physical:`` block (None without one)."""
        from ..science.physical import PhysicalSystem

        return None if self.physical is None else PhysicalSystem(**self.physical)

    def solver_values(self, values):
        """The parameters the sweep's method is called with for a case of ``values``.

        A case's own, except for a pull-off in physical units or in a sweep
        given by V (:attr:`held_speed`): it holds the speed, V = v tau/beta,
        keyed as :func:`held_speed_key`.
        """
        if values.get("W") != PULLOFF or (self.physical is None and not self.held_speed):
            return values
        return {"lam": values["lam"], "k": values["k"], "W": PULLOFF, "V": held_speed_from_key(values["V0"])}

    def material_k(self, values):
        """k of a case's material: its own parameter, or the ``physical:`` block's (an incline sweep)."""
        return values["k"] if "k" in values else self.system.k

    def differences(self, other):
        """Human-readable list of the settings that differ from ``other`` (a dict)."""
        mine, out = self.as_dict(), []
        for group in mine:
            a, b = mine[group], other.get(group)
            if a == b:
                continue
            if isinstance(a, dict) and isinstance(b, dict):
                for key in sorted(set(a) | set(b)):
                    if a.get(key) != b.get(key):
                        out.append(f"{group}.{key} = {b.get(key)!r} in the archive, {a.get(key)!r} in the spec")
            else:
                out.append(f"{group} = {b!r} in the archive, {a!r} in the spec")
        return out


@dataclass(frozen=True)
class SweepSpec:
    """A validated sweep: its name, cases (sorted, unique) and settings."""

    name: str
    cases: tuple
    settings: Settings
    output: str
    text: str = ""
    source: str = "<spec>"
    description: str = ""
    dask: dict = field(default_factory=dict)

    @property
    def fingerprint(self):
        """Identity of the whole sweep (settings and cases): shards of one spec share it."""
        return sha256({"settings": self.settings.as_dict(), "cases": [c.key for c in self.cases]})


def _canonical(value):
    return float(f"{float(value):.{SIGNIFICANT_DIGITS}g}")


def _format(value):
    return value if isinstance(value, str) else repr(float(value)) if value != int(value) or abs(value) >= 1e16 \
        else str(int(value))


def sha256(obj):
    return hashlib.sha256(json.dumps(obj, sort_keys=True).encode()).hexdigest()
