"""Reading an archive for people and other tools: ``rollsweep info`` and ``rollsweep export``."""
from __future__ import annotations

import csv
import math
import time
from collections import Counter

import numpy as np

from . import archive
from .kinds import KINDS
from .spec import parse_spec


def export_columns(kind):
    """Parameters first, then status, then every scalar result by its JSON name."""
    return tuple(c for c in archive.table_columns(kind) if c not in archive.META_COLUMNS)


#: cases that missed the tolerance listed by ``rollsweep info`` (``--json`` lists all).
MISSED_SHOWN = 20
#: the columns a sweep in physical units adds to its export.
SI_COLUMNS = ("w_N_per_m", "v_m_per_s", "f_T_N_per_m", "mu", "contact_width_m")


def export_rows(path):
    """(columns, rows) of the scalar table, one row per case in the archive's order; values as CSV text.

    A sweep with a ``physical:`` block also gets :data:`SI_COLUMNS`.
    """
    head = archive.header(path)
    table = archive.read_table(path)
    columns = export_columns(head["kind"])
    n = len(table["status"])
    rows = [[_csv_value(table[c][i], c) for c in columns] for i in range(n)]
    physical = head["settings"].get("physical")
    if physical and head["kind"] == "point":  # an incline sweep's results are in SI units already
        si = _si_columns(table, physical)
        columns = columns + SI_COLUMNS
        rows = [row + [_csv_value(si[c][i], c) for c in SI_COLUMNS] for i, row in enumerate(rows)]
    return columns, rows


def _si_columns(table, physical):
    from ..science.physical import PhysicalSystem, results_per_length

    W, V0, FT_star = (np.asarray(table[c], dtype=float) for c in ("W", "V0", "FT_star"))
    si = results_per_length(PhysicalSystem(**physical), W, V0, FT_star, table["x_leading"] - table["x_trailing"])
    return dict(zip(SI_COLUMNS, (si["w"], si["v"], si["f_T"], si["mu"], si["contact_width"])))


def write_csv(path, stream):
    """Write the export of ``path`` as CSV to a text stream."""
    columns, rows = export_rows(path)
    writer = csv.writer(stream, lineterminator="\n")
    writer.writerow(columns)
    writer.writerows(rows)
    return len(rows)


def _csv_value(value, column):
    if column in archive.BOOL_COLUMNS:
        return "true" if value else "false"
    if column in archive.STR_COLUMNS:
        return str(value)
    if column in archive.INT_COLUMNS:
        return str(int(value))
    value = float(value)
    return "" if math.isnan(value) else repr(value)


def summarize(path):
    """What ``rollsweep info`` shows, as a JSON-ready dict."""
    head = archive.header(path)
    table = archive.read_table(path)
    kind = head["kind"]
    status = Counter(table["status"])
    spec = parse_spec(head["spec"], source=head.get("spec_source", "<spec>"))
    keys = set(table["key"])
    from .driver import parse_shard, segments_of

    spec_keys = [c.key for seg in segments_of(spec, parse_shard(head["shard"]) if head["shard"] else None)
                 for c in seg.cases]
    seconds = np.asarray(table["seconds"], dtype=float)
    out = {
        "archive": str(path), "size_bytes": archive.disk_size(path), "name": head["name"], "kind": kind,
        "spec_source": head.get("spec_source", ""), "spec_sha256": head["spec_sha256"], "shard": head["shard"],
        "created": head["created"], "updated": head["updated"], "started": head["started"], "ended": head["ended"],
        "rollsweep_version": head["rollsweep_version"], "settings": head["settings"],
        "cases": int(len(table["key"])), "status": dict(sorted(status.items())),
        "spec_cases": len(spec_keys), "missing": sum(1 for k in spec_keys if k not in keys),
        "ranges": _ranges(table, kind),
        "runs": [{k: r.get(k) for k in ("index", "status", "started", "ended", "executor", "workers", "cases_run",
                                        "ok", "failed", "host")} for r in archive.runs(path)],
        "timing": _timing(seconds, table["key"]),
        "failure_reasons": dict(Counter(_reason_kind(r) for r, s in zip(table["reason"], table["status"])
                                        if s != "ok").most_common(5)),
    }
    if "accuracy_met" in KINDS[kind].result_keys:
        ok = table["status"] == "ok"
        out["accuracy_met"] = int(np.sum(table["accuracy_met"] & ok))
        missed = np.flatnonzero(ok & ~table["accuracy_met"])
        out["missed_tolerance"] = [
            {"key": str(table["key"][i]), "FT_star": _finite(table["FT_star"][i]),
             "error_estimate": _finite(table["error_estimate"][i]), "reason": str(table["reason"][i])}
            for i in missed]
    from .journal import live_progress

    out["live"] = _live(live_progress(path))
    return out


def _finite(value):
    value = float(value)
    return value if math.isfinite(value) else None


def _live(progress):
    """The progress record of the run writing the archive, with its rate and ETA (None if there is none)."""
    if progress is None:
        return None
    elapsed = max(progress["updated"] - progress["started"], 1e-9)
    rate = progress["done"] / elapsed
    left = max(progress["total"] - progress["done"], 0)
    return dict(progress, rate=rate, eta_seconds=left / rate if rate > 0 else None,
                age_seconds=time.time() - progress["updated"])


