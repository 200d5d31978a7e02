"""Sweep specifications: a YAML file becomes a validated, expanded list of cases.

A spec is checked completely before anything runs; every user error is an
:class:`~rollsweep.errors.InputError` naming the key path (``grid.k``,
``cases[2].V0``, ``solver.tol``) or the line of a YAML syntax error.  The
form::

    name: fig3
    grid:                        # cartesian product of the values
      lam: [0.1, 1, 2, 3]        # a number, a list, {logspace: [e0, e1, n]}
      k: 0.001                   #   or {linspace: [a, b, n]}
      W: [0.1, -0.1]             # numbers or "pulloff"
      V0: {logspace: [-3, 3, 61]}
    cases:                       # explicit cases, instead of or beside grid
                                 # (grid may also be a list of grids: their union)
      - {lam: 3, k: 0.01, W: pulloff, V0: 1}
    solver: {tol: 1e-3}          # the settings of `rollsweep solve`
    store: {fields: [P, U]}      # fields kept per case ([] for scalars only)
    output: results/fig3.h5      # default results/<name>.h5

A ``physical:`` block (R, E0, Einf, nu, tau, dgamma, sigma0 in SI units,
:mod:`rollsweep.science.physical`) fixes lam and k; the grid then gives the load per
length ``w`` [N/m] (or "pulloff") and the speed ``v`` [m/s], converted to W and V0.
A pull-off case there is solved at the speed v itself (V = v tau/beta held; its
V0 follows from the pull-off load found, and the table shows that V0).

A point sweep may give the speed V = v tau/beta in place of V0 (every grid and
case of the spec alike): a case at a numeric load is then the case at
V0 = V beta/a0(W), and a pull-off case is solved at V itself, as in physical
units (its V0 follows from the pull-off load found)::

    grid: {lam: [3, 5], k: 0.001, W: pulloff, V: {logspace: [-1, 1, 5]}}

A load-approach sweep replaces W and V0 by the fixed speed V and traces the
curve W(Delta) by continuation in Delta (:func:`rollsweep.solvers.load_curve.load_curve`)::

    path: {W_max: 1.0}
    grid: {lam: [1, 3], k: 0.001, V: [0.1, 1]}

An incline sweep (Barquins' experiment, :mod:`rollsweep.science.incline`)
needs a ``physical:`` block and finds the steady rolling speed of a cylinder
of weight f [N/m] on or under a plane inclined at theta [degrees]::

    incline: {unstable: true}    # also the high-speed root and the peak (default)
    physical: {R: 0.01, E0: 1e6, Einf: 1e9, nu: 0.5, tau: 0.01, dgamma: 0.05, sigma0: 6e4}
    grid: {weight: 2, side: [on, under], angle: {logspace: [-0.3, 1.5, 10]}}

The cases, settings and the resulting :class:`~rollsweep.sweeps.cases.SweepSpec`
are the data model of :mod:`rollsweep.sweeps.cases`; this module only reads
and checks YAML.
"""
from __future__ import annotations

import difflib
import functools
import itertools
import math
from pathlib import Path

import numpy as np
import yaml

from ..bem.materials import check_power_law, check_prony
from ..errors import InputError
from ..model import (
    PULLOFF,
    V0_from_speed,
    check_held_speed,
    check_k,
    check_load,
    check_speed,
    check_tabor,
    is_pulloff,
    validate_problem,
)
from ..solvers.base import SolverSettings
from .cases import (
    DEFAULT_FIELDS,
    FIELD_NAMES,
    PATH_PARAMETERS,
    POINT_PARAMETERS,
    Settings,
    SweepSpec,
    held_speed_key,
    incline_case,
    path_case,
    point_case,
)
from .kinds import INCLINE, KINDS, PATH, POINT

