"""Sweeps end to end: archive content, resume, crash safety, executors, shards, the single writer.

The reference for every comparison is an uninterrupted run in this process
(``-j 1``); "the same export" means the CSV of ``rollsweep export`` without
the wall-time column ``seconds``.  Warm-start chains are cut by the spec
alone, so results must agree to the last digit whatever the executor, the
number of workers, the shard or the interruptions.
"""
import multiprocessing
import os
import random
import re
import shutil
import signal
import socket
import subprocess
import sys
import time
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path

import h5py
import numpy as np
import pytest
from click.testing import CliRunner
from conftest import export, invoke

from rollsweep.cli import main
from rollsweep.errors import ArchiveBusy, ArchiveError
from rollsweep.solvers.result import SolveResult
from rollsweep.sweeps import archive
from rollsweep.sweeps.driver import run_sweep
from rollsweep.sweeps.executors import ProcessPool
from rollsweep.sweeps.journal import ArchiveLock, journal_dir, lock_path
from rollsweep.sweeps.merge import merge_archives
from rollsweep.sweeps.reports import export_columns, summarize
from rollsweep.sweeps.spec import load_spec, parse_spec

SPEC = """
name: small
grid:
  lam: [0.5, 1]
  k: 0.01
  W: [0.5, -0.1]
  V0: {{logspace: [-1, 1, {n}]}}
solver: {{tol: 1e-3}}
"""


