"""The route a pull-off's cold start takes where its continuation along the fold stalls (docs/model.md §4).

A stall is forced at the first continuation of a case, and the route's answer is held against the branch traced
on one fine mesh, or against the pull-off that the continuation along the fold finds.
"""
import math
import pickle
from types import SimpleNamespace

import pytest

from rollsweep import Problem, solve
from rollsweep.bem.materials import Material
from rollsweep.solvers import rolling
from rollsweep.solvers.base import settings_from
from rollsweep.solvers.level import SolveFailure, TaborStall


@pytest.fixture
def stall_once(monkeypatch):
    """Each solver's first continuation in lam stalls where it starts."""
    original = rolling.CaseSolver.continue_in_tabor

    def continue_in_tabor(self, stage, level, tabor, half):
        if not getattr(self, "_stalled", False):
            self._stalled = True
            raise TaborStall(stage.tabor, level)
        return original(self, stage, level, tabor, half)

    monkeypatch.setattr(rolling.CaseSolver, "continue_in_tabor", continue_in_tabor)


@pytest.fixture
def stall_along_the_fold(monkeypatch):
    """The continuation along the fold (a pull-off's) stalls where it starts; loaded continuations go on.  (The
    descent in Delta's route, which a viscoelastic pull-off above TWO_EDGE_TABOR takes only when the search with
    both edges pinned fails.)"""
    monkeypatch.setattr(rolling, "TWO_EDGE_TABOR", 100.0)
    original = rolling.CaseSolver.continue_in_tabor

    def continue_in_tabor(self, stage, level, tabor, half):
        if stage.pulloff:
            raise TaborStall(stage.tabor, level)
        return original(self, stage, level, tabor, half)

    monkeypatch.setattr(rolling.CaseSolver, "continue_in_tabor", continue_in_tabor)


def test_a_stall_says_where_and_pickles_without_its_state():
    stall = TaborStall(28.7149, level=object())
    assert str(stall) == "continuation in lam stalled at lam = 28.71"
    again = pickle.loads(pickle.dumps(stall))
    assert isinstance(again, TaborStall) and again.tabor == 28.7149 and again.level is None


@pytest.mark.parametrize("first, last, tabor, expected", [
    ((10.0, -2.0), (20.0, -4.0), 40.0, -8.0),      # exponent 1
    ((10.0, -2.0), (40.0, -4.0), 160.0, -8.0),     # exponent 1/2
    ((10.0, -4.0), (20.0, -2.0), 40.0, -2.0),      # a falling |W| is held at exponent 0
    ((10.0, -2.0), (20.0, -16.0), 40.0, -32.0),    # and a steep one at 1
    ((10.0, -2.0), (10.0, -3.0), 40.0, -3.0),      # one lam: the last load
])
def test_the_expected_pulloff_load_is_a_power_of_lam_through_two_folds(first, last, tabor, expected):
    assert rolling.power_law_load(first, last, tabor) == pytest.approx(expected)


@pytest.fixture
def route_fails(monkeypatch):
    """The branch unloaded from W = 1 at the case's lam fails, so a stalled pull-off is walked down from W = 0."""
    def unloaded_from_route_load(self, goal, half):
        raise SolveFailure("forced: the unloading fails")

    monkeypatch.setattr(rolling.CaseSolver, "unloaded_from_route_load", unloaded_from_route_load)


@pytest.mark.parametrize("route", ["unloaded", "walked"])
def test_a_pulloff_whose_continuation_along_the_fold_stalls_is_searched_at_its_lam(stall_along_the_fold, request,
                                                                                    route):
    """lam = 9, k = 1e-3 at the held V = 2.574: unloaded from W = 1 at lam = 9, or (where that fails) walked down
    from W = 0, the branch passes its internal fold (a minimum at -5.2037 and a maximum 9e-4 above it) to its
    lowest load, -5.8667 on the traced branch (test_solver's shallow internal fold)."""
    if route == "walked":
        request.getfixturevalue("route_fails")
    res = solve(Problem(9.0, 1e-3, "pulloff", V=2.574))
    assert res.converged and res.accuracy_met, res.reason
    assert ("walked down from W = 0 at the case's lam (unloading it from W = 1 failed: forced" if route == "walked"
            else "unloaded from W = 1 at the case's lam") in res.reason
    assert res.W == pytest.approx(-5.8667, rel=1e-3)


def _counted(monkeypatch, name):
    """The V of each call of CaseSolver.``name`` (one round on V of a stalled pull-off's search)."""
    speeds = []
    original = getattr(rolling.CaseSolver, name)
    monkeypatch.setattr(rolling.CaseSolver, name, lambda self, *args: speeds.append(self.speed) or original(
        self, *args))
    return speeds


