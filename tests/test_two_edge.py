"""The viscoelastic pull-off with both tensile peaks pinned and the axis free (rollsweep.solvers.two_edge)."""
import functools
from types import SimpleNamespace

import numpy as np
import pytest

from rollsweep import Problem, solve
from rollsweep.bem.adapt import interpolate_state
from rollsweep.bem.equations import Constraint
from rollsweep.bem.materials import Material
from rollsweep.bem.mesh import graded_mesh
from rollsweep.model import logy_from_gap
from rollsweep.solvers import rolling, two_edge
from rollsweep.solvers.base import settings_from
from rollsweep.solvers.comoving import MINIMUM_RTOL
from rollsweep.solvers.level import friction, guess_measures, measure_state
from rollsweep.solvers.pinned import interpolation_row

LAM, K, V = 3.0, 1e-3, 1.0


@functools.lru_cache(maxsize=None)
def loaded():
    """A loaded state (W = 0.1) with its measures, and a pull-off solver of the same lam and V to own meshes."""
    res = solve(Problem(LAM, K, 0.1, V=V), fields=True)
    assert res.converged, res.reason
    X, s = res.fields.X, logy_from_gap(res.fields.H, LAM)
    measures = guess_measures((X, s, res.Delta), LAM)
    owner = rolling.CaseSolver(Problem(LAM, K, "pulloff", V=V), Material(K), settings_from(None))
    return res, (X, s, res.Delta, measures, 0.0), owner


def crossing(X, s, near):
    """Where the piecewise-linear s crosses the pinned gap next to ``near``."""
    i = int(np.argmin(np.abs(X - near)))
    for lo in (i - 1, i):
        t = (two_edge.PEAK_LOG_GAP - s[lo]) / (s[lo + 1] - s[lo])
        if 0.0 <= t <= 1.0:
            return X[lo] + t * (X[lo + 1] - X[lo])
    raise AssertionError("no crossing next to the peak")


def pinned_at_its_peaks(shift=0.0):
    """The loaded state solved with both peaks pinned on the first mesh of its branch, everything moved by
    ``shift``."""
    res, (X, s, approach, measures, _), owner = loaded()
    moved = {key: (value + shift if value is not None and key not in ("width_left", "width_right", "pmin_left",
                                                                      "pmin_right") else value)
             for key, value in measures.items()}
    branch = two_edge.TwoEdgeBranch(owner, LAM, V, 0.5 * res.L, 1.0, moved)
    sample = branch.first((X + shift, s, approach, moved, shift))
    assert sample is not None
    return res, sample


def test_the_state_solved_with_the_axis_fixed_solves_the_bordered_system_pinned_where_its_peaks_are():
    """On one mesh: the load-controlled state at W = 0.1 is the solution of the bordered system with both rows
    pinned where its s crosses the pinned gap, from a perturbed start, with x0 = 0 and the same W and Delta."""
    res, (X, s, approach, _, _), owner = loaded()
    _, sample = pinned_at_its_peaks()
    system = sample.level.system
    fixed = system.newton(interpolate_state(system.mesh, LAM, X, s, approach), approach,
                          Constraint.load_control(0.1), patience=40)
    assert fixed.converged
    m = measure_state(system, fixed.s)
    rows = [interpolation_row(system.mesh.nodes, crossing(system.mesh.nodes, fixed.s, m[key]))
            for key in ("peak_left", "peak_right")]
    s_out, delta_out, shift, _, _ = two_edge.two_edge_newton(system, fixed.s + 1e-3 * np.cos(system.mesh.nodes),
                                                          approach + 0.01, 0.02, rows)
    assert abs(shift) < 1e-9
    assert delta_out == pytest.approx(fixed.approach, abs=1e-9)
    assert system.load(s_out) == pytest.approx(0.1, abs=1e-9)