def write_spec(directory, n=5, extra="", name="spec.yaml"):
    path = directory / name
    path.write_text(SPEC.format(n=n) + extra)
    return path


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The uninterrupted in-process run of the 8-speed spec (32 cases)."""
    directory = tmp_path_factory.mktemp("reference")
    spec = load_spec(write_spec(directory, n=8))
    report = run_sweep(spec, directory / "ref.h5", jobs=1, progress=False)
    assert report.ran == 32 and report.exit_code == 0
    return directory / "ref.h5", export(directory / "ref.h5")


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    """A finished 8-case archive (n = 2 speeds) that the read-only tests share."""
    directory = tmp_path_factory.mktemp("small")
    run_sweep(load_spec(write_spec(directory, n=2)), directory / "a.h5", jobs=1, progress=False)
    return directory / "a.h5"


def test_archive_content(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    write_spec(tmp_path, n=3)
    result = CliRunner().invoke(main, ["run", "spec.yaml", "-j", "2", "--no-progress"])
    assert result.exit_code == 0, result.output + result.stderr
    assert "small: 12 cases; 0 already archived, 12 run (12 ok, 0 failed) on 2 process workers" in result.output
    path = tmp_path / "results" / "small.h5"
    head = archive.header(path)
    for key in ("rollsweep_version", "numpy_version", "scipy_version", "h5py_version", "host", "spec",
                "spec_sha256", "started", "ended", "created"):
        assert head[key], key
    assert head["spec"] == (tmp_path / "spec.yaml").read_text() and head["n_ok"] == 12
    table = archive.read_table(path)
    assert list(table["status"]) == ["ok"] * 12
    assert np.all(table["FT_star"] > 0) and np.all(table["converged"])
    fields = archive.fields_of(path, table["key"][0])
    assert sorted(fields) == ["P", "U", "X"] and fields["X"].shape == fields["P"].shape
    with h5py.File(path) as f:
        assert f["fields"][table["key"][0]]["P"].compression == "gzip"
        assert f["runs"]["0001"].attrs["status"] == "complete"
    assert not journal_dir(path).exists() and not lock_path(path).exists()


def test_export_columns_and_csv_file(tmp_path):
    spec = load_spec(write_spec(tmp_path, n=2, extra="store: {fields: []}\n"))
    path = tmp_path / "a.h5"
    run_sweep(spec, path, jobs=1, progress=False)
    out = tmp_path / "a.csv"
    result = CliRunner().invoke(main, ["export", str(path), "--csv", str(out)])
    assert result.exit_code == 0
    header = out.read_text().splitlines()[0].split(",")
    assert header[:5] == ["lam", "k", "W", "V0", "status"]
    assert set(SolveResult.JSON_KEYS) <= set(header) and tuple(header) == export_columns("point")
    assert len(out.read_text().splitlines()) == 1 + 8
    with h5py.File(path) as f:
        assert len(f["fields"]) == 0  # store.fields: [] keeps scalars only


def test_xarray_opens_the_table_with_named_coordinates(small):
    xr = pytest.importorskip("xarray")
    pytest.importorskip("h5netcdf")
    with xr.open_dataset(small, engine="h5netcdf") as ds:
        assert ds.sizes["case"] == 8
        assert {"lam", "k", "W", "V0"} <= set(ds.FT_star.coords)
        assert float(ds.FT_star.where(ds.lam == 1, drop=True).max()) > 0
    with xr.open_dataset(small, engine="h5netcdf", group=f"fields/{archive.read_table(small)['key'][0]}") as field:
        assert field.P.dims == ("X",)


def test_rerun_runs_nothing_and_a_grown_spec_only_the_new_cases(tmp_path):
    path = tmp_path / "a.h5"
    first = run_sweep(load_spec(write_spec(tmp_path, n=2)), path, jobs=1, progress=False)
    again = run_sweep(load_spec(write_spec(tmp_path, n=2)), path, jobs=1, progress=False)
    assert (first.ran, again.ran, again.archived) == (8, 0, 8)
    grown = run_sweep(load_spec(write_spec(tmp_path, n=3)), path, jobs=1, progress=False)
    # logspace(-1, 1, 3) shares 0.1 and 10 with logspace(-1, 1, 2)
    assert (grown.ran, grown.archived, grown.total) == (4, 8, 12)
    assert archive.header(path)["n_cases"] == 12 and len(archive.runs(path)) == 2  # the no-op run left none


def test_conflicting_settings_are_refused_and_the_archive_untouched(tmp_path, small):
    path = small
    before = path.read_bytes()
    (tmp_path / "strict.yaml").write_text(SPEC.format(n=2).replace("tol: 1e-3", "tol: 1e-4"))
    result = CliRunner().invoke(main, ["run", str(tmp_path / "strict.yaml"), "-o", str(path)])
    assert result.exit_code == 2
    assert "other settings (solver.tol = 0.001 in the archive, 0.0001 in the spec)" in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1
    assert path.read_bytes() == before and not lock_path(path).exists()


def test_failed_case_is_recorded_with_its_reason_and_retried_on_request(tmp_path):
    spec = parse_spec("name: f\ngrid: {lam: 1, k: 1, W: [-5, 0.5], V0: 1}\nstore: {fields: []}\n")
    path = tmp_path / "f.h5"
    report = run_sweep(spec, path, jobs=1, progress=False)
    assert (report.ok, report.failed, report.exit_code) == (1, 1, 1)
    table = archive.read_table(path)
    failed = table["status"] == "failed"
    assert failed.sum() == 1 and "pull-off" in table["reason"][failed][0]
    assert np.isnan(table["FT_star"][failed][0]) and not table["converged"][failed][0]
    assert run_sweep(spec, path, jobs=1, progress=False).ran == 0
    spec_file = tmp_path / "f.yaml"
    spec_file.write_text(spec.text)
    noop = invoke(["run", spec_file, "-o", path, "--no-progress"])
    assert noop.exit_code == 1 and "nothing to run: 1 case of the spec is archived as failed" in noop.stderr
    assert len(archive.runs(path)) == 1  # no-op runs leave no run entry
    retry = run_sweep(spec, path, jobs=1, progress=False, retry_failed=True)
    assert retry.ran == 1 and retry.exit_code == 1
    info = summarize(path)
    assert info["status"] == {"failed": 1, "ok": 1} and info["missing"] == 0


def test_info_command(tmp_path, small):
    result = CliRunner().invoke(main, ["info", str(small)])
    assert result.exit_code == 0
    for needle in ("small (point sweep)", "8 archived: 8 ok; the spec has 8, 0 not yet run",
                   "lam       0.5 .. 1 (2 values)", "V0        0.1 .. 10 (2 values)", "run 1     complete"):
        assert needle in result.output, result.output
    as_json = CliRunner().invoke(main, ["info", str(small), "--json"])
    assert '"missing": 0' in as_json.output
    write_spec(tmp_path)
    bad = CliRunner().invoke(main, ["info", str(tmp_path / "spec.yaml")])
    assert bad.exit_code == 2 and "not a readable HDF5 file" in bad.stderr


def test_path_sweep_stores_the_curves(tmp_path):
    spec = parse_spec("name: p\npath: {W_max: 0.5}\ngrid: {lam: 1, k: 0.01, V: [0, 1]}\n")
    path = tmp_path / "p.h5"
    report = run_sweep(spec, path, jobs=1, progress=False)
    assert report.ok == 2
    table = archive.read_table(path)
    assert list(table["key"]) == ["lam=1;k=0.01;V=0", "lam=1;k=0.01;V=1"]
    curve = archive.fields_of(path, table["key"][0])
    assert {"Delta", "W", "FT_star", "stable"} <= set(curve)
    assert curve["W"].max() >= 0.5 and curve["W"].min() == pytest.approx(table["W_pulloff"][0])
    assert table["W_pulloff"][0] == pytest.approx(-1.632, abs=0.02)  # elastic-limit pull-off at lam = 1
    assert table["W_pulloff"][1] < table["W_pulloff"][0]  # viscoelastic toughening at V = 1
    header = export(path)[0]
    assert list(header)[:4] == ["lam", "k", "V", "status"]
    for command in (["fit-alpha", str(path)], ["plot", "fig3", str(path), "-o", str(tmp_path / "f.png")]):
        result = CliRunner().invoke(main, command)
        assert result.exit_code == 2 and "holds a load-approach (path) sweep" in result.stderr
    assert "path sweep" in CliRunner().invoke(main, ["info", str(path)]).output


@pytest.mark.slow
def test_serial_and_pool_give_the_same_export(tmp_path, reference):
    spec = load_spec(write_spec(tmp_path, n=8))
    run_sweep(spec, tmp_path / "pool.h5", jobs=2, progress=False)
    assert export(tmp_path / "pool.h5") == reference[1]


def _start(spec, out, *extra, jobs=2):
    # faulthandler: a run that hangs can be made to print its threads' stacks (SIGABRT, see _finish)
    return subprocess.Popen([sys.executable, "-m", "rollsweep", "run", str(spec), "-o", str(out), "-j", str(jobs),
                             "--no-progress", *extra], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            start_new_session=True, text=True, env=dict(os.environ, PYTHONFAULTHANDLER="1"))


def _finish(proc, timeout=60):
    """(stdout, stderr) of a run; one that does not end in time fails with its threads' stacks."""
    try:
        return proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        proc.send_signal(signal.SIGABRT)
        _, stderr = proc.communicate(timeout=30)
        raise AssertionError(f"the run did not end within {timeout} s; its stacks:\n{stderr[-8000:]}") from None