@pytest.mark.parametrize("route", ["unloaded", "walked"])
def test_a_stalled_pulloff_at_a_given_V0_is_walked_to_its_own_speed_in_one_round(route, request, monkeypatch):
    """lam = 9, k = 1e-3, V0 = 1, stalled at lam = 1: the first search (unloaded from W = 1, or walked down from W = 0
    where that fails) runs at the V of lam = 1's pull-off (1.63) and finds -5.3201 there, 0.47 from its own V in ln V;
    walked on from that fold with V kept at V0 a0(W)/beta of its load, the branch has its lowest load at its own V
    (measured mismatch 2.6e-4 and 2.7e-4), so one round settles V, where at the V held it took three, the third at
    the secant's V (mismatches 0.47, 0.05, -9e-4); the pull-off is the one the continuation along the fold finds,
    -5.93692 (the internal folds in docs/measurements.md), and the rounds' -5.937227 +- 2.5e-5 and -5.937230 +- 5e-5."""
    for fixture in (["stall_once", "route_fails"] if route == "walked" else ["stall_along_the_fold"]):
        request.getfixturevalue(fixture)
    rounds = _counted(monkeypatch, "walk_down" if route == "walked" else "unloaded_from_route_load")
    res = solve(Problem(9.0, 1e-3, "pulloff", 1.0))
    assert res.converged and res.accuracy_met, res.reason
    assert ("walked down" if route == "walked" else "unloaded from W = 1 at the case's lam") in res.reason
    assert len(rounds) == 1
    assert res.W == pytest.approx(-5.93692, abs=res.W_error_estimate + 1e-3 * 5.93692)
    assert res.W == pytest.approx(-5.937228, abs=res.W_error_estimate + 5e-5)


@pytest.fixture
def plain_steps_fail_above(monkeypatch):
    """Above lam = 13 a tracked step of the continuation in lam fails unless its state is extrapolated."""
    original = rolling.CaseSolver.tracked_step

    def tracked_step(self, stage, level, path, half, quick=False, previous=None,
                     max_iter=rolling.NEWTON_ITERATIONS):
        if previous is None and stage.tabor > 13.0:
            raise SolveFailure("forced: a step from the last state alone")
        return original(self, stage, level, path, half, quick, previous, max_iter)

    monkeypatch.setattr(rolling.CaseSolver, "tracked_step", tracked_step)


@pytest.fixture
def hasty_steps_fail_above(monkeypatch):
    """Above lam = 13 a tracked step of the continuation in lam fails unless it has LEVEL_RETRY_ITERATIONS Newton
    iterations; each step made is recorded as (iteration limit, state extrapolated, factor on lam)."""
    original, limits = rolling.CaseSolver.tracked_step, []

    def tracked_step(self, stage, level, path, half, quick=False, previous=None,
                     max_iter=rolling.NEWTON_ITERATIONS):
        if stage.tabor > 13.0:
            limits.append((max_iter, previous is not None, stage.tabor / level.system.tabor))
            if max_iter < rolling.LEVEL_RETRY_ITERATIONS:
                raise SolveFailure("forced: a step with the usual Newton iterations")
        return original(self, stage, level, path, half, quick, previous, max_iter)

    monkeypatch.setattr(rolling.CaseSolver, "tracked_step", tracked_step)
    return limits


def test_a_loaded_continuation_that_would_stall_goes_on_from_an_extrapolated_state(plain_steps_fail_above):
    """lam = 20, k = 1e-3, W = 0.1, V0 = 1: with every step from the last state alone failing above lam = 13, the
    continuation extrapolates the state from the last two steps and reaches lam = 20; F_T* is the reference on
    two other mesh families, 50.3384 (the large-lam entries of docs/measurements.md)."""
    res = solve(Problem(20.0, 1e-3, 0.1, 1.0))
    assert res.converged and res.accuracy_met, res.reason
    assert "state extrapolated from lam = " in res.reason
    assert res.FT_star == pytest.approx(50.3384, abs=res.error_estimate + 1e-3 * 50.3384)


