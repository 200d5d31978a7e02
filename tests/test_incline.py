"""Barquins' inclined-plane experiment: the steady speed, its round trip through `solve --si`, the fit."""
import json
import math
from dataclasses import replace

import numpy as np
import pytest
from conftest import invoke

from rollsweep import Problem, solve
from rollsweep.errors import InputError
from rollsweep.science.incline import fit_incline, incline_speed, read_incline_data
from rollsweep.science.physical import PhysicalSystem
from rollsweep.sweeps import archive
from rollsweep.sweeps.spec import parse_spec

#: rubber (E0 = 1 MPa, E_inf = 1 GPa, tau = 10 ms) and a cylinder of R = 1 cm; sigma0 = 60 kPa gives lam = 2.9
RUBBER = dict(R=0.01, E0=1e6, Einf=1e9, nu=0.5, tau=0.01, dgamma=0.05, sigma0=6e4)
SI_OPTIONS = [item for key, value in RUBBER.items() for item in (f"--{key}", str(value))]
WEIGHT = 2.0


@pytest.fixture(scope="module")
def rubber():
    return PhysicalSystem(**RUBBER)


@pytest.fixture(scope="module")
def on_plane(rubber):
    return incline_speed(rubber, WEIGHT, 2.0)


def test_the_stable_root_balances_the_drive_in_a_round_trip_through_solve_si(on_plane):
    """solve --si at the returned v and w = f cos theta gives f_T = f sin theta to the tolerance."""
    assert on_plane.converged and on_plane.stable and not on_plane.accelerates
    w = WEIGHT * math.cos(math.radians(2.0))
    out = invoke(["solve", "--si", *SI_OPTIONS, "--w", repr(w), "--v", repr(on_plane.v_m_per_s), "--json"])
    assert out.exit_code == 0, out.stderr
    f_T = json.loads(out.stdout)["si"]["f_T"]
    assert f_T == pytest.approx(WEIGHT * math.sin(math.radians(2.0)), rel=2e-3)


def test_the_unstable_root_is_on_the_falling_side_and_balances_too(rubber, on_plane):
    assert on_plane.peak_V0 < on_plane.unstable_V0 and on_plane.V0 < on_plane.peak_V0
    other = solve(Problem(on_plane.lam, on_plane.k, on_plane.W, on_plane.unstable_V0))
    assert other.FT_star == pytest.approx(on_plane.FT_target, rel=3e-3)
    assert on_plane.unstable_v_m_per_s == pytest.approx(on_plane.v_m_per_s * on_plane.unstable_V0 / on_plane.V0)


def test_a_steep_incline_has_no_steady_rolling_and_that_is_a_normal_answer():
    out = invoke(["incline", "--weight", str(WEIGHT), "--angle", "30", *SI_OPTIONS, "--json"])
    assert out.exit_code == 0, out.stderr
    data = json.loads(out.stdout)
    assert data["converged"] and data["accelerates"] and not data["stable"] and data["v_m_per_s"] is None
    assert data["peak_f_T_N_per_m"] < WEIGHT * math.sin(math.radians(30)) and "accelerates" in data["reason"]
    required = {"v_m_per_s", "lam", "k", "W", "V0", "f_T_N_per_m", "stable", "converged", "reason"}
    assert required <= set(data)


def test_under_the_plane_the_load_is_tensile(rubber):
    under = incline_speed(rubber, WEIGHT, 2.0, under=True, unstable=False)
    assert under.converged and under.stable and under.W < 0
    assert under.f_T_N_per_m == pytest.approx(WEIGHT * math.sin(math.radians(2.0)), rel=2e-3)


def test_under_the_plane_beyond_the_pull_off_at_rest_it_falls_off_and_just_inside_it_rolls(rubber):
    """The boundary is the elastic (E0) pull-off force: 3 % beyond it falls off, 3 % inside it rolls steadily."""
    theta = 0.5
    beyond = incline_speed(rubber, 8.0, theta, under=True, unstable=False)
    assert beyond.converged and beyond.falls_off and not beyond.stable and not beyond.accelerates
    assert math.isnan(beyond.v_m_per_s) and "falls off" in beyond.reason
    force = beyond.pulloff_f_N_per_m
    assert beyond.pulloff_W == pytest.approx(-force / rubber.load_scale)
    cos = math.cos(math.radians(theta))
    outside = incline_speed(rubber, 1.03 * force / cos, theta, under=True, unstable=False)
    assert outside.converged and outside.falls_off and outside.pulloff_f_N_per_m == pytest.approx(force, rel=1e-6)
    inside = incline_speed(rubber, 0.97 * force / cos, theta, under=True, unstable=False)
    assert inside.converged and inside.stable and not inside.falls_off
    assert inside.f_T_N_per_m == pytest.approx(0.97 * force * math.tan(math.radians(theta)), rel=2e-3)
    out = invoke(["incline", "--weight", "8", "--angle", str(theta), "--under", *SI_OPTIONS, "--json"])
    assert out.exit_code == 0, out.stderr
    assert json.loads(out.stdout)["falls_off"] is True


