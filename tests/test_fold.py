"""The direct pull-off: Newton on the extended (Moore-Spence) system for the fold of W(Delta)."""
import numpy as np
import pytest

from rollsweep.bem import fold
from rollsweep.bem.continuation import Trace, follow_curve, refine_pulloff, separated_state
from rollsweep.bem.equations import BemSystem, Constraint
from rollsweep.bem.materials import Material
from rollsweep.bem.mesh import uniform_mesh
from rollsweep.model import lj_pressure_d2logy, lj_pressure_dlogy


@pytest.fixture(scope="module", params=[1.0, 1e-2], ids=["elastic", "viscoelastic"])
def system(request):
    """lam = 1 on a coarse uniform mesh, elastic and viscoelastic (k = 1e-2, V = 1): milliseconds a solve."""
    return BemSystem(uniform_mesh(96, 12.0), 1.0, Material(request.param), 1.0)


@pytest.fixture(scope="module")
def near_minimum(system):
    """The traced point of the load-approach curve with the least load (near the pull-off)."""
    points = []
    for point in follow_curve(system, separated_state(system), Trace(), max_steps=400):
        points.append(point)
        if point.t_load > 0 and point.load > 0.5:
            break
    return min(points, key=lambda p: p.load)


def test_second_derivative_of_the_pressure_matches_a_finite_difference():
    s = np.linspace(-0.3, 2.0, 9)
    h = 1e-6
    numeric = (lj_pressure_dlogy(np.exp(s + h)) - lj_pressure_dlogy(np.exp(s - h))) / (2 * h)
    assert np.allclose(lj_pressure_d2logy(np.exp(s)), numeric, rtol=1e-7, atol=1e-7)


def test_hessian_action_is_the_derivative_of_the_jacobian_times_a_vector(system, near_minimum):
    """d(J(s) phi)/ds against a central difference of J(s) phi in s."""
    s, phi = near_minimum.s, np.random.default_rng(3).standard_normal(system.size)

    def j_phi(state):
        _, _, dP, dH = system.residual(state, near_minimum.approach)
        return dH * phi - system.coupling * (system.G @ (dP * phi))

    _, _, _, dH = system.residual(s, near_minimum.approach)
    M = fold._hessian_action(system, phi, dH, lj_pressure_d2logy(np.exp(s)))
    direction = np.random.default_rng(4).standard_normal(system.size)
    h = 1e-6
    numeric = (j_phi(s + h * direction) - j_phi(s - h * direction)) / (2 * h)
    assert np.allclose(M @ direction, numeric, rtol=1e-6, atol=1e-6 * np.max(np.abs(numeric)))


def test_fold_is_the_minimum_the_bracketing_search_finds(system, near_minimum):
    """Same load and approach as refine_pulloff (an independent search on W's slope), to its tolerance."""
    reference, _ = refine_pulloff(system, near_minimum.s, near_minimum.approach, xtol=1e-12)
    out = fold.solve_fold(system, near_minimum.s, near_minimum.approach)
    assert out.converged, out.reason
    assert out.load == pytest.approx(reference.load, abs=1e-10)
    assert out.approach == pytest.approx(reference.approach, abs=1e-8)
    assert abs(system.load_slope(out.s, out.approach)) < 1e-9
    assert np.max(np.abs(system.residual(out.s, out.approach)[0])) < 1e-10


def test_fold_newton_converges_quadratically_and_reports_the_curvature(system, near_minimum):
    out = fold.solve_fold(system, near_minimum.s, near_minimum.approach)
    assert out.converged and out.iterations <= 6
    h = 1e-5
    slopes = []
    for D in (out.approach - h, out.approach + h):
        solved = system.newton(out.s, D, Constraint.displacement_control(D))
        slopes.append(system.load_slope(solved.s, D))
    assert out.curvature > 0
    assert out.curvature == pytest.approx((slopes[1] - slopes[0]) / (2 * h), rel=1e-4)
    assert np.allclose(out.tangent, system.displacement_tangent(*system.residual(out.s, out.approach)[2:]), atol=1e-8)


def test_fold_near_starts_from_a_guess_off_the_equations(system, near_minimum):
    """A perturbed state is first put on F = 0 at its Delta, then the extended system converges to the same fold."""
    exact = fold.solve_fold(system, near_minimum.s, near_minimum.approach)
    noisy = near_minimum.s + 0.05 * np.random.default_rng(5).standard_normal(system.size)
    out = fold.fold_near(system, noisy, near_minimum.approach + 0.02)
    assert out.converged, out.reason
    assert out.load == pytest.approx(exact.load, abs=1e-10)


def test_tabor_tangent_is_the_derivative_of_the_fold_in_ln_lam(system, near_minimum):
    """(ds, dDelta)/d ln lam at the fold against a central difference of the folds at lam e^(+-h)."""
    exact = fold.solve_fold(system, near_minimum.s, near_minimum.approach)
    ds, dD = fold.fold_tabor_tangent(system, exact.s, exact.approach)
    h = 1e-4
    folds = []
    for t in (-h, h):
        other = BemSystem(system.mesh, system.tabor * np.exp(t), system.material, system.speed,
                          (system.G, system.D))
        out = fold.solve_fold(other, exact.s + t * ds, exact.approach + t * dD)
        assert out.converged, out.reason
        folds.append(out)
    numeric_s = (folds[1].s - folds[0].s) / (2 * h)
    numeric_D = (folds[1].approach - folds[0].approach) / (2 * h)
    assert dD == pytest.approx(numeric_D, rel=1e-5, abs=1e-8)
    assert np.allclose(ds, numeric_s, rtol=1e-5, atol=1e-5 * np.max(np.abs(numeric_s)))


