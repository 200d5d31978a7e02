"""The SLURM job-array scripts and dask-jobqueue on a real SLURM (``scripts/slurm_local.sh start``).

Skipped, not failed, where no SLURM answers (``sinfo`` missing or no idle
node).  ``.ci/run`` starts a one-node SLURM on the CI machine before the tests.
Every comparison is with a local run of the same spec: the exports must be
equal (wall times left out), since warm-start chains are cut by the spec alone.
"""
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest
from conftest import export

from rollsweep.sweeps import archive
from rollsweep.sweeps.driver import run_sweep
from rollsweep.sweeps.journal import journal_dir
from rollsweep.sweeps.spec import load_spec

SCRIPTS = Path(__file__).resolve().parents[1] / "scripts"
BIN = Path(sys.executable).parent


def _slurm_up():
    if shutil.which("sinfo") is None or shutil.which("sbatch") is None:
        return False
    try:
        states = subprocess.run(["sinfo", "-h", "-o", "%t"], capture_output=True, text=True, timeout=20).stdout
    except (OSError, subprocess.SubprocessError):
        return False
    return any(s.strip().rstrip("*") in ("idle", "mix", "alloc") for s in states.split())


pytestmark = [pytest.mark.slurm, pytest.mark.slow,
              pytest.mark.skipif(not _slurm_up(), reason="no SLURM here (scripts/slurm_local.sh start starts one)")]

SMALL = """
name: slurm-small
grid:
  lam: [0.5, 1]
  k: 0.01
  W: [0.5, -0.1]
  V0: {logspace: [-1, 1, 3]}
solver: {tol: 1e-3}
store: {fields: [P, U]}
"""

#: 240 cases at tol 1e-5: about 45 s a shard of two at -j 1, long enough to be stopped part-way
LONG = """
name: slurm-long
grid:
  lam: [2, 3]
  k: 0.001
  W: [0.1, -0.1]
  V0: {logspace: [-3, 3, 60]}
solver: {tol: 1e-5}
"""


def _env():
    env = dict(os.environ, PATH=f"{BIN}{os.pathsep}{os.environ.get('PATH', '')}",
               ROLLSWEEP=str(BIN / "rollsweep"), OMP_NUM_THREADS="1")
    return env


def _run(args, cwd, check=True):
    out = subprocess.run([str(a) for a in args], cwd=cwd, env=_env(), capture_output=True, text=True, timeout=120)
    if check and out.returncode != 0:
        raise AssertionError(f"{args}: exit {out.returncode}\n{out.stdout}\n{out.stderr}")
    return out


def _job_ids(text):
    """Job ids in the output of slurm_sweep.sh ('array job 12 (3 shards), merge job 13 -> ...')."""
    words = text.replace(",", " ").split()
    return [int(words[i + 1]) for i, w in enumerate(words[:-1]) if w == "job" and words[i + 1].isdigit()]