def _run_command(executor, *args):
    """The command line of ``rollsweep *args`` on ``executor``'s workers (two of them)."""
    if executor == "mpi":
        mpiexec = _mpiexec()
        if mpiexec is None:
            pytest.skip("needs mpiexec and mpi4py (.ci/run installs OpenMPI)")
        return [*mpiexec, "-n", "3", sys.executable, "-m", "mpi4py.futures", "-m", "rollsweep", *args, "--executor",
                "mpi"]
    if executor == "dask":
        pytest.importorskip("distributed")
    return [sys.executable, "-m", "rollsweep", *args, "--executor", executor, "-j", "2"]


@pytest.mark.parametrize("executor", ["process", pytest.param("dask", marks=pytest.mark.slow),
                                      pytest.param("mpi", marks=pytest.mark.slow)])
def test_verbose_run_logs_each_case_from_the_worker_that_solves_it_and_a_quiet_one_logs_nothing(tmp_path, executor):
    """``rollsweep -v run`` on two workers: they log on stderr on the parent's clock, each line naming its
    worker (host:pid), each case started and ended once; without ``-v`` they log nothing."""
    spec = write_spec(tmp_path, n=3)
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    logged = {}
    for verbose in ([], ["-v"]):
        command = _run_command(executor, *verbose, "run", str(spec), "-o", str(tmp_path / f"v{len(verbose)}.h5"),
                               "--no-progress")
        proc = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
        _, logged[bool(verbose)] = _finish(proc, timeout=300)
        assert proc.returncode == 0, logged[bool(verbose)]
    assert "rollsweep." not in logged[False]
    keys = [case.key for case in load_spec(spec).cases]
    lines = [line for line in logged[True].splitlines() if "rollsweep.sweeps.tasks: case " in line]
    assert sorted(line.split("case ")[1].split(":")[0] for line in lines if line.endswith(": started")) == sorted(keys)
    ended = [line for line in lines if not line.endswith(": started")]
    assert len(ended) == len(keys) and all(": ok in " in line for line in ended)
    workers = {re.match(rf"\[ *[0-9.]+ s\] worker {socket.gethostname()}:(\d+): ", line).group(1) for line in lines}
    assert 1 <= len(workers) <= 2 and str(proc.pid) not in workers
    assert any("worker " in line and "Richardson level" in line for line in logged[True].splitlines())