def test_the_pinned_state_in_the_axis_frame_has_the_loaded_results_friction():
    """The loaded state pinned at its own peaks on its branch's first mesh: x0 within a small fraction of the
    peak width, W within what the peaks' place on another mesh moves it (measured: 5e-4 in each peak, and
    dW/dc = 2 there, 0.098), and F_T* by both formulas in the axis frame within the tolerance of the result."""
    res, sample = pinned_at_its_peaks()
    width = min(sample.measures["width_left"], sample.measures["width_right"])
    assert abs(sample.shift) < 0.1 * width
    assert sample.load == pytest.approx(0.1, abs=4e-3)
    ft, moment = friction(two_edge.axis_level(sample))
    assert ft == pytest.approx(res.FT_star, rel=2e-2) and moment == pytest.approx(ft, rel=1e-3)


def test_steady_rolling_shifted_along_x_is_the_same_solution_with_the_axis_moved():
    """Shift invariance, which the route rests on: the same branch built about contact moved by 0.37 gives the
    same load and Delta, and an axis moved by 0.37."""
    _, here = pinned_at_its_peaks()
    _, there = pinned_at_its_peaks(shift=0.37)
    assert there.shift - here.shift == pytest.approx(0.37, abs=1e-9)
    assert there.load == pytest.approx(here.load, abs=1e-9)
    assert there.level.approach == pytest.approx(here.level.approach, abs=1e-9)


def test_the_route_is_taken_by_viscoelastic_pulloffs_above_lam_3_on_automatic_meshes_only():
    def route(tabor, k, load="pulloff", **settings):
        return rolling.CaseSolver(Problem(tabor, k, load, V0=1.0), Material(k), settings_from(None, **settings)).two_edge

    assert route(20.0, 1e-3) and route(100.0, 1e-4)
    assert not route(two_edge.TWO_EDGE_TABOR, 1e-3)  # up to lam = 3 the direct folds' answer stands
    assert not route(20.0, 1.0)  # elastic: one pin (rollsweep.solvers.pinned)
    assert not route(20.0, 1e-3, 0.1)
    assert not route(20.0, 1e-3, N=2000, L=10.0)



def test_a_warm_start_from_a_neighbour_gives_the_cases_own_pulloff_to_the_last_bit():
    """A sweep hands each case its neighbour in V0; the route starts from its own loaded state whatever it is
    handed, so the answer is that of the cold start exactly (a neighbour's load used to set the domain and the
    family, and moved lam = 10, V0 = 1 by 6e-6 |W|)."""
    neighbour = solve(Problem(5.0, K, "pulloff", V0=10.0), fields=True)
    warm = solve(Problem(5.0, K, "pulloff", V0=1e3), initial=neighbour)
    cold = solve(Problem(5.0, K, "pulloff", V0=1e3))
    assert warm.converged and cold.converged
    assert (warm.W, warm.FT_star, warm.N) == (cold.W, cold.FT_star, cold.N)


def recorded_multipliers(monkeypatch):
    """The multiplier of each solve with both edges pinned from now on: a list that fills as they are made."""
    multipliers = []
    branch_solve = two_edge.TwoEdgeBranch.solve

    def recorded(self, edge, guess):
        multipliers.append(self.multiplier)
        return branch_solve(self, edge, guess)

    monkeypatch.setattr(two_edge.TwoEdgeBranch, "solve", recorded)
    return multipliers