def _wait(job, timeout=600):
    """Wait until no task of ``job`` is pending or running; returns the job states seen by scontrol."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if not subprocess.run(["squeue", "-h", "-j", str(job)], capture_output=True, text=True).stdout.strip():
            break
        time.sleep(1)
    else:
        raise AssertionError(f"job {job} still queued after {timeout} s")
    shown = subprocess.run(["scontrol", "show", "job", str(job)], capture_output=True, text=True).stdout
    return [w.split("=", 1)[1] for w in shown.split() if w.startswith("JobState=")]


def _local(tmp_path, text, name):
    spec_path = tmp_path / f"{name}.yaml"
    spec_path.write_text(text)
    out = tmp_path / f"{name}-local.h5"
    run_sweep(load_spec(spec_path), out, jobs=2, progress=False)
    return spec_path, export(out)


def test_array_of_three_shards_and_the_merge_equal_a_local_run(tmp_path):
    """`slurm_sweep.sh SPEC 3 PREFIX` with no options: runs on a 2-CPU node, shards balanced, merge equal."""
    spec_path, local = _local(tmp_path, SMALL, "small")
    submitted = _run([SCRIPTS / "slurm_sweep.sh", spec_path, 3, tmp_path / "out" / "x"], cwd=tmp_path)
    array, merge = _job_ids(submitted.stdout)
    _wait(array)
    assert _wait(merge) == ["COMPLETED"]
    sizes = [archive.header(tmp_path / "out" / f"x.shard-{i}-of-3.h5")["n_cases"] for i in range(3)]
    assert sizes == [4, 4, 4]
    assert export(tmp_path / "out" / "x.h5") == local


def test_tasks_stopped_by_scancel_and_by_their_time_limit_resume_and_merge_equal(tmp_path):
    """Shard 0 is cancelled part-way, shard 1 runs into its time limit; resubmitted, both finish."""
    spec_path, local = _local(tmp_path, LONG, "long")
    prefix = tmp_path / "out" / "y"
    prefix.parent.mkdir()
    parts = [Path(f"{prefix}.shard-{i}-of-2.h5") for i in range(2)]
    # --time=1: one minute, with SIGTERM asked for 45 s before the limit (the script's own 60 s would come
    # at once); slurmctld sends it at its next look, 15-30 s in
    def submit(*options):
        return _run(["sbatch", "--parsable", *options, f"--output={prefix.parent}/first-%A_%a.out",
                     SCRIPTS / "slurm_array.sh", spec_path, prefix, 2], cwd=tmp_path).stdout.strip()

    cancelled = submit("--array=0")
    limited = submit("--array=1", "--time=1", "--signal=B:TERM@45")
    deadline = time.monotonic() + 300
    while not (journal_dir(parts[0]).is_dir() and any(journal_dir(parts[0]).glob("*.pkl"))):
        assert time.monotonic() < deadline, "shard 0 never finished a segment"
        time.sleep(0.2)
    _run(["scancel", cancelled], cwd=tmp_path)
    assert _wait(int(cancelled)) == ["CANCELLED"]
    assert _wait(int(limited)) in (["TIMEOUT"], ["FAILED"], ["CANCELLED"])  # stopped, whichever signal came first
    # each stopped part-way with its finished cases committed (a task stopped before rollsweep had
    # created its archive has none: the resubmission does it all)
    done = [archive.header(part)["n_cases"] if part.exists() else 0 for part in parts]
    for part in filter(Path.exists, parts):
        assert archive.runs(part)[-1]["status"] == "interrupted"
        assert not journal_dir(part).exists()
    assert 0 < done[0] < 120 and done[1] < 120, done
    merged = _run([BIN / "rollsweep", "merge", f"{prefix}.h5", *parts], cwd=tmp_path, check=False)
    assert merged.returncode == 1, merged.stderr
    assert merged.stderr.count("unfinished part:") + merged.stderr.count("missing part:") == 2, merged.stderr
    again = _run(["sbatch", "--parsable", "--array=0-1", f"--output={prefix.parent}/again-%A_%a.out",
                  SCRIPTS / "slurm_array.sh", spec_path, prefix, 2], cwd=tmp_path).stdout.strip()
    assert set(_wait(int(again))) == {"COMPLETED"}
    _run([BIN / "rollsweep", "merge", "--overwrite", f"{prefix}.h5", *parts], cwd=tmp_path)
    assert export(f"{prefix}.h5") == local


def test_a_dask_jobqueue_sweep_starts_its_workers_as_slurm_jobs_and_equals_a_process_pool_run(tmp_path):
    pytest.importorskip("dask_jobqueue")
    spec_path, local = _local(tmp_path, SMALL, "small")
    logs = tmp_path / "dask-logs"
    jobqueue = (f"dask:\n  jobqueue: {{cluster: SLURMCluster, jobs: 2, cores: 1, processes: 1, memory: 1GB, "
                f"walltime: '00:10:00', log_directory: '{logs}'}}\n")
    spec_path.write_text(SMALL + jobqueue)
    out = _run([BIN / "rollsweep", "run", spec_path, "-o", tmp_path / "dask.h5", "--executor", "dask",
                "--no-progress"], cwd=tmp_path)
    assert "dask worker" in out.stdout
    workers = sorted(logs.glob("dask-worker-*.err"))  # one log per SLURM job that ran a worker
    assert workers and "Start worker" in workers[0].read_text()
    assert export(tmp_path / "dask.h5") == local