@pytest.mark.slow
def test_resume_after_sigkill_at_random_moments(tmp_path, reference):
    """Kill -9 (the whole process group) at a random moment, resume, compare; until 4 kills hit a live run."""
    spec, out = write_spec(tmp_path, n=8), tmp_path / "killed.h5"
    rng = random.Random(20261214)
    live_kills = 0
    for attempt in range(16):
        if live_kills >= 4:
            break
        if out.exists():
            out.unlink()
        proc = _start(spec, out)
        if attempt % 3 == 0:  # any moment from start-up on
            moment = rng.uniform(0.1, 1.5)
        else:  # a moment after the run has taken the archive: recovery, solving, commits
            while not lock_path(out).exists() and proc.poll() is None:
                time.sleep(0.01)
            moment = rng.uniform(0.0, 1.5)
        time.sleep(moment)
        if proc.poll() is None:
            live_kills += 1
            os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate()
        if out.exists():  # the archive always opens, whenever the kill came
            archive.case_status(out)
        final = invoke(["run", spec, "-o", out, "-j", "1", "--no-progress"])  # any -j gives the same numbers
        assert final.exit_code == 0, (moment, final.stderr)
        assert export(out) == reference[1], f"killed at {moment:.2f} s"
        assert not journal_dir(out).exists() and not lock_path(out).exists()
        assert not archive.parts_dir(out).exists()  # folded into the archive file at the end of the run
    assert live_kills >= 4


@pytest.mark.slow
@pytest.mark.parametrize("jobs", [1, 2], ids=["j1", "j2"])
@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM], ids=["ctrl-c", "sigterm"])
def test_ctrl_c_stops_cleanly_and_leaves_a_resumable_archive(tmp_path, signum, jobs):
    spec, out = write_spec(tmp_path, n=10), tmp_path / "int.h5"  # 40 cases: work left after the first segment
    proc = _start(spec, out, jobs=jobs)
    deadline = time.monotonic() + 60
    while not (journal_dir(out).is_dir() and any(journal_dir(out).glob("*.pkl"))):
        assert time.monotonic() < deadline and proc.poll() is None
        time.sleep(0.02)
    os.killpg(proc.pid, signum)  # what a terminal's Ctrl-C (or a batch system's wall time) does
    stdout, stderr = _finish(proc)
    assert proc.returncode == 130, stderr
    assert "interrupted: finished cases are archived" in stderr and "Traceback" not in stderr
    runs = archive.runs(out)
    done = archive.header(out)["n_cases"]
    assert runs[-1]["status"] == "interrupted" and 0 < done < 40
    assert f"0 already archived, {done} run (" in stdout  # every case the run finished is in the archive
    resumed = invoke(["run", spec, "-o", out, "--no-progress"])
    assert resumed.exit_code == 0
    assert f"{done} already archived, {40 - done} run ({40 - done} ok, 0 failed)" in resumed.stdout
    assert archive.runs(out)[-1]["status"] == "complete"


