"""The descent past a fold (rollsweep.solvers.pulloff.PulloffSearch.descend): where a walk that fails ends; and
the other searches of PulloffSearch that need no full solve (fold steps, the fold walked to on one mesh)."""
from types import SimpleNamespace

import numpy as np
import pytest

from rollsweep.bem.equations import Constraint
from rollsweep.solvers import pulloff
from rollsweep.solvers.level import Level, SolveFailure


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
    assert search.lowest_beyond(fold) is fold and "no stable state" in search.unchecked
    assert "-5.2" in search.unchecked
    search._stable_side = lambda fold: "above"
    search.descend = lambda above: SimpleNamespace(load=-5.9)
    assert search.lowest_beyond(fold).load == -5.9 and search.unchecked is None


def test_a_failed_descent_is_raised_unless_the_fold_is_to_be_kept():
    owner = SimpleNamespace(elastic=False, low_speed=False)
    search = pulloff.PulloffSearch(owner=owner, estimate=-1.0)
    search._stable_side = lambda fold: "above"

    def descend(above):
        raise SolveFailure("pull-off: the descent along the branch failed (continuation step collapsed)")

    search.descend = descend
    fold = SimpleNamespace(load=-19.4, system=SimpleNamespace(tabor=50.0))
    with pytest.raises(SolveFailure, match="collapsed"):
        search.lowest_beyond(fold)
    assert search.lowest_beyond(fold, keep=True) is fold
    assert search.unchecked == ("the descent from the fold at W = -19.4 failed (the descent along the branch "
                                "failed (continuation step collapsed))")


def test_a_quick_fold_step_fails_on_the_extended_system_alone(monkeypatch):
    """PulloffSearch.fold(quick=True): one fold solve from the guess, none of the slower fallbacks."""
    counted = []
    owner = SimpleNamespace(elastic=False, low_speed=False, count=counted.append,
                            system=lambda tabor, mesh: SimpleNamespace(mesh=mesh, tabor=tabor))
    search = pulloff.PulloffSearch(owner=owner, estimate=-10.0)
    failed = SimpleNamespace(converged=False, iterations=12, load=3.0, reason="did not converge")
    monkeypatch.setattr(pulloff, "interpolate_state", lambda mesh, tabor, X, s, approach: s)
    monkeypatch.setattr(pulloff, "fold_near", lambda system, s0, approach0, **options: failed)

    def slower(*args, **kwargs):
        raise AssertionError("a quick step tried a fallback")

    monkeypatch.setattr(pulloff, "refine_pulloff", slower)
    search._direct_fold = slower
    with pytest.raises(SolveFailure, match="no fold near the step's guess"):
        search.fold(20.0, "mesh", ("X", "s", 5.0), quick=True)
    assert counted == [12] and search.estimate == -10.0


@pytest.mark.parametrize("elastic", [False, True])
def test_the_arclength_form_backs_up_folds_of_a_viscoelastic_solid_only(monkeypatch, elastic):
    """_fold_from asks fold_near (from a guess) and solve_fold_either (from a solved state) for the arclength
    form exactly when the solid is viscoelastic: an elastic pull-off's misses are lattice wiggles."""
    asked = []
    failed = SimpleNamespace(converged=False, iterations=1, load=0.0)
    monkeypatch.setattr(pulloff, "fold_near", lambda *a, arclength: asked.append(arclength) or failed)
    monkeypatch.setattr(pulloff, "solve_fold_either", lambda *a, arclength: asked.append(arclength) or failed)
    owner = SimpleNamespace(elastic=elastic, low_speed=False, count=lambda iterations: None)
    search = pulloff.PulloffSearch(owner=owner, estimate=-1.0)
    assert search._fold_from("system", "s", 1.0) is None
    assert search._fold_from("system", "s", 1.0, on_branch=True) is None
    assert asked == [not elastic, not elastic]


