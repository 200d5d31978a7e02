"""Durable staging of finished cases, and the single-writer lock of an archive.

The parent of a sweep writes every finished segment to the journal at once
(one pickle per segment, written to a temporary name and renamed, so a file
in the journal is always whole), and commits the journal to the archive from
time to time (:func:`rollsweep.sweeps.archive.commit`).  After a crash the next run
commits what the journal holds before doing anything else, so a kill -9
loses only the cases in flight.

The lock is an advisory ``flock`` on ``<archive>.lock``: the kernel releases
it when its holder dies, however it dies, so a stale lock never blocks a
resumed run.
"""
from __future__ import annotations

import fcntl
import json
import os
import pickle
import platform
import time
from pathlib import Path

from ..errors import ArchiveBusy


def journal_dir(archive):
    archive = Path(archive)
    return archive.with_name(archive.name + ".journal")


def lock_path(archive):
    archive = Path(archive)
    return archive.with_name(archive.name + ".lock")


class ArchiveLock:
    """Exclusive right to write an archive; raises :class:`ArchiveBusy` if another process holds it."""

    def __init__(self, archive):
        self.archive = Path(archive)
        self.path = lock_path(archive)
        self._fd = None

    def acquire(self):
        self.path.parent.mkdir(parents=True, exist_ok=True)
        while True:
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                holder = os.pread(fd, 200, 0).decode(errors="replace").strip() or "another process"
                os.close(fd)
                raise ArchiveBusy(f"{self.archive} is being written by {holder}; wait for it to finish "
                                  "or write to another archive (-o)") from None
            # the holder may have removed the file between our open and our lock: lock the file on disk
            try:
                same = os.stat(self.path).st_ino == os.fstat(fd).st_ino
            except FileNotFoundError:
                same = False
            if same:
                break
            os.close(fd)
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"rollsweep pid {os.getpid()} on {platform.node()} since "
                      f"{time.strftime('%Y-%m-%d %H:%M:%S')}\n".encode(), 0)
        self._fd = fd
        return self

    def release(self):
        if self._fd is None:
            return
        try:
            self.path.unlink()
        except FileNotFoundError:
            pass
        fcntl.flock(self._fd, fcntl.LOCK_UN)
        os.close(self._fd)
        self._fd = None

    def __enter__(self):
        return self.acquire()

    def __exit__(self, *exc):
        self.release()


PROGRESS = "progress.json"


class Journal:
    """Finished cases not yet committed to the archive, and the progress of the run writing it."""

    def __init__(self, archive):
        self.path = journal_dir(archive)
        self._count = 0

    def write_progress(self, **progress):
        """Replace the run's progress record (``rollsweep info`` reads it from another shell)."""
        self.path.mkdir(parents=True, exist_ok=True)
        tmp = self.path / (PROGRESS + ".tmp")
        tmp.write_text(json.dumps(dict(progress, pid=os.getpid(), host=platform.node(), updated=time.time())))
        os.replace(tmp, self.path / PROGRESS)

    def write(self, records):
        """Stage a list of CaseRecords durably; returns the file written."""
        self.path.mkdir(parents=True, exist_ok=True)
        self._count += 1
        name = self.path / f"{time.time_ns():020d}-{os.getpid()}-{self._count:06d}.pkl"
        tmp = name.with_suffix(".tmp")
        with open(tmp, "wb") as fh:
            pickle.dump(records, fh, protocol=pickle.HIGHEST_PROTOCOL)
        os.replace(tmp, name)
        return name

    def pending(self):
        """(files, records) staged so far, oldest first; leftover temporaries are removed."""
        if not self.path.is_dir():
            return [], []
        files, records = [], []
        for tmp in self.path.glob("*.tmp"):
            tmp.unlink()
        for name in sorted(self.path.glob("*.pkl")):
            with open(name, "rb") as fh:
                records.extend(pickle.load(fh))
            files.append(name)
        return files, records

    def discard(self, files):
        for name in files:
            name.unlink(missing_ok=True)

    def remove(self):
        """Remove the (empty) journal directory and the progress record."""
        if self.path.is_dir():
            (self.path / PROGRESS).unlink(missing_ok=True)
            for tmp in self.path.glob("*.tmp"):
                tmp.unlink()
            try:
                self.path.rmdir()
            except OSError:
                pass


def live_progress(archive):
    """What the run writing ``archive`` has done so far, or None if no run has left a progress record.

    Returns the record written by :meth:`Journal.write_progress` with ``pending``
    (finished cases staged in the journal, not yet committed) and ``alive``
    (True or False when the writer's pid can be checked on this host, None
    when it ran on another host).
    """
    directory = journal_dir(archive)
    try:
        progress = json.loads((directory / PROGRESS).read_text())
    except (OSError, ValueError):
        return None
    pending = 0
    for name in sorted(directory.glob("*.pkl")):
        try:
            with open(name, "rb") as fh:
                pending += len(pickle.load(fh))
        except (OSError, EOFError, pickle.UnpicklingError):
            continue  # committed and removed meanwhile
    progress["pending"] = pending
    progress["alive"] = _alive(progress.get("pid"), progress.get("host"))
    return progress


def _alive(pid, host):
    if host != platform.node() or not isinstance(pid, int):
        return None
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True