def test_a_stop_at_j1_keeps_the_cases_finished_in_the_running_segment(tmp_path, monkeypatch):
    """SIGTERM in the middle of a segment at -j 1: the run stops after the current case and keeps it."""
    from rollsweep.sweeps import tasks

    spec = load_spec(write_spec(tmp_path, n=10))  # 40 cases in segments of 3 or 2
    solved = []
    solve_case = tasks._solve_case

    def solve_and_signal(case, settings, previous):
        out = solve_case(case, settings, previous)
        solved.append(case.key)
        if len(solved) == 5:  # inside the second segment
            os.kill(os.getpid(), signal.SIGTERM)
        return out

    monkeypatch.setattr(tasks, "_solve_case", solve_and_signal)
    report = run_sweep(spec, tmp_path / "stop.h5", jobs=1, progress=False)
    assert report.interrupted and len(solved) == 5
    assert sorted(archive.case_status(tmp_path / "stop.h5")) == sorted(solved)
    assert archive.runs(tmp_path / "stop.h5")[-1]["status"] == "interrupted"


def _children(parent):
    """PIDs whose parent is ``parent`` (from /proc: Linux)."""
    out = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == parent:
            out.append(int(stat.parent.name))
    return out


@pytest.mark.slow
def test_a_dead_worker_stops_the_run_without_failing_cases(tmp_path):
    spec, out = write_spec(tmp_path, n=10), tmp_path / "dead.h5"
    proc = _start(spec, out)
    deadline = time.monotonic() + 60
    while not (journal_dir(out).is_dir() and any(journal_dir(out).glob("*.pkl"))):
        assert time.monotonic() < deadline and proc.poll() is None
        time.sleep(0.02)
    for pid in _children(proc.pid):  # the workers (and multiprocessing's resource tracker), as an OOM killer would
        os.kill(pid, signal.SIGKILL)
    _, stderr = _finish(proc)
    assert proc.returncode == 1 and "a worker process died" in stderr, stderr
    assert "failed" not in set(archive.case_status(out).values())
    assert invoke(["run", spec, "-o", out, "--no-progress"]).exit_code == 0


def test_a_killed_local_worker_is_seen_by_the_pool_itself():
    """check_workers does not wait for the executor, which misses a worker killed while writing its result
    (scripts/worker_killed_mid_result.py: with a 400 MB result killed 0.6 s into returning it, no future
    completed within 10 s, and the interpreter hung at exit)."""
    before = set(multiprocessing.active_children())
    pool = ProcessPool(1)
    try:
        pool.submit(time.sleep, 30)
        workers = set(multiprocessing.active_children()) - before
        assert len(workers) == 1, workers
        pool.check_workers()  # alive: nothing to say
        for worker in workers:
            worker.kill()
            worker.join(30)
        with pytest.raises(BrokenProcessPool, match="ended with exit code -9"):
            pool.check_workers()
    finally:
        pool.abort()


def test_second_writer_is_refused(tmp_path):
    out = tmp_path / "busy.h5"
    with ArchiveLock(out):
        with pytest.raises(ArchiveBusy, match=r"is being written by rollsweep pid \d+"):
            ArchiveLock(out).acquire()
        spec = write_spec(tmp_path, n=2)
        result = invoke(["run", spec, "-o", out])  # flock: another open of the lock file conflicts in-process too
        assert result.exit_code == 2
        assert result.stderr.startswith(f"rollsweep: error: {out} is being written by rollsweep pid {os.getpid()}")
        assert not out.exists()
    assert not lock_path(out).exists()


@pytest.mark.slow
def test_second_writer_is_refused_while_a_sweep_runs(tmp_path):
    spec, out = write_spec(tmp_path, n=8), tmp_path / "busy.h5"
    proc = _start(spec, out)
    try:
        deadline = time.monotonic() + 60
        while not out.exists():
            assert time.monotonic() < deadline and proc.poll() is None
            time.sleep(0.02)
        os.kill(proc.pid, signal.SIGSTOP)  # hold the first writer mid-run, so the second surely meets it
        try:
            second = invoke(["run", spec, "-o", out, "--no-progress"])
        finally:
            os.kill(proc.pid, signal.SIGCONT)
        assert second.exit_code == 2, second.output
        assert f"is being written by rollsweep pid {proc.pid} on" in second.stderr
    finally:
        proc.communicate(timeout=120)
    assert proc.returncode == 0


