"""Low speed: the dissipation functional, the exact limit of F_T*/V0, and the switch between the two friction paths.

References are independent of the path under test: the limit comes from a
relaxed solve that never sees a speed; the dissipation functional is checked
against the pressure-slope friction where V is resolved (V0 = 1).
Tolerances from scripts/bench_lowspeed.py (measured: |F/V0/c - 1| <= 1e-4 for
lam <= 3 at V0 <= 1e-3, estimates 1e-5 to 3e-4).
"""
import json
import math

import numpy as np
import pytest
from conftest import invoke

from rollsweep import Material, Problem, SolverSettings, low_speed_limit, solve
from rollsweep.model import speed_from_V0
from rollsweep.solvers.lowspeed import alpha_from_limit, fields_friction
from rollsweep.solvers.rolling import is_low_speed


@pytest.fixture(scope="module")
def limit_3():
    return low_speed_limit(3.0, 1e-3, 0.1, tol=1e-5)


def test_the_limit_converges_and_gives_alpha_of_eq_21_exactly(limit_3):
    coarse = low_speed_limit(3.0, 1e-3, 0.1)
    assert limit_3.converged and limit_3.accuracy_met and limit_3.order == pytest.approx(2.0, abs=0.5)
    assert abs(coarse.FT_star_over_V0 - limit_3.FT_star_over_V0) <= 2 * coarse.error_estimate
    c, lam = limit_3.FT_star_over_V0, 3.0
    assert (2 * math.pi) ** 2 * limit_3.alpha_low ** 2 * lam ** 2 == pytest.approx(c, rel=1e-12)
    assert alpha_from_limit(c, lam) == limit_3.alpha_low


@pytest.mark.parametrize("V0", [1e-3, 1e-4, 1e-5])
def test_friction_over_speed_tends_to_the_limit(V0, limit_3):
    res = solve(Problem(3.0, 1e-3, 0.1, V0))
    assert res.converged and res.accuracy_met and res.N < 1000  # no mesh on the scale of V
    c = limit_3.FT_star_over_V0
    assert res.FT_star / V0 == pytest.approx(c, rel=1e-3)
    assert abs(res.FT_star / V0 - c) <= 2 * res.error_estimate / V0 + 2 * limit_3.error_estimate


def test_the_dissipation_functional_equals_the_pressure_slope_friction_where_v_is_resolved():
    res = solve(Problem(3.0, 1e-3, 0.1, 1.0), tol=1e-4, fields=True)
    from_gap, from_pressure = fields_friction(res.fields, 3.0, res.W, res.V, Material(1e-3))
    assert from_gap == pytest.approx(res.FT_star, rel=1e-3) and from_pressure == pytest.approx(from_gap, rel=1e-4)


def test_the_limit_of_a_prony_material_scales_with_its_retardation_moment():
    """Im C(w) -> sum_m w_m t_m w: two terms at times 0.5 and 2 of weight (1 - k)/2 give 1.25 times the SLS."""
    k = 1e-3
    sls = low_speed_limit(1.0, k, 0.1)
    prony = low_speed_limit(1.0, k, 0.1, material=Material(k, [(1 - k) / 2] * 2, [0.5, 2.0]))
    assert prony.FT_star_over_V0 == pytest.approx(1.25 * sls.FT_star_over_V0, rel=1e-12)


def test_the_switch_to_the_dissipation_functional():
    settings = SolverSettings()
    slow, fast = Problem(3.0, 1e-3, 0.1, 1e-3), Problem(3.0, 1e-3, 0.1, 1.0)
    assert is_low_speed(slow, Material(1e-3), 0.1, settings)
    assert not is_low_speed(fast, Material(1e-3), 0.1, settings)
    assert not is_low_speed(slow, Material(1.0), 0.1, settings)  # elastic: no friction to compute
    assert not is_low_speed(slow, Material(1e-3), 0.1, SolverSettings(N=500))  # the user's uniform mesh
    # the threshold: V below the peak elements (PEAK_WIDTH/lam^2/20)
    V = speed_from_V0(1e-3, 0.1)
    assert V < 1.1 / 9 / 20 < speed_from_V0(1.0, 0.1)


def test_low_speed_limit_command(tmp_path):
    text = invoke(["solve", "--lam", "1", "--k", "0.001", "--W", "0.1", "--low-speed-limit"])
    assert text.exit_code == 0 and "F_T*/V0     -> 4.8357" in text.output and "alpha (eq. 21) = 0.34998" in text.output
    data = json.loads(invoke(["solve", "--lam", "1", "--k", "0.001", "--W", "0.1", "--low-speed-limit",
                              "--json"]).output)
    assert data["FT_star_over_V0"] == pytest.approx(4.8357, rel=1e-4) and data["converged"] is True
    bad = invoke(["solve", "--lam", "1", "--k", "0.001", "--W", "0.1", "--V0", "1", "--low-speed-limit"])
    assert bad.exit_code == 2 and "--V0: not used with --low-speed-limit" in bad.stderr


