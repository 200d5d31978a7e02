"""The influence kernel (docs/model.md §3) against quadrature and its limits."""
import math
import warnings

import numpy as np
import pytest
from scipy import integrate, special

from rollsweep.bem.kernel import (
    EULER_GAMMA,
    element_antiderivative,
    influence_matrices,
    point_kernel,
    qt,
    scaled_exp1,
    uniform_influence_matrices,
)
from rollsweep.bem.materials import Material
from rollsweep.bem.mesh import uniform_mesh

K = 1e-3
SPEEDS = [1e-3, 0.37, 5.0, 1e3]
DISTANCES = [-7.0, -3.0, -0.01, 0.02, 0.5, 7.0]


def kernel_by_quadrature(r, k, V):
    """K(r) = -[k ln|r| + (1-k) int_0^inf e^-q ln|r + V q| dq] by adaptive quadrature."""
    def integrand(q):
        return math.exp(-q) * math.log(abs(r + V * q))
    warnings.simplefilter("ignore", integrate.IntegrationWarning)  # 1e-14 asked; ~1e-13 reached
    if r > 0:
        integral = integrate.quad(integrand, 0, np.inf, limit=500, epsabs=1e-14, epsrel=1e-14)[0]
    else:  # log singularity at q = -r/V: split there
        q0 = -r / V
        integral = (integrate.quad(integrand, 0, q0, limit=500, epsabs=1e-14, epsrel=1e-14)[0]
             + integrate.quad(integrand, q0, np.inf, limit=500, epsabs=1e-14, epsrel=1e-14)[0])
    return -(k * math.log(abs(r)) + (1 - k) * integral)


def scipy_scaled_exp1(z):
    return np.exp(z) * special.exp1(z) if z > 0 else -np.exp(z) * special.expi(-z)


@pytest.mark.parametrize("z", [-650.0, -100.0, -40.5, -39.5, -3.0, -0.6, -0.4, -1e-3, -1e-9,
                               1e-9, 1e-3, 0.4, 0.6, 3.0, 39.5, 40.5, 100.0, 650.0])
def test_scaled_exp1_matches_scipy_across_all_branches(z):
    assert scaled_exp1(np.array([z]))[0] == pytest.approx(scipy_scaled_exp1(z), rel=1e-12, abs=1e-15)


def test_scaled_exp1_does_not_overflow():
    z = np.array([-1e6, -800.0, 800.0, 1e6])
    f = scaled_exp1(z)
    assert np.all(np.isfinite(f))
    assert f == pytest.approx(1 / z - 1 / z**2 + 2 / z**3 - 6 / z**4 + 24 / z**5, rel=1e-12)


@pytest.mark.parametrize("V", SPEEDS)
@pytest.mark.parametrize("r", DISTANCES)
def test_point_kernel_matches_quadrature(r, V):
    # the closed form drops the additive constant (1 - k)(ln V - gamma)
    closed = point_kernel(np.array([r]), Material(K), V)[0] - (1 - K) * (math.log(V) - EULER_GAMMA)
    assert closed == pytest.approx(kernel_by_quadrature(r, K, V), rel=1e-10, abs=1e-10)


@pytest.mark.parametrize("V", SPEEDS)
@pytest.mark.parametrize("x", [-2.3, -0.05, 0.0, 0.05, 1.1])
def test_element_response_matches_quadrature_of_point_kernel(x, V):
    """(Kint(x - a) - Kint(x - b)) = int_a^b K~(x - S) dS, up to the constant (b - a) c."""
    a, b = -0.1, 0.1
    mat = Material(K)
    closed = element_antiderivative(np.array([x - a]), mat, V)[0] - element_antiderivative(np.array([x - b]), mat, V)[0]
    points = [x] if a < x < b else None
    quad = integrate.quad(lambda S: point_kernel(np.array([x - S]), mat, V)[0], a, b, points=points,
                          limit=200, epsabs=1e-13, epsrel=1e-13)[0]
    # Kint' = K~ - (1 - k)(ln V - gamma): the element integral carries that constant times the width
    assert closed == pytest.approx(quad - (1 - K) * (math.log(V) - EULER_GAMMA) * (b - a), rel=1e-10, abs=1e-11)