def test_the_stable_side_of_a_near_cusp_fold_comes_from_a_walk_where_steps_in_delta_stay_on_it(stored_state):
    """The fold where lam = 30, k = 1e-3, V0 = 0.1 found no stable side (W = -6.121299, N = 1169): a step in
    Delta comes back to the fold (the same W to 7 digits, load control not stable there), while the first point
    of a walk from it, in the descent's arclength, is on the stable branch, just above the fold."""
    system, s, approach = stored_state("near_cusp_fold_lam30.npz")
    fold = Level(system, s, approach, system.load(s), 0)
    D = fold.approach + 1e-4 * (1.0 + abs(fold.approach))
    out = system.newton(fold.s, D, Constraint.displacement_control(D))
    assert out.converged and out.load == pytest.approx(fold.load, rel=1e-7)
    check = system.newton(out.s, D, Constraint.load_control(out.load), max_iter=3)
    assert not (check.converged and check.det_sign > 0)
    work = []
    search = pulloff.PulloffSearch(owner=SimpleNamespace(count=work.append), estimate=fold.load)
    above = search._stable_side_walked(fold)
    assert above is not None and system.stable_under_load(above.s, above.approach)
    assert fold.load < above.load < fold.load + 1e-5 * abs(fold.load)
    F, *_ = system.residual(above.s, above.approach)
    assert np.max(np.abs(F)) < 1e-9 and sum(work) > 0


def test_the_fold_at_the_tip_of_a_near_cusp_is_found_by_walking_the_branch_on_its_own_mesh(stored_state):
    """lam = 100, k = 1e-3, V0 = 0.1: the m = 0.71 Richardson level's mesh (N = 542) with the state of the
    continuation's pull-off (W = -16.688497 on its own mesh) interpolated onto it.  The extended system from it
    fails (W(Delta) falls with slope -0.69 up to where Delta turns, so there is no fold of W(Delta) near the
    guess); walked on this mesh, the branch has its lowest load at the turn, -16.689518 (measured), a fold of W
    on the same mesh, within 3e-4 |W| of the guess's."""
    from rollsweep.bem.fold import fold_near

    system, s0, approach = stored_state("cusp_tip_fold_lam100.npz")
    assert not fold_near(system, s0, approach, arclength=True).converged
    work = []
    owner = SimpleNamespace(elastic=False, low_speed=False, count=work.append)
    search = pulloff.PulloffSearch(owner=owner, estimate=-16.688497)
    fold = search.fold_walked_on_mesh(system, (system.mesh.nodes, s0, approach))  # (the guess is on this mesh)
    assert fold is not None and fold.system is system
    assert fold.load == pytest.approx(-16.689518, abs=2e-6)
    F, *_ = system.residual(fold.s, fold.approach)
    assert np.max(np.abs(F)) < 1e-9
    # a fold of W: displacement control a little either side of it finds higher loads
    for D in (fold.approach - 1e-4, fold.approach + 1e-4):
        out = system.newton(fold.s, D, Constraint.displacement_control(D))
        assert not out.converged or out.load > fold.load
    assert sum(work) > 0


def fallback_search(monkeypatch, walked, descends=True):
    """A PulloffSearch whose other ways to a fold from a guess all fail; its walk on the mesh gives ``walked``."""
    owner = SimpleNamespace(elastic=not descends, low_speed=False, count=lambda iterations: None)

    def no_load(system, target, guess, cold=True):
        raise SolveFailure(f"Newton did not converge at W = {target:g}")

    def no_bracket(*args, **kwargs):
        raise pulloff.ContinuationFailure("pull-off refinement: the branch ends before the load minimum")

    owner.solve_load = no_load
    search = pulloff.PulloffSearch(owner=owner, estimate=-16.7)
    search.moving_meshes = False
    monkeypatch.setattr(pulloff, "interpolate_state", lambda mesh, tabor, X, s, approach: s)
    monkeypatch.setattr(pulloff, "refine_pulloff", no_bracket)
    search._direct_fold = lambda system, s0, guess: None
    calls = []
    search.fold_walked_on_mesh = lambda system, guess: calls.append(guess) or walked
    return search, calls