@pytest.mark.slow
def test_a_failed_low_speed_path_falls_back_to_meshes_graded_on_v():
    """At large lam under tension the unresolved-V mesh can leave Newton without a solution (stress.py found
    three such cases); the case is then solved the previous way and says so."""
    res = solve(Problem(8.644971146578504, 0.0013584636168018005, -0.09879223509127133, 0.001011687341376485))
    assert res.converged and res.FT_star > 0
    assert res.reason.startswith("low-speed path fell short (") or res.accuracy_met


@pytest.mark.parametrize("speed", [1e-6, 1e-2, 1.0, 1e3, 1e6])
def test_the_loss_weights_integrate_a_spectrum_linear_between_samples_exactly_at_any_speed(speed):
    """Product integration (lowspeed.loss_weights): for Q linear between the samples the weights give the
    integral of Im C(sV) Q exactly, whether the peak of Im C at s = 1/V lies far above the spacing of s, inside
    it, or far below the first sample (high speed, where a plain sum of Im C Q ds misses the part below it);
    checked against quad on each interval, for a two-term Prony material."""
    from scipy import integrate

    from rollsweep.solvers.lowspeed import loss_weights

    material = Material(0.2, [0.3, 0.5], [1.0, 0.01])
    s = np.linspace(0.0, 6.0, 13)
    Q = np.interp(s, [0.0, 2.0, 6.0], [1.0, 0.4, 0.0])  # linear on each interval
    exact = sum(integrate.quad(lambda x: material.loss_compliance(x * speed) * np.interp(x, s, Q), a, b,
                               epsabs=0.0, epsrel=1e-13, limit=200)[0] for a, b in zip(s[:-1], s[1:]))
    assert float(loss_weights(s, speed, material) @ Q) == pytest.approx(exact, rel=1e-10)


@pytest.mark.parametrize("W, V0", [("pulloff", 1e3), (0.5, 1e5)])
def test_the_dissipation_form_agrees_with_the_pressure_at_high_speed(W, V0):
    """The two friction paths at lam = 1, k = 1e-2, where V is far above the domain length: the dissipation form
    (path "low-speed") against the pressure's own friction on meshes graded on V, within the two estimates.
    Before its integral over s was taken by product integration it gave 0.002194 for the pull-off at V0 = 1e3
    (against 0.0086686) and 9.98e-5 at W = 0.5, V0 = 1e5 (against 1.2207e-4), both reported as met."""
    problem = Problem(1.0, 1e-2, W, V0)
    low, graded = solve(problem, path="low-speed"), solve(problem, path="graded")
    assert low.converged and low.accuracy_met and graded.converged and graded.accuracy_met
    assert abs(low.FT_star - graded.FT_star) <= low.error_estimate + graded.error_estimate


@pytest.mark.parametrize("speed", [0.0, 1e-2, 1.0, 1e3])
def test_the_integral_over_s_meets_its_spacing_tolerance_and_its_residual_bounds_its_error(speed):
    """lowspeed.spacing_converged on a Gaussian pressure -exp(-x^2/2) sampled on [-20, 20], whose |P^(s)|^2 =
    2 pi exp(-s^2) is known: with Q(0) = 2 pi (a pull-off's (W/lam)^2 is at most a few) the spacing error is
    as large as it gets.  Against the exact integral (2 pi int s exp(-s^2) ds = pi for the low-speed limit,
    ``speed`` 0; quad of Im C(sV) Q for an SLS otherwise) the value is within its residual, and the residual
    within the asked fraction (measured: the residual is 3-65 times the error); the padding doubles (four to
    nine times here) for a tight fraction and stays at twice the samples for a loose one."""
    from scipy import integrate

    from rollsweep.solvers.lowspeed import SampledPressure, linear_loss_integrals, loss_integrals, spacing_converged

    n = 2 ** 10
    x = np.linspace(-20.0, 20.0, n, endpoint=False)
    gauss = -np.exp(-x * x / 2.0)
    samples = SampledPressure(x[1] - x[0], gauss, gauss)
    material = Material(1e-2)
    if speed:
        def integrals(s):
            return loss_integrals(s, speed, material)
        exact = integrate.quad(lambda t: material.loss_compliance(t * speed) * 2 * np.pi * np.exp(-t * t), 0, 40,
                               epsabs=0.0, epsrel=1e-13, limit=400)[0]
    else:
        integrals, exact = linear_loss_integrals, math.pi
    sizes = []
    spectra = SampledPressure.spectra

    def counted(self, size):
        sizes.append(size)
        return spectra(self, size)

    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(SampledPressure, "spectra", counted)
        for rtol in (1e-9, 1e-3):
            sizes.clear()
            value, check, residual = spacing_converged(samples, integrals, rtol)
            assert check == value and residual <= rtol * abs(value)
            assert abs(value - exact) <= residual
            assert len(sizes) > 1 if rtol < 1e-6 else sizes == [2 * n]
