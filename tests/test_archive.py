"""The archive's storage layer: commits as part files, level merges, compaction, and crashes between them."""
import numpy as np
import pytest

from rollsweep.sweeps import archive
from rollsweep.sweeps.spec import parse_spec
from rollsweep.sweeps.tasks import CaseRecord

SPEC = parse_spec("""
name: layers
grid:
  lam: [0.5, 1]
  k: 0.01
  W: [0.5, -0.1]
  V0: {logspace: [-2, 2, 20]}
store: {fields: [P, U]}
""")
RUN = ("0001", {"index": 1, "status": "running"})


def record(case, value, fields=True):
    lam, k, W, V0 = case.params
    scalars = {"lam": lam, "k": k, "W": W, "V0": V0, "FT_star": value, "converged": True, "accuracy_met": True,
               "reason": "", "N": 10, "iterations": 3}
    X = np.linspace(-1.0, 1.0, 10)
    arrays = {"X": X, "P": value * (1 - X ** 2), "U": value * X} if fields else {}
    return CaseRecord(case.key, "ok", "", scalars, arrays, "host", 1.0)


def snapshot(path):
    """Everything a reader sees: the table, every case's arrays, the runs and the counts."""
    table = archive.read_table(path)
    arrays = {r.key: {n: a.tolist() for n, a in r.arrays.items()} for r in archive.read_records(path)}
    head = archive.header(path)
    return ({name: list(map(str, values)) for name, values in table.items()}, arrays, archive.runs(path),
            (head["n_cases"], head["n_ok"], head["n_failed"]))


@pytest.fixture
def streamed(tmp_path):
    """40 commits of 2 cases each, some replacing earlier ones; the expected final values by key."""
    path = tmp_path / "a.h5"
    archive.create(path, SPEC)
    cases = list(SPEC.cases)
    expected = {}
    rng = np.random.default_rng(1)
    for i in range(40):
        batch = [cases[(2 * i) % len(cases)], cases[int(rng.integers(len(cases)))]]
        records = [record(c, float(i) + 0.1 * j) for j, c in enumerate(batch)]
        archive.commit(path, records, runs=[RUN])
        expected.update((r.key, r.scalars["FT_star"]) for r in records)
    return path, expected


def test_commits_write_part_files_that_readers_see_through_and_merge_by_level(streamed):
    path, expected = streamed
    parts = archive._parts(path)
    levels = [p.level for p in parts]
    assert levels.count(0) < archive.MERGE_FANOUT and 1 in levels  # 40 commits: two merges into level 1
    assert len(parts) == 40 - 2 * (archive.MERGE_FANOUT - 1)
    table = archive.read_table(path)
    assert dict(zip(table["key"], table["FT_star"].tolist())) == pytest.approx(expected)
    assert list(table["key"]) == [c.key for c in sorted(c for c in SPEC.cases if c.key in expected)]
    key = table["key"][0]
    assert archive.fields_of(path, key)["P"][5] == pytest.approx(expected[key] * (1 - np.linspace(-1, 1, 10)[5] ** 2))


def test_compaction_folds_the_parts_into_one_file_that_reads_the_same(streamed):
    path, _ = streamed
    before = snapshot(path)
    archive.compact(path)
    assert not archive.parts_dir(path).exists()
    assert snapshot(path) == before
    xr = pytest.importorskip("xarray")
    pytest.importorskip("h5netcdf")
    with xr.open_dataset(path, engine="h5netcdf") as ds:
        assert ds.sizes["case"] == len(before[0]["key"])
    key = before[0]["key"][0]
    with xr.open_dataset(path, engine="h5netcdf", group=f"fields/{key}") as field:
        assert field.P.dims == ("X",)


@pytest.mark.parametrize("step", ["merge", "compact"])
def test_a_crash_between_publishing_and_removing_the_inputs_reads_the_same(tmp_path, monkeypatch, step):
    """kill -9 after a merged part (or the compacted file) is published, before its inputs are removed."""
    path = tmp_path / "c.h5"
    archive.create(path, SPEC)
    cases = list(SPEC.cases)
    for i in range(archive.MERGE_FANOUT - 1):
        archive.commit(path, [record(cases[i], float(i))], runs=[RUN])
    before = archive._parts(path)
    monkeypatch.setattr(archive, "_remove_parts", lambda files: None)  # the crash: nothing is removed
    if step == "merge":
        archive.commit(path, [record(cases[0], 99.0)], runs=[RUN])  # the 16th part: a merge
        assert len(archive._parts(path)) == len(before) + 2  # inputs, the last part and the merge
    else:
        archive.commit(path, [record(cases[0], 99.0)], runs=[RUN])
        archive.compact(path)
    crashed = snapshot(path)
    monkeypatch.undo()
    archive.compact(path)
    assert snapshot(path) == crashed
    assert dict(zip(crashed[0]["key"], crashed[0]["FT_star"]))[cases[0].key] == "99.0"


def test_a_commit_without_fields_replaces_the_stored_fields_of_its_case(tmp_path):
    path = tmp_path / "f.h5"
    archive.create(path, SPEC)
    case = next(iter(SPEC.cases))
    archive.commit(path, [record(case, 1.0)], runs=[RUN])
    archive.commit(path, [record(case, 2.0, fields=False)], runs=[RUN])
    with pytest.raises(archive.ArchiveError, match="no stored arrays"):
        archive.fields_of(path, case.key)
    archive.compact(path)
    with pytest.raises(archive.ArchiveError, match="no stored arrays"):
        archive.fields_of(path, case.key)


def test_a_new_archive_discards_parts_left_by_a_removed_one(tmp_path):
    path = tmp_path / "g.h5"
    archive.create(path, SPEC)
    archive.commit(path, [record(next(iter(SPEC.cases)), 1.0)], runs=[RUN])
    path.unlink()
    archive.create(path, SPEC)
    assert archive.header(path)["n_cases"] == 0 and not archive.parts_dir(path).exists()


def test_compaction_removes_the_temporaries_of_a_killed_writer(tmp_path):
    path = tmp_path / "t.h5"
    archive.create(path, SPEC)
    archive.commit(path, [record(next(iter(SPEC.cases)), 1.0)], runs=[RUN])
    (archive.parts_dir(path) / ".p-0000000002-L0.h5.tmp-999999").write_bytes(b"half a part")  # kill -9 mid-write
    (tmp_path / ".t.h5.tmp-999999").write_bytes(b"half a copy")
    archive.compact(path)
    assert not archive.parts_dir(path).exists() and not list(tmp_path.glob(".t.h5.tmp-*"))
    assert archive.header(path)["n_cases"] == 1