@pytest.mark.slow
def test_shards_merge_to_the_full_run(tmp_path, reference):
    spec = load_spec(write_spec(tmp_path, n=8))
    parts = []
    for i in range(3):
        report = run_sweep(spec, shard=(i, 3), jobs=1, progress=False, output=tmp_path / f"part{i}.h5")
        assert report.exit_code == 0 and 0 < report.total < 32
        parts.append(tmp_path / f"part{i}.h5")
    assert sum(archive.header(p)["n_cases"] for p in parts) == 32
    result = CliRunner().invoke(main, ["merge", str(tmp_path / "all.h5"), *map(str, parts)])
    assert result.exit_code == 0, result.stderr
    assert "merged 32 cases from 3 parts" in result.output and "0 duplicates, 0 missing" in result.output
    assert export(tmp_path / "all.h5") == reference[1]
    # a gap and a duplicate are reported; the merge is still written, with exit code 1
    result = CliRunner().invoke(main, ["merge", str(tmp_path / "gap.h5"), str(parts[0]), str(parts[0]),
                                       str(parts[1])])
    assert result.exit_code == 1 and "missing: lam=" in result.stderr and "duplicate: lam=" in result.stderr
    # a shard of another spec is refused
    other = load_spec(write_spec(tmp_path, n=3, name="other.yaml"))
    run_sweep(other, shard=(0, 2), jobs=1, progress=False, output=tmp_path / "other0.h5")
    with pytest.raises(ArchiveError, match="comes from another spec"):
        merge_archives(tmp_path / "bad.h5", [parts[0], tmp_path / "other0.h5"])
    assert not (tmp_path / "bad.h5").exists()


