"""``rollsweep merge``: combine the shard archives of one spec into one archive."""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from ..errors import ArchiveError
from . import archive
from .journal import ArchiveLock
from .spec import parse_spec


@dataclass
class MergeReport:
    """What a merge found: cases written, cases in two parts, cases of the spec in no part."""

    output: str
    parts: int
    cases: int
    duplicates: list = field(default_factory=list)
    missing: list = field(default_factory=list)


def merge_archives(output, parts):
    """Merge ``parts`` (archives of the same spec fingerprint) into the new archive ``output``.

    A case present in several parts is taken once (an ``ok`` result before a
    failed one); cases of the spec found in no part are reported as missing.
    """
    output = Path(output)
    parts = [Path(p) for p in parts]
    if not parts:
        raise ArchiveError("merge needs at least one part")
    if output.exists():
        raise ArchiveError(f"{output} exists; merge writes a new archive (remove it or choose another name)")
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
    runs = []
    for part in parts:
        for attrs in archive.runs(part):
            attrs = dict(attrs, part=str(part), index=len(runs) + 1)
            runs.append((f"{len(runs) + 1:04d}", attrs))
    output.parent.mkdir(parents=True, exist_ok=True)
    with ArchiveLock(output):
        archive.create(output, spec)
        archive.commit(output, merged.values(), runs=runs,
                       root={"merged_from": [str(p) for p in parts], "started": min(h["started"] for h in heads),
                             "ended": max(h["ended"] for h in heads)})
    return MergeReport(str(output), len(parts), len(merged), duplicates, missing)