#: a sweep with a ``physical:`` block gives the load per length w [N/m] and the speed v [m/s].
PHYSICAL_PARAMETERS = ("w", "v")
#: the form of a point spec that gives the speed V in place of V0, and its parameters.
HELD_SPEED = "point-held-speed"
HELD_SPEED_PARAMETERS = ("lam", "k", "W", "V")
#: an incline sweep gives the weight per length [N/m], the side ("on" or "under") and the angle [degrees].
INCLINE_SPEC_PARAMETERS = ("weight", "side", "angle")
INCLINE_KEYS = ("unstable", "asymptotic")
#: the form of an incline spec whose cases the Persson-Brener estimate solves (lam may exceed 100).
INCLINE_ASYMPTOTIC = "incline-asymptotic"
TOP_KEYS = ("name", "description", "grid", "cases", "path", "solver", "store", "output", "dask", "physical",
            "material", "incline")
DASK_KEYS = ("scheduler", "jobqueue")
#: the dask_jobqueue cluster classes a spec may name.
JOBQUEUE_CLUSTERS = ("SLURMCluster", "PBSCluster", "SGECluster", "LSFCluster", "HTCondorCluster",
                     "MoabCluster", "OARCluster")
#: largest number of cases one spec may expand to.
MAX_CASES = 1_000_000


