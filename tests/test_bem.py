"""The BEM core on small meshes: Newton, continuation through the folds, mesh adaptation, contact measures."""
import math

import numpy as np
import pytest

from rollsweep.bem.adapt import (
    domain_half_length,
    features_from_solution,
    features_settled,
    interpolate_state,
    peaks_moved,
)
from rollsweep.bem.contact import contact_measures
from rollsweep.bem.continuation import (
    Trace,
    follow_curve,
    refine_pulloff,
    separated_state,
    state_metric,
    trace_to_load,
)
from rollsweep.bem.equations import BemSystem, Constraint
from rollsweep.bem.materials import Material
from rollsweep.bem.mesh import Feature, graded_mesh, summed_cumulative, uniform_mesh
from rollsweep.errors import NumericalFailure
from rollsweep.model import gap_from_logy, logy_from_gap


@pytest.fixture(scope="module")
def system():
    """lam = 1, elastic, on a coarse uniform mesh: every solve takes milliseconds."""
    return BemSystem(uniform_mesh(96, 12.0), 1.0, Material(1.0), 1.0)


@pytest.fixture(scope="module")
def loaded(system):
    """The physical solution at W = 0.5 under load control."""
    before, after = trace_to_load(system, 0.5)
    frac = (0.5 - before.load) / (after.load - before.load)
    out = system.newton(before.s + frac * (after.s - before.s),
                        before.approach + frac * (after.approach - before.approach), Constraint.load_control(0.5))
    assert out.converged
    return out


def test_newton_converges_quadratically_near_a_solution(system, loaded):
    F, *_ = system.residual(loaded.s, loaded.approach)
    assert np.max(np.abs(F)) < 1e-9 and loaded.load == pytest.approx(0.5, abs=1e-10)
    again = system.newton(loaded.s, loaded.approach, Constraint.load_control(0.5))
    assert again.converged and again.iterations == 1
    rng = np.random.default_rng(1)
    near = system.newton(loaded.s + 1e-3 * rng.standard_normal(loaded.s.size), loaded.approach,
                         Constraint.load_control(0.5))
    assert near.converged and near.iterations <= 4
    assert np.max(np.abs(near.s - loaded.s)) < 1e-9


def test_a_system_at_a_nearby_speed_from_the_derivatives_solves_as_the_assembled_one():
    """A viscoelastic system moved by 1e-7 in ln V to first order: its matrices lie within (1e-7)^2 times their
    size of those assembled there, and Newton ends at the same state to 1e-12; beyond LINEAR_SPEED_STEP, or
    without derivatives, it is not made."""
    from rollsweep.bem.equations import LINEAR_SPEED_STEP

    mesh = graded_mesh([Feature(-1.0, 1.0, 0.05)], 8.0, 1.0)
    base = BemSystem(mesh, 2.0, Material(1e-3), 0.7, speed_derivative=True)
    speed = 0.7 * math.exp(1e-7)
    near, exact = base.at_nearby_speed(speed), BemSystem(mesh, 2.0, Material(1e-3), speed)
    scale = np.max(np.abs(exact.G))
    assert np.max(np.abs(near.G - exact.G)) < 1e-13 * scale and np.max(np.abs(near.D - exact.D)) < 1e-13 * scale
    assert near.speed == speed and near.speed_derivatives is base.speed_derivatives
    before, after = trace_to_load(exact, 0.3)
    guess = (after.s, after.approach, Constraint.load_control(0.3))
    solved = [system.newton(*guess) for system in (near, exact)]
    assert all(out.converged for out in solved)
    assert np.max(np.abs(solved[0].s - solved[1].s)) < 1e-12
    assert base.at_nearby_speed(0.7 * math.exp(2 * LINEAR_SPEED_STEP)) is None
    assert exact.at_nearby_speed(speed) is None


