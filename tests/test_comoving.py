"""The pull-off on meshes that move with the edges (rollsweep.solvers.comoving), above lam = 10."""
from types import SimpleNamespace

import numpy as np
import pytest
from scipy import optimize

from rollsweep import Problem, solve
from rollsweep.bem.materials import Material
from rollsweep.bem.mesh import Feature, graded_mesh
from rollsweep.errors import NumericalFailure
from rollsweep.solvers import comoving, rolling
from rollsweep.solvers.base import settings_from


def test_a_graded_mesh_knows_its_multiplier_and_can_be_held_to_a_size():
    feats = [Feature(-1.0, 1.0, 0.05), Feature(0.9, 0.95, 0.001)]
    mesh = graded_mesh(feats, 5.0, 0.7)
    assert mesh.multiplier == 0.7
    moved = graded_mesh([Feature(-1.0, 1.0, 0.05), Feature(0.91, 0.96, 0.001)], 5.0, 0.7, size=mesh.size)
    assert moved.size == mesh.size and moved.multiplier == 0.7
    assert np.all(np.diff(moved.boundaries) > 0)


def curve_branch(curve):
    """A ComovingBranch whose solves land on the curve (Delta(t), W(t)) where the solve's line crosses it."""
    branch = comoving.ComovingBranch(owner=None, tabor=20.0, speed=1.0, half=5.0, multiplier=1.0)
    branch.widths = {}

    def solve(point, normal, centre, nearest, **options):
        def offset(t):
            D, W = curve(t)
            return normal[0] * (D - point[0]) + normal[1] * (W - point[1])

        grid = np.linspace(-1.0, 2.0, 3001)
        values = np.array([offset(x) for x in grid])
        roots = [optimize.brentq(offset, grid[i], grid[i + 1]) for i in np.flatnonzero(values[:-1] * values[1:] < 0)]
        t = min(roots, key=lambda r: np.hypot(*(np.subtract(curve(r), point))))  # the crossing nearest the point
        D, W = curve(t)
        sample = comoving.Sample(SimpleNamespace(approach=D, load=W, mesh=SimpleNamespace(size=100)), {})
        branch.samples.append(sample)
        return sample

    branch.solve = solve
    return branch


def sample_at(branch, t, curve):
    D, W = curve(t)
    return comoving.Sample(SimpleNamespace(approach=D, load=W, mesh=SimpleNamespace(size=100)), {})


@pytest.mark.parametrize("delta", [lambda t: t, lambda t: 2.0 - 3.0 * t - t ** 3])
def test_the_minimum_of_a_bracketed_branch_is_found_on_the_chord_of_the_bracket(delta):
    # W has its minimum -1.7 at t = 0.3, on a branch that runs either way in Delta, unevenly
    def curve(t):
        return delta(t), (t - 0.3) ** 2 - 1.7

    branch = curve_branch(curve)
    triple = tuple(sample_at(branch, t, curve) for t in (0.0, 0.25, 0.7))
    level = branch.minimum(triple)
    assert level.load == pytest.approx(-1.7, abs=1e-8)
    assert level.approach == pytest.approx(delta(0.3), abs=1e-3)


def test_a_pulloff_whose_levels_fail_on_moving_meshes_is_solved_again_by_the_bracketing_search(monkeypatch):
    # measured at lam = 50, k = 1: the march and the first level went through, the next level failed, and the
    # case failed with it
    cs = rolling.CaseSolver(Problem(50.0, 1.0, "pulloff", V0=1.0), Material(1.0), settings_from(None))
    assert cs.pulloff.comoving
    calls = []

    def levels(start):
        calls.append((cs.pulloff.comoving, start))
        if cs.pulloff.comoving:
            raise NumericalFailure("Newton did not converge in 40 iterations")
        return ["levels"]

    monkeypatch.setattr(cs, "_first_level", lambda half, guess: SimpleNamespace(load=-1.74, guess=guess))
    monkeypatch.setattr(cs, "_levels_from", levels)
    assert cs.graded_levels(5.0, "a guess") == ["levels"]
    assert [(moving, start.guess) for moving, start in calls] == [(True, "a guess"), (False, None)]
    assert "found by the bracketing search instead" in cs.notes[0] and "Newton" in cs.notes[0]