def load_spec(path):
    """Read and validate a spec file; raises :class:`InputError` naming the file and the problem."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise InputError("SPEC", f"cannot read {path}: {exc.strerror or exc}") from None
    except UnicodeDecodeError:
        raise InputError("SPEC", f"{path} is not UTF-8 text") from None
    return parse_spec(text, source=str(path), default_name=path.stem)


def load_material(path, where="--material"):
    """The material settings of a YAML file holding a spec's ``material:`` block (or the block alone).

    Read and checked as a spec's block is (:func:`parse_spec`); errors name ``where``, the file and the key.
    """
    try:
        text = Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(where, f"cannot read {path}: {getattr(exc, 'strerror', None) or exc}") from None
    data = _load_yaml(text, f"{where} {path}")
    block = data.get("material", data) if isinstance(data, dict) else data
    try:
        return _material_settings(block)
    except InputError as exc:
        raise InputError(f"{where} {path}: {exc.where}", exc.message) from None


def parse_spec(text, source="<spec>", default_name="sweep"):
    """Validate the YAML text of a spec and expand it into a :class:`SweepSpec`."""
    data = _load_yaml(text, source)
    if data is None:
        raise InputError(source, "the spec is empty")
    if not isinstance(data, dict):
        raise InputError(source, f"the spec must be a mapping of keys, got {_kind(data)}")
    _reject_unknown(data, TOP_KEYS, "")
    name = _name(data.get("name", default_name))
    description = data.get("description", "")
    if not isinstance(description, str):
        raise InputError("description", f"expected text, got {_kind(description)}")
    if "path" in data and "incline" in data:
        raise InputError("incline", "a sweep is a path sweep (path:) or an incline sweep (incline:), not both")
    kind = PATH if "path" in data else INCLINE if "incline" in data else POINT
    path_settings = _path_settings(data["path"]) if kind is PATH else None
    incline_settings = _incline_settings(data["incline"]) if kind is INCLINE else None
    solver = _solver_settings(data.get("solver", {}), kind)
    fields = _store_fields(data.get("store", {}), kind)
    output = _output(data.get("output", f"results/{name}.h5"))
    dask = _dask_options(data.get("dask", {}))
    if "grid" not in data and "cases" not in data:
        raise InputError(source, "the spec needs 'grid' or 'cases' (or both)")
    system, form = None, kind.name
    if "physical" in data:
        from ..science.physical import system_from_mapping

        if kind is PATH:
            raise InputError("physical", "a path sweep is dimensionless (lam, k, V); remove physical: or path:")
        system = system_from_mapping(data["physical"])
        form = "physical" if kind is POINT else INCLINE_ASYMPTOTIC if incline_settings["asymptotic"] else kind.name
    elif kind is INCLINE:
        raise InputError("incline", "an incline sweep needs a physical: block (R, E0, Einf, nu, tau, dgamma, "
                                    "sigma0 in SI units)")
    elif kind is POINT and _gives_held_speed(data):
        form = HELD_SPEED
    cases = []
    if isinstance(data.get("grid"), list):  # several grids: their union
        if not data["grid"]:
            raise InputError("grid", "empty list: give at least one grid")
        for i, grid in enumerate(data["grid"]):
            cases += _grid_cases(grid, form, f"grid[{i}]", system)
    elif "grid" in data:
        cases += _grid_cases(data["grid"], form, system=system)
    if "cases" in data:
        cases += _listed_cases(data["cases"], form, system)
    cases = tuple(sorted(set(cases)))
    material = _material_settings(data["material"]) if "material" in data else None
    physical = None if system is None else system.as_dict()
    settings = Settings(kind.name, solver, fields, path_settings, physical, material, incline_settings,
                        held_speed=True if form == HELD_SPEED else None)
    return SweepSpec(name, cases, settings, output, text, source, description, dask)


class _UniqueKeyLoader(yaml.SafeLoader):
    """SafeLoader that refuses duplicate keys instead of keeping the last."""


def _construct_mapping(loader, node, deep=False):
    seen = {}
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=deep)
        if key in seen:
            raise yaml.constructor.ConstructorError(
                None, None, f"duplicate key {key!r} (first on line {seen[key] + 1})", key_node.start_mark)
        seen[key] = key_node.start_mark.line
    return loader.construct_mapping(node, deep)


_UniqueKeyLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)


def _load_yaml(text, source):
    try:
        return yaml.load(text, Loader=_UniqueKeyLoader)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        where = f"{source}:{mark.line + 1}:{mark.column + 1}" if mark else source
        raise InputError(where, f"YAML syntax error: {exc.problem or exc.context}") from None
    except yaml.YAMLError as exc:
        raise InputError(source, f"YAML syntax error: {exc}") from None


def _reject_unknown(mapping, allowed, prefix):
    for key in mapping:
        if key not in allowed:
            where = f"{prefix}.{key}" if prefix else str(key)
            hint = difflib.get_close_matches(str(key), allowed, n=1) or [
                a for a in allowed if str(key).lower().startswith(a.lower()) or a.lower().startswith(str(key).lower())]
            extra = f"; did you mean '{hint[0]}'?" if hint else f" (expected one of {', '.join(allowed)})"
            raise InputError(where, f"unknown key{extra}")


def _kind(value):
    if value is None:
        return "nothing"
    if isinstance(value, bool):
        return f"a boolean ({str(value).lower()})"
    if isinstance(value, str):
        return f"text {value!r}"
    if isinstance(value, dict):
        return "a mapping"
    if isinstance(value, list):
        return "a list"
    return f"{value!r}"


def _number(value, where, integer=False):
    """A finite number (YAML booleans are not numbers; '1e-3' written as text is accepted)."""
    if isinstance(value, str):
        try:
            value = float(value)
        except ValueError:
            pass
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise InputError(where, f"expected {'an integer' if integer else 'a number'}, got {_kind(value)}")
    if not math.isfinite(value):
        raise InputError(where, f"must be finite, got {value}")
    if integer:
        if value != int(value):
            raise InputError(where, f"expected an integer, got {value}")
        return int(value)
    return float(value)


def _name(value):
    if not isinstance(value, str) or not value.strip():
        raise InputError("name", f"expected a non-empty name, got {_kind(value)}")
    if any(ch in value for ch in "/\\\0") or value.startswith("."):
        raise InputError("name", f"must not contain '/' or start with '.', got {value!r}")
    return value.strip()


def _output(value):
    if not isinstance(value, str) or not value.strip():
        raise InputError("output", f"expected a file path, got {_kind(value)}")
    if Path(value).is_dir():
        raise InputError("output", f"{value} is a directory; give the archive's file name")
    return value


def _mapping(value, where):
    if not isinstance(value, dict):
        raise InputError(where, f"expected a mapping, got {_kind(value)}")
    return value


def _solver_settings(value, kind):
    """The ``solver:`` block: the keys the kind's method takes, checked by :class:`SolverSettings`."""
    _mapping(value, "solver")
    _reject_unknown(value, kind.solver_keys, "solver")
    given = {key: _number(value[key], f"solver.{key}", integer=key == "N")
             for key in kind.solver_keys if value.get(key) is not None}
    checked = SolverSettings(**given, names={key: f"solver.{key}" for key in kind.solver_keys}).as_dict()
    return {key: checked[key] for key in kind.solver_keys}


