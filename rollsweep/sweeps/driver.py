"""Run a sweep into its archive: plan, dispatch, stage, commit, resume.

:func:`run_sweep` is the whole of ``rollsweep run``.  Its order of work:

1. check the archive, if there is one, against the spec (same settings, same
   shard) without touching it;
2. take the archive's lock, commit what a killed run left in the journal,
   create the archive if it does not exist;
3. plan: the segments (:mod:`rollsweep.sweeps.tasks`) holding a case not yet archived
   (or failed, with ``retry_failed``), longest first;
4. dispatch them to the executor's workers, a few ahead of the free workers;
   stage each finished segment in the journal at once and commit the journal
   to the archive every few seconds (more rarely as the archive grows, so
   that copying it stays a small part of the run);
5. on Ctrl-C or SIGTERM stop the workers, commit what finished and mark the
   run interrupted (:func:`_stop_requests`); the next run resumes where this
   one stopped.
"""
from __future__ import annotations

import concurrent.futures as cf
import signal
import sys
import threading
import time
from collections import deque
from concurrent.futures import BrokenExecutor
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import ArchiveError, InputError
from . import archive
from .executors import check_available, default_jobs, open_pool
from .journal import ArchiveLock, Journal
from .tasks import SEGMENT_CASES, balanced_order, failed_record, run_segment, segments
from .tasks import shard as shard_segments

#: shortest time between two commits of the journal, in seconds.
MIN_COMMIT_INTERVAL = 2.0
#: a commit may take at most this fraction of the time between commits.
COMMIT_SHARE = 0.05


@dataclass
class SweepReport:
    """What a run did.

    Attributes
    ----------
    total : int
        Cases of the spec (of this shard).
    archived : int
        Cases already archived (and not retried) before the run.
    ran, ok, failed : int
        Cases solved by this run, by status.
    interrupted : bool
        Stopped by Ctrl-C or SIGTERM; the archive is resumable.
    failures : list of (key, reason)
        The failed cases of this run.
    missed : list of (key, reason)
        The cases of this run that converged but missed the requested accuracy.
    not_ok : int
        Cases of the spec (of this shard) not archived as ok after the run.
    archive_seconds : float
        Time the parent spent staging results in the journal and committing them.
    commits : int
    error : str
        Why the run stopped early without being asked to (a worker process died).
    """

    name: str
    output: str
    total: int
    archived: int = 0
    ran: int = 0
    ok: int = 0
    failed: int = 0
    interrupted: bool = False
    seconds: float = 0.0
    executor: str = ""
    workers: int = 0
    failures: list = field(default_factory=list)
    missed: list = field(default_factory=list)
    not_ok: int = 0
    archive_seconds: float = 0.0
    commits: int = 0
    error: str = ""

    @property
    def exit_code(self):
        """0 if every case of the spec is archived ok, 130 if interrupted, 1 otherwise."""
        if self.error:
            return 1
        if self.interrupted:
            return 130
        return 0 if self.not_ok == 0 else 1


def parse_shard(text, where="--shard"):
    """``"I/N"`` (0 <= I < N) as (I, N)."""
    try:
        index, count = (int(part) for part in str(text).split("/"))
    except ValueError:
        raise InputError(where, f"expected I/N with integers 0 <= I < N, got {text!r}") from None
    if count < 1 or not 0 <= index < count:
        raise InputError(where, f"expected I/N with 0 <= I < N, got {text!r}")
    return index, count


def output_path(spec, output=None, shard=None):
    """The archive of a run: ``output`` or the spec's, with ``.shard-I-of-N`` for a shard."""
    if output is not None:
        return Path(output)
    path = Path(spec.output)
    if shard is not None:
        path = path.with_name(f"{path.stem}.shard-{shard[0]}-of-{shard[1]}{path.suffix}")
    return path


def shard_label(shard):
    return "" if shard is None else f"{shard[0]}/{shard[1]}"


def check_archive(path, spec, shard=None):
    """Refuse an existing archive whose settings or shard conflict with the spec (read-only)."""
    if not path.exists():
        return None
    if path.is_dir():
        raise InputError("--output", f"{path} is a directory")
    head = archive.header(path)
    if head["kind"] != spec.settings.kind:
        raise ArchiveError(f"{path} holds a {head['kind']} sweep; the spec is a {spec.settings.kind} sweep")
    if head["settings_sha256"] != spec.settings.fingerprint:
        diff = "; ".join(spec.settings.differences(head["settings"]))
        raise ArchiveError(f"{path} was computed with other settings ({diff}); a spec may only add cases "
                           "to an archive: change it back or write to another archive (-o)")
    if head["name"] != spec.name:
        raise ArchiveError(f"{path} holds the sweep {head['name']!r}; the spec is {spec.name!r}: give it the same "
                           "name to add its cases there, or write to another archive (-o)")
    if head["shard"] != shard_label(shard):
        raise ArchiveError(f"{path} holds shard {head['shard'] or 'none (a full run)'}, "
                           f"the run asks for shard {shard_label(shard) or 'none'}")
    return head