def test_the_levels_start_one_coarser_than_a_loaded_cases_and_land_within_the_estimates_of_those_from_m_half(
        monkeypatch):
    """The levels with both edges pinned start at m = 0.354 (TWO_EDGE_COARSER_LEVELS), one level below a loaded
    case's first: their family puts about 2.4 times the loaded case's elements on each level, and from m = 0.5
    the estimates lay far inside the tolerance.  The march stays on m = 0.25.  Against the levels from m = 0.5
    (lam = 5, V0 = 1): W and F_T* within the two estimates, on coarser meshes."""
    problem = Problem(5.0, K, "pulloff", V0=1.0)
    multipliers = recorded_multipliers(monkeypatch)
    coarser = solve(problem)
    assert coarser.converged and coarser.accuracy_met
    first = rolling.FIRST_LEVEL / rolling.LEVEL_RATIO
    assert sorted(set(multipliers))[:2] == pytest.approx([first / rolling.LEVEL_RATIO, first], rel=1e-12)
    monkeypatch.setattr(rolling, "TWO_EDGE_COARSER_LEVELS", 0)
    multipliers.clear()
    from_half = solve(problem)
    assert from_half.converged and from_half.accuracy_met
    assert min(multipliers) == pytest.approx(rolling.FIRST_LEVEL * two_edge.MARCH_MULTIPLIER, rel=1e-12)
    assert coarser.N < from_half.N
    assert abs(coarser.W - from_half.W) <= coarser.W_error_estimate + from_half.W_error_estimate
    assert abs(coarser.FT_star - from_half.FT_star) <= coarser.error_estimate + from_half.error_estimate


def test_a_quantity_converging_like_h_squared_is_predicted_exactly_from_the_two_levels_before():
    def x(m):
        return 0.25 - 3e-3 / m ** 2

    assert two_edge.predicted_at(1.5, (0.7, x(0.7)), (1.1, x(1.1))) == pytest.approx(x(1.5), rel=1e-14)


def test_the_later_levels_are_solved_once_at_the_predicted_minimum_and_give_the_minimised_answer(monkeypatch):
    """From the third Richardson level on, the minimum's c and load are predicted from the two levels before
    (TwoEdgeSearch.predicted) and solved once, instead of found again by parabolas and rounds in V.  Against
    the levels minimised each (the prediction switched off): W within the two estimates, F_T* within them (c
    moves F_T* at first order, but the prediction misses c by O(h^4))."""
    problem = Problem(5.0, K, "pulloff", V0=1.0)
    solves = recorded_multipliers(monkeypatch)
    predicted = solve(problem)
    finest = sorted(set(solves))[-2:]
    assert predicted.converged and predicted.accuracy_met
    assert [solves.count(m) for m in finest] == [2, 2]  # the solve, and one round in V
    solves.clear()
    monkeypatch.setattr(two_edge.TwoEdgeSearch, "predicted", lambda self, multiplier: None)
    minimised = solve(problem)
    assert minimised.converged and minimised.accuracy_met
    # parabolas (3 solves), and two rounds in V, the first with the slope of the level before
    assert [solves.count(m) for m in finest] == [5, 5]
    assert abs(predicted.W - minimised.W) <= predicted.W_error_estimate + minimised.W_error_estimate
    assert abs(predicted.FT_star - minimised.FT_star) <= predicted.error_estimate + minimised.error_estimate


def test_the_round_in_v_after_a_predicted_solve_takes_the_matrices_to_first_order_and_gives_the_same_pulloff(
        monkeypatch):
    """The one round in V left after a predicted level's solve (1e-8 in ln V) is made from that solve's matrices
    and their derivatives in ln V, starting from its factorisation: no assembly and one factorisation fewer on
    each of the two finest meshes, and the pull-off of the assembled rounds to 1e-12."""
    from rollsweep.bem import equations

    problem = Problem(5.0, K, "pulloff", V0=1.0)
    assembled, nearby, factorised = [], [], []
    build, near, factorise = (equations.influence_matrices, equations.BemSystem.at_nearby_speed,
                              two_edge.linalg.lu_factor)
    monkeypatch.setattr(equations, "influence_matrices", lambda nodes, *a, **kw: assembled.append(nodes.size)
                        or build(nodes, *a, **kw))
    monkeypatch.setattr(equations.BemSystem, "at_nearby_speed",
                        lambda self, speed: nearby.append(self.size) or near(self, speed))
    monkeypatch.setattr(two_edge.linalg, "lu_factor", lambda A, **kw: factorised.append(A.shape[0] - 2)
                        or factorise(A, **kw))
    linear = solve(problem)
    finest = sorted(set(assembled))[-2:]
    assert [assembled.count(n) for n in finest] == [1, 1] and sorted(nearby) == finest
    linear_factorisations = [factorised.count(n) for n in finest]
    assembled.clear()
    factorised.clear()
    monkeypatch.setattr(two_edge.TwoEdgeBranch, "linearise", lambda self: self)
    plain = solve(problem)
    assert [assembled.count(n) for n in finest] == [2, 2]
    assert all(lin < pl for lin, pl in zip(linear_factorisations, [factorised.count(n) for n in finest]))
    assert linear.accuracy_met and plain.accuracy_met
    assert linear.W == pytest.approx(plain.W, abs=1e-12)
    assert linear.FT_star == pytest.approx(plain.FT_star, abs=1e-12)