@pytest.mark.parametrize("moving_fails", [False, True])
def test_a_viscoelastic_pulloff_whose_levels_fail_with_direct_folds_is_solved_again_on_moving_meshes(
        monkeypatch, moving_fails):
    """lam = 30, k = 1e-3, V0 = 1e-3 (measured: the m = 1 level failed with the folds found directly; on moving
    meshes from the same start, -2.018580 +- 2e-5): the levels are searched again on moving meshes from the
    start already found, and a failure there is raised, not retried again."""
    cs = rolling.CaseSolver(Problem(30.0, 1e-3, "pulloff", V0=1e-3), Material(1e-3), settings_from(None))
    assert cs.pulloff.direct and not cs.pulloff.comoving
    cs.two_edge = False  # the descent in Delta, where the search with both edges pinned has failed
    starts, calls = [], []

    start = SimpleNamespace(load=-2.01585)

    def first_level(half, guess):
        starts.append(guess)
        return start

    def levels(start):
        calls.append((cs.pulloff.comoving, start))
        if moving_fails or not cs.pulloff.comoving:
            raise NumericalFailure("Newton did not converge in 40 iterations")
        return ["levels"]

    monkeypatch.setattr(cs, "_first_level", first_level)
    monkeypatch.setattr(cs, "_levels_from", levels)
    if moving_fails:
        with pytest.raises(NumericalFailure):
            cs.graded_levels(5.0, None)
    else:
        assert cs.graded_levels(5.0, None) == ["levels"]
    assert starts == [None] and calls == [(False, start), (True, start)] and cs.pulloff.found == -2.01585
    assert "searched on meshes that move with the edges" in cs.notes[0] and "Newton" in cs.notes[0]


#: level loads measured at k = 1e-3 (coarsest first, m = 0.5 on): lam = 10, V0 = 1e-3 on fixed meshes (Delta
#: moved by 0.1 among them) and on moving ones; lam = 10, V0 = 0.1 and lam = 20, V0 = 1 on fixed meshes
WANDERING = [-1.7558348, -1.7581559, -1.7582274, -1.7604451, -1.7623388, -1.7622291, -1.762224, -1.7622452]
MOVING = [-1.7615174, -1.7619062, -1.7620942, -1.7621895, -1.7622346, -1.7622575, -1.7622689]
CONVERGING = ([-3.1426642, -3.1512187, -3.1574503, -3.1608642, -3.16254, -3.163371],
              [-10.183883, -10.187041, -10.188649, -10.189446])


@pytest.mark.parametrize("loads, upto, wanders", [(WANDERING, 3, False), (WANDERING, 4, True), (MOVING, 7, False),
                                                  (CONVERGING[0], 6, False), (CONVERGING[1], 4, False),
                                                  # a turn back below the floor (2e-5 |W|) is noise, not wandering
                                                  ([-1.0, -1.001, -1.0015, -1.00149], 4, False),
                                                  ([-1.0, -1.001, -1.0015, -1.00145], 4, True)])
def test_level_loads_wander_when_a_step_turns_back_or_grows(loads, upto, wanders):
    assert rolling.loads_wander(loads[:upto], 2e-5) is wanders


@pytest.mark.parametrize("moving_fails", [False, True])
def test_a_viscoelastic_pulloff_whose_fixed_levels_wander_is_searched_again_on_moving_meshes(monkeypatch,
                                                                                              moving_fails):
    """The wandering levels are searched again on moving meshes from the same start; where those fail, the
    fixed ones are taken to their end without the check, and the result carries the caveat."""
    cs = rolling.CaseSolver(Problem(10.0, 1e-3, "pulloff", V0=1e-3), Material(1e-3), settings_from(None))
    cs.two_edge = False  # the descent in Delta, where the search with both edges pinned has failed
    assert cs.checks_wander
    start, calls = SimpleNamespace(load=-1.7558), []

    def levels(start):
        calls.append((cs.pulloff.comoving, cs.checks_wander))
        if cs.checks_wander:
            raise rolling.LevelsWander("the loads of the levels on fixed meshes wandered (m = 1.41)")
        if moving_fails and cs.pulloff.comoving:
            raise NumericalFailure("Newton did not converge in 40 iterations")
        return ["moving" if cs.pulloff.comoving else "fixed"]

    monkeypatch.setattr(cs, "_first_level", lambda half, guess: start)
    monkeypatch.setattr(cs, "_levels_from", levels)
    if moving_fails:
        assert cs.graded_levels(5.0, None) == ["fixed"]
        assert calls == [(False, True), (True, False), (False, False)]
        assert "wandered" in cs.notes[0] and "Newton" in cs.notes[0] and "may not cover" in cs.notes[0]
    else:
        assert cs.graded_levels(5.0, None) == ["moving"]
        assert calls == [(False, True), (True, False)] and cs.notes == []


def test_only_a_viscoelastic_pulloff_on_fixed_graded_meshes_watches_its_levels_wander():
    settings = settings_from(None)
    assert not rolling.CaseSolver(Problem(10.0, 1e-3, 0.1, V0=1e-3), Material(1e-3), settings).checks_wander
    assert not rolling.CaseSolver(Problem(10.0, 1.0, "pulloff", V0=1.0), Material(1.0), settings).checks_wander
    assert not rolling.CaseSolver(Problem(10.0, 1e-3, "pulloff", V0=1e-3), Material(1e-3),
                                  settings_from(None, N=400)).checks_wander
    low = rolling.CaseSolver(Problem(20.0, 1e-3, "pulloff", V0=1e-3), Material(1e-3), settings, low_speed=True)
    assert low.pulloff.comoving and not low.checks_wander