def segments_of(spec, shard=None, segment_cases=SEGMENT_CASES):
    """The segments of ``spec`` in shard ``shard`` (all of them without one)."""
    segs = segments(spec.cases, segment_cases)
    return segs if shard is None else shard_segments(segs, *shard)


def plan(spec, status, shard=None, retry_failed=False, segment_cases=SEGMENT_CASES):
    """The segments to run, each with the keys of its cases already archived (to skip).

    Returns
    -------
    todo : list of (Segment, frozenset)
    cases : list of Case
        Every case of the spec in this shard.
    """
    segs = segments_of(spec, shard, segment_cases)
    keep = {"ok", "failed"} if not retry_failed else {"ok"}
    todo = []
    for seg in balanced_order(segs):
        skip = frozenset(c.key for c in seg.cases if status.get(c.key) in keep)
        if len(skip) < len(seg.cases):
            todo.append((seg, skip))
    return todo, [c for seg in segs for c in seg.cases]


def run_sweep(spec, output=None, executor="process", jobs=None, shard=None, retry_failed=False,
              progress=True, scheduler=None, command="", segment_cases=SEGMENT_CASES, time_limit=None):
    """Run ``spec`` into its archive (see the module docstring); returns a :class:`SweepReport`.

    ``time_limit`` (seconds, or None) bounds each case's wall-clock time (:mod:`rollsweep.timelimit`): a
    case past it is archived as failed with that reason, and the run's entry records the limit.

    ``segment_cases`` (the length of the warm-start segments) is for benchmarks:
    1 solves every case cold.  Runs into one archive must use one value, or a
    resumed sweep differs from an uninterrupted one within the tolerance.
    """
    t0 = time.perf_counter()
    path = output_path(spec, output, shard)
    check_archive(path, spec, shard)
    check_available(executor, spec.dask)
    jobs = jobs or default_jobs()
    with ArchiveLock(path), _stop_requests() as stop:
        journal = Journal(path)
        if not path.exists():
            archive.create(path, spec, shard_label(shard))
        _commit_journal(path, journal)
        status = archive.case_status(path)
        todo, cases = plan(spec, status, shard, retry_failed, segment_cases)
        report = SweepReport(spec.name, str(path), len(cases))
        report.archived = len(cases) - sum(len(seg.cases) - len(skip) for seg, skip in todo)
        run_name = archive.next_run_name(path)
        started = archive.now_iso()
        run = {"index": int(run_name), "started": started, "ended": "", "status": "running", "command": command,
               "executor": executor, "spec": spec.text, "spec_sha256": spec.fingerprint, "shard": shard_label(shard),
               **({"time_limit": float(time_limit)} if time_limit is not None else {}), **archive.provenance()}
        root = {"spec": spec.text, "spec_source": spec.source, "spec_sha256": spec.fingerprint,
                "started": started, "ended": ""}
        # a run still marked running while we hold the lock was killed (kill -9, node failure)
        killed = [(f"{int(r['index']):04d}", dict(r, status="killed")) for r in archive.runs(path)
                  if r.get("status") == "running" and r.get("index")]
        if todo:  # a run with nothing to do leaves no run entry
            archive.commit(path, runs=killed + [(run_name, run)], root=root)
            _dispatch(spec, path, journal, todo, report, run_name, run, executor, jobs, scheduler, progress, stop,
                      time_limit)
            run.update(ended=archive.now_iso(), status="interrupted" if report.interrupted else "complete",
                       workers=report.workers, cases_run=report.ran, ok=report.ok, failed=report.failed)
            _commit_journal(path, journal, run=(run_name, run), root={"ended": run["ended"]}, report=report)
        elif killed:
            archive.commit(path, runs=killed)
        tick = time.perf_counter()
        archive.compact(path)  # one self-contained file again (the parts folded in)
        report.archive_seconds += time.perf_counter() - tick
        journal.remove()
        status = archive.case_status(path)
        report.not_ok = sum(1 for c in cases if status.get(c.key) != "ok")
    report.seconds = time.perf_counter() - t0
    return report