def test_the_marchs_vertex_is_that_of_the_parabola_through_its_lowest_sample_and_neighbours():
    def sample(c, load):
        return SimpleNamespace(edge=c, load=load)

    path = [sample(c, 2.0 * (c - 0.3) ** 2 - 4.0) for c in (0.5, 0.4, 0.33, 0.27)]
    assert two_edge.march_vertex(path, 2) == pytest.approx(0.3, rel=1e-12)
    flat = [sample(0.5, -2.5), sample(0.4, -2.5), sample(0.3, -2.5)]
    assert two_edge.march_vertex(flat, 1) == 0.4  # no curvature: the sample's own c


def test_the_march_stops_once_the_pinned_peaks_lie_inside_one_bridge_and_finds_the_same_lowest_load(monkeypatch):
    """The march's tail, where c is below MARCH_BRIDGE of the widest tensile peak, only follows the plateau of a
    single bridge: cut there, it finds the same lowest sample in fewer solves (lam = 5, k = 1e-3, V0 = 1: 34
    against 47).  Over the 33 pinned pull-offs measured (stress sample and bench grid) the lowest sample lay at
    c = 0.24-114 widths, and every result was bit for bit the same."""
    marches = []
    march = two_edge.TwoEdgeBranch.march

    def recorded(self, start, speed_of):
        out = march(self, start, speed_of)
        marches.append((out[0].edge, out[0].load, len(self.samples)))
        return out

    monkeypatch.setattr(two_edge.TwoEdgeBranch, "march", recorded)
    cut = solve(Problem(5.0, K, "pulloff", V0=1.0))
    monkeypatch.setattr(two_edge, "MARCH_BRIDGE", 0.0)
    whole = solve(Problem(5.0, K, "pulloff", V0=1.0))
    (c_cut, w_cut, n_cut), (c_whole, w_whole, n_whole) = marches
    assert (c_cut, w_cut) == (c_whole, w_whole)
    assert n_cut <= n_whole - 10
    assert (cut.W, cut.FT_star) == (whole.W, whole.FT_star)


def test_the_first_level_found_by_parabolas_from_the_marchs_vertex_is_brents_minimum(monkeypatch):
    """The first level's minimum is found from the march's parabola vertex: V settled at that c, parabolas from
    FIRST_PARABOLA_STEP, then from PARABOLA_STEP (12 solves at lam = 5, V0 = 1, against 18 by bracket, Brent and
    a minimisation after the first round in V).  Brent on the same branch, bracketed about it, finds a load at
    most MINIMUM_RTOL |W| lower (the tolerance both searches stop at)."""
    found = {}
    first_minimum = two_edge.TwoEdgeSearch.first_minimum

    def kept(self, multiplier):
        found["branch"], found["best"] = first_minimum(self, multiplier)
        found["multiplier"] = multiplier
        return found["branch"], found["best"]

    monkeypatch.setattr(two_edge.TwoEdgeSearch, "first_minimum", kept)
    solves = recorded_multipliers(monkeypatch)
    res = solve(Problem(5.0, K, "pulloff", V0=1.0))
    assert res.converged and res.accuracy_met
    assert solves.count(found["multiplier"]) <= 12
    branch, best = found["branch"], found["best"]
    branch.minimum(branch.bracket_near(best))
    brent = branch.lowest()
    assert best.load - brent.load <= MINIMUM_RTOL * abs(best.load)
    assert abs(best.edge - brent.edge) < 1e-4 * best.edge


