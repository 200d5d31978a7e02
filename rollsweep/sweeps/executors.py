"""Where the segments of a sweep run: local processes, Dask, or MPI.

Each executor is a thin adapter over an existing engine that hands out
:class:`concurrent.futures.Future` objects; the sweep driver
(:mod:`rollsweep.sweeps.driver`) only calls ``submit``, ``check_workers``, ``abort`` and ``close`` and
reads ``workers``.  Workers never touch the archive: they return results, and
the parent is the single writer.

=========  ==================================================================
process    :class:`concurrent.futures.ProcessPoolExecutor` (spawned workers);
           ``jobs = 1`` solves in the parent process
dask       :class:`distributed.Client` on a scheduler address, a
           ``dask_jobqueue`` cluster from the spec, or a ``LocalCluster``
mpi        :class:`mpi4py.futures.MPIPoolExecutor`; launched as
           ``mpiexec -n N python -m mpi4py.futures -m rollsweep run ...``
           it uses the N - 1 other ranks (a run with no other ranks is
           refused: spawning them hangs on many MPIs)
=========  ==================================================================

BLAS threads are pinned to one per worker by the task itself
(:func:`rollsweep.sweeps.tasks.run_segment`), whatever started the worker.
"""
from __future__ import annotations

import concurrent.futures as cf
import multiprocessing
import os
import signal
import socket
import time
from concurrent.futures.process import BrokenProcessPool
from multiprocessing import connection as mp_connection

from ..errors import InputError
from ..logs import log_to_stderr, stderr_logging


def default_jobs():
    """All the cores this process may use."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        return os.cpu_count() or 1


def _ignore_stop_signals():
    """Worker initializer: Ctrl-C and SIGTERM reach the whole process group, but stopping is the
    parent's to handle (it commits what finished, then kills the workers)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)


def _logging_like_the_parent(logging_to_stderr, fn, *args):
    """Run the task ``fn(*args)`` in a worker that logs as its parent does.

    ``logging_to_stderr`` is the parent's (level, started) from :func:`rollsweep.logs.stderr_logging`
    (under ``rollsweep -v``; None otherwise).  The worker then logs on its own stderr, its lines on the
    parent's clock and named by its host and pid: the terminal for local processes and for MPI ranks
    (mpiexec forwards their stderr), the job's log file for a Dask worker started as a batch job.
    """
    if logging_to_stderr is not None:
        log_to_stderr(*logging_to_stderr, label=f"worker {socket.gethostname()}:{os.getpid()}")
    return fn(*args)


class SerialPool:
    """Runs each task in the calling process at submission (``-j 1``)."""

    name = "process"
    workers = 1
    #: tasks run in the parent, so they can be asked to stop between cases
    in_process = True

    def submit(self, fn, *args):
        future = cf.Future()
        try:
            future.set_result(fn(*args))
        except Exception as exc:
            future.set_exception(exc)
        return future

    def abort(self):
        pass

    def close(self):
        pass

    def check_workers(self):
        pass


def _has_ended(process):
    """True once ``process`` has ended, whichever thread reaps it.

    Its exit code alone can stay None: when the executor's manager thread
    reaps the worker at the same moment, the caller's own ``waitpid`` finds
    no child and returns nothing (seen in half the runs of the dead-worker
    test).  The sentinel becomes readable when the process ends, whoever
    waits for it.
    """
    try:
        return process.exitcode is not None or bool(mp_connection.wait([process.sentinel], timeout=0))
    except ValueError:  # closed by the executor: it has been joined
        return True


def _exit_code(process, patience=1.0):
    """The exit code of an ended ``process``, once the thread that reaped it has recorded it (None after
    ``patience`` seconds)."""
    deadline = time.monotonic() + patience
    try:
        while process.exitcode is None and time.monotonic() < deadline:
            time.sleep(0.01)
        return process.exitcode
    except ValueError:  # closed by the executor meanwhile
        return None


