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

Commits and crash safety: no file is ever modified in place.  A commit
writes its new cases (table rows, fields, run attributes) to a new *part
file* ``<archive>.parts/p-<seq>-L0.h5``, flushed to disk and renamed into
place (:func:`os.replace` is atomic), so it costs O(new data) whatever the
size of the archive, and a process killed at any moment leaves every part
whole or absent.  A part stores the fields of its cases end to end, one
dataset per field name (:class:`_Arrays`), not a group per case.  The
readers of this module see the archive file and its parts as one archive
(a later part wins for a case present twice).  Sixteen
parts of one level are merged into one part of the next level (levels 0 and
1; a merge is published before its inputs are removed, and reading a merge
and its inputs together gives the same archive), which bounds the number of
part files without making any one commit cost more than 256 commits' data.
At the end of a run the parts are folded into the archive file
(:func:`compact`: a copy written and renamed over the original, as before),
so a finished archive is one self-contained HDF5 file that xarray or h5py
open directly; while a run writes it, or after a kill -9, the newest cases
are in the part files, which ``rollsweep info``/``export``/``merge`` include
and the next run folds in.  Results not yet committed wait in the journal
(:mod:`rollsweep.sweeps.journal`).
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
BOOL_COLUMNS = frozenset({"converged", "accuracy_met", "pulloff", "stable", "accelerates", "falls_off"})
INT_COLUMNS = frozenset({"iterations", "N", "points", "run", "solves"})
STR_COLUMNS = frozenset({"status", "reason", "key", "host", "method"})
#: bookkeeping columns after the results.
META_COLUMNS = ("key", "host", "finished", "run")
COMPRESSION = {"compression": "gzip", "compression_opts": 4, "shuffle": True}


#: CF ``long_name`` of the table columns (all quantities are dimensionless, units "1", but for the
#: times); :class:`rollsweep.solvers.result.SolveResult` defines them.
LONG_NAMES = {
    "lam": "Maugis-Tabor parameter lambda", "k": "modulus ratio k = E0/E_inf",
    "W": "dimensionless load per unit length W (the pull-off load for pull-off cases)",
    "V0": "dimensionless rolling speed V0", "V": "dimensionless speed V = v tau / beta",
    "FT_star": "dimensionless friction force F_T* (eq. 14, Richardson-extrapolated)",
    "FT_star_moment": "F_T* from the moment of the pressure (check formula)",
    "Delta": "dimensionless approach Delta", "H0": "dimensionless gap at X = 0",
    "x_trailing": "position of the trailing tensile-pressure peak", "x_leading": "position of the leading one",
    "x_trailing_gap": "trailing edge of the compressive contact (H = 0)",
    "x_leading_gap": "leading edge of the compressive contact (H = 0)",
    "P_max": "largest dimensionless pressure", "P_min": "smallest (most tensile) dimensionless pressure",
    "converged": "every Newton solve converged on the physical branch",
    "accuracy_met": "error_estimate within the requested tolerance", "iterations": "Newton iterations in all",
    "residual": "largest gap-equation residual at the solution", "N": "elements of the finest mesh",
    "L": "length of the finest mesh's domain", "error_estimate": "estimated absolute error of FT_star",
    "order": "observed convergence order of FT_star", "pulloff": "the load is the pull-off load",
    "W_error_estimate": "estimated absolute error of W (pull-off cases)", "seconds": "wall time of the solve",
    "status": "ok or failed", "reason": "why a case failed, or its caveats", "key": "case identity",
    "host": "host that solved the case", "finished": "time the case was solved", "run": "index of the run",
}
UNITS = {"seconds": "s", "finished": "seconds since 1970-01-01T00:00:00Z", "iterations": "1", "N": "1",
         "run": "1", "solves": "1",
         # an incline sweep's SI columns
         "weight": "N/m", "angle": "degree", "angle_deg": "degree", "weight_N_per_m": "N/m", "v_m_per_s": "m/s",
         "unstable_v_m_per_s": "m/s", "f_T_N_per_m": "N/m", "peak_f_T_N_per_m": "N/m", "pulloff_f_N_per_m": "N/m",
         "v_error_estimate": "m/s"}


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
    """The root attributes of an archive as a dict (settings decoded from JSON), its part files included."""
    with _layers(path) as layers:
        attrs = _merged_root(layers)
        if len(layers) > 1:
            statuses = list(_merged_table(layers, ("status",), ordered=False)["status"])
            attrs.update(n_cases=len(statuses), n_ok=statuses.count("ok"), n_failed=statuses.count("failed"))
    attrs["settings"] = json.loads(attrs["settings"])
    return attrs