def test_shard_default_output_and_shard_mismatch(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    write_spec(tmp_path, n=2)
    result = CliRunner().invoke(main, ["run", "spec.yaml", "--shard", "1/2", "-j", "1", "--no-progress"])
    assert result.exit_code == 0 and (tmp_path / "results" / "small.shard-1-of-2.h5").exists()
    result = CliRunner().invoke(main, ["run", "spec.yaml", "-o", "results/small.shard-1-of-2.h5", "-j", "1"])
    assert result.exit_code == 2 and "holds shard 1/2, the run asks for shard none" in result.stderr


def test_missing_jobqueue_is_refused_before_the_archive_is_touched(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "dask_jobqueue", None)  # as if it were not installed: import fails
    path = write_spec(tmp_path, n=2, extra="dask: {jobqueue: {cluster: SLURMCluster, jobs: 2, cores: 1}}\n")
    result = CliRunner().invoke(main, ["run", str(path), "--executor", "dask", "-o", str(tmp_path / "jq.h5")])
    assert result.exit_code == 2 and "dask.jobqueue: dask needs dask_jobqueue (pip install dask-jobqueue)" in \
        result.stderr
    assert not (tmp_path / "jq.h5").exists() and not lock_path(tmp_path / "jq.h5").exists()


@pytest.mark.slow
def test_dask_local_cluster_gives_the_same_export(tmp_path, reference):
    pytest.importorskip("distributed")
    spec = load_spec(write_spec(tmp_path, n=8))
    report = run_sweep(spec, tmp_path / "dask.h5", executor="dask", jobs=2, progress=False)
    assert report.executor == "dask" and report.workers == 2 and report.exit_code == 0
    assert export(tmp_path / "dask.h5") == reference[1]


def _mpiexec():
    exe = shutil.which("mpiexec")
    if exe is None:
        return None
    try:
        import mpi4py.MPI  # noqa: F401  (needs the MPI library at run time)
    except ImportError:
        return None
    version = subprocess.run([exe, "--version"], capture_output=True, text=True).stdout
    return [exe, "--oversubscribe"] if "Open MPI" in version or "OpenRTE" in version else [exe]


@pytest.mark.slow
def test_mpi_run_gives_the_same_export(tmp_path, reference):
    mpiexec = _mpiexec()
    if mpiexec is None:
        pytest.skip("needs mpiexec and mpi4py (.ci/run installs OpenMPI)")
    spec = write_spec(tmp_path, n=8)
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    out = subprocess.run([*mpiexec, "-n", "3", sys.executable, "-m", "mpi4py.futures", "-m", "rollsweep", "run",
                          str(spec), "-o", str(tmp_path / "mpi.h5"), "--executor", "mpi", "--no-progress"],
                         capture_output=True, text=True, env=env, timeout=300)
    assert out.returncode == 0, out.stderr
    assert "on 2 mpi workers" in out.stdout
    assert export(tmp_path / "mpi.h5") == reference[1]


@pytest.mark.slow
def test_mpi_without_mpiexec_is_refused_in_one_line_instead_of_spawning(tmp_path):
    """A spawned pool hangs on MPIs without MPI_Comm_spawn (Open MPI 4.1 as a singleton did, through SIGTERM)."""
    if _mpiexec() is None:
        pytest.skip("needs mpiexec and mpi4py (.ci/run installs OpenMPI)")
    spec = write_spec(tmp_path, n=2)
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    out = subprocess.run([sys.executable, "-m", "rollsweep", "run", str(spec), "-o", str(tmp_path / "mpi.h5"),
                          "--executor", "mpi", "--no-progress"], capture_output=True, text=True, env=env, timeout=120)
    assert out.returncode == 2 and out.stderr.count("\n") == 1, out.stderr
    assert "mpiexec -n N python -m mpi4py.futures" in out.stderr and not (tmp_path / "mpi.h5").exists()


@pytest.mark.slow
def test_slurm_array_script_runs_shards_that_merge_to_the_full_run(tmp_path, reference):
    """The job-array script, run as SLURM would run its two tasks (environment variables only)."""
    script = Path(__file__).resolve().parents[1] / "scripts" / "slurm_array.sh"
    spec = write_spec(tmp_path, n=8)
    for index in range(2):
        env = dict(os.environ, SLURM_ARRAY_TASK_ID=str(index), SLURM_ARRAY_TASK_MAX="1", SLURM_CPUS_PER_TASK="1",
                   PATH=f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}")
        env.pop("SLURM_ARRAY_TASK_COUNT", None)
        done = subprocess.run(["bash", str(script), str(spec), str(tmp_path / "s")], env=env, capture_output=True,
                              text=True)
        assert done.returncode == 0, done.stderr
    parts = [tmp_path / f"s.shard-{i}-of-2.h5" for i in range(2)]
    assert merge_archives(tmp_path / "s.h5", parts).missing == []
    assert export(tmp_path / "s.h5") == reference[1]


def test_run_counts_and_info_lists_the_cases_that_missed_the_tolerance(tmp_path):
    spec = tmp_path / "miss.yaml"
    spec.write_text("name: miss\ngrid: {lam: [1], k: 0.001, W: [0.1], V0: [0.5, 1]}\n"
                    "solver: {tol: 1e-3, N: 64, L: 16}\n")  # a coarse hand-set mesh: estimates above tol
    out = tmp_path / "miss.h5"
    ran = invoke(["run", spec, "-o", out, "-j", "1", "--no-progress"])
    assert ran.exit_code == 0 and "accuracy: 2 of the 2 ok cases missed the tolerance" in ran.stderr
    info = invoke(["info", out])
    assert "accuracy  0 of 2 ok cases met the tolerance" in info.stdout
    assert info.stdout.count("missed    lam=1;k=0.001;W=0.1;V0=") == 2 and "F_T* = " in info.stdout


def test_the_table_variables_carry_long_names_and_units_for_xarray(small):
    xr = pytest.importorskip("xarray")
    pytest.importorskip("h5netcdf")
    with xr.open_dataset(small, engine="h5netcdf") as ds:
        assert ds.FT_star.attrs["units"] == "1" and "friction" in ds.FT_star.attrs["long_name"]
        assert ds.lam.attrs["long_name"].startswith("Maugis-Tabor") and ds.seconds.attrs["units"] == "s"


def test_a_spec_of_another_name_is_refused_on_an_archive(tmp_path, small):
    other = tmp_path / "other.yaml"
    other.write_text(SPEC.format(n=2).replace("name: small", "name: other"))
    result = invoke(["run", other, "-o", small, "--no-progress"])
    assert result.exit_code == 2 and "holds the sweep 'small'; the spec is 'other'" in result.stderr


def test_fit_alpha_on_an_archive_being_written_points_to_no_store(tmp_path, small):
    with ArchiveLock(small):
        result = invoke(["fit-alpha", small, "--no-exact"])
    assert result.exit_code == 2 and "--no-store fits without writing" in result.stderr
    assert "another archive (-o)" not in result.stderr
