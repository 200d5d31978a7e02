"""The ``rollsweep`` loggers on stderr: for ``rollsweep -v`` and for the worker processes of its sweeps.

Each line is stamped with the seconds since the command started (these logs are
for runs of hours).  A sweep's spawned workers are handed the parent's level and
start time (:func:`stderr_logging`), so their lines share its clock, and they name
the worker they come from.
"""
from __future__ import annotations

import logging
import time

import click

LOGGER = "rollsweep"


class StderrLog(logging.Handler):
    """Records on stderr through click (so that a test's runner sees them), each stamped with the seconds since
    ``started`` (a :func:`time.time`) and prefixed with ``label`` when one is given."""

    def __init__(self, started, label=""):
        super().__init__()
        self.started = started
        self.prefix = f"{label}: " if label else ""

    def emit(self, record):
        try:
            click.echo(f"[{record.created - self.started:9.1f} s] {self.prefix}{record.name}: {record.getMessage()}",
                       err=True)
        except Exception:
            self.handleError(record)


def log_to_stderr(level, started=None, label=""):
    """Send the ``rollsweep`` loggers' records at ``level`` and above to stderr (one handler per process).

    ``started`` is the time the stamps count from (now when not given).
    """
    logger = logging.getLogger(LOGGER)
    logger.setLevel(level)
    if not any(isinstance(handler, StderrLog) for handler in logger.handlers):
        logger.addHandler(StderrLog(time.time() if started is None else started, label))


def stderr_logging():
    """(level, started) of this process's stderr log, for a worker to log the same way; None when it has none."""
    logger = logging.getLogger(LOGGER)
    for handler in logger.handlers:
        if isinstance(handler, StderrLog):
            return logger.level, handler.started
    return None
