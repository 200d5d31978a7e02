"""``rollsweep merge``: combine the shard archives of one spec into one archive."""
from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import ArchiveError
from . import archive
from .journal import ArchiveLock
from .spec import parse_spec


@dataclass
class MergeReport:
    """What a merge found: cases written, cases in two parts, cases of the spec in no part, absent parts."""

    output: str
    parts: int
    cases: int
    duplicates: list = field(default_factory=list)
    missing: list = field(default_factory=list)
    #: part files that do not exist (a shard whose task never wrote its archive)
    absent_parts: list = field(default_factory=list)
    #: (part, status) of parts whose last run did not complete (a task stopped at its time limit, say)
    unfinished_parts: list = field(default_factory=list)


def merge_archives(output, parts, overwrite=False):
    """Merge ``parts`` (archives of the same spec fingerprint) into the new archive ``output``.

    A case present in several parts is taken once (an ``ok`` result before a
    failed one); cases of the spec found in no part are reported as missing,
    and so are part files that do not exist (at least one must).  With
    ``overwrite`` an existing ``output`` is replaced, atomically, once the
    merge is complete (a re-merge after unfinished shards were resumed).
    """
    output = Path(output)
    parts = [Path(p) for p in parts]
    if not parts:
        raise ArchiveError("merge needs at least one part")
    if output.exists() and not overwrite:
        raise ArchiveError(f"{output} exists; merge writes a new archive (remove it, choose another name, "
                           "or pass --overwrite)")
    absent = [p for p in parts if not p.exists()]
    parts = [p for p in parts if p.exists()]
    if not parts:
        raise ArchiveError(f"{absent[0]}: no such part" if len(absent) == 1 else
                           f"none of the {len(absent)} parts exists ({absent[0]}, ...)")
    heads = [archive.header(p) for p in parts]
    first = heads[0]
    for part, head in zip(parts[1:], heads[1:]):
        if head["spec_sha256"] != first["spec_sha256"]:
            raise ArchiveError(f"{part} comes from another spec (fingerprint {head['spec_sha256'][:12]}, "
                               f"{parts[0]} has {first['spec_sha256'][:12]}); only shards of one spec merge")
    spec = parse_spec(first["spec"], source=first.get("spec_source", "<spec>"))
    merged, origin, duplicates = {}, {}, []
    for part in parts:
        for record in archive.read_records(part):
            if record.key in merged:
                duplicates.append((record.key, str(origin[record.key]), str(part)))
                if merged[record.key].status == "ok" or record.status != "ok":
                    continue
            merged[record.key] = record
            origin[record.key] = part
    missing = [c.key for c in spec.cases if c.key not in merged]
    runs, unfinished = [], []
    for part in parts:
        part_runs = archive.runs(part)
        if not part_runs or part_runs[-1].get("status") != "complete":
            unfinished.append((str(part), part_runs[-1].get("status", "never run") if part_runs else "never run"))
        for attrs in part_runs:
            attrs = dict(attrs, part=str(part), index=len(runs) + 1)
            runs.append((f"{len(runs) + 1:04d}", attrs))
    output.parent.mkdir(parents=True, exist_ok=True)
    building = output.with_name(f".{output.name}.merging")
    with ArchiveLock(output):
        building.unlink(missing_ok=True)
        try:
            archive.create(building, spec)
            archive.commit(building, merged.values(), runs=runs,
                           root={"merged_from": [str(p) for p in parts],
                                 "started": min(h["started"] for h in heads), "ended": max(h["ended"] for h in heads)})
            archive.compact(building)
            archive.discard_parts(output)
            os.replace(building, output)
        finally:
            building.unlink(missing_ok=True)
    return MergeReport(str(output), len(parts), len(merged), duplicates, missing, [str(p) for p in absent],
                       unfinished)