def test_a_loaded_continuation_that_would_stall_when_extrapolated_goes_on_with_more_newton_iterations(
        hasty_steps_fail_above):
    """lam = 20, k = 1e-3, W = 0.1, V0 = 1: with every step above lam = 13 failing in NEWTON_ITERATIONS, the
    continuation extrapolates the state, then (stalling again) gives each step LEVEL_RETRY_ITERATIONS from the
    factor PATIENT_TABOR_STEP at most, and reaches lam = 20 without the route through W = 1; F_T* is the reference
    50.3384."""
    res = solve(Problem(20.0, 1e-3, 0.1, 1.0))
    assert res.converged and res.accuracy_met, res.reason
    assert "state extrapolated from lam = " in res.reason
    assert f"{rolling.LEVEL_RETRY_ITERATIONS} Newton iterations per step from lam = " in res.reason
    assert "continued in lam at W = " not in res.reason
    hasty = [limit for limit, _, _ in hasty_steps_fail_above if limit < rolling.LEVEL_RETRY_ITERATIONS]
    patient = [(extrapolated, factor) for limit, extrapolated, factor in hasty_steps_fail_above
               if limit == rolling.LEVEL_RETRY_ITERATIONS]
    assert hasty and patient and all(extrapolated for extrapolated, _ in patient)  # extrapolated too
    assert max(factor for _, factor in patient) <= rolling.PATIENT_TABOR_STEP * (1 + 1e-12)
    assert max(factor for _, _, factor in hasty_steps_fail_above) > rolling.PATIENT_TABOR_STEP  # a real bound
    assert res.FT_star == pytest.approx(50.3384, abs=res.error_estimate + 1e-3 * 50.3384)


def stall_light_loads(monkeypatch, below=rolling.ROUTE_LOAD):
    """From here on a continuation in lam at a load below ``below`` stalls where it starts."""
    original = rolling.CaseSolver.continue_in_tabor

    def continue_in_tabor(self, stage, level, tabor, half):
        if not stage.pulloff and stage.target < below:
            raise TaborStall(stage.tabor, level)
        return original(self, stage, level, tabor, half)

    monkeypatch.setattr(rolling.CaseSolver, "continue_in_tabor", continue_in_tabor)


def test_a_loaded_case_whose_continuation_stalls_is_reached_from_the_route_load(monkeypatch):
    """lam = 20, k = 1e-3, W = 0.1, V0 = 1 with no continuation in lam at W = 0.1: continued in lam at W = 1 and
    then in W down to 0.1 at lam = 20 (V following W), it gives the reference on two other mesh families,
    50.3384."""
    stall_light_loads(monkeypatch)
    res = solve(Problem(20.0, 1e-3, 0.1, 1.0))
    assert res.converged and res.accuracy_met, res.reason
    assert "stalled at lam = 1: continued in lam at W = 1 instead, then in W at lam = 20" in res.reason
    assert res.FT_star == pytest.approx(50.3384, abs=res.error_estimate + 1e-3 * 50.3384)


def test_the_route_load_keeps_a_held_speed(monkeypatch):
    """At a held V the route runs at that V at every load: lam = 12, k = 1e-3, W = 0.3, V = 0.5 by the route
    and by the continuation in lam at W = 0.3."""
    direct = solve(Problem(12.0, 1e-3, 0.3, V=0.5))
    stall_light_loads(monkeypatch)
    res = solve(Problem(12.0, 1e-3, 0.3, V=0.5))
    assert res.converged and res.accuracy_met, res.reason
    assert "then in W at lam = 12" in res.reason and "then in W" not in direct.reason
    assert res.V == direct.V == 0.5
    assert res.FT_star == pytest.approx(direct.FT_star, abs=res.error_estimate + direct.error_estimate)


def test_a_route_load_whose_continuation_stalls_too_is_reached_from_the_next(monkeypatch):
    """lam = 12, k = 1e-3, W = 0.3, V = 0.5 with every continuation in lam below the last route load stalled:
    W = 0.3 is reached from W = 1, W = 1 from W = 3 and W = 3 from W = 10 (as lam = 100, k = 0.1, V0 = 1e-3,
    whose continuation stalls at W = 0.1 and at W = 1), each followed down in W; the same F_T* as the
    continuation in lam at W = 0.3.  With the last route load stalled as well, the case fails, naming every
    stall."""
    direct = solve(Problem(12.0, 1e-3, 0.3, V=0.5))
    stall_light_loads(monkeypatch, below=rolling.ROUTE_LOADS[-1])
    res = solve(Problem(12.0, 1e-3, 0.3, V=0.5))
    assert res.converged and res.accuracy_met, res.reason
    assert "continued in lam at W = 1 instead, then in W at lam = 12" in res.reason
    assert "at W = 1: continuation in lam stalled at lam = 1: continued in lam at W = 3 instead" in res.reason
    assert "at W = 1: at W = 3: continuation in lam stalled at lam = 1: continued in lam at W = 10" in res.reason
    assert res.FT_star == pytest.approx(direct.FT_star, abs=res.error_estimate + direct.error_estimate)
    stall_light_loads(monkeypatch, below=math.inf)
    failed = solve(Problem(12.0, 1e-3, 0.3, V=0.5))
    assert not failed.converged
    assert failed.reason == ("continuation in lam stalled at lam = 1, and at W = 1: continuation in lam stalled "
                             "at lam = 1, and at W = 3: continuation in lam stalled at lam = 1, and at W = 10 at "
                             "lam = 1")