def _dispatch(spec, path, journal, todo, report, run_name, run, executor, jobs, scheduler, progress, stop,
              time_limit=None):
    from tqdm import tqdm

    queue = deque(todo)
    pending = {}
    last_commit, interval = time.monotonic(), MIN_COMMIT_INTERVAL
    bar = tqdm(total=sum(len(seg.cases) - len(skip) for seg, skip in todo), unit="case", desc=spec.name,
               disable=not progress, dynamic_ncols=True, smoothing=0.05)
    pool = None
    try:
        pool = open_pool(executor, jobs, scheduler, spec.dask)
        report.executor, report.workers = pool.name, pool.workers
        ahead = 1 if pool.workers == 1 else pool.workers + 2

        # a task in this process stops between cases when asked; its finished cases are kept
        extra = (stop.is_set if pool.in_process else None, time_limit)
        started = time.time()

        def show_progress():
            journal.write_progress(run=run_name, started=started, total=bar.total, done=report.ran,
                                   failed=report.failed, workers=pool.workers,
                                   running=sum(len(seg.cases) - len(skip) for seg, skip in pending.values()))

        def fill():
            while queue and len(pending) < ahead and not stop.is_set():
                seg, skip = queue.popleft()
                pending[pool.submit(run_segment, seg, spec.settings, skip, *extra)] = (seg, skip)

        def harvest(done):
            for future in done:
                seg, skip = pending.pop(future)
                records = _records_of(future, seg, skip, stop)
                if not records:  # in flight when the run was stopped: not done, not failed
                    continue
                tick = time.perf_counter()
                journal.write(records)
                report.archive_seconds += time.perf_counter() - tick
                _tally(report, records)
                bar.update(len(records))
                bar.set_postfix(failed=report.failed, refresh=False)
                show_progress()

        fill()
        show_progress()
        while pending and not stop.is_set():
            done, _ = cf.wait(pending, timeout=0.2, return_when=cf.FIRST_COMPLETED)
            if not done:
                pool.check_workers()  # a worker killed while writing its result completes no future
            harvest(done)
            if time.monotonic() - last_commit >= interval:
                took = _commit_journal(path, journal, run=(run_name, dict(run, cases_run=report.ran)), report=report)
                last_commit = time.monotonic()
                interval = max(MIN_COMMIT_INTERVAL, took / COMMIT_SHARE)
            if not stop.is_set():
                fill()
        if stop.is_set():
            report.interrupted = True
            harvest([f for f in pending if f.done() and not f.cancelled()])
            pool.abort()
        else:
            pool.close()
    except KeyboardInterrupt:  # a second Ctrl-C, or one while the pool starts
        report.interrupted = True
        if pool is not None:
            pool.abort()
    except BrokenExecutor as exc:  # a worker died (killed, out of memory): stop; a rerun resumes
        report.interrupted = True
        report.error = f"a worker process died ({type(exc).__name__}: {exc}); rerun to resume"
        pool.abort()
    finally:
        bar.close()


def _records_of(future, seg, skip, stop):
    """The records of a finished segment; None if it did not finish because the run is stopping.

    A broken pool (a worker process died) is raised: the cases of every queued
    segment would fail with it, though none of them is at fault.  Any other
    error of a task fails that segment's cases with the reason; the sweep goes on.
    """
    try:
        return future.result()
    except cf.CancelledError:
        return None
    except BrokenExecutor:
        if stop.is_set():
            return None
        raise
    except Exception as exc:
        if stop.is_set():
            return None
        reason = f"worker failure ({type(exc).__name__}): {exc}"
        return [failed_record(c, reason) for c in seg.cases if c.key not in skip]


def _tally(report, records):
    for r in records:
        report.ran += 1
        if r.status == "ok":
            report.ok += 1
            if r.scalars.get("accuracy_met") is False:
                report.missed.append((r.key, r.reason))
        else:
            report.failed += 1
            report.failures.append((r.key, r.reason))


def _commit_journal(path, journal, run=None, root=None, report=None):
    """Commit what the journal holds (and run/root attributes); returns the seconds it took.

    With ``report``, the time and the commit are added to its archive accounting.
    """
    tick = time.perf_counter()
    files, records = journal.pending()
    if records or run or root:
        archive.commit(path, records, runs=[run] if run else [], root=root)
    journal.discard(files)
    took = time.perf_counter() - tick
    if report is not None:
        report.archive_seconds += took
        report.commits += 1
    return took


@contextmanager
def _stop_requests():
    """Ctrl-C or SIGTERM (a batch system's wall-time kill) asks the run to stop cleanly.

    The signal only sets an event that the dispatch loop polls: an exception
    raised by the handler could land anywhere, even in a garbage-collector
    callback that swallows it.  A second Ctrl-C raises KeyboardInterrupt.
    """
    from tqdm import tqdm

    stop = threading.Event()
    if threading.current_thread() is not threading.main_thread():
        yield stop
        return

    def handler(signum, frame):
        if stop.is_set() and signum == signal.SIGINT:
            raise KeyboardInterrupt
        stop.set()
        # tqdm.write: on its own line, above a progress bar if one is drawn (imported outside the handler)
        tqdm.write("rollsweep: stopping: committing the finished cases (Ctrl-C again to stop at once)",
                   file=sys.stderr)

    previous = {sig: signal.signal(sig, handler) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield stop
    finally:
        for sig, old in previous.items():
            signal.signal(sig, old)