def create(path, spec, shard=None):
    """Write an empty archive for ``spec`` (atomically; an existing file is left alone).

    Part files left beside a removed archive of the same name are discarded.
    """
    path = Path(path)
    discard_parts(path)
    with _written(path, fs_strategy="fsm", fs_persist=True) as f:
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


def commit(path, records=(), runs=(), root=None):
    """Add ``records`` (replacing cases of the same key), update run and root attributes: one new part file.

    Parameters
    ----------
    path : path-like
    records : iterable of CaseRecord
    runs : iterable of (str, dict)
        Name and attributes of run groups under ``/runs`` (created or updated);
        a run's ``index`` attribute is written to the ``run`` column of its records.
    root : dict, optional
        Root attributes to set.

    The cost is that of writing the new data (see the module docstring); the
    caller holds the archive's lock.
    """
    path = Path(path)
    with open_archive(path) as f:
        kind = _attr(f.attrs["kind"])
    runs = list(runs)
    run_index = int(runs[-1][1].get("index", 0)) if runs else 0
    records = list({record.key: record for record in records}.values())  # the last record of a key wins
    parts = _parts(path)
    seq = max((p.seq for p in parts), default=0) + 1
    directory = parts_dir(path)
    directory.mkdir(exist_ok=True)
    with _written(directory / _part_name(seq, 0)) as f:
        _start_part(f, kind, dict(root or {}, updated=now_iso()))
        _write_table(f, kind, [_row(record, kind, run_index) for record in records])
        _write_ragged(f, [(record.key, record.arrays) for record in records if record.arrays])
        _write_runs(f, runs)
    _merge_levels(path, kind)


def compact(path):
    """Fold the part files into the archive file (one copy of the whole archive), then remove them.

    Afterwards the archive is a single HDF5 file again.  Killed at any moment,
    it leaves either the old archive file with its parts or the new one (with
    some parts not yet removed, which read the same on top of it).  The
    caller holds the archive's lock.
    """
    path = Path(path)
    _remove_stale_temporaries(path)
    parts = _parts(path)
    if not parts:
        _remove_parts([], path)
        return
    with _layers(path) as layers, _written(path, copy=True) as f:
        kind = _attr(f.attrs["kind"])
        _fold(layers, f, kind)
    _remove_parts([p.file for p in parts])


def store_analysis(path, name, rows, attrs=None):
    """Replace the table ``/analysis/<name>`` (a column per key of ``rows``, dimension ``row``), atomically.

    Values may be numbers, None (stored as NaN), booleans or text; the caller
    holds the archive's lock.  The archive is compacted first (:func:`compact`).
    """
    compact(path)
    with _written(path, copy=True) as f:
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
    with _layers(path) as layers:
        table = _merged_table(layers, ("key", "status"), ordered=False)
    return dict(zip(table["key"], table["status"]))


def read_table(path, kind=None, purpose=""):
    """The scalar table as {column: numpy array}, in the archive's (sorted) order.

    With ``kind`` (a sweep kind's name) an archive of another kind is refused
    with an :class:`ArchiveError` saying it is needed for ``purpose``.
    """
    with _layers(path) as layers:
        found = _attr(layers[0].attrs["kind"])
        if kind is not None and found != kind:
            raise ArchiveError(f"{path} holds a {KINDS[found].description}; "
                               f"{purpose} needs a {KINDS[kind].description}")
        return _merged_table(layers, table_columns(found))


def read_records(path):
    """Every case as a :class:`CaseRecord`, arrays included (for merging archives)."""
    with _layers(path) as layers:
        kind = _attr(layers[0].attrs["kind"])
        table = _merged_table(layers, table_columns(kind) + (_LAYER,))
        arrays = [_Arrays(f, kind) for f in layers]
        out = []
        for row in _rows(table, kind):
            stored = arrays[row.pop(_LAYER)]
            scalars = {k: v for k, v in row.items() if k not in ("status", *META_COLUMNS)}
            out.append(CaseRecord(row["key"], row["status"], row["reason"], scalars, stored.get(row["key"]),
                                  row["host"], row["finished"]))
        return out


def runs(path):
    """The attributes of every run, oldest first."""
    with _layers(path) as layers:
        merged = _merged_runs(layers)
    return [merged[name] for name in sorted(merged)]


def next_run_name(path):
    with _layers(path) as layers:
        return f"{len(_merged_runs(layers)) + 1:04d}"


