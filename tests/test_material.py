"""Prony-series and power-law materials in the BEM sweeps (spec ``material:``)."""
import pytest

from rollsweep import Problem, solve
from rollsweep.bem.materials import material_from_settings, power_law_spectrum
from rollsweep.errors import InputError
from rollsweep.sweeps import archive
from rollsweep.sweeps.driver import run_sweep
from rollsweep.sweeps.spec import parse_spec

GRID = "grid: {lam: 1, k: 0.001, W: 0.1, V0: [0.01, 1, 100]}\nstore: {fields: []}\n"


def friction(spec_text, path):
    spec = parse_spec(spec_text)
    assert run_sweep(spec, path, jobs=1, progress=False).exit_code == 0
    return archive.read_table(path)["FT_star"]


def test_one_term_prony_sweep_equals_the_sls_sweep(tmp_path):
    sls = friction(GRID, tmp_path / "sls.h5")
    prony = friction(GRID + "material: {prony: {weights: [5], times: [1]}}\n", tmp_path / "prony.h5")
    assert list(prony) == list(sls)


def test_two_equal_time_terms_and_a_narrow_power_law_are_the_sls():
    problem = Problem(1.0, 1e-3, 0.1, 1.0)
    sls = solve(problem).FT_star
    split = solve(problem, material=material_from_settings({"prony": {"weights": [1, 3], "times": [1, 1]}}, 1e-3))
    assert split.FT_star == pytest.approx(sls, rel=1e-9)
    narrow = solve(problem, material=power_law_spectrum(1e-3, 0.5, 1 - 1e-6, 1.0, points_per_decade=2))
    assert narrow.FT_star == pytest.approx(sls, rel=1e-4)


@pytest.mark.slow
def test_a_broad_power_law_spreads_the_friction_over_speed(tmp_path):
    sls = friction(GRID, tmp_path / "sls.h5")
    broad = friction(GRID + "material: {power_law: {s: 0.5, tau1: 1e-4, tau2: 1, points_per_decade: 2}}\n",
                     tmp_path / "pl.h5")
    # retardation spread over four decades below tau2: less friction at low speed, more at high speed
    assert broad[0] < sls[0] and broad[2] > sls[2]


def test_material_changes_the_fingerprint():
    plain = parse_spec(GRID)
    prony = parse_spec(GRID + "material: {prony: {weights: [1], times: [1]}}\n")
    assert plain.settings.fingerprint != prony.settings.fingerprint
    assert "material" not in plain.settings.as_dict()


#: malformed ``material:`` blocks and their messages (part of the spec catalogue, see test_spec)
BAD_MATERIAL = [
    ("material: {maxwell: {}}", "material: give exactly one of prony"),
    ("material: {prony: {weights: [1, 2], times: [1]}}", "material.prony: 2 weights but 1 times"),
    ("material: {prony: {weights: [-1], times: [1]}}", "material.prony.weights: weights must be >= 0"),
    ("material: {prony: {weights: [1], times: [0]}}", "material.prony.times: times must be > 0"),
    ("material: {prony: {weights: 1, times: [1]}}", "material.prony.weights: expected a non-empty list"),
    ("material: {power_law: {s: 0.5, tau1: 1, tau2: 1e-3}}", "material.power_law.tau1: need 0 < tau1 < tau2"),
    ("material: {power_law: {s: 0.5, tau2: 1}}", "material.power_law: missing tau1"),
    ("material: {power_law: {s: 0.5, tau1: 1e-3, tau2: 1, points_per_decade: 100}}",
     "material.power_law.points_per_decade: must be in [1, 24]"),
]


@pytest.mark.parametrize("block, message", BAD_MATERIAL)
def test_bad_material_blocks(block, message):
    with pytest.raises(InputError) as info:
        parse_spec(GRID + block + "\n")
    assert message in str(info.value)
