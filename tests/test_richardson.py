"""Richardson extrapolation, the two-formula estimate and the refinement loop, on sequences with exact answers."""
import math

import pytest

from rollsweep.solvers.richardson import (
    RestartFiner,
    StopRefinement,
    estimate_with_check,
    extrapolate,
    refine,
    richardson,
)


def sequence(limit, C, p, ratio, n, m0=0.5):
    """f(m) = limit + C m^-p on the multipliers m0 ratio^i: the error model of a mesh family."""
    return [limit + C * (m0 * ratio ** i) ** -p for i in range(n)]


@pytest.mark.parametrize("p", [1.0, 2.0, 3.0])
@pytest.mark.parametrize("ratio", [math.sqrt(2.0), 2.0])
@pytest.mark.parametrize("C", [0.3, -2.0])
def test_richardson_recovers_the_limit_and_the_order_of_a_power_law_sequence(p, ratio, C):
    values = sequence(1.25, C, p, ratio, 3)
    value, err, order = richardson(values, ratio)
    assert order == pytest.approx(p, rel=1e-9)
    assert value == pytest.approx(1.25, abs=1e-12)
    assert err == pytest.approx(abs(values[-1] - 1.25), rel=1e-9)  # the correction is the finest level's error


def test_the_error_of_the_extrapolated_value_comes_from_two_extrapolations():
    # a second error term makes successive extrapolations differ by O(m^-q), q > p
    values = [3.0 + 0.5 * m ** -2 + 0.2 * m ** -3 for m in (0.5 * math.sqrt(2) ** i for i in range(5))]
    value, err, order = extrapolate(values, math.sqrt(2))
    previous, _, _ = richardson(values[-4:-1], math.sqrt(2))
    assert err == pytest.approx(abs(value - previous))
    assert abs(value - 3.0) < err  # the estimate covers the real error of the extrapolated value
    assert 1.5 < order < 3.5


def test_orders_outside_the_trusted_band_give_the_finest_value_and_the_largest_change():
    oscillating = [1.0, 1.2, 1.1]
    value, err, order = richardson(oscillating, 2.0)
    assert value == 1.1 and order is None and err == pytest.approx(0.2)
    too_fast = sequence(0.0, 1.0, 6.0, 2.0, 3)  # p = 6 is outside [0.5, 4]
    value, err, order = richardson(too_fast, 2.0)
    assert order is None and value == too_fast[-1]
    assert richardson([2.0, 2.0, 2.0], 2.0) == (2.0, 0.0, None)


def test_the_two_formula_estimate_is_at_least_their_gap():
    primary = sequence(1.0, 0.1, 2.0, 2.0, 4)
    check = sequence(1.01, -0.1, 2.0, 2.0, 4)
    est = estimate_with_check(primary, check, 2.0)
    assert est.value == pytest.approx(1.0) and est.check == pytest.approx(1.01)
    assert est.error == pytest.approx(0.01, rel=1e-6) and est.order == pytest.approx(2.0)
    fixed = estimate_with_check(primary[:3], check[:3], 2.0, extrapolated=False)
    assert fixed.value == primary[2] and fixed.check == check[2]
    assert fixed.error == pytest.approx(max(abs(primary[2] - 1.0), abs(primary[2] - check[2])))


def _loop(schedule, fail=(), restart=(), tol=1e-6, last=None):
    calls = []

    def solve(item, levels):
        calls.append(item)
        if item in restart:
            raise RestartFiner
        if item in fail:
            raise StopRefinement
        return 1.0 + 0.1 / item ** 2

    def estimate(levels):
        return estimate_with_check(levels, levels, 2.0)

    levels = refine(schedule, solve, estimate, lambda est: est.error <= tol, min_levels=3, last=last)
    return levels, calls


def test_refine_stops_as_soon_as_the_estimate_meets_the_tolerance():
    levels, calls = _loop([1, 2, 4, 8, 16, 32], tol=1e-12)
    assert len(levels) == 4 and calls == [1, 2, 4, 8]  # three levels give a finest-value estimate; four suffice
    levels, calls = _loop([1, 2, 4, 8], tol=0.0)
    assert calls == [1, 2, 4, 8] and len(levels) == 4  # never met: the schedule ends the loop


def test_refine_restarts_after_a_too_coarse_level_and_keeps_the_levels_before_a_stop():
    levels, calls = _loop([1, 2, 4, 8, 16], restart={2}, tol=0.0)
    assert calls == [1, 2, 4, 8, 16] and levels == [1.0 + 0.1 / n ** 2 for n in (4, 8, 16)]
    levels, calls = _loop([1, 2, 4, 8, 16], fail={8}, tol=0.0)
    assert calls == [1, 2, 4, 8] and len(levels) == 3


def test_refine_honours_a_size_cap_once_enough_levels_exist():
    levels, calls = _loop([1, 2, 4, 8, 16], tol=0.0, last=lambda level: level < 1.01)
    assert calls == [1, 2, 4]  # 1 + 0.1/16 < 1.01 at the third level, when the estimate is first tried
