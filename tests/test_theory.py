"""Persson–Brener theory (eq. 17 and spectra) and the alpha fits (eqs. 21, 22)."""
import json
import math

import numpy as np
import pytest
from click.testing import CliRunner

from rollsweep.bem.materials import Material, power_law_spectrum, prony_spectrum
from rollsweep.cli import main
from rollsweep.science import fits, theory
from rollsweep.sweeps import archive
from rollsweep.sweeps.spec import parse_spec
from rollsweep.sweeps.tasks import CaseRecord


def speed_of(y, k):
    """The inverse of eq. 17 in closed form: squaring sqrt(1 + z^2) = z + c, c = (1 - 1/y)/(1 - k),
    gives z = y/u = (1 - c^2)/(2c)."""
    c = (1.0 - 1.0 / y) / (1.0 - k)
    return 2.0 * c * y / (1.0 - c * c)


@pytest.mark.parametrize("k", [1e-6, 1e-3, 0.1, 0.5, 0.9])
def test_root_matches_the_closed_form_inverse(k):
    y = np.logspace(1e-9, math.log10(1 / k) - 1e-9, 200)[1:-1]
    u = speed_of(y, k)
    # near the plateau y -> 1/k the inverse loses digits in 1 - c^2 (measured: 1.6e-10 at k = 1e-6)
    assert np.allclose(theory.trailing_release_rate(u, k), y, rtol=1e-9, atol=0)


def test_limits_of_eq_17():
    assert theory.trailing_release_rate(0.0, 0.01) == 1.0
    assert theory.trailing_release_rate(math.inf, 0.01) == pytest.approx(100.0)
    assert theory.trailing_release_rate(1e14, 0.01) == pytest.approx(100.0, rel=1e-10)
    assert np.all(theory.trailing_release_rate([1e-3, 1, 1e3], 1.0) == 1.0)  # elastic: no toughening
    with pytest.raises(ValueError):
        theory.trailing_release_rate(-1.0, 0.1)


def test_both_asymptotes_of_eq_18():
    k = 1e-3
    u = np.logspace(-8, -5, 4)
    assert np.allclose(theory.friction_over_gamma(u, k) / theory.low_speed_asymptote(u, k), 1.0, rtol=1e-4)
    # intermediate: y ~ u^(1/2) with corrections of order y/u = u^(-1/2) and k y
    k = 1e-12
    for u in (1e4, 1e6):
        ratio = theory.friction_over_gamma(u, k) / theory.intermediate_asymptote(u)
        assert abs(ratio - 1.0) < 2.0 / math.sqrt(u)
    assert theory.friction_over_gamma(1e16, 1e-3) == pytest.approx(theory.high_speed_limit(1e-3), rel=1e-6)


def test_one_term_prony_and_a_narrow_power_law_are_the_sls():
    u = np.logspace(-3, 5, 17)
    sls = theory.trailing_release_rate(u, 1e-3)
    assert np.allclose(theory.trailing_release_rate(u, prony_spectrum(1e-3, [2.0], [1.0])), sls, rtol=1e-12)
    narrow = power_law_spectrum(1e-3, 0.5, 1.0 - 1e-7, 1.0)
    assert isinstance(narrow, Material) and narrow.weights.sum() == pytest.approx(1 - 1e-3)
    assert np.allclose(theory.trailing_release_rate(u, narrow), sls, rtol=1e-6)


def test_power_law_spectrum_quadrature_is_converged():
    u = np.logspace(-4, 6, 11)
    coarse = theory.trailing_release_rate(u, power_law_spectrum(1e-3, 0.25, 1e-6, 1.0, points_per_decade=24))
    fine = theory.trailing_release_rate(u, power_law_spectrum(1e-3, 0.25, 1e-6, 1.0, points_per_decade=96))
    assert np.allclose(coarse, fine, rtol=1e-6)


def test_friction_star_lines_are_the_asymptotes_in_project_units():
    V0 = 1e-7
    assert theory.friction_star(V0, 3.0, 0.1, 1e-9, 0.4) == pytest.approx(
        theory.friction_star_low(V0, 3.0, 0.4), rel=1e-4)
    # intermediate regime: u between 1 and 1/k
    V0, k = 3000.0, 1e-12
    u = theory.speed_ratio(V0, 3.0, 0.1, 0.4)
    assert 1e3 < u < 1e9
    assert theory.friction_star(V0, 3.0, 0.1, k, 0.4) == pytest.approx(
        theory.friction_star_intermediate(V0, 3.0, 0.1, 0.4), rel=2 / math.sqrt(u))


def synthetic(alpha, tabor=3.0, load=0.1, k=1e-3):
    V0 = np.logspace(-6, 1, 71)
    return V0, theory.friction_star(V0, tabor, load, k, alpha)