@pytest.mark.slow
def test_the_lam_10_pulloff_at_v0_1e_3_converges_on_moving_meshes_to_the_held_speed_one():
    """Its fixed levels wander (-1.762245 +- 2.1e-5 where they were taken to their end, 4e-5 from the pull-off at
    the same V held); on moving meshes the levels converge, to within the estimates of that one.  (Since
    TWO_EDGE_TABOR = 3 both are found with both edges pinned, the descent's route being the fallback, and the
    same holds: -1.7622798 +- 7.6e-7.)"""
    res = solve(Problem(10.0, 1e-3, "pulloff", V0=1e-3))
    held = solve(Problem(10.0, 1e-3, "pulloff", V=res.V))
    assert res.converged and res.accuracy_met and held.converged and held.accuracy_met
    assert abs(res.W - held.W) < max(res.W_error_estimate, held.W_error_estimate)
    assert res.W_error_estimate < 1e-5


def test_a_viscoelastic_pulloff_searches_on_moving_meshes_only_on_the_low_speed_path():
    """k = 1e-3, V0 = 1e-3 at lam = 20: V = 1.5e-3 at the JKR load puts the case on meshes graded on V, where
    the folds are found directly; on the low-speed path (nearly the relaxed solid) on moving meshes."""
    problem, material, settings = Problem(20.0, 1e-3, "pulloff", V0=1e-3), Material(1e-3), settings_from(None)
    graded = rolling.CaseSolver(problem, material, settings)
    assert not graded.low_speed and graded.pulloff.direct and not graded.pulloff.comoving
    low = rolling.CaseSolver(problem, material, settings, low_speed=True)
    assert low.pulloff.comoving and not low.pulloff.descends


def test_a_failed_pulloff_is_retried_on_the_other_path_and_an_inaccurate_one_is_not():
    problem, material, settings = Problem(20.0, 1e-3, "pulloff", V0=1e-3), Material(1e-3), settings_from(None)
    failed, inaccurate = SimpleNamespace(converged=False), SimpleNamespace(converged=True, accuracy_met=False)
    for low_speed in (False, True):
        assert rolling._retry_other_path(problem, failed, low_speed, material, settings)
        assert not rolling._retry_other_path(problem, inaccurate, low_speed, material, settings)


@pytest.mark.slow
def test_a_low_speed_pulloff_on_moving_meshes_agrees_with_the_one_on_meshes_graded_on_v():
    """lam = 12, k = 1e-3, V0 = 1e-3 on the low-speed path (moving meshes, friction from the dissipation form)
    against the same case on meshes graded on V (bracketed folds), measured: -1.777820 +- 1.5e-5 (322 s).  Its
    F_T* there: the pressure slope 0.313463 +- 6.4e-5; on the levels of a later run (2026-12-24) the pressure's
    moment 0.313533 and the dissipation form 0.3135306 +- 4.6e-6.  The low-speed path gave -1.777811 +- 5e-6 and
    0.313485 +- 7e-7 before the dissipation form's integral over s was extrapolated in its spacing (an O(ds^2)
    (W/lam)^2 error of -4.6e-5 at this pull-off), 0.3135318 +- 8e-7 since."""
    res = solve(Problem(12.0, 1e-3, "pulloff", V0=1e-3), path="low-speed")
    assert res.converged and res.accuracy_met, res.reason
    assert res.W == pytest.approx(-1.777820, abs=res.W_error_estimate + 1.5e-5)
    assert res.FT_star == pytest.approx(0.3135306, abs=res.error_estimate + 4.6e-6)


@pytest.mark.parametrize("retry_load, flagged", [(-6.22523, True), (-7.1635, False), (-7.20, False)])
def test_a_pulloff_retried_on_the_low_speed_path_above_the_lowest_load_found_is_flagged(retry_load, flagged):
    """lam = 12, k = 1e-3, V0 = 1 with the levels on meshes graded on V made to fail after the cold start had
    found -7.1640 (measured): the low-speed retry gave -6.22523 +- 3.4e-5, an internal fold, and met the
    tolerance.  A retry within the tolerance of the lowest load found, or below it, is left as it is."""
    retry = SimpleNamespace(converged=True, accuracy_met=True, W=retry_load, W_error_estimate=3.4e-5, reason="")
    rolling._check_against_lowest_found(retry, -7.1640, settings_from(None))
    assert retry.accuracy_met is not flagged
    assert ("may have stopped at an internal fold" in retry.reason) is flagged
    nothing_found = SimpleNamespace(converged=True, accuracy_met=True, W=retry_load, W_error_estimate=0.0, reason="")
    rolling._check_against_lowest_found(nothing_found, None, settings_from(None))
    assert nothing_found.accuracy_met
