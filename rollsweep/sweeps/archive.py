"""The HDF5 archive of a sweep: layout, atomic commits, reading back.

Layout (readable by xarray, ``xr.open_dataset(path, engine="h5netcdf")``)::

    /                      attrs: format, name, kind, spec text, spec and settings
                           fingerprints, versions, host, created/started/ended
    /case                  dimension scale 0..n-1 (the scalar table's dimension)
    /lam /k /W /V0         coordinates of the table (``/lam /k /V`` for paths)
    /status /FT_star ...   one variable per scalar of ``rollsweep solve --json``,
                           plus key, host, finished, run; all along ``case``
    /fields/<key>/X P U H  fields of one case (gzip), X a dimension scale
    /paths/<key>/...       a traced load-approach curve (dimension ``point``)
    /runs/<0001>           attrs of every run into this archive

The table is sorted by case (lam, k, load, speed).  Booleans are stored as
uint8 with CF ``flag_values``; a missing value (a failed case has no F_T*) is
NaN in a float column, 0 in an integer one.

Crash safety: the archive is never modified in place.  A commit copies it,
writes the copy, flushes it to disk and renames it over the original
(:func:`os.replace` is atomic), so a process killed at any moment leaves
either the old or the new archive, complete.  Results not yet committed wait
in the journal (:mod:`rollsweep.sweeps.journal`).
"""
from __future__ import annotations

import json
import math
import os
import platform
import shutil
from contextlib import contextmanager
from datetime import datetime, timezone
from pathlib import Path

import h5py
import numpy as np

from .. import __version__
from ..errors import ArchiveError
from .cases import case_from_key
from .kinds import KINDS
from .tasks import CaseRecord

FORMAT = "rollsweep-archive"
FORMAT_VERSION = 1
BOOL_COLUMNS = frozenset({"converged", "accuracy_met", "pulloff"})
INT_COLUMNS = frozenset({"iterations", "N", "points", "run"})
STR_COLUMNS = frozenset({"status", "reason", "key", "host"})
#: bookkeeping columns after the results.
META_COLUMNS = ("key", "host", "finished", "run")
COMPRESSION = {"compression": "gzip", "compression_opts": 4, "shuffle": True}


def table_columns(kind):
    """Columns of the scalar table of a sweep kind (by name): parameters, status, results (JSON names), bookkeeping."""
    sweep_kind = KINDS[kind]
    params = sweep_kind.parameters
    return params + ("status",) + tuple(k for k in sweep_kind.result_keys if k not in params) + META_COLUMNS


def now_iso():
    return datetime.now(timezone.utc).isoformat(timespec="seconds")


def provenance():
    """Versions and host, stored on the root and with every run."""
    import scipy

    return {"rollsweep_version": __version__, "numpy_version": np.__version__, "scipy_version": scipy.__version__,
            "h5py_version": h5py.__version__, "hdf5_version": h5py.version.hdf5_version,
            "python_version": platform.python_version(), "host": platform.node()}


@contextmanager
def open_archive(path):
    """Open an archive read-only, with a clear error if it is not one."""
    path = Path(path)
    try:
        f = h5py.File(path, "r")
    except FileNotFoundError:
        raise ArchiveError(f"{path}: no such archive") from None
    except OSError as exc:
        raise ArchiveError(f"{path}: not a readable HDF5 file ({exc})") from None
    try:
        if f.attrs.get("format") != FORMAT:
            raise ArchiveError(f"{path}: not a rollsweep archive (no format = {FORMAT!r} attribute)")
        yield f
    finally:
        f.close()


def header(path):
    """The root attributes of an archive as a dict (settings decoded from JSON)."""
    with open_archive(path) as f:
        attrs = {key: _attr(value) for key, value in f.attrs.items()}
    attrs["settings"] = json.loads(attrs["settings"])
    return attrs


def create(path, spec, shard=None):
    """Write an empty archive for ``spec`` (atomically; an existing file is left alone)."""
    path = Path(path)
    tmp = _temporary(path)
    with h5py.File(tmp, "w", fs_strategy="fsm", fs_persist=True) as f:
        f.attrs.update({
            "format": FORMAT, "format_version": FORMAT_VERSION, "name": spec.name, "kind": spec.settings.kind,
            "description": spec.description, "spec": spec.text, "spec_source": spec.source,
            "spec_sha256": spec.fingerprint, "settings": json.dumps(spec.settings.as_dict(), sort_keys=True),
            "settings_sha256": spec.settings.fingerprint, "shard": shard or "", "created": now_iso(),
            "updated": now_iso(), "started": "", "ended": "", "n_cases": 0, "n_ok": 0, "n_failed": 0,
            "Conventions": "CF-1.8", "title": f"rollsweep sweep {spec.name}",
            **provenance()})
        _write_table(f, spec.settings.kind, [])
        f.create_group("runs")
        f.create_group(_arrays_group(spec.settings.kind))
    _publish(tmp, path)