def test_slope_matrix_is_the_derivative_of_the_deflection_matrix():
    mat = Material(0.2)
    mesh = uniform_mesh(12, 3.0)
    h = 1e-6
    G_plus, _ = influence_matrices(mesh.nodes + h, mesh.boundaries, mat, 0.7)
    G_minus, _ = influence_matrices(mesh.nodes - h, mesh.boundaries, mat, 0.7)
    _, D = influence_matrices(mesh.nodes, mesh.boundaries, mat, 0.7)
    assert (G_plus - G_minus) / (2 * h) == pytest.approx(D, abs=1e-7)


@pytest.mark.parametrize("material", [Material(K), Material(0.3, [0.5, 0.2], [1.0, 30.0])], ids=["sls", "prony"])
@pytest.mark.parametrize("V", [1e-3, 0.4, 2.3, 1e4])
def test_speed_derivatives_are_those_of_the_assembled_matrices(material, V):
    """dG/d ln V and dD/d ln V against central differences of the matrices assembled at V e^-+h: the differences'
    error falls like h^2 (a ratio of 4 per halving, and the second below 1e-6 of the derivative's size)."""
    rng = np.random.default_rng(3)
    boundaries = np.sort(rng.uniform(-30.0, 30.0, 61))
    nodes = 0.5 * (boundaries[1:] + boundaries[:-1])
    G, D, dG, dD = influence_matrices(nodes, boundaries, material, V, speed_derivative=True)
    assert np.array_equal(G, influence_matrices(nodes, boundaries, material, V)[0])
    for exact, which in ((dG, 0), (dD, 1)):
        errors = []
        for h in (2e-3, 1e-3):
            plus = influence_matrices(nodes, boundaries, material, V * math.exp(h))[which]
            minus = influence_matrices(nodes, boundaries, material, V * math.exp(-h))[which]
            errors.append(np.max(np.abs((plus - minus) / (2 * h) - exact)))
        assert 3.5 < errors[0] / errors[1] < 4.5
        assert errors[1] < 1e-6 * np.max(np.abs(exact))


@pytest.mark.parametrize("V", [0.0, math.inf])
def test_speed_derivatives_vanish_in_the_limits(V):
    mesh = uniform_mesh(9, 4.0)
    _, _, dG, dD = influence_matrices(mesh.nodes, mesh.boundaries, Material(K), V, speed_derivative=True)
    assert not dG.any() and not dD.any()


def test_assembly_by_blocks_of_rows_is_the_whole_assembly(monkeypatch):
    """Rows assembled in blocks (the cache-sized default) give the same matrices to the last bit, at the
    elements' midpoints and at other points, also where the blocks' own ranges of |z| would ask for series of
    other lengths: at V = 1e-3 the coarse rows have no |z| below 0.5, and at V = 50 every |z| is below 0.5 but
    the rows' largest ones differ."""
    from rollsweep.bem import kernel

    rng = np.random.default_rng(4)
    boundaries = np.unique(np.concatenate([np.sort(rng.uniform(-10.0, 10.0, 201)), np.linspace(-0.05, 0.05, 100)]))
    n = boundaries.size - 1
    for V, material in ((0.9, Material(K)), (1e-3, Material(K)), (50.0, Material(K)),
                        (0.2, Material(0.3, [0.5, 0.2], [1.0, 3e3]))):
        for nodes in (0.5 * (boundaries[1:] + boundaries[:-1]), rng.uniform(-12.0, 12.0, 77)):
            monkeypatch.setattr(kernel, "_BLOCK_ENTRIES", 1000)  # blocks of 3 rows
            blocks = influence_matrices(nodes, boundaries, material, V, speed_derivative=True)
            monkeypatch.setattr(kernel, "_BLOCK_ENTRIES", 10 ** 9)
            whole = influence_matrices(nodes, boundaries, material, V, speed_derivative=True)
            assert all(a.shape == (nodes.size, n) and np.array_equal(a, b) for a, b in zip(blocks, whole))


