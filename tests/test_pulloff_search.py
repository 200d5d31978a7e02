"""The descent past a fold (rollsweep.solvers.pulloff.PulloffSearch.descend): where a walk that fails ends."""
from types import SimpleNamespace

import pytest

from rollsweep.solvers import pulloff
from rollsweep.solvers.level import SolveFailure


def search_walking(loads):
    """A PulloffSearch whose walk yields points at ``loads`` and then fails; the fold is found at the lowest."""
    search = pulloff.PulloffSearch(owner=None, estimate=-1.0)

    def walk(level):
        for load in loads:
            yield "system", SimpleNamespace(load=load)
        raise SolveFailure("pull-off: the descent along the branch failed (continuation step collapsed)")

    search._walk = walk
    search._fold_at_lowest = lambda system, point: point
    return search


def test_a_walk_that_fails_after_rising_past_its_lowest_load_ends_there():
    rise = pulloff.DESCENT_MIN_RISE
    lowest = search_walking([-5.0, -6.0, -6.0 * (1 - 2 * rise)]).descend(None)
    assert lowest.load == -6.0


def test_a_walk_that_fails_before_it_has_risen_past_its_lowest_load_fails():
    with pytest.raises(SolveFailure, match="collapsed"):
        search_walking([-5.0, -5.5, -6.0]).descend(None)
    with pytest.raises(SolveFailure, match="collapsed"):  # risen, but by less than an internal pair could hide
        search_walking([-5.0, -6.0, -6.0 * (1 - 0.5 * pulloff.DESCENT_MIN_RISE)]).descend(None)


def test_a_walk_that_ends_by_rising_descent_rise_does_not_need_to_fail():
    lowest = search_walking([-5.0, -6.0, -6.0 * (1 - 2 * pulloff.DESCENT_RISE), -7.0]).descend(None)
    assert lowest.load == -6.0  # stopped at the rise, before the later points


def test_a_fold_with_no_stable_side_is_returned_and_flagged():
    owner = SimpleNamespace(elastic=False, low_speed=False)
    search = pulloff.PulloffSearch(owner=owner, estimate=-1.0)
    search._stable_side = lambda fold: None
    fold = SimpleNamespace(load=-5.2, system=SimpleNamespace(tabor=9.0))
    assert search.lowest_beyond(fold) is fold and search.unchecked == -5.2
    search._stable_side = lambda fold: "above"
    search.descend = lambda above: SimpleNamespace(load=-5.9)
    assert search.lowest_beyond(fold).load == -5.9 and search.unchecked is None