def _path_settings(value):
    _mapping(value, "path")
    _reject_unknown(value, ("W_max", "max_points"), "path")
    W_max = _number(value.get("W_max", 1.0), "path.W_max")
    if W_max <= 0:
        raise InputError("path.W_max", f"must be > 0 (the trace ends in compression), got {W_max:g}")
    max_points = _number(value.get("max_points", 1000), "path.max_points", integer=True)
    if max_points < 10:
        raise InputError("path.max_points", f"must be >= 10, got {max_points}")
    return {"W_max": W_max, "max_points": max_points}


def _incline_settings(value):
    """The ``incline:`` block (may be empty): ``unstable`` (default true) also finds the unstable root and the
    peak; ``asymptotic`` (default false) uses the Persson-Brener estimate instead of the BEM (lam beyond 100)."""
    value = {} if value is None else value
    _mapping(value, "incline")
    _reject_unknown(value, INCLINE_KEYS, "incline")
    out = {}
    for key, default in (("unstable", True), ("asymptotic", False)):
        out[key] = value.get(key, default)
        if not isinstance(out[key], bool):
            raise InputError(f"incline.{key}", f"expected true or false, got {_kind(out[key])}")
    return out


def _material_settings(value):
    """``material: {prony: {weights, times}}`` or ``{power_law: {s, tau1, tau2, points_per_decade}}``.

    k stays a case parameter (the instantaneous compliance fraction); Prony
    weights are relative (scaled to sum 1 - k) and times are over tau, the
    time of V and V0; a power law's times are over tau2 (so V0 = v tau2/a0).
    """
    _mapping(value, "material")
    if len(value) != 1 or next(iter(value)) not in ("prony", "power_law"):
        raise InputError("material", "give exactly one of prony: {weights, times} or "
                                     "power_law: {s, tau1, tau2, points_per_decade}")
    (form, options), = value.items()
    where = f"material.{form}"
    _mapping(options, where)
    if form == "prony":
        _reject_unknown(options, ("weights", "times"), where)
        lists = {}
        for key in ("weights", "times"):
            items = options.get(key)
            if not isinstance(items, list) or not items:
                raise InputError(f"{where}.{key}", f"expected a non-empty list of numbers, got {_kind(items)}")
            lists[key] = [_number(v, f"{where}.{key}[{i}]") for i, v in enumerate(items)]
        check_prony(lists["weights"], lists["times"], where)
        return {"prony": lists}
    _reject_unknown(options, ("s", "tau1", "tau2", "points_per_decade"), where)
    for key in ("s", "tau1", "tau2"):
        if key not in options:
            raise InputError(where, f"missing {key}")
    out = {key: _number(options[key], f"{where}.{key}") for key in ("s", "tau1", "tau2")}
    out["points_per_decade"] = _number(options.get("points_per_decade", 2), f"{where}.points_per_decade",
                                       integer=True)
    check_power_law(out["tau1"], out["tau2"], where, s=out["s"])
    if not 1 <= out["points_per_decade"] <= 24:
        raise InputError(f"{where}.points_per_decade", f"must be in [1, 24], got {out['points_per_decade']}")
    return {"power_law": out}