class ProcessPool:
    """Local worker processes (spawned, so each starts with a clean BLAS)."""

    name = "process"
    in_process = False

    def __init__(self, jobs):
        self.workers = jobs
        self._executor = cf.ProcessPoolExecutor(max_workers=jobs, mp_context=multiprocessing.get_context("spawn"),
                                                initializer=_ignore_stop_signals)
        #: the worker processes its submits have spawned (:meth:`check_workers`)
        self._seen = set()

    def submit(self, fn, *args):
        """Submit a task; the pool may spawn a worker for it, with the stop signals blocked.

        A worker inherits the signal mask of the thread that spawns it.  Ctrl-C
        or SIGTERM sent to the process group while a new worker is still
        importing (before :func:`_ignore_stop_signals` runs) then stays pending
        in it and is discarded when the initializer ignores it; unblocked, it
        killed the worker with a KeyboardInterrupt traceback on stderr.  The
        parent receives a signal sent meanwhile as soon as the mask is restored.
        """
        if not hasattr(signal, "pthread_sigmask"):  # not POSIX
            return self._submit(fn, *args)
        previous = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT, signal.SIGTERM})
        try:
            return self._submit(fn, *args)
        finally:
            signal.pthread_sigmask(signal.SIG_SETMASK, previous)

    def _submit(self, fn, *args):
        before = set(multiprocessing.active_children())
        future = self._executor.submit(_logging_like_the_parent, stderr_logging(), fn, *args)
        # the pool spawns its workers in submit; other children of this process are not its workers
        self._seen.update(set(multiprocessing.active_children()) - before)
        return future

    def abort(self):
        """Stop now: drop queued tasks and kill the workers (their cases are in flight, not lost).

        The workers are killed before and after the shutdown: one spawned in
        between (the pool starts them on demand) would otherwise run a queued
        task to its end before the interpreter can exit.
        """
        writer = self._results_writer()  # (shutdown drops the executor's reference to it)
        for child in multiprocessing.active_children():
            child.kill()
        self._executor.shutdown(wait=False, cancel_futures=True)
        for child in multiprocessing.active_children():
            child.kill()
        if writer is not None:
            writer.close()

    def close(self):
        self._executor.shutdown(wait=True)

    def check_workers(self):
        """Raise BrokenProcessPool if a worker has died.

        The executor sees a dead worker by itself, except one killed while it
        was writing a result: the executor's manager thread then waits for the
        rest of that message for ever (this process holds the pipe's write end
        too), and no future completes.  That hung a run whose workers were
        killed (tests/test_sweep.py, the dead-worker test, once in CI: the
        manager thread in ``Connection._recv``).
        """
        dead = [p for p in self._seen if _has_ended(p)]
        if dead:
            raise BrokenProcessPool(f"worker pid {dead[0].pid} ended with exit code {_exit_code(dead[0])}")

    def _results_writer(self):
        """This process's write end of the executor's results pipe, or None.

        :meth:`abort` closes it once the workers are dead, so that a manager
        thread blocked in a half-written result reads EOF, marks the pool
        broken and ends.  Otherwise the interpreter would hang at exit, since
        it joins that thread.  The attribute is private to CPython's executor,
        hence the guard.
        """
        return getattr(getattr(self._executor, "_result_queue", None), "_writer", None)


class DaskPool:
    """A ``distributed`` client; the futures come from ``Client.get_executor``."""

    name = "dask"
    in_process = False

    def __init__(self, jobs, scheduler=None, jobqueue=None):
        from distributed import Client, LocalCluster

        self._cluster = None
        if scheduler:
            self._client = Client(scheduler)
        else:
            if jobqueue:
                self._cluster = _jobqueue_cluster(jobqueue)
            else:
                self._cluster = LocalCluster(n_workers=jobs, threads_per_worker=1, processes=True,
                                             dashboard_address=None)
            self._client = Client(self._cluster)
        if jobqueue:
            self._client.wait_for_workers(1)
        self.workers = max(1, len(self._client.scheduler_info().get("workers", {})) or jobs)
        self._executor = self._client.get_executor(pure=False)

    def submit(self, fn, *args):
        return self._executor.submit(_logging_like_the_parent, stderr_logging(), fn, *args)

    def abort(self):
        self._executor.shutdown(wait=False)
        self.close()

    def close(self):
        self._client.close()
        if self._cluster is not None:
            self._cluster.close()

    def check_workers(self):
        """Nothing to check here: the engine reports lost workers itself."""


