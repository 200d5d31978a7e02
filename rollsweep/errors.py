"""Exceptions of rollsweep.

All of them pickle (``__reduce__``) so that they cross process boundaries
intact when a sweep runs cases in worker processes.
"""


class RollsweepError(Exception):
    """Base class of every error rollsweep raises on purpose."""

    def __reduce__(self):
        return (type(self), self.args)


class InputError(RollsweepError, ValueError):
    """A parameter is out of its domain.

    Parameters
    ----------
    where : str
        Name of the offending parameter as the user wrote it (CLI option or
        YAML key path), e.g. ``"--k"`` or ``"grid.k"``.
    message : str
        What is wrong, e.g. ``"k must be in (0, 1], got 2"``.
    """

    def __init__(self, where, message):
        super().__init__(where, message)
        self.where = where
        self.message = message

    def __str__(self):
        return f"{self.where}: {self.message}" if self.where else self.message


class ArchiveError(RollsweepError):
    """An archive cannot be used: not a rollsweep archive, unreadable, or in conflict with a spec."""


class ArchiveBusy(ArchiveError):
    """Another process is writing the archive."""


class NumericalFailure(RollsweepError):
    """A case could not be solved: Newton, a continuation or a refinement failed (carries the reason).

    The solvers turn it into a non-converged result with this reason; any
    other exception inside a solver is a bug and propagates.
    """


class TimeLimitExceeded(RollsweepError):
    """A solve ran past the wall-clock limit it was given (:func:`rollsweep.timelimit.time_limit`).

    Not a :class:`NumericalFailure`: no fallback route, shorter step or retry
    catches it, so a limited solve stops within one Newton iteration of its
    limit, and the solver's entry point reports it as a failed case.
    """

    def __init__(self, seconds):
        super().__init__(seconds)
        self.seconds = seconds

    def __str__(self):
        return f"time limit of {self.seconds:g} s exceeded"


#: how the reason of a case whose load is below its pull-off load begins.
BELOW_PULLOFF = "load below pull-off"


def below_pulloff_reason(load, minimum):
    """The reason of a case whose load W lies below ``minimum``, the lowest load of its stable branch."""
    return f"{BELOW_PULLOFF}: W = {load:g} is below the minimum load {minimum:.6g} of the stable branch"


def is_below_pulloff(reason):
    """True when a failure's reason says the load is below the pull-off load (no attached state exists)."""
    return BELOW_PULLOFF in str(reason)
