"""Physical units at the edge: conversions round-trip, `solve --si`, and sweeps with a `physical:` block."""
import csv
import io
import json
import math
import re

import pytest
from click.testing import CliRunner

from rollsweep.cli import main
from rollsweep.errors import InputError
from rollsweep.science.physical import PhysicalSystem
from rollsweep.sweeps.driver import run_sweep
from rollsweep.sweeps.reports import write_csv
from rollsweep.sweeps.spec import parse_spec

RUBBER = dict(R=0.01, E0=1e6, Einf=1e9, nu=0.5, tau=0.01, dgamma=0.05, sigma0=6e4)
SI_ARGS = ["--si", "--R", "0.01", "--E0", "1e6", "--Einf", "1e9", "--nu", "0.5", "--tau", "0.01",
           "--dgamma", "0.05", "--sigma0", "6e4"]


def test_groups_follow_their_definitions():
    s = PhysicalSystem(**RUBBER)
    E_star = 1e6 / 0.75
    assert s.E_star == pytest.approx(E_star) and s.k == pytest.approx(1e-3)
    assert s.beta == pytest.approx((0.01 ** 2 * 0.05 / E_star) ** (1 / 3))
    assert s.tabor == pytest.approx(6e4 * (0.01 / (0.05 * E_star ** 2)) ** (1 / 3))
    # identities of docs/model.md §2: beta^2/(R eps) = zeta lam, sigma0 R/(E* beta) = lam
    from rollsweep.model import ZETA

    assert s.beta ** 2 / (s.R * s.epsilon) == pytest.approx(ZETA * s.tabor)
    assert s.sigma0 * s.R / (s.E_star * s.beta) == pytest.approx(s.tabor)
    # a0 = (2/sqrt pi) beta sqrt|W|
    w = 2.5
    assert s.hertz_half_width(w) == pytest.approx(2 / math.sqrt(math.pi) * s.beta * math.sqrt(s.load(w)))


@pytest.mark.parametrize("w, v", [(1.0, 1e-3), (-0.3, 2e-6), (40.0, 0.5)])
def test_conversions_round_trip(w, v):
    s = PhysicalSystem(**RUBBER)
    W = s.load(w)
    assert s.load_per_length(W) == pytest.approx(w, rel=1e-14)
    assert s.velocity(s.speed(v, w), W) == pytest.approx(v, rel=1e-14)
    assert s.length(1.0) == pytest.approx(s.beta) and s.pressure(2.0) == pytest.approx(1.2e5)
    # F_T* back to the force: f_T/w = mu and mu R/a0 = F_T*/W
    f = s.friction_force(3.0, W)
    assert f / abs(w) * s.R / s.hertz_half_width(w) == pytest.approx(3.0 / abs(W))


@pytest.mark.parametrize("key, value, message", [
    ("nu", 0.7, "Poisson's ratio must be in [0, 0.5]"), ("Einf", 1e5, "must be >= E0"),
    ("R", -1.0, "must be > 0"), ("tau", float("nan"), "expected a finite number")])
def test_bad_physical_parameters(key, value, message):
    with pytest.raises(InputError, match=re.escape(message)) as info:
        PhysicalSystem(**dict(RUBBER, **{key: value}))
    assert info.value.where == key


def test_solve_si_reports_both_unit_systems():
    result = CliRunner().invoke(main, ["solve", *SI_ARGS, "--w", "1", "--v", "1e-3", "--json"])
    assert result.exit_code == 0, result.stderr
    data = json.loads(result.output)
    s = PhysicalSystem(**RUBBER)
    assert data["lam"] == pytest.approx(s.tabor) and data["W"] == pytest.approx(s.load(1.0))
    assert data["V0"] == pytest.approx(s.speed(1e-3, 1.0))
    assert data["si"]["w"] == pytest.approx(1.0) and data["si"]["v"] == pytest.approx(1e-3)
    assert data["si"]["f_T"] == pytest.approx(s.friction_force(data["FT_star"], data["W"]))
    assert data["si"]["mu"] == pytest.approx(data["si"]["f_T"])
    mixed = CliRunner().invoke(main, ["solve", *SI_ARGS, "--w", "1", "--v", "1e-3", "--lam", "3"])
    assert mixed.exit_code == 2 and "--lam" in mixed.stderr
    missing = CliRunner().invoke(main, ["solve", "--si", "--R", "0.01"])
    assert missing.exit_code == 2 and "--si needs --E0" in missing.stderr