def commit(path, records=(), runs=(), root=None):
    """Add ``records`` (replacing cases of the same key), update run and root attributes, atomically.

    Parameters
    ----------
    path : path-like
    records : iterable of CaseRecord
    runs : iterable of (str, dict)
        Name and attributes of run groups under ``/runs`` (created or updated);
        a run's ``index`` attribute is written to the ``run`` column of its records.
    root : dict, optional
        Root attributes to set.
    """
    with _rewritten(path) as f:
        kind = _attr(f.attrs["kind"])
        rows = {row["key"]: row for row in _read_rows(f, kind)}
        arrays_group = f[_arrays_group(kind)]
        runs = list(runs)
        run_index = int(runs[-1][1].get("index", 0)) if runs else 0
        for record in records:
            rows[record.key] = _row(record, kind, run_index)
            _write_arrays(arrays_group, record, kind)
        ordered = sorted(rows.values(), key=lambda r: case_from_key(r["key"]))
        _write_table(f, kind, ordered)
        for name, attrs in runs:
            group = f["runs"].require_group(name)
            group.attrs.update({k: v for k, v in attrs.items() if v is not None})
        statuses = [r["status"] for r in ordered]
        f.attrs.update({"updated": now_iso(), "n_cases": len(ordered), "n_ok": statuses.count("ok"),
                        "n_failed": statuses.count("failed"), **(root or {})})


def store_analysis(path, name, rows, attrs=None):
    """Replace the table ``/analysis/<name>`` (a column per key of ``rows``, dimension ``row``), atomically.

    Values may be numbers, None (stored as NaN), booleans or text; the caller
    holds the archive's lock.
    """
    with _rewritten(path) as f:
        group = f.require_group("analysis")
        if name in group:
            del group[name]
        table = group.create_group(name)
        table.attrs.update({"created": now_iso(), **(attrs or {})})
        scale = table.create_dataset("row", data=np.arange(len(rows), dtype=np.int64))
        scale.make_scale("row")
        for column in (rows[0].keys() if rows else ()):
            values = [r[column] for r in rows]
            if all(isinstance(v, bool) for v in values):
                data = np.array(values, dtype=np.uint8)
            elif all(v is None or (isinstance(v, (int, float)) and not isinstance(v, bool)) for v in values):
                data = np.array([math.nan if v is None else float(v) for v in values])
            else:
                data = np.array(["" if v is None else str(v) for v in values], dtype=h5py.string_dtype())
            ds = table.create_dataset(column, data=data)
            ds.dims[0].attach_scale(scale)


def read_analysis(path, name):
    """The rows of ``/analysis/<name>`` as a list of dicts (NaN read back as None)."""
    with open_archive(path) as f:
        if "analysis" not in f or name not in f["analysis"]:
            raise ArchiveError(f"{path}: no analysis table {name!r} (run rollsweep fit-alpha first)")
        table = f["analysis"][name]
        columns = {c: table[c][()] for c in table if c != "row"}
        n = len(table["row"])
    rows = []
    for i in range(n):
        row = {}
        for c, values in columns.items():
            v = values[i]
            if isinstance(v, bytes):
                v = v.decode()
            elif isinstance(v, np.floating):
                v = None if math.isnan(v) else float(v)
            elif isinstance(v, np.integer):
                v = int(v)
            row[c] = v
        rows.append(row)
    return rows


def case_status(path):
    """{case key: status} of every case in the archive."""
    with open_archive(path) as f:
        return dict(zip(_strings(f["key"]), _strings(f["status"])))


def read_table(path, kind=None, purpose=""):
    """The scalar table as {column: numpy array}, in the archive's (sorted) order.

    With ``kind`` (a sweep kind's name) an archive of another kind is refused
    with an :class:`ArchiveError` saying it is needed for ``purpose``.
    """
    with open_archive(path) as f:
        found = _attr(f.attrs["kind"])
        if kind is not None and found != kind:
            raise ArchiveError(f"{path} holds a {KINDS[found].description}; "
                               f"{purpose} needs a {KINDS[kind].description}")
        return {name: _column(f, name) for name in table_columns(found)}


def read_records(path):
    """Every case as a :class:`CaseRecord`, arrays included (for merging archives)."""
    with open_archive(path) as f:
        kind = _attr(f.attrs["kind"])
        group = f[_arrays_group(kind)]
        out = []
        for row in _read_rows(f, kind):
            arrays = {name: ds[()] for name, ds in group[row["key"]].items()} if row["key"] in group else {}
            scalars = {k: v for k, v in row.items() if k not in ("status", *META_COLUMNS)}
            out.append(CaseRecord(row["key"], row["status"], row["reason"], scalars, arrays, row["host"],
                                  row["finished"]))
        return out


def runs(path):
    """The attributes of every run, oldest first."""
    with open_archive(path) as f:
        return [{k: _attr(v) for k, v in f["runs"][name].attrs.items()} for name in sorted(f["runs"])]


def next_run_name(path):
    with open_archive(path) as f:
        return f"{len(f['runs']) + 1:04d}"