@pytest.mark.parametrize("alpha", [0.25, 0.7])
def test_fit_recovers_a_known_alpha_from_pb_data(alpha):
    V0, F = synthetic(alpha)
    fit = fits.fit_group(V0, F, np.full_like(V0, 0.1), 3.0, 1e-3)
    assert fit.alpha_pb == pytest.approx(alpha, rel=1e-6) and fit.residual_pb < 1e-8
    assert fit.alpha_low == pytest.approx(alpha, rel=0.02) and fit.slope_low == pytest.approx(1.0, abs=0.05)
    assert fit.alpha_mid == pytest.approx(alpha, rel=0.15) and fit.slope_mid == pytest.approx(0.5, abs=0.1)
    assert fit.low_V0_min == V0[0] and fit.low_V0_max < fit.mid_V0_min


def test_fit_reports_missing_regimes():
    V0 = np.logspace(-3, 0, 10)
    fit = fits.fit_group(V0, 5.0 * V0 ** 2, np.full_like(V0, 0.1), 1.0, 1e-3)
    assert fit.alpha_low is None and fit.alpha_mid is None and "no low-speed regime" in fit.note


def test_fit_flags_an_unbracketed_peak_and_a_poor_fit():
    V0 = np.logspace(-3, 0, 10)
    rising = fits.fit_group(V0, 5.0 * V0 ** 2, np.full_like(V0, 0.1), 1.0, 1e-3)
    assert "the friction peak is not bracketed" in rising.note and "last speed" in rising.note
    V0, F = synthetic(0.5)
    noisy = F * np.exp(np.random.default_rng(3).normal(0.0, 0.8, V0.size))  # a misfit of about 80 %
    poor = fits.fit_group(V0, noisy, np.full_like(V0, 0.1), 3.0, 1e-3)
    assert "poor Persson-Brener fit" in poor.note
    clean = fits.fit_group(V0, F, np.full_like(V0, 0.1), 3.0, 1e-3)
    assert "poor" not in clean.note


def test_fit_alpha_command_on_an_archive(tmp_path):
    spec = parse_spec("grid: {lam: 3, k: 0.001, W: [0.1, -0.1], V0: {logspace: [-6, 1, 36]}}\nstore: {fields: []}\n")
    path = tmp_path / "synthetic.h5"
    archive.create(path, spec)
    records = []
    for case in spec.cases:
        lam, k, W, V0 = case.params
        F = float(theory.friction_star(V0, lam, W, k, 0.3 if W > 0 else 0.5))
        records.append(CaseRecord(case.key, "ok", "", {"FT_star": F, "converged": True, "W": W}))
    archive.commit(path, records)
    result = CliRunner().invoke(main, ["fit-alpha", str(path), "--json", "--no-exact"])
    assert result.exit_code == 0, result.stderr
    rows = json.loads(result.output)
    assert [(r["lam"], r["k"], r["W"]) for r in rows] == [(3.0, 0.001, -0.1), (3.0, 0.001, 0.1)]
    assert rows[0]["alpha_pb"] == pytest.approx(0.5, rel=1e-6) and rows[1]["alpha_pb"] == pytest.approx(0.3, rel=1e-6)
    stored = archive.read_analysis(path, "alpha")
    assert [r["alpha_pb"] for r in stored] == pytest.approx([0.5, 0.3], rel=1e-6)
    table = CliRunner().invoke(main, ["fit-alpha", str(path), "--no-store", "--no-exact"])
    assert "alpha_low" in table.output and "0.3" in table.output


def test_theory_pb_command():
    result = CliRunner().invoke(main, ["theory", "pb", "--k", "0.001", "--u", "0.01", "--u", "1", "--json"])
    assert result.exit_code == 0
    rows = json.loads(result.output)
    assert [r["u"] for r in rows] == [0.01, 1.0]
    for r in rows:
        assert r["fT"] == pytest.approx(r["G_trailing"] - 1 / r["G_trailing"])
        assert r["G_trailing"] == pytest.approx(theory.trailing_release_rate(r["u"], 1e-3))
    power = CliRunner().invoke(main, ["theory", "pb", "--k", "0.001", "--u", "1", "--s", "0.5", "--json"])
    assert json.loads(power.output)[0]["G_trailing"] < rows[1]["G_trailing"]
    bad = CliRunner().invoke(main, ["theory", "pb", "--k", "2", "--u", "1"])
    assert bad.exit_code == 2 and "--k" in bad.stderr
    none = CliRunner().invoke(main, ["theory", "pb", "--k", "0.1"])
    assert none.exit_code == 2 and "at least one --u" in none.stderr
