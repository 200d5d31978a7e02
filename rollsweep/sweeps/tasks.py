"""The work of a sweep: warm-start chains cut into segments, and what a worker does with one.

Cases sharing all parameters but the speed form a *chain*, solved in order of
increasing speed, each case starting from its neighbour's solution
(``solve(..., initial=previous)``).  Long chains are cut into *segments* of at
most :data:`SEGMENT_CASES` cases; a segment is the unit a worker receives.
The cut depends on the spec alone (not on the number of workers, the shard or
what an archive already holds), so every case is always solved from the same
warm start and a resumed, sharded or differently parallel sweep gives the
same numbers as one uninterrupted run.  A segment holding a case still
missing is solved whole; its cases already archived only serve as warm starts.
"""
from __future__ import annotations

import logging
import math
import socket
import time
from dataclasses import dataclass, field

import numpy as np

#: largest number of cases in one segment of a warm-start chain.
SEGMENT_CASES = 8
#: a sweep is cut into at least this many segments where its cases allow (shorter segments in a small
#: sweep), so that up to this many workers or shards get balanced shares of it.
MIN_SEGMENTS = 16

log = logging.getLogger(__name__)


@dataclass
class CaseRecord:
    """What a worker sends back for one case; what the archive stores.

    Attributes
    ----------
    key : str
        :attr:`rollsweep.sweeps.cases.Case.key`.
    status : str
        ``"ok"`` or ``"failed"`` (not converged; ``reason`` says why).
    reason : str
    scalars : dict
        The JSON scalars of the result (``rollsweep solve --json``, or
        ``JSON_KEYS`` of the sweep kind's result type).
    arrays : dict
        Fields (X and the stored ones) or the arrays along a path.
    host : str
        Where it was solved.
    finished : float
        Unix time at which it was solved.
    """

    key: str
    status: str
    reason: str
    scalars: dict
    arrays: dict = field(default_factory=dict)
    host: str = ""
    finished: float = 0.0


@dataclass(frozen=True)
class Segment:
    """Consecutive cases of one warm-start chain."""

    cases: tuple

    @property
    def key(self):
        return self.cases[0].key

    @property
    def cost(self):
        return sum(case_cost(c) for c in self.cases)


def case_cost(case):
    """A rough relative cost of a case, only for balancing work between workers and shards."""
    return case.sweep_kind.cost(case.params)


def segments(cases, max_cases=SEGMENT_CASES):
    """Cut the warm-start chains of ``cases`` into segments of near-equal length (deterministic).

    Segments hold at most ``max_cases`` cases, and fewer in a sweep of fewer
    than MIN_SEGMENTS x ``max_cases`` cases, so that it still has about
    MIN_SEGMENTS segments to share out.  The cut depends on the case list alone.
    """
    cases = sorted(cases)
    max_cases = max(1, min(max_cases, math.ceil(len(cases) / MIN_SEGMENTS)))
    chains = {}
    for case in cases:
        chains.setdefault(case.chain, []).append(case)
    out = []
    for chain in chains.values():
        pieces = math.ceil(len(chain) / max_cases)
        for part in np.array_split(np.arange(len(chain)), pieces):
            out.append(Segment(tuple(chain[i] for i in part)))
    return out


def balanced_order(segs):
    """Longest first (LPT): the order that keeps workers evenly busy to the end."""
    return sorted(segs, key=lambda s: (-s.cost, s.key))


def shard(segs, index, count):
    """Segments of shard ``index`` of ``count``: greedy cost balance, deterministic."""
    loads = [0.0] * count
    mine = []
    for seg in balanced_order(segs):
        target = min(range(count), key=lambda i: (loads[i], i))
        loads[target] += seg.cost
        if target == index:
            mine.append(seg)
    return mine


def run_segment(segment, settings, skip=frozenset(), should_stop=None, time_limit=None):
    """Solve a segment's cases in order, each warm-started from the previous one.

    Parameters
    ----------
    segment : Segment
    settings : rollsweep.sweeps.cases.Settings
    skip : set of str
        Keys of cases already archived: solved (as warm starts) but not returned.
    should_stop : callable() -> bool, optional
        Asked before each case (by a run in this process, ``-j 1``): when it
        says True the cases finished so far are returned and the rest are left
        to a later run, which solves the segment again from its start.
    time_limit : float, optional
        Seconds of wall-clock time each case may take (:mod:`rollsweep.timelimit`); past it the case is
        a failed record with that reason, and the next case starts cold.

    Returns
    -------
    list of CaseRecord
    """
    from threadpoolctl import threadpool_limits

    from ..timelimit import time_limit as limit_of_each_case

    records = []
    with threadpool_limits(limits=1):
        previous = None
        for case in segment.cases:
            if should_stop is not None and should_stop():
                break
            try:
                with limit_of_each_case(time_limit):
                    record, previous = _solve_case(case, settings, previous)
            except Exception as exc:  # a bug must not take the other cases of the segment down
                record, previous = failed_record(case, f"internal failure ({type(exc).__name__}): {exc}"), None
            if case.key not in skip:
                records.append(record)
    return records


def _solve_case(case, settings, previous):
    """(record, warm start for the next case) of one case, by the method of its sweep kind."""
    from ..bem.materials import material_from_settings
    from ..solvers import SolverSettings

    kind = case.sweep_kind
    options = kind.options(settings)
    if kind.warm_starts:
        options["initial"] = previous
    material = material_from_settings(settings.material, settings.material_k(case.values))
    log.info("case %s: started", case.key)
    started = time.perf_counter()
    result = kind.solver.solve(settings.solver_values(case.values), SolverSettings(**settings.solver),
                               material=material, **options)
    status = "ok" if result.converged else "failed"
    log.info("case %s: %s in %.2f s", case.key, status, time.perf_counter() - started)
    record = CaseRecord(case.key, status, result.reason, result.to_json_dict(), kind.arrays(result, settings),
                        socket.gethostname(), time.time())
    return record, (result if result.converged and kind.warm_starts else None)


def failed_record(case, reason):
    """The record of a case that failed before its solver could say why (a bug, a dead worker)."""
    scalars = case.sweep_kind.failed_scalars(case.values)
    scalars.update(converged=False, reason=reason)
    return CaseRecord(case.key, "failed", reason, scalars, {}, socket.gethostname(), time.time())