@pytest.mark.parametrize("V", [0.0, 1e-4, 0.3, 1e4, math.inf])
def test_toeplitz_assembly_equals_general_assembly(V):
    mesh = uniform_mesh(9, 4.0)
    G1, D1 = influence_matrices(mesh.nodes, mesh.boundaries, Material(K), V)
    G2, D2 = uniform_influence_matrices(9, 0.5 * mesh.widths[0], Material(K), V)
    assert G1 == pytest.approx(G2, abs=1e-13)
    assert D1 == pytest.approx(D2, abs=1e-13)


def test_slow_limit_is_the_relaxed_elastic_kernel():
    """V -> 0: every element sees the relaxed modulus E0 (kernel of k = 1)."""
    mesh = uniform_mesh(20, 8.0)
    G_slow, _ = influence_matrices(mesh.nodes, mesh.boundaries, Material(K), 1e-9)
    G_relaxed, _ = influence_matrices(mesh.nodes, mesh.boundaries, Material(1.0), 0.3)
    assert G_slow == pytest.approx(G_relaxed, abs=1e-7)


def test_fast_limit_is_the_instantaneous_kernel_plus_a_log_constant():
    """V -> inf: modulus E0/k plus the additive deflection -(1 - k) ln V * width per unit pressure."""
    mesh = uniform_mesh(20, 8.0)
    V = 1e9
    G_fast, _ = influence_matrices(mesh.nodes, mesh.boundaries, Material(K), V)
    G_inst, _ = influence_matrices(mesh.nodes, mesh.boundaries, Material(K), math.inf)
    G_elastic, _ = influence_matrices(mesh.nodes, mesh.boundaries, Material(1.0), 1.0)
    constant = np.broadcast_to(-(1 - K) * math.log(V) * mesh.widths[None, :], G_fast.shape)
    assert G_fast - G_inst == pytest.approx(constant, abs=1e-6)
    # the instantaneous kernel is k times the elastic one, up to a constant per element
    diff = (G_inst - K * G_elastic) / mesh.widths[None, :]
    assert np.ptp(diff) < 1e-12


def test_one_term_prony_series_is_the_standard_linear_solid():
    mesh = uniform_mesh(15, 5.0)
    sls = influence_matrices(mesh.nodes, mesh.boundaries, Material(0.3), 0.8)
    prony = influence_matrices(mesh.nodes, mesh.boundaries, Material(0.3, [0.35, 0.35], [1.0, 1.0]), 0.8)
    assert sls[0] == pytest.approx(prony[0], abs=1e-13)
    assert sls[1] == pytest.approx(prony[1], abs=1e-13)


def test_qt_is_small_and_regular_near_zero():
    z = np.array([-1e-12, 1e-12])
    assert np.all(np.abs(qt(z)) < 1e-10)


def test_scaled_exp1_between_the_series_matches_scipy_everywhere():
    rng = np.random.default_rng(1)
    z = rng.uniform(0.5, 40.0, 20000) * rng.choice([-1.0, 1.0], 20000)
    ref = np.array([scipy_scaled_exp1(v) for v in z])
    assert np.max(np.abs(scaled_exp1(z) - ref) / np.abs(ref)) < 1e-12


@pytest.mark.parametrize("largest", [0.49, 0.05, 5e-3, 1e-5])
@pytest.mark.parametrize("mixed", [False, True])
def test_the_power_series_cut_to_the_largest_z_agrees_with_all_its_terms(largest, mixed):
    """qt on |z| <= 0.5 sums only the terms its largest |z| needs (14 at 0.5, 6 at 5e-3): the same to rounding as
    the full 18-term series, both where every z is small (high V: no gathering) and among larger ones."""
    from rollsweep.bem import kernel

    rng = np.random.default_rng(2)
    z = rng.uniform(-largest, largest, 5000)
    full = (-np.expm1(z) * (EULER_GAMMA + np.log(np.abs(z)))
            - np.exp(z) * z * np.polynomial.polynomial.polyval(z, kernel._series_coeff))
    if mixed:
        z = np.concatenate([z, [3.0, -70.0]])
    got = qt(z)[:full.size]
    assert kernel.series_terms(largest) < kernel._SERIES_TERMS
    assert np.max(np.abs(got - full) / np.abs(full)) < 1e-15