def fields_of(path, key):
    """The stored fields (or path arrays) of one case, {name: array}."""
    with _layers(path) as layers:
        kind = _attr(layers[0].attrs["kind"])
        table = _merged_table(layers, ("key", _LAYER), ordered=False)
        where = {k: layer for k, layer in zip(table["key"], table[_LAYER])}
        arrays = _Arrays(layers[where[key]], kind, bulk=False).get(key) if key in where else {}
        if not arrays:
            raise ArchiveError(f"{path}: no stored arrays for case {key}")
        return arrays


def disk_size(path):
    """Bytes on disk of the archive file and its part files."""
    path = Path(path)
    return path.stat().st_size + sum(p.file.stat().st_size for p in _parts(path) if p.file.exists())


# --- part files ----------------------------------------------------------------------------------

#: a part file's levels: MERGE_FANOUT parts of one level become one of the next, up to MAX_LEVEL.
MERGE_FANOUT = 16
MAX_LEVEL = 2
#: pseudo-column of a merged table: which layer (0 the archive file, then the parts) holds the row.
_LAYER = "_layer"


class _Part:
    __slots__ = ("seq", "level", "file")

    def __init__(self, seq, level, file):
        self.seq, self.level, self.file = seq, level, file


def parts_dir(path):
    path = Path(path)
    return path.with_name(path.name + ".parts")


def _part_name(seq, level):
    return f"p-{seq:010d}-L{level}.h5"


def _parts(path):
    """The part files of an archive in reading order: by sequence number, a merge after its inputs."""
    directory = parts_dir(path)
    if not directory.is_dir():
        return []
    out = []
    for file in directory.glob("p-*-L*.h5"):
        try:
            seq, level = file.stem[2:].split("-L")
            out.append(_Part(int(seq), int(level), file))
        except ValueError:
            continue
    return sorted(out, key=lambda p: (p.seq, p.level))


@contextmanager
def _layers(path, attempts=5):
    """The archive file and its parts, open read-only, oldest first.

    A part can vanish between listing and opening (the writer merged it);
    the listing is then taken again.
    """
    path = Path(path)
    for attempt in range(attempts):
        with open_archive(path) as base:
            files = []
            try:
                for part in _parts(path):
                    files.append(h5py.File(part.file, "r"))
            except (FileNotFoundError, OSError):
                for f in files:
                    f.close()
                if attempt == attempts - 1:
                    raise ArchiveError(f"{path}: its part files kept changing while being read") from None
                continue
            try:
                yield [base] + files
            finally:
                for f in files:
                    f.close()
            return


def _start_part(f, kind, root):
    f.attrs.update({"format": FORMAT + "-part", "format_version": FORMAT_VERSION, "kind": kind,
                    "root": json.dumps(root, sort_keys=True, default=str)})


def _merged_table(layers, columns, ordered=True):
    """Columns of the archive seen through its layers: the last row of every key, sorted by case
    (``ordered`` False: in no particular order, for counts)."""
    kind = _attr(layers[0].attrs["kind"])
    sort_columns = _sort_columns(kind) if ordered and len(layers) > 1 else ()
    wanted = list(dict.fromkeys([c for c in columns if c != _LAYER] + ["key", *sort_columns]))
    pieces = []
    for index, f in enumerate(layers):
        n = len(f["case"]) if "case" in f else 0
        if n == 0 and index > 0:
            continue
        piece = {name: _column(f, name) for name in wanted}
        piece[_LAYER] = np.full(n, index, dtype=np.int64)
        pieces.append(piece)
    table = {name: np.concatenate([p[name] for p in pieces]) for name in wanted + [_LAYER]}
    if len(pieces) > 1:
        last = np.array(sorted({key: i for i, key in enumerate(table["key"])}.values()), dtype=np.int64)
        table = {name: values[last] for name, values in table.items()}
        if ordered:
            order = _case_order(table, kind)
            table = {name: values[order] for name, values in table.items()}
    for name in set(table) - set(columns):
        del table[name]
    return table


def _sort_columns(kind):
    params = KINDS[kind].parameters
    return params + ("pulloff",) if "W" in params else params


def _case_order(table, kind):
    """The order of :class:`~rollsweep.sweeps.cases.Case` (lam, k, loads before pull-off, W, speed)."""
    params = KINDS[kind].parameters
    if "W" in params:
        pulloff = table["pulloff"].astype(bool)
        keys = [table["lam"], table["k"], pulloff.astype(float), np.where(pulloff, 0.0, table["W"]), table["V0"]]
    else:
        keys = [table[name] for name in params]
    return np.lexsort([np.asarray(k, dtype=float) for k in keys[::-1]])


