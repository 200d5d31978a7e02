"""Dimensionless groups, conversions and the Lennard-Jones law (docs/model.md §2)."""
import math

import numpy as np
import pytest
from scipy import integrate

from rollsweep import InputError, Problem
from rollsweep.model import (
    ZETA,
    V0_from_speed,
    friction_star_factor,
    gap_from_logy,
    hertz_half_width,
    lj_pressure,
    lj_pressure_dlogy,
    logy_from_gap,
    speed_from_V0,
)


def test_lj_law_zero_at_equilibrium_and_unit_peak_tension():
    assert lj_pressure(1.0) == 0.0
    y_peak = 3.0 ** (1.0 / 6.0)
    assert lj_pressure(y_peak) == pytest.approx(-1.0, rel=1e-14)
    assert lj_pressure_dlogy(y_peak) == pytest.approx(0.0, abs=1e-14)


@pytest.mark.parametrize("tabor", [0.1, 1.0, 3.0])
def test_work_of_adhesion_in_these_units_is_minus_one_over_lambda(tabor):
    """int_0^inf P dH = -1/lam (docs/model.md §2)."""
    work = integrate.quad(lambda H: lj_pressure(1 + ZETA * tabor * H), 0, np.inf, epsabs=1e-13)[0]
    assert work == pytest.approx(-1.0 / tabor, rel=1e-10)


def test_derivative_of_lj_law():
    y = np.geomspace(0.5, 20, 50)
    h = 1e-6
    numeric = (lj_pressure(y * math.exp(h)) - lj_pressure(y * math.exp(-h))) / (2 * h)
    assert lj_pressure_dlogy(y) == pytest.approx(numeric, rel=1e-7, abs=1e-9)


def test_gap_and_log_gap_round_trip():
    H = np.array([-0.3, 0.0, 1.0, 100.0])
    s = logy_from_gap(H, 2.0)
    back, _ = gap_from_logy(s, 2.0)
    assert back == pytest.approx(H, rel=1e-13, abs=1e-14)


def test_speed_conversions_round_trip_and_hertz_width():
    assert hertz_half_width(math.pi / 4) == pytest.approx(1.0)
    assert V0_from_speed(speed_from_V0(0.37, -0.2), -0.2) == pytest.approx(0.37)
    assert friction_star_factor(2.0, -4.0) == pytest.approx(math.sqrt(math.pi) / 2)


@pytest.mark.parametrize("args, where", [
    ((0.0, 0.1, 1.0, 1.0), "lam"), ((-1.0, 0.1, 1.0, 1.0), "lam"), ((math.nan, 0.1, 1.0, 1.0), "lam"),
    ((1.0, 0.0, 1.0, 1.0), "k"), ((1.0, 1.5, 1.0, 1.0), "k"), ((1.0, math.inf, 1.0, 1.0), "k"),
    ((1.0, 0.1, 0.0, 1.0), "W"), ((1.0, 0.1, math.inf, 1.0), "W"), ((1.0, 0.1, "heavy", 1.0), "W"),
    ((1.0, 0.1, 1.0, 0.0), "V0"), ((1.0, 0.1, 1.0, -2.0), "V0"),
])
def test_problem_rejects_out_of_domain_values(args, where):
    with pytest.raises(InputError) as info:
        Problem(*args)
    assert info.value.where == where


def test_input_error_pickles():
    import pickle

    err = pickle.loads(pickle.dumps(InputError("--k", "k must be in (0, 1], got 2")))
    assert isinstance(err, InputError) and str(err) == "--k: k must be in (0, 1], got 2"


def test_problem_accepts_pulloff():
    assert Problem(1.0, 0.5, "pulloff", 1.0).pulloff


def test_problem_given_by_its_speed_V():
    """V = v tau/beta instead of V0: held for a pull-off (V0 only with the answer), converted at a load."""
    from rollsweep.model import hertz_half_width

    held = Problem(1.0, 0.5, "pulloff", V=2.0)
    assert held.fixed_speed and held.V0 is None and held.speed(-1.7) == 2.0
    assert held.V0_at(-1.7) == pytest.approx(2.0 / hertz_half_width(-1.7), rel=1e-15)
    assert repr(held) == "Problem(lam=1.0, k=0.5, W='pulloff', V=2.0)"
    loaded = Problem(1.0, 0.5, 0.3, V=2.0)
    assert loaded.V0 == pytest.approx(2.0 / hertz_half_width(0.3), rel=1e-15) and loaded.speed(0.3) == 2.0
    given_V0 = Problem(1.0, 0.5, "pulloff", 1.0)
    assert not given_V0.fixed_speed and given_V0.V0_at(-1.7) == 1.0


@pytest.mark.parametrize("speeds, message", [
    ({}, "not neither"), ({"V0": 1.0, "V": 2.0}, "not both"), ({"V": 0.0}, "V must be > 0"),
    ({"V": math.nan}, "must be finite")])
def test_problem_takes_one_speed(speeds, message):
    with pytest.raises(InputError, match=message) as info:
        Problem(1.0, 0.5, "pulloff", **speeds)
    assert info.value.where in ("V0", "V")


def test_jkr_half_width_solves_the_jkr_relation_and_starts_at_pulloff():
    from rollsweep.model import JKR_PULLOFF_LOAD, jkr_half_width

    A = jkr_half_width(0.3)
    assert math.pi / 4 * A * A - math.sqrt(2 * math.pi * A) == pytest.approx(0.3, rel=1e-12)
    assert jkr_half_width(JKR_PULLOFF_LOAD) == pytest.approx((2 / math.pi) ** (1 / 3), rel=1e-6)
    k = 0.1
    A = jkr_half_width(5.0, k)
    assert math.pi / (4 * k) * A * A - math.sqrt(2 * math.pi * A / k) == pytest.approx(5.0, rel=1e-12)