def fields_of(path, key):
    """The stored fields (or path arrays) of one case, {name: array}."""
    with open_archive(path) as f:
        group = f[_arrays_group(_attr(f.attrs["kind"]))]
        if key not in group:
            raise ArchiveError(f"{path}: no stored arrays for case {key}")
        return {name: ds[()] for name, ds in group[key].items()}


# --- writing -------------------------------------------------------------------------------------

def _temporary(path):
    return path.with_name(f".{path.name}.tmp-{os.getpid()}")


def _arrays_group(kind):
    return KINDS[kind].arrays_group


@contextmanager
def _rewritten(path):
    """An open, writable copy of the archive that replaces it when the block ends without error.

    The original is never modified in place (see the module docstring); a
    failed block leaves it as it was and removes the copy.
    """
    path = Path(path)
    tmp = _temporary(path)
    shutil.copyfile(path, tmp)
    try:
        with h5py.File(tmp, "r+") as f:
            yield f
        _publish(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def _publish(tmp, path):
    """Flush ``tmp`` to disk and rename it over ``path`` (atomic on POSIX)."""
    with open(tmp, "rb+") as fh:
        os.fsync(fh.fileno())
    os.replace(tmp, path)
    try:
        dir_fd = os.open(path.parent, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(dir_fd)
    finally:
        os.close(dir_fd)


def _row(record, kind, run_index):
    row = {name: record.scalars.get(name) for name in table_columns(kind)}
    row.update(KINDS[kind].table_values(case_from_key(record.key).values, record.scalars))
    row.update(status=record.status, reason=record.reason, key=record.key, host=record.host,
               finished=record.finished, run=run_index)
    return row


def _write_table(f, kind, rows):
    columns = table_columns(kind)
    coords = KINDS[kind].parameters
    for name in columns + ("case",):
        if name in f:
            del f[name]
    scale = f.create_dataset("case", data=np.arange(len(rows), dtype=np.int64))
    scale.make_scale("case")
    scale.attrs["long_name"] = "case index (sorted by lam, k, load, speed)"
    for name in columns:
        ds = f.create_dataset(name, data=_encode([r.get(name) for r in rows], name))
        ds.dims[0].attach_scale(scale)
        if name in BOOL_COLUMNS:
            ds.attrs.update({"flag_values": np.array([0, 1], dtype=np.uint8), "flag_meanings": "false true"})
        if name not in coords:
            ds.attrs["coordinates"] = " ".join(coords + ("key",)) if name != "key" else " ".join(coords)


def _encode(values, name):
    if name in STR_COLUMNS:
        return np.array(["" if v is None else str(v) for v in values], dtype=h5py.string_dtype())
    if name in BOOL_COLUMNS:
        return np.array([bool(v) for v in values], dtype=np.uint8)
    if name in INT_COLUMNS:
        return np.array([0 if v is None else int(v) for v in values], dtype=np.int64)
    return np.array([math.nan if v is None else float(v) for v in values], dtype=np.float64)


def _write_arrays(group, record, kind):
    if record.key in group:
        del group[record.key]
    if not record.arrays:
        return
    sub = group.create_group(record.key)
    sub.attrs.update({k: v for k, v in case_from_key(record.key).values.items() if not isinstance(v, str)})
    dim = KINDS[kind].arrays_dimension
    first = record.arrays[dim] if dim in record.arrays else np.arange(len(next(iter(record.arrays.values()))))
    scale = sub.create_dataset(dim, data=first, **_chunked(first))
    scale.make_scale(dim)
    for name, values in record.arrays.items():
        if name == dim:
            continue
        values = np.asarray(values)
        ds = sub.create_dataset(name, data=values.astype(np.uint8) if values.dtype == bool else values,
                                **_chunked(values))
        ds.dims[0].attach_scale(scale)


def _chunked(values):
    return COMPRESSION if np.asarray(values).size > 1 else {}


# --- reading -------------------------------------------------------------------------------------

def _attr(value):
    if isinstance(value, bytes):
        return value.decode()
    if isinstance(value, np.generic):
        return value.item()
    return value


def _strings(ds):
    return [v.decode() if isinstance(v, bytes) else str(v) for v in ds[()]]


def _column(f, name):
    if name not in f:
        raise ArchiveError(f"{f.filename}: the table has no column {name!r}")
    if name in STR_COLUMNS:
        return np.array(_strings(f[name]), dtype=object)
    data = f[name][()]
    return data.astype(bool) if name in BOOL_COLUMNS else data


def _read_rows(f, kind):
    columns = {name: _column(f, name) for name in table_columns(kind)}
    n = len(f["case"])
    rows = []
    for i in range(n):
        row = {}
        for name, values in columns.items():
            v = values[i]
            if name in BOOL_COLUMNS:
                v = bool(v)
            elif name in INT_COLUMNS:
                v = int(v)
            elif name not in STR_COLUMNS:
                v = float(v)
                v = None if math.isnan(v) else v
            row[name] = v
        rows.append(row)
    return rows

