"""Adhesion-free rolling (Hunter's problem) and the dissipation form of the friction."""
import json
import math

import numpy as np
import pytest
from click.testing import CliRunner

from rollsweep import Problem, solve
from rollsweep.bem.materials import Material
from rollsweep.bem.mesh import uniform_mesh
from rollsweep.cli import main
from rollsweep.science.dissipation import dissipation_integral
from rollsweep.solvers.adhesionless import contact_on_mesh, hertz_pressure_estimate, solve_adhesionless


def test_low_speed_limit_is_the_relaxed_hertz_contact():
    r = solve_adhesionless(1e-3, 1e-5)
    assert r.converged and r.accuracy_met and r.method == "edge-fitted"
    assert r.half_width == pytest.approx(1.0, abs=1e-3) and abs(r.offset) < 1e-3  # measured 1.00002
    # friction vanishes linearly: (1 - k) V0, the low-speed limit of the Hertz-pressure estimate
    assert r.mu_R_over_a0 == pytest.approx((1 - 1e-3) * 1e-5, rel=1e-4)  # measured 1.3e-5
    assert hertz_pressure_estimate(1e-5, 1e-3) == pytest.approx((1 - 1e-3) * 1e-5, rel=1e-3)


@pytest.mark.parametrize("k", [1e-3, 0.1])
def test_high_speed_limit_is_the_instantaneous_hertz_contact(k):
    r = solve_adhesionless(k, 1e5)
    assert r.converged
    assert r.half_width == pytest.approx(math.sqrt(k), rel=2e-2) and r.mu_R_over_a0 < 1e-3


@pytest.mark.slow
def test_friction_is_bell_shaped_with_a_maximum_near_one_half():
    V0 = [0.1, 1.0, 3.0, 30.0]
    mu = [solve_adhesionless(1e-3, v).mu_R_over_a0 for v in V0]
    assert mu[0] < mu[1] and mu[2] > mu[3]
    assert 0.45 < max(mu) < 0.65  # the paper: "a maximum of about 0.5 for k < 0.1"


def test_the_active_set_fallback_where_the_edge_fit_does_not_apply():
    r = solve_adhesionless(1e-3, 0.1)  # the edge-fitted pressure dips below 0 near the leading edge
    assert r.converged and r.method == "active set" and r.mu_R_over_a0 == pytest.approx(0.0949, rel=5e-3)


def test_mesh_convergence_of_the_active_set_solution():
    material = Material(1e-3)
    mu = []
    for n in (100, 200, 400, 800):
        mu.append(contact_on_mesh(uniform_mesh(n, 1.4, centre=0.35), material, 1.0, guess=(-0.2, 0.9)).mu)
    d = np.abs(np.diff(mu))
    assert d[1] < 0.6 * d[0] and d[2] < 0.6 * d[1]  # measured order about 1.5-3.4 (edge resolution)
    # the two friction formulas agree on the finest mesh
    state = contact_on_mesh(uniform_mesh(800, 1.4, centre=0.35), material, 1.0, guess=(-0.2, 0.9))
    assert state.mu == pytest.approx(state.mu_moment, rel=2e-3)


def test_dissipated_power_equals_the_friction_of_the_hard_contact():
    r = solve_adhesionless(1e-3, 1.0, fields=True)
    h = r.X[1] - r.X[0]
    edges = np.concatenate([r.X - h / 2, [r.X[-1] + h / 2]])
    # mu R/a0 = (4/pi) (-int q du/dxi) = (4/pi) I with c = 1
    mu = 4.0 / math.pi * dissipation_integral(edges, r.P, Material(1e-3), 1.0)
    assert mu == pytest.approx(r.mu_R_over_a0, rel=1e-3)


def test_dissipated_power_converges_to_the_bem_friction_at_second_order():
    lam, W, k = 1.0, 0.5, 0.01
    gaps = []
    for n in (200, 400, 800):
        r = solve(Problem(lam, k, W, 1.0), N=n, L=20.0, fields=True)
        f = r.fields
        edges = np.concatenate([f.X - f.widths / 2, [f.X[-1] + f.widths[-1] / 2]])
        diss = 0.5 * math.sqrt(math.pi) * lam / math.sqrt(W) * lam * dissipation_integral(
            edges, f.P, Material(k), r.V)
        gaps.append(abs(diss / r.FT_star - 1.0))
    # measured: 2.5e-3, 6.2e-4, 1.5e-4 (ratio 4 per halving of the elements)
    assert gaps[1] < gaps[0] / 3 and gaps[2] < gaps[1] / 3 and gaps[2] < 3e-4


def test_the_adhesive_solution_tends_to_the_adhesion_free_one_at_large_load():
    mu = solve_adhesionless(1e-3, 1.0).mu_R_over_a0
    gaps = [abs(solve(Problem(1.0, 1e-3, W, 1.0)).FT_star / W / mu - 1.0) for W in (3.0, 10.0, 100.0)]
    # measured: 0.89, 0.20, 0.010
    assert gaps[0] > gaps[1] > gaps[2] and gaps[2] < 0.02


def test_solve_adhesion_none_command():
    result = CliRunner().invoke(main, ["solve", "--adhesion", "none", "--k", "0.001", "--V0", "1", "--json"])
    assert result.exit_code == 0, result.stderr
    data = json.loads(result.output)
    assert data["converged"] and 0.5 < data["mu_R_over_a0"] < 0.6
    assert 0 < data["half_width"] < 1 and data["offset"] > 0
    text = CliRunner().invoke(main, ["solve", "--adhesion", "none", "--k", "0.001", "--V0", "1"])
    assert "mu R/a0" in text.output
    bad = CliRunner().invoke(main, ["solve", "--adhesion", "none", "--k", "0.001", "--V0", "1", "--W", "1"])
    assert bad.exit_code == 2 and "--W" in bad.stderr and "not used with --adhesion none" in bad.stderr
    missing = CliRunner().invoke(main, ["solve", "--k", "0.001", "--V0", "1", "--W", "1"])
    assert missing.exit_code == 2 and "--lam: missing option" in missing.stderr


@pytest.mark.parametrize("V0", [0.1, 1.0, 10.0])
def test_hertz_pressure_estimate_closed_form_against_quadrature(V0):
    from scipy import integrate, special

    def integrand(s):
        return V0 * special.j1(s) ** 2 / (s * (1.0 + (s * V0) ** 2))

    edges = np.concatenate([[0.0], np.arange(1.0, 20001.0, 1.0)])
    total = sum(integrate.quad(integrand, a, b)[0] for a, b in zip(edges[:-1], edges[1:]))
    S = 20000.0  # the tail, with J1(s)^2 replaced by its average 1/(pi s)
    total += V0 / math.pi * (1.0 / S - V0 * (math.pi / 2 - math.atan(S * V0)))
    assert hertz_pressure_estimate(V0, 0.0) == pytest.approx(2.0 * total, rel=2e-5)