def test_chord_steps_reach_plain_newtons_solution_with_fewer_factorisations(system, loaded, monkeypatch):
    """The frozen-Jacobian tail ends at the same solution and det sign, to the step tolerance."""
    from rollsweep.bem import equations

    calls = []
    factorise = equations.linalg.lu_factor
    monkeypatch.setattr(equations.linalg, "lu_factor", lambda *a, **k: calls.append(1) or factorise(*a, **k))
    start = loaded.s + 1e-2 * np.random.default_rng(2).standard_normal(loaded.s.size)
    outcomes = {}
    for chord in (False, True):
        calls.clear()
        outcomes[chord] = (system.newton(start, loaded.approach, Constraint.load_control(0.5), chord=chord),
                           len(calls))
    (plain, plain_lu), (frozen, frozen_lu) = outcomes[False], outcomes[True]
    assert plain.converged and frozen.converged
    assert np.max(np.abs(frozen.s - plain.s)) < 1e-9 and frozen.det_sign == plain.det_sign > 0
    assert frozen_lu < plain_lu


def test_load_and_displacement_control_agree_and_the_physical_branch_has_det_b_positive(system, loaded):
    assert loaded.det_sign > 0
    fixed = system.newton(loaded.s, loaded.approach, Constraint.displacement_control(loaded.approach))
    assert fixed.converged and fixed.load == pytest.approx(0.5, abs=1e-9)
    slope = system.load_slope(loaded.s, loaded.approach)
    assert slope > 0  # W rises with Delta on the stable branch


def test_newton_reports_non_convergence_with_a_reason(system, loaded):
    out = system.newton(loaded.s, loaded.approach, Constraint.load_control(0.5), max_iter=1, tol=0.0)
    assert not out.converged and "did not converge in 1 iterations" in out.reason
    # with patience, an iteration still converging at max_iter gets that many more steps
    out = system.newton(loaded.s, loaded.approach, Constraint.load_control(0.5), max_iter=1, tol=0.0, patience=3)
    assert not out.converged and out.iterations == 4 and "did not converge in 4 iterations" in out.reason


def test_the_traced_curve_passes_its_folds_with_unit_tangents(system):
    trace = Trace()
    start = separated_state(system)
    points = []
    for point in follow_curve(system, start, trace, max_steps=400):
        points.append(point)
        if point.t_load > 0 and point.load > 1.0:
            break
    loads = np.array([p.load for p in points])
    assert all(math.hypot(p.t_approach, p.t_load) == pytest.approx(1.0) for p in points)
    assert loads.min() < -1.0 < 1.0 < loads[-1]  # through the pull-off fold and back to compression
    assert trace.newton_iterations > 0 and len(trace.points) == len(points)


def test_the_refined_pull_off_is_the_stationary_minimum_of_the_traced_curve(system):
    trace = Trace()
    points = []
    for point in follow_curve(system, separated_state(system), trace, max_steps=400):
        points.append(point)
        if point.t_load > 0 and point.load > 0.5:
            break
    i = int(np.argmin([p.load for p in points]))
    out, iterations = refine_pulloff(system, points[i].s, points[i].approach)
    assert out.load <= points[i].load + 1e-12 and out.load == pytest.approx(points[i].load, rel=1e-2)
    assert abs(system.load_slope(out.s, out.approach)) < 1e-6 * (1 + abs(out.load)) and iterations > 0


def test_the_curve_traced_with_the_state_in_the_arclength_is_the_same_curve(system):
    """With the state counted in the arclength the points still solve F = 0, the tangents are unit in that metric,
    and the trace passes the pull-off fold: refined from either trace's lowest point, the same load minimum."""
    metric = state_metric(system.mesh)
    lowest = {}
    for weighted in (False, True):
        points = []
        for point in follow_curve(system, separated_state(system), Trace(), max_steps=600,
                                  metric=metric if weighted else None):
            points.append(point)
            if point.t_load > 0 and point.load > 0.5:
                break
        if weighted:
            for p in points:
                assert np.max(np.abs(system.residual(p.s, p.approach)[0])) < 1e-6
                norm = p.t_approach ** 2 + p.t_load ** 2 + float(metric @ p.t_state ** 2)
                assert norm == pytest.approx(1.0)
        i = int(np.argmin([p.load for p in points]))
        lowest[weighted], _ = refine_pulloff(system, points[i].s, points[i].approach, xtol=1e-12)
    assert lowest[True].load == pytest.approx(lowest[False].load, abs=1e-10)