@pytest.mark.parametrize("args, says", [
    (["--angle", "95"], "--angle: the inclination must be in (0, 90)"),
    (["--angle", "2", "--weight", "-1"], "--weight: must be > 0"),
    (["--angle", "2", "--under", "--both"], "--both: give --under or --both"),
    (["--angles", "1", "100", "3"], "--angles: need 0 < START, STOP < 90"),
    ([], "--angle: missing option: give --angle (repeatable) or --angles"),
])
def test_bad_incline_input_is_one_line(args, says):
    base = ["incline", "--weight", str(WEIGHT), *SI_OPTIONS]
    if "--weight" in args:
        base = ["incline", *SI_OPTIONS]
    out = invoke(base + args)
    assert out.exit_code == 2 and says in out.stderr and out.stderr.count("\n") == 1, out.stderr


def test_a_sweep_writes_its_csv_and_the_figure(tmp_path):
    csv, png = tmp_path / "sweep.csv", tmp_path / "fig1b.png"
    out = invoke(["incline", "--weight", str(WEIGHT), "--angle", "1", "--angle", "30", "--both", *SI_OPTIONS,
                  "--csv", str(csv), "--plot", str(png)])
    assert out.exit_code == 0, out.stderr
    rows = csv.read_text().splitlines()
    assert len(rows) == 5 and rows[0].startswith("angle_deg,")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_the_data_file_is_checked(tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("theta_deg,v_m_per_s,side\n2,0.001,sideways\n")
    with pytest.raises(Exception, match=r"bad.csv:2: side must be 'on' or 'under'"):
        read_incline_data(bad)
    bad.write_text("theta,v\n2,0.001\n")
    out = invoke(["incline-fit", str(bad), "--fit", "dgamma", "--weight", "2", *SI_OPTIONS])
    assert out.exit_code == 2 and "missing column(s) theta_deg, v_m_per_s, side" in out.stderr


@pytest.mark.slow
def test_the_fit_recovers_the_parameters_that_generated_noisy_data(rubber, tmp_path):
    """Speeds from the model (dgamma = 0.05, tau = 10 ms) with 2 % noise, fitted from dgamma = 0.07, tau = 20 ms."""
    rng = np.random.default_rng(7)
    lines = ["theta_deg,v_m_per_s,side"]
    for side, angle in (("on", 1.0), ("on", 2.5), ("on", 5.0), ("under", 1.5)):
        v = incline_speed(rubber, WEIGHT, angle, side == "under", unstable=False).v_m_per_s
        lines.append(f"{angle},{v * math.exp(0.02 * rng.standard_normal())!r},{side}")
    data = tmp_path / "data.csv"
    data.write_text("\n".join(lines) + "\n")
    fit = fit_incline(replace(rubber, dgamma=0.07, tau=0.02), WEIGHT, read_incline_data(data), ["dgamma", "tau"])
    assert fit.converged and fit.rms < 0.05
    for name, true in (("dgamma", 0.05), ("tau", 0.01)):
        assert abs(fit.parameters[name] - true) < max(3 * fit.uncertainty[name], 0.03 * true), (name, fit)
    assert len(fit.residuals) == 4


def test_a_prony_material_file_is_read_as_a_spec_block_is(tmp_path):
    prony = tmp_path / "prony.yaml"
    prony.write_text("material:\n  prony: {weights: [1, 1], times: [0.1, 1]}\n")
    out = invoke(["incline", "--weight", str(WEIGHT), "--angle", "2", *SI_OPTIONS, "--material", str(prony), "--json"])
    assert out.exit_code == 0, out.stderr
    data = json.loads(out.stdout)
    assert data["stable"] and data["f_T_N_per_m"] == pytest.approx(WEIGHT * math.sin(math.radians(2.0)), rel=2e-3)
    typo = tmp_path / "typo.yaml"
    typo.write_text("prony: {weights: [1], tims: [1]}\n")
    out = invoke(["incline", "--weight", str(WEIGHT), "--angle", "2", *SI_OPTIONS, "--material", str(typo)])
    assert out.exit_code == 2 and "material.prony.tims: unknown key; did you mean 'times'?" in out.stderr


PHYSICAL_BLOCK = "physical: {" + ", ".join(f"{k}: {v}" for k, v in RUBBER.items()) + "}\n"


def test_an_incline_spec_sweeps_the_angle_into_an_archive_that_plots_fig1b(on_plane, tmp_path):
    """rollsweep run of an incline: block: the same speeds as incline_speed, archived, exported and drawn."""
    spec = tmp_path / "incline.yaml"
    spec.write_text("name: incline\nincline: {unstable: false}\n" + PHYSICAL_BLOCK
                    + f"grid: {{weight: {WEIGHT}, side: [on], angle: [1, 2, 30]}}\n"
                    + f"cases: [{{weight: 8, side: under, angle: 0.5}}]\noutput: {tmp_path / 'incline.h5'}\n")
    out = invoke(["run", str(spec), "-j", "1"])
    assert out.exit_code == 0, out.stderr
    table = archive.read_table(tmp_path / "incline.h5", "incline")
    rows = {(float(w), bool(u), float(a)): i for i, (w, u, a) in
            enumerate(zip(table["weight"], table["under"], table["angle"]))}
    at_2 = rows[(WEIGHT, False, 2.0)]
    assert table["stable"][at_2] and table["v_m_per_s"][at_2] == pytest.approx(on_plane.v_m_per_s, rel=1e-3)
    assert table["accelerates"][rows[(WEIGHT, False, 30.0)]] and table["falls_off"][rows[(8.0, True, 0.5)]]
    assert set(table["status"]) == {"ok"} and set(table["method"]) == {"bem"}
    csv = tmp_path / "incline.csv"
    assert invoke(["export", str(tmp_path / "incline.h5"), "--csv", str(csv)]).exit_code == 0
    assert csv.read_text().splitlines()[0].startswith("weight,under,angle,status,")
    png = tmp_path / "fig1b.png"
    drawn = invoke(["plot", "fig1b", str(tmp_path / "incline.h5"), "-o", str(png)])
    assert drawn.exit_code == 0, drawn.stderr
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    again = invoke(["run", str(spec), "-j", "1"])   # resumes: nothing left to run
    assert again.exit_code == 0 and "0 run" in again.stdout


#: malformed incline specs and their one-line messages (tests/test_spec.py checks that every top key has one)
BAD_INCLINE = [
    ("incline: {}\ngrid: {weight: 2, side: on, angle: 2}\n", "incline: an incline sweep needs a physical: block"),
    ("incline: {}\n" + PHYSICAL_BLOCK + "grid: {weight: 2, side: sideways, angle: 2}\n",
     "grid.side: expected 'on' or 'under', got text 'sideways'"),
    ("incline: {}\n" + PHYSICAL_BLOCK + "grid: {weight: 2, side: on, angle: [2, 95]}\n",
     "grid.angle[1]: the inclination must be in (0, 90) degrees"),
    ("incline: {}\n" + PHYSICAL_BLOCK + "grid: {weight: -2, side: on, angle: 2}\n", "grid.weight: must be > 0"),
    ("incline: {unstabel: true}\n" + PHYSICAL_BLOCK + "grid: {weight: 2, side: on, angle: 2}\n",
     "incline.unstabel: unknown key; did you mean 'unstable'?"),
    ("incline: {}\n" + PHYSICAL_BLOCK + "grid: {weight: 2, side: on, V0: 2}\n", "grid.V0: not a parameter of an incline sweep: give weight (N/m), side"),
    ("incline: {}\n" + PHYSICAL_BLOCK + "store: {fields: [P]}\ngrid: {weight: 2, side: on, angle: 2}\n",
     "store.fields: an incline sweep stores scalars only"),
    ("incline: {}\npath: {}\n" + PHYSICAL_BLOCK + "grid: {weight: 2, side: on, angle: 2}\n",
     "incline: a sweep is a path sweep (path:) or an incline sweep (incline:), not both"),
]


@pytest.mark.parametrize("body, says", BAD_INCLINE)
def test_bad_incline_specs_name_the_key(body, says):
    with pytest.raises(InputError) as info:
        parse_spec(body)
    assert says in str(info.value)