@pytest.mark.parametrize("fold_found", [True, False], ids=["fold-found", "no-fold-found"])
def test_a_stalled_pulloff_is_unloaded_from_the_route_load_before_any_walk(stall_along_the_fold, monkeypatch,
                                                                           fold_found):
    """lam = 9, k = 1e-3, V0 = 1 with the continuation along the fold stalled at lam = 1: the branch at W = 1 is
    unloaded at lam = 9 to where it ends, past the internal pair to its lowest load, at the V of each expected load
    until V matches it, and no walk is made; the pull-off is the one the continuation along the fold finds,
    -5.93692 (as in the walked case above).  Where no fold is found from the last state unloaded, the branch is
    followed on from that state, to the same load."""
    def walk_down(self, goal, start, stall, half):
        raise AssertionError("walked although the unloading from W = 1 was to come first")

    def fold(self, tabor, mesh, guess, quick=False):
        raise SolveFailure("forced: no fold")

    monkeypatch.setattr(rolling.CaseSolver, "walk_down", walk_down)
    if not fold_found:  # (the route's last step is the only fold solve left: the steps along the fold stall)
        monkeypatch.setattr(rolling.PulloffSearch, "fold", fold)
    res = solve(Problem(9.0, 1e-3, "pulloff", 1.0))
    assert res.converged and res.accuracy_met, res.reason
    assert "so the branch was unloaded from W = 1 at the case's lam" in res.reason
    assert res.W == pytest.approx(-5.93692, abs=res.W_error_estimate + 1e-3 * 5.93692)


def contracting_rounds(ratio, settled=-16.68):
    """lowest_at(expected, again) for rounds whose load found is ln|W| = ln|settled| + ratio (ln|expected| -
    ln|settled|), as the rounds at lam = 100, k = 1e-3, V0 = 0.1 contract (ratio 0.154), with the rounds' V."""
    def lowest_at(expected, again):
        load = -abs(settled) * (abs(expected) / abs(settled)) ** ratio
        return SimpleNamespace(load=load, system=SimpleNamespace(speed=Problem(30.0, 1e-3, "pulloff", 0.1).speed(
            abs(expected))))
    return lowest_at


@pytest.mark.parametrize("rounds, expected", [
    ([(-12.534, -15.96687)], -15.96687),                              # one round: the load found
    ([(-12.534, -15.96687), (-15.96687, -16.57487)], -16.68835),      # lam = 100, V0 = 0.1: the secant
    ([(-10.0, -12.0), (-12.0, -12.0)], -12.0),                        # settled: the load found
    ([(-10.0, -12.0), (-12.0, -20.0)], -20.0),                        # diverging (a secant step back): no secant
    ([(-10.0, -12.0), (-12.0, -12.1)], -12.0 * (12.1 / 12.0) ** (1 / (1 - 0.0477))),  # ratio 0.048
])
def test_the_next_round_of_a_pulloff_search_runs_at_the_secant_load_once_it_can(rounds, expected):
    assert rolling.next_expected_load(rounds) == pytest.approx(expected, rel=1e-4)


@pytest.mark.parametrize("ratio, secant_rounds, fixed_rounds", [(0.154, 3, 4), (-0.5, 3, None), (0.6, 3, None)])
def test_rounds_on_V_settle_in_fewer_rounds_on_the_secant(monkeypatch, ratio, secant_rounds, fixed_rounds):
    """Rounds that contract as those at lam = 100, V0 = 0.1 do (0.154 a round) settle in three rounds on the
    secant against four at the loads found; an oscillating contraction (-0.5) and a slow one (0.6) settle in three
    on the secant and not within WALK_MAX_ROUNDS at the loads found (the rounds alone: no walk to the folds' own V)."""
    def rounds_taken():
        cs = rolling.CaseSolver(Problem(30.0, 1e-3, "pulloff", 0.1), Material(1e-3), settings_from(None))
        cs.pulloff.at_own_speed = lambda fold: fold
        found = []
        lowest_at = contracting_rounds(ratio)
        try:
            cs._at_its_own_speed(-12.534, lambda load, again: found.append(load) or lowest_at(load, again))
        except SolveFailure:
            return None
        return len(found)

    assert rounds_taken() == secant_rounds
    monkeypatch.setattr(rolling, "next_expected_load", lambda rounds: rounds[-1][1])
    assert rounds_taken() == fixed_rounds