def test_where_the_marchs_vertex_does_not_solve_at_once_its_lowest_state_is_carried_there(monkeypatch):
    """The first level's first solve (the march's vertex on the level's mesh) failing, the march's lowest state
    is carried to the level's V at its own c instead; the pull-off is the same within its estimates."""
    problem = Problem(5.0, K, "pulloff", V0=1.0)
    plain = solve(problem)
    branch_solve, failed = two_edge.TwoEdgeBranch.solve, []

    def first_fails(self, edge, guess):
        if self.multiplier == pytest.approx(rolling.FIRST_LEVEL / rolling.LEVEL_RATIO, rel=1e-12) and not failed:
            failed.append(edge)
            return None
        return branch_solve(self, edge, guess)

    monkeypatch.setattr(two_edge.TwoEdgeBranch, "solve", first_fails)
    carried = solve(problem)
    assert failed and carried.converged and carried.accuracy_met
    assert abs(carried.W - plain.W) <= carried.W_error_estimate + plain.W_error_estimate
    assert abs(carried.FT_star - plain.FT_star) <= carried.error_estimate + plain.error_estimate


def test_where_the_loaded_start_fails_the_search_starts_from_the_first_route_load_that_solves(monkeypatch):
    """The march needs a loaded state on the branch, not one at W = 0.1: with that cold start failing, the
    search starts from W = 1 (as lam = 100, k = 0.1, V0 = 1e-5 might, whose W = 0.1 start is reached only by a
    continuation in W that stalls), says so, and finds the same pull-off within its estimates."""
    problem = Problem(5.0, K, "pulloff", V0=1.0)
    plain = solve(problem)
    cold_start = rolling.CaseSolver.cold_start

    def failing_at_start_load(self, half):
        if self.stage.target == two_edge.START_LOAD:
            raise rolling.SolveFailure("forced")
        return cold_start(self, half)

    monkeypatch.setattr(rolling.CaseSolver, "cold_start", failing_at_start_load)
    res = solve(problem)
    assert res.converged and res.accuracy_met, res.reason
    assert "loaded start of the search with both edges pinned failed (at W = 0.1: forced)" in res.reason
    assert "so it was made at W = 1" in res.reason
    assert abs(res.W - plain.W) <= res.W_error_estimate + plain.W_error_estimate
    assert abs(res.FT_star - plain.FT_star) <= res.error_estimate + plain.error_estimate


def test_where_the_loaded_starts_route_fails_in_w_the_search_starts_from_the_state_it_reached(monkeypatch):
    """The W = 0.1 start stalling in lam and its route from W = 1 failing in W (as at lam = 100, k = 0.1,
    V0 = 1e-5), the search starts from the route's state at W = 1, which is not solved again, says so, and finds
    the same pull-off within its estimates."""
    problem = Problem(5.0, K, "pulloff", V0=1.0)
    plain = solve(problem)
    continue_in_tabor, cold_start, starts = rolling.CaseSolver.continue_in_tabor, rolling.CaseSolver.cold_start, []

    def stalling_at_start_load(self, stage, level, tabor, half):
        if not stage.pulloff and stage.target == two_edge.START_LOAD:
            raise rolling.TaborStall(stage.tabor, level)
        return continue_in_tabor(self, stage, level, tabor, half)

    def counted(self, half):
        starts.append(self.stage.target)
        return cold_start(self, half)

    def failing_in_load(self, level, target, half):
        raise rolling.SolveFailure("forced")

    monkeypatch.setattr(rolling.CaseSolver, "continue_in_tabor", stalling_at_start_load)
    monkeypatch.setattr(rolling.CaseSolver, "cold_start", counted)
    monkeypatch.setattr(rolling.CaseSolver, "continue_in_load", failing_in_load)
    res = solve(problem)
    assert res.converged and res.accuracy_met, res.reason
    assert "and from W = 1: forced)" in res.reason
    assert "so it was made at W = 1, the state its route had reached there" in res.reason
    assert starts.count(1.0) == 1
    assert abs(res.W - plain.W) <= res.W_error_estimate + plain.W_error_estimate
    assert abs(res.FT_star - plain.FT_star) <= res.error_estimate + plain.error_estimate