def test_a_load_below_pull_off_is_a_numerical_failure(system):
    with pytest.raises(NumericalFailure, match="load below pull-off"):
        trace_to_load(system, -5.0)


def test_interpolating_a_state_keeps_it_on_its_own_mesh_and_continues_the_end_gaps_by_the_rigid_rise():
    mesh = uniform_mesh(40, 8.0)
    s = np.sin(mesh.nodes)
    assert np.array_equal(interpolate_state(mesh, 1.0, mesh.nodes, s, 0.2), s)
    wide = uniform_mesh(80, 16.0)
    out = interpolate_state(wide, 1.0, mesh.nodes, s, 0.2)
    gap = gap_from_logy(s, 1.0)[0]
    for outside, end in ((wide.nodes < -4.0, 0), (wide.nodes > 4.0, -1)):
        rise = 0.5 * (wide.nodes[outside] ** 2 - mesh.nodes[end] ** 2)
        assert np.allclose(gap_from_logy(out[outside], 1.0)[0], gap[end] + rise)


def test_interpolating_a_state_with_a_large_approach_keeps_its_outermost_gaps_open():
    # lam = 20, V0 = 10 pull-off: Delta = 20 on a domain of half-length 6, the deflection as large as Delta;
    # the rigid gap X^2/2 - Delta put the outermost node of a finer mesh in contact
    coarse, fine = uniform_mesh(24, 12.0), uniform_mesh(48, 12.0)
    approach = 20.0
    gap = 0.5 * coarse.nodes ** 2 + 3.0  # the gap of a deflected state: open everywhere
    out = interpolate_state(fine, 20.0, coarse.nodes, logy_from_gap(gap, 20.0), approach)
    assert np.all(gap_from_logy(out, 20.0)[0] > 3.0 - 1e-12)
    assert np.allclose(gap_from_logy(out, 20.0)[0], 0.5 * fine.nodes ** 2 + 3.0, rtol=0.01)


def test_features_settle_and_peaks_move_by_their_element_size():
    measures = {"peak_left": -1.0, "peak_right": 1.1, "gap_left": -0.8, "gap_right": 0.9, "width_left": 0.2,
                "width_right": 0.2}
    feats = features_from_solution(measures, speed=0.05)
    assert features_settled(feats, features_from_solution(measures, speed=0.05))
    peak = next(f for f in feats if f.name == "peak_right")
    assert peak.size == pytest.approx(0.01)  # width/20, below V/2 = 0.025
    moved = dict(measures, peak_right=1.1 + 3 * peak.size / 0.25)
    assert peaks_moved(feats, moved) and not peaks_moved(feats, measures)
    assert not features_settled(feats, features_from_solution(moved, speed=0.05))
    symmetric = features_from_solution(measures, speed=0.05, symmetric=True)
    named = {f.name: f for f in symmetric}
    assert named["peak_left"].left == pytest.approx(-named["peak_right"].left)