def _store_fields(value, kind):
    _mapping(value, "store")
    _reject_unknown(value, ("fields",), "store")
    if not kind.stores_fields:
        if value.get("fields"):
            what = "a path sweep stores its curves" if kind is PATH else "an incline sweep stores scalars only"
            raise InputError("store.fields", f"{what}, not fields; remove store.fields")
        return ()
    fields = value.get("fields", list(DEFAULT_FIELDS))
    if isinstance(fields, str):
        fields = [fields]
    if not isinstance(fields, list):
        raise InputError("store.fields", f"expected a list of field names, got {_kind(fields)}")
    for i, name in enumerate(fields):
        if name not in FIELD_NAMES:
            raise InputError(f"store.fields[{i}]",
                             f"unknown field {name!r} (expected some of {', '.join(FIELD_NAMES)})")
    if len(set(fields)) != len(fields):
        raise InputError("store.fields", "a field is listed twice")
    return tuple(n for n in FIELD_NAMES if n in fields)


def _dask_options(value):
    _mapping(value, "dask")
    _reject_unknown(value, DASK_KEYS, "dask")
    out = {}
    if value.get("scheduler") is not None:
        if not isinstance(value["scheduler"], str):
            raise InputError("dask.scheduler", f"expected an address, got {_kind(value['scheduler'])}")
        out["scheduler"] = value["scheduler"]
    if value.get("jobqueue") is not None:
        jq = dict(_mapping(value["jobqueue"], "dask.jobqueue"))
        cls = jq.get("cluster")
        if cls not in JOBQUEUE_CLUSTERS:
            raise InputError("dask.jobqueue.cluster",
                             f"expected one of {', '.join(JOBQUEUE_CLUSTERS)}, got {_kind(cls)}")
        jobs = _number(jq.get("jobs", 1), "dask.jobqueue.jobs", integer=True)
        if jobs < 1:
            raise InputError("dask.jobqueue.jobs", f"must be >= 1, got {jobs}")
        jq["jobs"] = jobs
        out["jobqueue"] = jq
    if "scheduler" in out and "jobqueue" in out:
        raise InputError("dask", "give either dask.scheduler or dask.jobqueue, not both")
    return out


def _values(value, where):
    """The list of values one grid entry stands for."""
    if isinstance(value, dict):
        if len(value) != 1 or next(iter(value)) not in ("logspace", "linspace"):
            raise InputError(where, "a mapping must be {logspace: [e0, e1, n]} or {linspace: [a, b, n]}, "
                                    f"got keys {', '.join(map(str, value))}")
        rule, args = next(iter(value.items()))
        if not isinstance(args, list) or len(args) != 3:
            raise InputError(f"{where}.{rule}", f"expected [start, stop, n], got {_kind(args)}")
        start = _number(args[0], f"{where}.{rule}[0]")
        stop = _number(args[1], f"{where}.{rule}[1]")
        n = _number(args[2], f"{where}.{rule}[2]", integer=True)
        if n < 1:
            raise InputError(f"{where}.{rule}[2]", f"the number of points must be >= 1, got {n}")
        if n > MAX_CASES:
            raise InputError(f"{where}.{rule}[2]", f"{n} points is more than {MAX_CASES:,}")
        if rule == "logspace" and max(abs(start), abs(stop)) > 300:
            raise InputError(f"{where}.{rule}", f"exponents must lie in [-300, 300], got [{start:g}, {stop:g}]")
        grid = np.logspace(start, stop, n) if rule == "logspace" else np.linspace(start, stop, n)
        return [(f"{where}.{rule}", float(v)) for v in grid]
    if isinstance(value, list):
        if not value:
            raise InputError(where, "empty list: give at least one value")
        return [(f"{where}[{i}]", v) for i, v in enumerate(value)]
    return [(where, value)]