@pytest.mark.slow
def test_the_pulloff_at_lam_20_and_v0_0_1_is_the_bridge_below_the_first_minimum_of_w():
    """lam = 20, k = 1e-3, V0 = 0.1: W(c) has a first minimum at -4.715 (c = 2.48, V = 0.2452), which the
    descent in Delta took for the pull-off (-4.720736 +- 1e-3), and its lowest load at a bridge about one peak
    width wide, far behind the axis.  Measured with both edges pinned: -4.9672357 +- 2.1e-6, F_T* = 6.636194 +-
    2.0e-5 (moment form 6.636215).

    Checked on another path (``scripts/check_pulloff_state.py``): the finest state carried to the solver's
    graded mesh built from its measures at m = 5.66 (no pinned core, the axis fixed), and the fold of W(Delta)
    found there by the extended system.  Measured at lam = 20, V0 = 1 on m = 5.66 and 8: -10.190205 and
    -10.190228, Richardson -10.190251 against the pinned -10.1902517; a single mesh lies above the limit by
    its discretisation error, 4.6e-5 at m = 5.66 there."""
    res = solve(Problem(20.0, 1e-3, "pulloff", V0=0.1), fields=True)
    assert res.converged and res.accuracy_met, res.reason
    assert res.W < -4.9  # below the first minimum, by 5 %
    assert res.W == pytest.approx(-4.9672357, abs=3 * res.W_error_estimate + 1e-6)
    assert res.FT_star == pytest.approx(res.FT_star_moment, abs=2 * res.error_estimate)
    assert res.x_leading - res.x_trailing < 0.05 and res.x_trailing < -3.0  # the bridge, behind the axis
    X, s = res.fields.X, logy_from_gap(res.fields.H, 20.0)
    owner = rolling.CaseSolver(Problem(20.0, 1e-3, "pulloff", V=res.V), Material(1e-3), settings_from(None))
    measures = guess_measures((X, s, res.Delta), 20.0)
    mesh = graded_mesh(owner.features(measures, res.V), 0.5 * res.L, 4.0 * 2.0 ** 0.5)
    system = owner.system(20.0, mesh, res.V)
    start = system.newton(interpolate_state(mesh, 20.0, X, s, res.Delta), res.Delta,
                          Constraint.displacement_control(res.Delta), patience=40)
    assert start.converged
    fold = owner.pulloff.fold(20.0, mesh, (mesh.nodes, start.s, res.Delta))
    assert res.W - 1e-6 < fold.load < res.W + 1e-4


def test_a_failed_search_with_both_edges_pinned_falls_back_to_the_descent_in_delta_with_a_caveat(monkeypatch):
    cs = rolling.CaseSolver(Problem(30.0, 1e-3, "pulloff", V0=0.1), Material(1e-3), settings_from(None))
    assert cs.two_edge

    def failing(self, *args):
        raise rolling.SolveFailure("pull-off: no minimum of W(c) with both edges pinned")

    monkeypatch.setattr(two_edge.TwoEdgeSearch, "first_minimum", failing)
    monkeypatch.setattr(cs, "_first_level", lambda half, guess: SimpleNamespace(load=-6.1))
    monkeypatch.setattr(cs, "_levels_from", lambda start: ["levels of the descent"])
    assert cs.graded_levels(5.0, None) == ["levels of the descent"]
    assert "both edges pinned failed" in cs.notes[0] and "internal fold" in cs.notes[0]
