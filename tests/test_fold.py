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
