"""The Persson-Brener estimate beyond the BEM's lam (rollsweep.science.asymptotic), and where it refuses."""
import json
import math

import pytest
from conftest import invoke

from rollsweep import Problem, solve
from rollsweep.errors import InputError
from rollsweep.science import theory
from rollsweep.science.asymptotic import (
    LARGE_LAM_ALPHA,
    RELATIVE_ERROR_BY_U,
    V0_MAX,
    persson_brener_estimate,
    relative_error,
)


def test_the_low_speed_line_is_eq_21_with_the_large_lam_alpha():
    """u -> 0: F_T*/V0 -> (1 - k)(2 pi)^2 alpha^2 lam^2 (eqs. 17 and 21), whatever lam."""
    k = 1e-3
    for lam in (150.0, 500.0):
        r = persson_brener_estimate(lam, k, 0.1, 1e-13)
        assert r.converged and r.accuracy_met is None and r.method == "persson-brener"
        assert r.FT_star / 1e-13 == pytest.approx((1 - k) * (2 * math.pi) ** 2 * LARGE_LAM_ALPHA ** 2 * lam ** 2,
                                                  rel=1e-6)


def test_the_intermediate_line_is_eq_22():
    """1 << u << 1/k: F_T* -> pi sqrt(2 pi) alpha lam pi^(-1/4) |W|^(-1/4) V0^(1/2) (eq. 22)."""
    k, lam, W, V0 = 1e-8, 300.0, 0.5, 1e-3
    r = persson_brener_estimate(lam, k, W, V0)
    assert 1e2 < r.u < 1e6
    line = theory.friction_star_intermediate(V0, lam, W, LARGE_LAM_ALPHA)
    assert r.FT_star == pytest.approx(float(line), rel=0.02)


def test_the_error_estimate_is_the_measured_error_at_its_u():
    r = persson_brener_estimate(200.0, 1e-3, -0.3, 0.05)
    assert r.error_estimate == pytest.approx(relative_error(r.u) * r.FT_star)
    errors = [e for _, e in RELATIVE_ERROR_BY_U]
    assert min(errors) <= relative_error(r.u) <= max(errors)


@pytest.mark.parametrize("args, says", [
    ((200.0, 1e-3, "pulloff", 0.1), "W: the Persson-Brener estimate has no pull-off load"),
    ((200.0, 1e-3, 0.1, 10 * V0_MAX), f"V0: the Persson-Brener estimate holds below the friction peak, V0 <= {V0_MAX:g}"),
    ((200.0, 1e-3, 0.0, 0.1), "W: W must be non-zero"),
    ((-1.0, 1e-3, 0.1, 0.1), "lam: lam must be > 0"),
    ((200.0, 2.0, 0.1, 0.1), "k: k must be in (0, 1]"),
])
def test_it_refuses_where_it_does_not_apply(args, says):
    with pytest.raises(InputError) as info:
        persson_brener_estimate(*args)
    assert says in str(info.value)


def test_solve_asymptotic_goes_beyond_lam_100_only_when_asked():
    plain = invoke(["solve", "--lam", "300", "--k", "1e-3", "--W", "0.1", "--V0", "0.1"])
    assert plain.exit_code == 2
    assert "the Persson-Brener estimate with the large-lam alpha is there when asked for (--asymptotic" in plain.stderr
    asked = invoke(["solve", "--lam", "300", "--k", "1e-3", "--W", "0.1", "--V0", "0.1", "--asymptotic", "--json"])
    assert asked.exit_code == 0, asked.stderr
    data = json.loads(asked.stdout)
    assert data["method"] == "persson-brener" and data["converged"] and data["accuracy_met"] is None
    assert data["FT_star"] == pytest.approx(persson_brener_estimate(300.0, 1e-3, 0.1, 0.1).FT_star)
    mesh = invoke(["solve", "--lam", "300", "--k", "1e-3", "--W", "0.1", "--V0", "0.1", "--asymptotic", "--N", "64"])
    assert mesh.exit_code == 2 and "--N: not with --asymptotic" in mesh.stderr


def test_incline_asymptotic_balances_the_drive_with_the_estimate():
    """At lam = 145 (sigma0 = 3 MPa) the stable root puts the estimate's f_T on f sin theta."""
    rubber = ["--R", "0.01", "--E0", "1e6", "--Einf", "1e9", "--nu", "0.5", "--tau", "0.01", "--dgamma", "0.05",
              "--sigma0", "3e6"]
    refused = invoke(["incline", "--weight", "2", "--angle", "2", *rubber])
    assert refused.exit_code == 2 and "--sigma0: lam must be <= 100" in refused.stderr
    out = invoke(["incline", "--weight", "2", "--angle", "2", *rubber, "--asymptotic", "--json"])
    assert out.exit_code == 0, out.stderr
    data = json.loads(out.stdout)
    assert data["method"] == "persson-brener" and data["stable"] and data["lam"] > 100
    estimate = persson_brener_estimate(data["lam"], data["k"], data["W"], data["V0"])
    assert estimate.FT_star == pytest.approx(data["FT_target"], rel=1e-3)
    assert data["f_T_N_per_m"] == pytest.approx(2 * math.sin(math.radians(2)), rel=1e-3)


@pytest.mark.slow
@pytest.mark.parametrize("lam, load, V0", [(30.0, 0.1, 0.0316), (50.0, 1.0, 0.1)])
def test_the_estimate_agrees_with_the_bem_within_its_error(lam, load, V0):
    """Where both run (scripts/check_asymptotic.py: -1.0 % at both): the BEM lies within the estimate's error."""
    bem = solve(Problem(lam, 1e-3, load, V0))
    assert bem.converged and bem.accuracy_met
    pb = persson_brener_estimate(lam, 1e-3, load, V0)
    assert abs(pb.FT_star - bem.FT_star) <= pb.error_estimate


def test_an_incline_spec_goes_beyond_lam_100_with_asymptotic_true(tmp_path):
    physical = "physical: {R: 0.01, E0: 1e6, Einf: 1e9, nu: 0.5, tau: 0.01, dgamma: 0.05, sigma0: 3e6}\n"
    grid = "grid: {weight: 2, side: ['on', under], angle: [1, 30]}\n"
    from rollsweep.sweeps.spec import parse_spec

    with pytest.raises(InputError, match="physical.sigma0: lam must be <= 100"):
        parse_spec("incline: {}\n" + physical + grid)
    spec = tmp_path / "asymptotic.yaml"
    spec.write_text("incline: {asymptotic: true}\n" + physical + grid + f"output: {tmp_path / 'a.h5'}\n")
    out = invoke(["run", str(spec), "-j", "1"])
    assert out.exit_code == 0, out.stderr
    from rollsweep.sweeps import archive

    table = archive.read_table(tmp_path / "a.h5", "incline")
    assert set(table["method"]) == {"persson-brener"} and table["stable"].all() and (table["lam"] > 100).all()