def _merged_runs(layers):
    merged = {}
    for f in layers:
        if "runs" not in f:
            continue
        for name in f["runs"]:
            merged.setdefault(name, {}).update({k: _attr(v) for k, v in f["runs"][name].attrs.items()})
    return merged


def _merged_root(layers):
    """The archive file's root attributes updated by those its parts carry."""
    return {**{key: _attr(value) for key, value in layers[0].attrs.items()}, **_part_roots(layers[1:])}


def _part_roots(parts):
    """The root attributes a sequence of part files sets, later parts winning."""
    root = {}
    for part in parts:
        root.update(json.loads(_attr(part.attrs["root"])))
    return root


def _write_runs(f, runs):
    for name, attrs in runs:
        group = f.require_group("runs").require_group(name)
        group.attrs.update({k: v for k, v in attrs.items() if v is not None})


def _fold(layers, f, kind):
    """Write into ``f`` (an open copy of the archive file, ``layers[0]``) what the parts add to it."""
    table = _merged_table(layers, table_columns(kind) + (_LAYER,))
    group = f.require_group(_arrays_group(kind))
    arrays = [None] + [_Arrays(part, kind) for part in layers[1:]]
    for key, layer in zip(table["key"], table[_LAYER]):
        if layer == 0:  # the archive file's own row: its arrays are in the copy already
            continue
        _write_arrays(group, CaseRecord(key, "", "", {}, arrays[layer].get(key)), kind)
    del table[_LAYER]
    _write_columns(f, kind, table)
    _write_runs(f, sorted(_merged_runs(layers).items()))
    statuses = list(table["status"])
    f.attrs.update(_merged_root(layers))
    f.attrs.update({"n_cases": len(statuses), "n_ok": statuses.count("ok"), "n_failed": statuses.count("failed")})


def _merge_levels(path, kind):
    """Merge MERGE_FANOUT parts of a level into one of the next (see the module docstring)."""
    for level in range(MAX_LEVEL):
        same = [p for p in _parts(path) if p.level == level]
        if len(same) < MERGE_FANOUT:
            continue
        files = [h5py.File(p.file, "r") for p in same]
        try:
            with _written(parts_dir(path) / _part_name(max(p.seq for p in same), level + 1)) as f:
                _start_part(f, kind, _part_roots(files))
                _fold_parts(files, f, kind)
        finally:
            for part in files:
                part.close()
        _remove_parts([p.file for p in same])


def _fold_parts(files, f, kind):
    """Write the union of some part files into the new part file ``f`` (the last row of a key wins)."""
    table = _merged_table(files, table_columns(kind) + (_LAYER,), ordered=False)
    arrays = [_Arrays(part, kind) for part in files]
    _write_ragged(f, [(key, arrays[layer].get(key)) for key, layer in zip(table["key"], table.pop(_LAYER))
                      if key in arrays[layer]])
    _write_columns(f, kind, table)
    _write_runs(f, sorted(_merged_runs(files).items()))


class _Arrays:
    """The stored arrays of one layer by case key: a group per case (the archive file) or ragged (a part).

    A part keeps, for each array name, the values of all its cases end to end
    (``ragged/<name>/values``) with their ``keys`` and ``offsets`` (CF's
    contiguous ragged arrays, in effect): a commit then writes a few datasets
    however many cases it holds, where a group per case costs milliseconds of
    HDF5 object creation each.  ``bulk`` reads a name's values once (for
    folding many cases); otherwise each case reads its own slice.
    """

    def __init__(self, f, kind, bulk=True):
        self.f, self.kind, self.bulk = f, kind, bulk
        self._values = {}
        self.index = None
        if "ragged" in f:
            self.index = {}
            for name in f["ragged"]:
                group = f["ragged"][name]
                offsets = group["offsets"][()]
                for i, key in enumerate(_strings(group["keys"])):
                    self.index.setdefault(key, []).append((name, int(offsets[i]), int(offsets[i + 1])))
        else:
            self.group = f[_arrays_group(kind)] if _arrays_group(kind) in f else {}

    def __contains__(self, key):
        return key in (self.index if self.index is not None else self.group)

    def get(self, key):
        """{name: array} of ``key`` ({} if it has none here)."""
        if key not in self:
            return {}
        if self.index is None:
            return {name: ds[()] for name, ds in self.group[key].items()}
        out = {}
        for name, start, stop in self.index[key]:
            if name not in self._values:
                values = self.f["ragged"][name]["values"]
                self._values[name] = values[()] if self.bulk else values
            out[name] = self._values[name][start:stop]
        return out