def test_solve_si_pulloff_rolls_at_the_speed_asked():
    """A pull-off in SI units holds v: V = v tau/beta, and the V0 found with the load gives back v."""
    result = CliRunner().invoke(main, ["solve", *SI_ARGS, "--w", "pulloff", "--v", "1e-3", "--json"])
    assert result.exit_code == 0, result.stderr
    data = json.loads(result.output)
    s = PhysicalSystem(**RUBBER)
    assert data["pulloff"] and data["W"] < 0 and data["V"] == pytest.approx(1e-3 * s.tau / s.beta, rel=1e-14)
    assert data["V0"] == pytest.approx(s.speed(1e-3, s.load_per_length(data["W"])), rel=1e-12)
    assert data["si"]["v"] == pytest.approx(1e-3, rel=1e-12)


def test_sweep_in_physical_units_pulloff_rolls_at_the_speeds_asked(tmp_path):
    spec = parse_spec("physical: {R: 0.01, E0: 1e6, Einf: 1e9, nu: 0.5, tau: 0.01, dgamma: 0.05, sigma0: 6e4}\n"
                      "grid: {w: pulloff, v: [1e-4, 1e-3]}\nstore: {fields: []}\n")
    path = tmp_path / "si.h5"
    assert run_sweep(spec, path, jobs=1, progress=False).exit_code == 0
    buffer = io.StringIO()
    write_csv(path, buffer)
    rows = list(csv.DictReader(io.StringIO(buffer.getvalue())))
    assert sorted(float(r["v_m_per_s"]) for r in rows) == pytest.approx([1e-4, 1e-3], rel=1e-12)
    assert all(float(r["w_N_per_m"]) < 0 and r["status"] == "ok" for r in rows)


def test_sweep_in_physical_units(tmp_path):
    spec = parse_spec("physical: {R: 0.01, E0: 1e6, Einf: 1e9, nu: 0.5, tau: 0.01, dgamma: 0.05, sigma0: 6e4}\n"
                      "grid: {w: [1, -0.5], v: [1e-4, 1e-3]}\nstore: {fields: []}\n")
    assert spec.settings.physical == RUBBER
    assert all(c.params[0] == pytest.approx(PhysicalSystem(**RUBBER).tabor, rel=1e-11) for c in spec.cases)
    path = tmp_path / "si.h5"
    assert run_sweep(spec, path, jobs=1, progress=False).exit_code == 0
    buffer = io.StringIO()
    write_csv(path, buffer)
    rows = list(csv.DictReader(io.StringIO(buffer.getvalue())))
    assert sorted(float(r["w_N_per_m"]) for r in rows) == pytest.approx([-0.5, -0.5, 1, 1], rel=1e-9)
    assert sorted(float(r["v_m_per_s"]) for r in rows) == pytest.approx([1e-4, 1e-4, 1e-3, 1e-3], rel=1e-9)
    assert all(float(r["f_T_N_per_m"]) > 0 and float(r["mu"]) > 0 for r in rows)


#: malformed ``physical:`` specs and their messages (part of the spec catalogue, see test_spec)
BAD_PHYSICAL = [
    ("physical: {R: 0.01}\ngrid: {w: 1, v: 1}\n", "physical: missing E0"),
    ("physical: {R: 0.01, E0: 1e6, Einf: 1e9, nu: 0.5, tau: 0.01, dgamma: 0.05, sigma0: 6e4, T: 3}\n"
     "grid: {w: 1, v: 1}\n", "physical.T: unknown key"),
    ("physical: {R: 0.01, E0: 1e6, Einf: 1e9, nu: 0.9, tau: 0.01, dgamma: 0.05, sigma0: 6e4}\n"
     "grid: {w: 1, v: 1}\n", "physical.nu: Poisson's ratio"),
    ("physical: {R: 0.01, E0: 1e6, Einf: 1e9, nu: 0.5, tau: 0.01, dgamma: 0.05, sigma0: 6e4}\n"
     "grid: {lam: 1, w: 1, v: 1}\n", "grid.lam: not a parameter of a sweep in physical units"),
    ("physical: {R: 0.01, E0: 1e6, Einf: 1e9, nu: 0.5, tau: 0.01, dgamma: 0.05, sigma0: 6e4}\n"
     "grid: {w: 0, v: 1}\n", "grid.w: the load per length must be non-zero"),
    ("physical: {R: 0.01, E0: 1e6, Einf: 1e9, nu: 0.5, tau: 0.01, dgamma: 0.05, sigma0: 6e4}\n"
     "grid: {w: 1, v: -1}\n", "grid.v: the speed must be > 0"),
]


@pytest.mark.parametrize("text, message", BAD_PHYSICAL)
def test_bad_physical_specs(text, message):
    with pytest.raises(InputError, match=re.escape(message)):
        parse_spec(text)