def test_a_pulloff_on_a_mesh_is_walked_to_only_after_every_other_way_from_the_guess_failed(monkeypatch):
    system = SimpleNamespace(mesh="mesh", tabor=100.0)
    guess = ("X", "s", 18.58)
    search, calls = fallback_search(monkeypatch, walked="the fold walked to")
    assert search._pulloff_on(system, guess, cold=False) == "the fold walked to" and calls == [guess]
    search, calls = fallback_search(monkeypatch, walked=None)
    with pytest.raises(SolveFailure, match="at W = 0"):  # the last resort's own failure
        search._pulloff_on(system, guess, cold=False)
    assert calls == [guess]
    search, calls = fallback_search(monkeypatch, walked="the fold walked to", descends=False)
    with pytest.raises(SolveFailure, match="at W = 0"):  # not for a solid whose branch is not followed
        search._pulloff_on(system, guess, cold=False)
    assert calls == []


def search_at_own_speed(fixed_speed=False, elastic=False):
    """A PulloffSearch of a case at V0 = 1 (V = a0(W)) whose stable side and descent at its own speed are faked."""
    problem = SimpleNamespace(fixed_speed=fixed_speed, speed=lambda load: 2.0 * abs(load) ** 0.5)
    search = pulloff.PulloffSearch(owner=SimpleNamespace(elastic=elastic, low_speed=False, problem=problem),
                                   estimate=-1.0)
    search._stable_side = lambda fold: "above"
    search.descend_at_own_speed = lambda above: SimpleNamespace(load=-5.9)
    return search


def test_a_fold_at_another_speed_is_walked_to_its_own_speed_where_the_branch_is_followed():
    fold = SimpleNamespace(load=-5.3)
    assert search_at_own_speed().at_own_speed(fold).load == -5.9
    for held in (search_at_own_speed(fixed_speed=True), search_at_own_speed(elastic=True)):
        assert held.at_own_speed(fold) is fold
    search = search_at_own_speed()
    search._stable_side = lambda fold: None
    assert search.at_own_speed(fold) is fold

    def descend(above):
        raise SolveFailure("pull-off: the descent along the branch failed (continuation step collapsed)")

    search = search_at_own_speed()
    search.descend_at_own_speed = descend
    assert search.at_own_speed(fold) is fold


@pytest.mark.parametrize("load, expected", [(-1.0, 2.0), (-1.0201, 2.02), (-4.0, 2.0 * np.exp(0.01)),
                                            (-0.25, 2.0 * np.exp(-0.01))])
def test_a_walk_at_its_own_speed_moves_v_towards_that_of_its_load_by_at_most_its_step(load, expected):
    """V = 2 sqrt|W| here, and the walk's mesh is at V = 2 (that of W = -1)."""
    speed = search_at_own_speed()._walk_speed(SimpleNamespace(speed=2.0), SimpleNamespace(load=load), 0.01)
    assert speed == pytest.approx(expected, rel=1e-12)


def test_the_secant_on_ln_v_takes_its_own_slope_within_bounds_else_the_one_measured_before():
    """residual(x) = 0.9 (x - 2): the secant through two iterates lands on the root; with one iterate the step
    takes the slope given (as a level's first round takes the one measured on the level before), and a
    secant slope outside the bounds is not used."""
    def residual(x):
        return 0.9 * (x - 2.0)

    xs = [0.0, 0.5]
    assert pulloff.secant_slope(xs, [residual(x) for x in xs], (0.25, 2.0)) == pytest.approx(0.9)
    assert pulloff.guarded_secant_step(xs, [residual(x) for x in xs], (0.25, 2.0)) == pytest.approx(2.0)
    assert pulloff.guarded_secant_step([0.0], [residual(0.0)], (0.25, 2.0)) == pytest.approx(1.8)
    assert pulloff.guarded_secant_step([0.0], [residual(0.0)], (0.25, 2.0), 0.9) == pytest.approx(2.0)
    assert pulloff.secant_slope(xs, [residual(x) for x in xs], (1.0, 2.0)) is None
    assert pulloff.guarded_secant_step(xs, [residual(x) for x in xs], (1.0, 2.0), 0.9) == pytest.approx(2.0)