def test_the_summed_cumulative_by_pieces_is_the_sum_of_the_whole_formulas_to_the_last_bit():
    """summed_cumulative evaluates each feature's three pieces on their own slices; the meshes it gives must
    be those of the whole formula summed, bit for bit (features with crossed ends keep the whole formula)."""
    rng = np.random.default_rng(7)
    x = np.unique(rng.uniform(-8.0, 8.0, 3000))
    for _ in range(50):
        feats = []
        for _ in range(int(rng.integers(1, 8))):
            left = rng.uniform(-6.0, 5.0)
            width = rng.choice([0.0, rng.uniform(0.0, 2.0), -rng.uniform(0.0, 0.05)])
            feats.append(Feature(left, left + width, 10 ** rng.uniform(-4, -1), rng.choice([0.1, 0.25, 0.5])))
        points = np.sort(np.concatenate([x, [f.left for f in feats], [f.right for f in feats]]))
        whole = sum(f.cumulative(points) for f in feats)
        assert np.array_equal(summed_cumulative(feats, points), whole)


def test_graded_meshes_scale_their_elements_with_the_multiplier():
    feats = [Feature(-1.0, 1.0, 0.05, 0.25)]
    coarse, fine = graded_mesh(feats, 8.0, 1.0), graded_mesh(feats, 8.0, 2.0)
    assert fine.size == pytest.approx(2 * coarse.size, rel=0.05)
    assert coarse.boundaries[0] == -8.0 and coarse.boundaries[-1] == 8.0
    assert np.max(coarse.widths[np.abs(coarse.nodes) < 1]) < 1.2 * 0.05


def test_the_domain_grows_as_the_tolerance_tightens():
    sizes = [domain_half_length(1.0, 0.1, tol) for tol in (1e-2, 1e-3, 1e-4)]
    assert sizes == sorted(sizes) and sizes[0] >= 6.0
    assert domain_half_length(1.0, 30.0, 1e-3) >= 4 * 2 / math.sqrt(math.pi) * math.sqrt(30.0)


def test_contact_measures_of_a_known_profile():
    from scipy.optimize import minimize_scalar

    def pressure(x):
        return 2.0 * np.exp(-x ** 2) - np.exp(-((x + 1.7) / 0.2) ** 2) - 0.8 * np.exp(-((x - 1.5) / 0.2) ** 2)

    X = np.linspace(-4, 4, 801)  # h = 0.01
    H = 0.5 * X ** 2 - 1.0  # crosses 0 at +-sqrt 2
    m = contact_measures(X, pressure(X), H)
    assert m["gap_left"] == pytest.approx(-math.sqrt(2), abs=1e-4)  # linear interpolation: O(h^2)
    assert m["gap_right"] == pytest.approx(math.sqrt(2), abs=1e-4)
    for side, bounds in (("left", (-2.0, -1.4)), ("right", (1.2, 1.8))):
        exact = minimize_scalar(pressure, bounds=bounds, method="bounded", options={"xatol": 1e-10}).x
        assert m[f"peak_{side}"] == pytest.approx(exact, abs=1e-4)  # the parabola through three nodes
    assert m["pmin_left"] < m["pmin_right"] < 0
    separated = contact_measures(X, -np.exp(-X ** 2), 0.5 * X ** 2 + 0.1)
    assert separated["gap_left"] is None and separated["gap_right"] is None


def test_the_second_order_predictor_finds_the_same_points_in_fewer_newton_iterations(system):
    """At a fixed step the corrector solves on the same hyperplanes (normal to the tangent through x + h t) with or
    without the curvature term, so the points agree to the path tolerance; started O(h^3) from the curve instead of
    O(h^2), it needs fewer iterations for them (78 against 94 over these 40 points)."""
    points, iterations = {}, {}
    for curvature in (False, True):
        trace = Trace()
        walk = follow_curve(system, separated_state(system), trace, step=0.1, max_step=0.1, curvature=curvature)
        points[curvature] = [next(walk) for _ in range(40)]
        iterations[curvature] = trace.newton_iterations
    for old, new in zip(points[False], points[True]):
        assert new.load == pytest.approx(old.load, abs=1e-6) and new.approach == pytest.approx(old.approach, abs=1e-6)
    assert iterations[True] < iterations[False], iterations
