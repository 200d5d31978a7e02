"""The sweep engine's parts on their own: segments and shards, the sweep kinds, the journal, the lock, the executors."""
import os
import pickle
import random
import subprocess
import sys

import pytest

from rollsweep.errors import ArchiveBusy, InputError
from rollsweep.sweeps.cases import case_from_key, point_case
from rollsweep.sweeps.executors import SerialPool, check_available, default_jobs, open_pool
from rollsweep.sweeps.journal import ArchiveLock, Journal, journal_dir, lock_path
from rollsweep.sweeps.kinds import KINDS, PATH, POINT
from rollsweep.sweeps.spec import parse_spec
from rollsweep.sweeps.tasks import SEGMENT_CASES, CaseRecord, balanced_order, case_cost, failed_record, segments, shard

SPEC = parse_spec("grid:\n  - {lam: [0.5, 3], k: [0.001, 0.1], W: [0.1, -0.1, pulloff], V0: {logspace: [-3, 2, 19]}}\n"
                  "  - {lam: 1, k: 0.01, W: 1, V0: [1, 2, 3]}\n")


def test_segments_partition_the_cases_into_short_runs_of_one_chain():
    segs = segments(SPEC.cases)
    keys = [c.key for seg in segs for c in seg.cases]
    assert sorted(keys) == sorted(c.key for c in SPEC.cases) and len(keys) == len(set(keys))
    for seg in segs:
        assert 1 <= len(seg.cases) <= SEGMENT_CASES
        assert len({c.chain for c in seg.cases}) == 1
        assert [c.speed for c in seg.cases] == sorted(c.speed for c in seg.cases)
    # a chain of 19 speeds is cut into near-equal pieces: 7, 6, 6
    chain = [seg for seg in segs if seg.cases[0].chain == SPEC.cases[0].chain]
    assert sorted(len(s.cases) for s in chain) == [6, 6, 7]


def test_segments_depend_on_the_cases_alone_not_on_their_order():
    shuffled = list(SPEC.cases)
    random.Random(3).shuffle(shuffled)
    assert segments(shuffled) == segments(SPEC.cases)


@pytest.mark.parametrize("count", [1, 2, 3, 5])
def test_shards_partition_the_segments_deterministically_and_in_balance(count):
    segs = segments(SPEC.cases)
    parts = [shard(segs, i, count) for i in range(count)]
    flat = [seg.key for part in parts for seg in part]
    assert sorted(flat) == sorted(seg.key for seg in segs) and len(flat) == len(set(flat))
    assert parts == [shard(list(reversed(segs)), i, count) for i in range(count)]
    costs = [sum(seg.cost for seg in part) for part in parts]
    # greedy LPT: no shard exceeds the mean by more than the largest segment
    assert max(costs) <= sum(costs) / count + max(seg.cost for seg in segs) + 1e-9
    assert balanced_order(segs)[0].cost == max(seg.cost for seg in segs)


def test_sweep_kinds_describe_their_cases():
    assert set(KINDS) == {"point", "path", "incline"}
    case = point_case(3.0, 0.001, "pulloff", 0.5)
    assert case.sweep_kind is POINT and case_from_key(case.key) == case
    assert case_cost(case) > case_cost(point_case(3.0, 0.001, 0.1, 0.5)) > 0
    assert POINT.table_values(case.values, {"W": -3.3}) == {"lam": 3.0, "k": 0.001, "W": -3.3, "V0": 0.5,
                                                            "pulloff": True}
    failed = failed_record(case, "worker died")
    assert failed.status == "failed" and failed.scalars["W"] is None and failed.scalars["pulloff"] is True
    assert "x_trailing" in POINT.result_keys and "W_pulloff" in PATH.result_keys
    path = parse_spec("path: {W_max: 1}\ngrid: {lam: 1, k: 0.1, V: [0.1, 1]}\n")
    assert path.settings.sweep_kind is PATH and path.settings.solver == {"N": None, "L": None}
    incline = parse_spec("incline: {}\nphysical: {R: 0.01, E0: 1e6, Einf: 1e9, nu: 0.5, tau: 0.01, dgamma: 0.05, "
                         "sigma0: 6e4}\ngrid: {weight: 2, side: [on, under], angle: [1, 2]}\n")
    assert incline.settings.sweep_kind.name == "incline" and len(incline.cases) == 4
    under = [c for c in incline.cases if c.values["under"]]
    assert len(under) == 2 and all(case_from_key(c.key) == c for c in incline.cases)
    assert incline.settings.material_k(under[0].values) == pytest.approx(1e-3)
    assert {c.chain for c in incline.cases} == {(2.0, 0.0), (2.0, 1.0)}  # warm starts run along the angle


def test_the_journal_returns_what_was_staged_and_cleans_up(tmp_path):
    journal = Journal(tmp_path / "a.h5")
    assert journal.pending() == ([], [])
    first = [CaseRecord("lam=1;k=0.1;W=1;V0=1", "ok", "", {"FT_star": 1.0})]
    second = [CaseRecord("lam=1;k=0.1;W=1;V0=2", "failed", "why", {})]
    files = [journal.write(first), journal.write(second)]
    (journal.path / "leftover.tmp").write_bytes(b"half a pickle")  # a write cut short by a kill
    staged, records = journal.pending()
    assert staged == files and [r.key for r in records] == [first[0].key, second[0].key]
    assert not list(journal.path.glob("*.tmp"))
    journal.discard(staged)
    journal.remove()
    assert not journal_dir(tmp_path / "a.h5").exists()


LOCK_HOLDER = """
import sys, time
from rollsweep.sweeps.journal import ArchiveLock
with ArchiveLock(sys.argv[1]):
    print("locked", flush=True)
    sys.stdin.readline()
"""


def test_the_lock_excludes_another_process_and_dies_with_its_holder(tmp_path):
    archive = tmp_path / "busy.h5"
    holder = subprocess.Popen([sys.executable, "-c", LOCK_HOLDER, str(archive)], stdin=subprocess.PIPE,
                              stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "locked"
        with pytest.raises(ArchiveBusy, match=rf"is being written by rollsweep pid {holder.pid} "):
            ArchiveLock(archive).acquire()
    finally:
        holder.kill()
        holder.wait()
    with ArchiveLock(archive):  # the kernel released the killed holder's lock
        assert lock_path(archive).exists()
    assert not lock_path(archive).exists()


def _square(x):
    return x * x


def _fail(x):
    raise ValueError(f"bad {x}")


def test_executors_run_tasks_and_name_what_is_missing():
    assert default_jobs() >= 1
    pool = open_pool("process", 1)
    assert isinstance(pool, SerialPool)
    assert pool.submit(_square, 7).result() == 49
    with pytest.raises(ValueError, match="bad 3"):
        pool.submit(_fail, 3).result()
    with pytest.raises(InputError, match="unknown executor 'slurm'"):
        check_available("slurm")


@pytest.mark.slow
def test_the_process_pool_runs_tasks_in_spawned_workers():
    parallel = open_pool("process", 2)
    try:
        assert [f.result(timeout=60) for f in [parallel.submit(_square, i) for i in range(4)]] == [0, 1, 4, 9]
    finally:
        parallel.close()


def test_errors_and_records_survive_pickling():
    err = pickle.loads(pickle.dumps(InputError("grid.k", "k must be in (0, 1], got 2")))
    assert err.where == "grid.k" and str(err) == "grid.k: k must be in (0, 1], got 2"
    record = CaseRecord("lam=1;k=0.1;W=1;V0=1", "ok", "", {"FT_star": 1.0}, host=os.uname().nodename)
    assert pickle.loads(pickle.dumps(record)) == record