def _checked_point(values, wheres):
    """A point case from its parameters (``wheres`` names each one's key for the errors)."""
    lam, k, V0 = (_number(values[n], wheres[n]) for n in ("lam", "k", "V0"))
    lam, k, W, V0 = validate_problem(lam, k, _load(values["W"], wheres["W"]), V0,
                                     names=tuple(wheres[n] for n in POINT_PARAMETERS))
    return point_case(lam, k, W, V0)


def _gives_held_speed(data):
    """True when the first grid or case of a point spec gives V (the speed held) rather than V0."""
    grid = data.get("grid")
    first = grid[0] if isinstance(grid, list) and grid else grid
    if first is None:
        items = data.get("cases")
        first = items[0] if isinstance(items, list) and items else None
    return isinstance(first, dict) and "V" in first and "V0" not in first


def _checked_held_speed(values, wheres):
    """A point case from (lam, k, W, V): at V0 = V beta/a0(W), or a pull-off at V held (keyed as
    :func:`~rollsweep.sweeps.cases.held_speed_key`)."""
    load = check_load(_load(values["W"], wheres["W"]), wheres["W"])  # checked before a0(W) is taken of it
    speed = check_held_speed(_number(values["V"], wheres["V"]), wheres["V"])
    V0 = held_speed_key(speed) if load == PULLOFF else V0_from_speed(speed, load)
    case = {"lam": values["lam"], "k": values["k"], "W": load, "V0": V0}
    return _checked_point(case, {"lam": wheres["lam"], "k": wheres["k"], "W": wheres["W"], "V0": wheres["V"]})


def _load(value, where):
    """A number or the pull-off load (see :func:`rollsweep.model.is_pulloff`)."""
    if is_pulloff(value):
        return PULLOFF
    try:
        return _number(value, where)
    except InputError as exc:
        raise InputError(exc.where, exc.message.replace("a number", "a number or 'pulloff'")) from None


def _checked_path(values, wheres):
    lam, k, V = (_number(values[n], wheres[n]) for n in PATH_PARAMETERS)
    return path_case(check_tabor(lam, wheres["lam"]), check_k(k, wheres["k"]), check_speed(V, wheres["V"]))


def _checked_physical(values, wheres, system):
    """A point case from the load per length w [N/m] (or 'pulloff') and the speed v [m/s]."""
    from ..science.physical import dimensionless_case

    case = dimensionless_case(system, _load(values["w"], wheres["w"]), _number(values["v"], wheres["v"]),
                              where=(wheres["w"], wheres["v"]))
    if "V" in case:   # a pull-off at the speed v
        return _checked_held_speed(case, {"lam": "physical", "k": "physical", "W": wheres["w"], "V": wheres["v"]})
    return _checked_point(case, {"lam": "physical", "k": "physical", "W": wheres["w"], "V0": wheres["v"]})


def _checked_incline(values, wheres, system, asymptotic=False):
    """An incline case from the weight [N/m], the side ("on" or "under") and the angle [degrees]."""
    from ..science.incline import incline_case as dimensionless_incline

    side = values["side"]
    if side is True:   # YAML 1.1 (PyYAML) reads an unquoted on as true
        side = "on"
    if side not in ("on", "under"):
        raise InputError(wheres["side"], f"expected 'on' or 'under', got {_kind(side)}")
    weight, angle = _number(values["weight"], wheres["weight"]), _number(values["angle"], wheres["angle"])
    dimensionless_incline(system, weight, angle, side == "under",
                          where=(wheres["weight"], wheres["angle"], "physical.sigma0", "physical.Einf"),
                          asymptotic=asymptotic)
    return incline_case(weight, side == "under", angle)


#: how a case of each form of spec is checked and built: the sweep kinds, and a point sweep in SI units.
_CASE_BUILDERS = {POINT.name: lambda values, wheres, system: _checked_point(values, wheres),
                  HELD_SPEED: lambda values, wheres, system: _checked_held_speed(values, wheres),
                  PATH.name: lambda values, wheres, system: _checked_path(values, wheres),
                  "physical": _checked_physical, INCLINE.name: _checked_incline,
                  INCLINE_ASYMPTOTIC: functools.partial(_checked_incline, asymptotic=True)}