def test_fold_near_solves_from_a_guess_on_another_mesh_without_the_displacement_controlled_start(system,
                                                                                                   near_minimum):
    """A fold carried over to a finer mesh is close to the new fold: the extended system converges from it as it
    is, and F = 0 at the guess's Delta (which fails at sharp folds) is not solved."""
    from rollsweep.bem.adapt import interpolate_state

    exact = fold.solve_fold(system, near_minimum.s, near_minimum.approach)
    finer = BemSystem(uniform_mesh(128, 12.0), system.tabor, system.material, system.speed)
    s0 = interpolate_state(finer.mesh, finer.tabor, system.mesh.nodes, exact.s, exact.approach)
    calls = []
    finer.newton = lambda *a, **k: calls.append(a) or BemSystem.newton(finer, *a, **k)
    out = fold.fold_near(finer, s0, exact.approach)
    assert out.converged, out.reason
    assert calls == [] and out.iterations <= 7
    assert out.load == pytest.approx(exact.load, rel=1e-2)  # the same fold, on the finer mesh


def _null_vector_delta(system, out):
    """v_Delta of the arclength fold: J v_s + v_Delta 1 = 0 (every row gives it)."""
    _, _, dP, dH = system.residual(out.s, out.approach)
    rows = -(system.gap_jacobian(dP, dH) @ out.tangent)
    assert np.allclose(rows, rows[0], rtol=1e-8, atol=1e-10)
    return rows[0]


def test_arclength_form_finds_the_fold_of_the_delta_form(system, near_minimum):
    """Same fold; the tangent is phi scaled by v_Delta, and d2W/dsigma2 = d2W/dDelta2 v_Delta^2 (W' = 0 there)."""
    exact = fold.solve_fold(system, near_minimum.s, near_minimum.approach)
    out = fold.solve_fold_arclength(system, near_minimum.s, near_minimum.approach)
    assert out.converged and out.iterations <= 8, out.reason
    assert out.load == pytest.approx(exact.load, abs=1e-10)
    assert out.approach == pytest.approx(exact.approach, abs=1e-8)
    v_delta = _null_vector_delta(system, out)
    assert np.allclose(out.tangent, v_delta * exact.tangent, rtol=1e-7, atol=1e-9)
    assert out.curvature == pytest.approx(exact.curvature * v_delta ** 2, rel=1e-6)


def test_either_form_keeps_the_delta_form_where_it_converges(system, near_minimum):
    exact = fold.solve_fold(system, near_minimum.s, near_minimum.approach)
    out = fold.solve_fold_either(system, near_minimum.s, near_minimum.approach)
    assert out.load == exact.load and out.iterations == exact.iterations
    assert np.array_equal(out.tangent, exact.tangent)


@pytest.fixture(scope="module")
def near_cusp(stored_state):
    """A fold the solver reached at lam = 63.08, k = 1e-3, V = 5.29 (lam = 100, V0 = 1 pull-off; N = 1070), where
    J is nearly singular (smallest singular value 1.3e-7): Delta turns next to the minimum of W."""
    return stored_state("near_cusp_fold.npz")


def test_arclength_form_follows_a_near_cusp_fold_where_the_delta_form_fails(near_cusp):
    """The fold at lam / 1.02 from the fold at lam: the Delta form diverges (phi ~ 3e3 at the start; also with 40
    iterations), the arclength form converges (19 iterations) to a state that solves its equations: F = 0, the
    load-controlled bordered matrix singular with the null vector found, and a minimum of W."""
    system, s, approach = near_cusp
    assert fold.solve_fold(system, s, approach).converged  # the stored state is a fold of this system
    other = BemSystem(system.mesh, system.tabor / 1.02, system.material, system.speed, (system.G, system.D))
    assert not fold.solve_fold(other, s, approach, max_iter=40).converged
    out = fold.solve_fold_either(other, s, approach)
    assert out.converged, out.reason
    F, _, dP, dH = other.residual(out.s, out.approach)
    assert np.max(np.abs(F)) < 1e-9
    v = np.append(out.tangent, _null_vector_delta(other, out))
    bordered = other.bordered_matrix(dP, dH, Constraint.load_control(out.load))
    assert np.max(np.abs(bordered @ v)) < 1e-9 * np.max(np.abs(v))
    assert out.curvature > 0
    assert -23.0 < out.load < -22.0  # it moved with lam (-22.726 at the stored fold), not to another branch


@pytest.mark.slow
def test_a_walk_with_the_state_in_the_arclength_passes_the_near_cusp_fold(near_cusp):
    """From the stable side of the stored fold towards lower W: measured in the (Delta, W) plane alone the step
    collapses at the fold (Delta and W turn together); with the state in the arclength the walk goes through it
    and rises 2 % above it, and its lowest load is the fold's (W is stationary there)."""
    from rollsweep.bem.continuation import ContinuationFailure, state_metric

    system, s, approach = near_cusp
    fold_load = system.load(s)
    D = approach - 1e-5 * (1.0 + abs(approach))
    side = system.newton(s, D, Constraint.displacement_control(D))
    side = system.newton(side.s, D, Constraint.load_control(side.load), max_iter=3)
    assert side.converged and side.det_sign > 0  # on the stable branch
    with pytest.raises(ContinuationFailure, match="collapsed"):
        for _ in follow_curve(system, side, Trace(), unload=True, max_steps=200):
            pass
    loads = []
    for point in follow_curve(system, side, Trace(), unload=True, metric=state_metric(system.mesh), max_steps=200):
        loads.append(point.load)
        if point.load > min(loads) + 0.02 * abs(min(loads)):
            break
    assert loads[-1] > min(loads) + 0.02 * abs(min(loads))
    assert min(loads) == pytest.approx(fold_load, rel=1e-6)