def _jobqueue_cluster(options):
    import dask_jobqueue

    options = dict(options)
    cls = getattr(dask_jobqueue, options.pop("cluster"))
    jobs = options.pop("jobs")
    cluster = cls(**options)
    cluster.scale(jobs=jobs)
    return cluster


class MpiPool:
    """``mpi4py.futures``: the other ranks of ``mpiexec -n N python -m mpi4py.futures``."""

    name = "mpi"
    in_process = False

    def __init__(self, jobs):
        from mpi4py.futures import MPIPoolExecutor

        # the workers are the other ranks of the world under `python -m mpi4py.futures` (mpiexec -n sets
        # their number, not ``jobs``); check_available refuses a run with no other ranks rather than spawn them
        self._executor = MPIPoolExecutor()
        self.workers = self._executor.num_workers

    def submit(self, fn, *args):
        return self._executor.submit(_logging_like_the_parent, stderr_logging(), fn, *args)

    def abort(self):
        self._executor.shutdown(wait=False, cancel_futures=True)

    def close(self):
        self._executor.shutdown(wait=True)

    def check_workers(self):
        """Nothing to check here: the engine reports lost workers itself."""


EXECUTORS = ("process", "dask", "mpi")
#: the modules each executor needs, with the way to get them.
REQUIREMENTS = {"dask": [("distributed", "pip install \"rollsweep[cluster]\"")],
                "mpi": [("mpi4py.futures", "pip install \"rollsweep[cluster]\" and an MPI library")]}


def check_available(executor, dask_options=None):
    """Raise InputError naming what is missing before a run touches its archive."""
    import importlib

    if executor not in EXECUTORS:
        raise InputError("--executor", f"unknown executor {executor!r} (expected one of {', '.join(EXECUTORS)})")
    needs = list(REQUIREMENTS.get(executor, []))
    if executor == "dask" and (dask_options or {}).get("jobqueue"):
        needs.append(("dask_jobqueue", "pip install dask-jobqueue"))
    for module, how in needs + ([("mpi4py.MPI", "")] if executor == "mpi" else []):
        try:
            importlib.import_module(module)
        except ImportError as exc:
            where = "dask.jobqueue" if module == "dask_jobqueue" else "--executor"
            raise InputError(where, f"{executor} needs {module.split('.')[0]} ({how}): {exc}") from None
        except (RuntimeError, OSError) as exc:  # mpi4py is there but cannot load an MPI library
            raise InputError("--executor", f"mpi needs an MPI library that mpi4py can load (install OpenMPI or "
                                           f"MPICH): {' '.join(str(exc).split())}") from None
    if executor == "mpi":
        _check_launched_by_mpiexec()


#: how the mpi executor is launched: the pool is the other ranks of the MPI world.
MPI_LAUNCH = "mpiexec -n N python -m mpi4py.futures -m rollsweep run SPEC --executor mpi"


def _check_launched_by_mpiexec():
    """Refuse an MPI run that would have to spawn its workers.

    Outside ``python -m mpi4py.futures`` under mpiexec, MPIPoolExecutor spawns
    the workers with MPI_Comm_spawn; many MPI installations and clusters do
    not support it, and where they do not, the spawn hangs without an error
    (measured: Open MPI 4.1 as a singleton, for minutes and through SIGTERM).
    """
    from mpi4py import MPI

    if MPI.COMM_WORLD.Get_size() < 2:
        raise InputError("--executor", f"mpi needs ranks to run on: launch it as '{MPI_LAUNCH}' (N >= 2; "
                                       "rank 0 runs the sweep, the others solve)")


def open_pool(executor, jobs, scheduler=None, dask_options=None):
    """The pool of ``executor`` (one of :data:`EXECUTORS`) with ``jobs`` workers.

    Raises InputError (:func:`check_available`) for an unknown executor or a missing package.
    """
    dask_options = dask_options or {}
    check_available(executor, dask_options)
    if executor == "process":
        return SerialPool() if jobs == 1 else ProcessPool(jobs)
    if executor == "dask":
        return DaskPool(jobs, scheduler or dask_options.get("scheduler"), dask_options.get("jobqueue"))
    return MpiPool(jobs)