def _make_case(form, values, wheres, system=None):
    return _CASE_BUILDERS[form](values, wheres, system)


def _parameters(form):
    """The keys a grid or a case of this form of spec gives."""
    if form in (INCLINE.name, INCLINE_ASYMPTOTIC):
        return INCLINE_SPEC_PARAMETERS
    if form == HELD_SPEED:
        return HELD_SPEED_PARAMETERS
    return PHYSICAL_PARAMETERS if form == "physical" else KINDS[form].parameters


def _check_parameter_keys(mapping, kind, prefix):
    names = _parameters(kind)
    for key in mapping:
        if key not in names:
            if kind in (INCLINE.name, INCLINE_ASYMPTOTIC):
                raise InputError(f"{prefix}.{key}", "not a parameter of an incline sweep: give weight (N/m), side "
                                                    "(on or under) and angle (degrees); lam, k, W and V0 follow "
                                                    "from physical:, the weight and the angle")
            if kind == "physical" and key in POINT_PARAMETERS + PATH_PARAMETERS:
                raise InputError(f"{prefix}.{key}", "not a parameter of a sweep in physical units: lam and k "
                                                    "follow from physical:; give w (N/m) and v (m/s)")
            if kind == HELD_SPEED and key == "V0":
                raise InputError(f"{prefix}.{key}", "this sweep gives the speed V (held) in place of V0: give V "
                                                    "in every grid and case, or V0 in all of them")
            if kind == "point" and key == "V":
                raise InputError(f"{prefix}.{key}", "this sweep gives V0: give V0 in every grid and case, or V "
                                                    "(the speed held) in all of them; a path sweep (add "
                                                    "'path:') takes lam, k, V")
            other = PATH_PARAMETERS if kind == "point" else POINT_PARAMETERS
            if key in other:
                why = ("a path sweep traces W(Delta) at fixed V: give lam, k, V" if kind == "path"
                       else "V is the speed of a path sweep (add 'path:'); a point sweep takes V0")
                raise InputError(f"{prefix}.{key}", f"not a parameter of this sweep; {why}")
            _reject_unknown({key: None}, names, prefix)
    missing = [n for n in names if n not in mapping]
    if missing:
        raise InputError(prefix, f"missing {', '.join(missing)}")


def _grid_cases(grid, kind, prefix="grid", system=None):
    _mapping(grid, prefix)
    if not grid:
        raise InputError(prefix, "empty grid: give " + ", ".join(_parameters(kind)))
    _check_parameter_keys(grid, kind, prefix)
    names = _parameters(kind)
    axes = [_values(grid[n], f"{prefix}.{n}") for n in names]
    count = math.prod(len(a) for a in axes)
    if count > MAX_CASES:
        raise InputError(prefix, f"{count:,} cases is more than {MAX_CASES:,}")
    cases = []
    for combo in itertools.product(*axes):
        wheres = {n: w for n, (w, _) in zip(names, combo)}
        values = {n: v for n, (_, v) in zip(names, combo)}
        cases.append(_make_case(kind, values, wheres, system))
    return cases


def _listed_cases(items, kind, system=None):
    if not isinstance(items, list):
        raise InputError("cases", f"expected a list of mappings, got {_kind(items)}")
    if not items:
        raise InputError("cases", "empty list: give at least one case")
    cases = []
    for i, item in enumerate(items):
        prefix = f"cases[{i}]"
        _mapping(item, prefix)
        _check_parameter_keys(item, kind, prefix)
        for n in _parameters(kind):
            if isinstance(item[n], (list, dict)):
                raise InputError(f"{prefix}.{n}", f"a case takes one value, got {_kind(item[n])}; use grid for lists")
        cases.append(_make_case(kind, item, {n: f"{prefix}.{n}" for n in _parameters(kind)}, system))
    return cases