def _write_ragged(f, items):
    """``ragged/<name>/{keys,offsets,values}`` of the (key, {name: array}) items (see :class:`_Arrays`)."""
    by_name = {}
    for key, arrays in items:
        for name, values in arrays.items():
            values = np.asarray(values)
            by_name.setdefault(name, []).append((key, values.astype(np.uint8) if values.dtype == bool else values))
    ragged = f.create_group("ragged")
    for name, entries in by_name.items():
        group = ragged.create_group(name)
        group.create_dataset("keys", data=np.array([k for k, _ in entries], dtype=h5py.string_dtype()))
        group.create_dataset("offsets", data=np.cumsum([0] + [v.size for _, v in entries]).astype(np.int64))
        # uncompressed: a part lives until the end of its run, and gzip would cost more than the
        # commit's own writing (it is applied once, when the parts are folded into the archive file)
        group.create_dataset("values", data=np.concatenate([v.ravel() for _, v in entries]))


def discard_parts(path):
    """Remove the part files of ``path`` (before an archive of that name is created or replaced)."""
    _remove_stale_temporaries(path)
    _remove_parts([p.file for p in _parts(path)], path)


def _remove_parts(files, path=None):
    for file in files:
        file.unlink(missing_ok=True)
    directory = files[0].parent if files else (parts_dir(path) if path is not None else None)
    if directory is not None:
        try:
            directory.rmdir()
        except OSError:
            pass


def _remove_stale_temporaries(path):
    """Temporaries a killed writer left (``.<name>.tmp-<pid>``) beside the archive and among its parts.

    Only the lock holder writes, so every temporary found by the holder is stale.
    """
    path = Path(path)
    for tmp in [*path.parent.glob(f".{path.name}.tmp-*"), *parts_dir(path).glob(".*.tmp-*")]:
        tmp.unlink(missing_ok=True)


# --- writing -------------------------------------------------------------------------------------

def _temporary(path):
    return path.with_name(f".{path.name}.tmp-{os.getpid()}")


def _arrays_group(kind):
    return KINDS[kind].arrays_group


@contextmanager
def _written(path, copy=False, **options):
    """An open, writable new file that replaces ``path`` when the block ends without error.

    With ``copy`` it starts as a copy of the archive at ``path`` (which is never
    modified in place, see the module docstring); otherwise it is empty
    (``options`` go to :class:`h5py.File`).  A failed block leaves ``path`` as
    it was and removes the temporary.
    """
    path = Path(path)
    tmp = _temporary(path)
    if copy:
        shutil.copyfile(path, tmp)
    try:
        with h5py.File(tmp, "r+" if copy else "w", **options) as f:
            yield f
        _publish(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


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
    """The scalar table from row dicts (:func:`_row`)."""
    _write_columns(f, kind, {name: [r.get(name) for r in rows] for name in table_columns(kind)}, len(rows))


def _write_columns(f, kind, columns, n=None):
    """The scalar table from {column: values} (decoded values as :func:`_column` gives them, or row values)."""
    coords = KINDS[kind].parameters
    n = len(columns["key"]) if n is None else n
    for name in table_columns(kind) + ("case",):
        if name in f:
            del f[name]
    scale = f.create_dataset("case", data=np.arange(n, dtype=np.int64))
    scale.make_scale("case")
    scale.attrs["long_name"] = "case index (sorted by lam, k, load, speed)"
    for name in table_columns(kind):
        ds = f.create_dataset(name, data=_encode(list(columns[name]), name))
        ds.dims[0].attach_scale(scale)
        if name in LONG_NAMES:
            ds.attrs["long_name"] = LONG_NAMES[name]
        if name not in STR_COLUMNS and name not in BOOL_COLUMNS:
            ds.attrs["units"] = UNITS.get(name, "1")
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


def _rows(table, kind):
    """Row dicts from table columns (NaN read back as None)."""
    names = [n for n in table if n in table_columns(kind) or n == _LAYER]
    rows = []
    for i in range(len(table["key"])):
        row = {}
        for name in names:
            v = table[name][i]
            if name in BOOL_COLUMNS:
                v = bool(v)
            elif name in INT_COLUMNS or name == _LAYER:
                v = int(v)
            elif name not in STR_COLUMNS:
                v = float(v)
                v = None if math.isnan(v) else v
            row[name] = v
        rows.append(row)
    return rows