def _format_live(live):
    workers = f"{live['workers']} worker{'s' * (live['workers'] > 1)}"
    who = f"run {live['run']} (pid {live['pid']} on {live['host']}, {workers})"
    if live["alive"] is False:
        return [f"stale     {who} ended without finishing (killed?) after {live['done']} of {live['total']} "
                f"cases; {live['pending']} finished cases wait in its journal: run the same command to resume"]
    eta = "?" if live["eta_seconds"] is None else _duration(live["eta_seconds"])
    lines = [f"live      {who}: {live['done']} of {live['total']} cases done ({live['failed']} failed), "
             f"{live['running']} running; {live['rate']:.3g} cases/s, ETA {eta}; "
             f"updated {_duration(live['age_seconds'])} ago"]
    if live["alive"] is None:
        lines.append(f"{'':10}(ran on another host: whether it is still alive cannot be checked from here)")
    if live["pending"]:
        lines.append(f"{'':10}{live['pending']} finished cases in the journal, not yet in the archive's table")
    return lines


def _duration(seconds):
    seconds = int(round(seconds))
    h, rest = divmod(seconds, 3600)
    m, s = divmod(rest, 60)
    return f"{h}:{m:02d}:{s:02d}" if h else f"{m}:{s:02d}" if m else f"{s} s"


def _ranges(table, kind):
    out = {}
    for name in KINDS[kind].parameters:
        values = np.asarray(table[name], dtype=float)
        if name == "W":  # a pull-off case stores its computed load
            pull = np.asarray(table["pulloff"], dtype=bool)
            values = values[~pull]
            out["pulloff_cases"] = int(pull.sum())
        finite = values[np.isfinite(values)]
        out[name] = ({"min": float(finite.min()), "max": float(finite.max()), "values": int(np.unique(finite).size)}
                     if finite.size else None)
    return out


def _timing(seconds, keys):
    ok = np.isfinite(seconds)
    if not ok.any():
        return None
    slowest = int(np.nanargmax(np.where(ok, seconds, -np.inf)))
    return {"total": float(seconds[ok].sum()), "median": float(np.median(seconds[ok])),
            "max": float(seconds[slowest]), "slowest": str(keys[slowest])}


def _reason_kind(reason):
    """The reason of a failure without its numbers, to group similar failures."""
    head = str(reason).split(":")[0]
    return "".join(ch for ch in head if not ch.isdigit()).strip() or "unknown"


def format_summary(info):
    """``rollsweep info`` as text."""
    lines = [f"archive   {info['archive']} ({info['size_bytes'] / 1e6:.2f} MB)",
             f"sweep     {info['name']} ({info['kind']} sweep){' shard ' + info['shard'] if info['shard'] else ''}; "
             f"spec {info['spec_source']} sha256 {info['spec_sha256'][:12]}",
             "settings  " + ", ".join(f"{k}={v}" for k, v in info["settings"]["solver"].items() if v is not None)
             + (f"; fields {','.join(info['settings']['fields']) or 'none'}" if KINDS[info["kind"]].stores_fields
                else f"; path {info['settings']['path']}" if info["kind"] == "path" else ""),
             f"created   {info['created']}, updated {info['updated']} (rollsweep {info['rollsweep_version']})"]
    for extra in ("material", "physical", "incline"):
        if info["settings"].get(extra):
            lines.append(f"{extra:<10}{info['settings'][extra]}")
    status = ", ".join(f"{n} {s}" for s, n in info["status"].items()) or "none yet"
    lines.append(f"cases     {info['cases']} archived: {status}; the spec has {info['spec_cases']}, "
                 f"{info['missing']} not yet run")
    if "accuracy_met" in info:
        lines.append(f"accuracy  {info['accuracy_met']} of {info['status'].get('ok', 0)} ok cases met the tolerance")
        shown = info["missed_tolerance"][:MISSED_SHOWN]
        for miss in shown:
            value = "?" if miss["FT_star"] is None else f"{miss['FT_star']:.6g}"
            error = "?" if miss["error_estimate"] is None else f"{miss['error_estimate']:.2g}"
            lines.append(f"{'missed':<10}{miss['key']}: F_T* = {value} +- {error}"
                         + (f" ({miss['reason']})" if miss["reason"] else ""))
        if len(info["missed_tolerance"]) > len(shown):
            lines.append(f"{'missed':<10}... and {len(info['missed_tolerance']) - len(shown)} more (--json lists all)")
    for name, r in info["ranges"].items():
        if name == "pulloff_cases":
            if r:
                lines.append(f"{'':10}+ {r} pull-off cases")
            continue
        span = "-" if r is None else f"{r['min']:.6g} .. {r['max']:.6g} ({r['values']} value{'s' * (r['values'] > 1)})"
        lines.append(f"{name:<10}" + span)
    t = info["timing"]
    if t:
        lines.append(f"timing    {t['total']:.1f} s of solving in all, median {t['median']:.3g} s, "
                     f"slowest {t['max']:.3g} s ({t['slowest']})")
    for run in info["runs"]:
        lines.append(f"run {run['index']:<5} {run['status']:<11} {run['started']} .. {run['ended'] or '?'}, "
                     f"{run.get('executor') or '?'} x{run.get('workers') or '?'}, {run.get('cases_run') or 0} cases "
                     f"on {run.get('host')}")
    for reason, n in info["failure_reasons"].items():
        lines.append(f"failed    {n} x {reason}")
    if info.get("live"):
        lines += _format_live(info["live"])
    return "\n".join(lines)
