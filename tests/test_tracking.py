"""Following the contact edges along the continuation in lam (rollsweep.bem.tracking, docs/model.md §4)."""
import math

import numpy as np
import pytest

from rollsweep import Problem, solve
from rollsweep.bem.mesh import graded_mesh
from rollsweep.bem.tracking import (
    DOMAIN_REACH,
    TRACK_ELEMENT,
    TRACK_WIDTHS,
    EdgePath,
    half_length_for,
    misplacement,
    secant_state,
    tracking_features,
    travel,
    warp_nodes,
)


def measures(peak_left, gap_left, gap_right, peak_right, width_left, width_right):
    return {"peak_left": peak_left, "gap_left": gap_left, "gap_right": gap_right, "peak_right": peak_right,
            "width_left": width_left, "width_right": width_right}


def test_a_single_solution_predicts_fixed_edges_and_peaks_narrowing_as_one_over_lam_squared():
    path = EdgePath(10.0, measures(-4.0, -2.5, 1.8, 1.9, 0.1, 0.01), 3.0)
    predicted, approach = path.predict(20.0)
    assert predicted["peak_left"] == -4.0 and approach == 3.0
    assert predicted["width_left"] == pytest.approx(0.1 / 4) and predicted["width_right"] == pytest.approx(0.01 / 4)


def test_edges_linear_in_ln_lam_are_extrapolated_exactly():
    def edges(lam):
        return measures(-1.0 - math.log(lam), -0.5 - 0.5 * math.log(lam), 1.0, 2.0 + 0.1 * math.log(lam),
                        0.5 / lam, 1.0 / lam ** 2)

    path = EdgePath(10.0, edges(10.0), 1.0 + math.log(10.0))
    path.add(13.0, edges(13.0), 1.0 + math.log(13.0))
    predicted, approach = path.predict(16.9)
    for key in ("peak_left", "gap_left", "gap_right", "peak_right"):
        assert predicted[key] == pytest.approx(edges(16.9)[key], abs=1e-12)
    assert approach == pytest.approx(1.0 + math.log(16.9), abs=1e-12)
    # widths: their own power law, within [-2, 0]
    assert predicted["width_left"] == pytest.approx(0.5 / 16.9)
    assert predicted["width_right"] == pytest.approx(1.0 / 16.9 ** 2)


def test_a_noisy_width_is_not_extrapolated_beyond_the_fixed_crack_narrowing():
    path = EdgePath(10.0, measures(-4.0, -2.5, 1.8, 1.9, 0.1, 0.01), 3.0)
    path.add(11.0, measures(-4.1, -2.6, 1.8, 1.9, 0.05, 0.012), 3.1)  # halved over 10 %: quantisation
    predicted, _ = path.predict(12.1)
    assert predicted["width_left"] == pytest.approx(0.05 / 1.1 ** 2)  # power held at -2
    assert predicted["width_right"] == pytest.approx(0.012)  # a growing width is held


def test_the_warp_moves_each_edge_to_its_prediction_and_keeps_the_nodes_in_order():
    X = np.linspace(-10.0, 10.0, 2001)
    old = measures(-4.0, -2.5, 1.8, 1.9, 0.1, 0.01)
    new = measures(-5.0, -3.0, 1.7, 2.0, 0.1, 0.01)
    warped = warp_nodes(X, old, new)
    assert np.all(np.diff(warped) > 0)
    for key in ("peak_left", "gap_left", "gap_right", "peak_right"):
        assert np.interp(old[key], X, warped) == pytest.approx(new[key], abs=1e-12)
    assert warped[0] > X[0] - 1.0 and warped[-1] < X[-1] + 1.0
    crossed = dict(new, gap_left=-6.0)  # out of order: left alone
    assert np.array_equal(warp_nodes(X, old, crossed), X)


def test_a_state_that_moves_with_its_edges_and_changes_linearly_is_extrapolated_exactly():
    """secant_state: in coordinates that move with the edges, s(lam) linear in ln lam is extrapolated exactly
    (here a crack tip profile that deepens by the same amount per step), on any pair of meshes."""
    def state(X, edge, depth):  # a dip between the edges, which move together (the warp is a shift there)
        return -depth * np.exp(-((X - edge - 2.0) / 0.3) ** 2)

    edges = (-3.0, -3.4, -3.8)  # equal steps in ln lam, t = 1
    depths = (1.0, 1.2, 1.4)
    X1, X2 = np.linspace(-8.0, 8.0, 801), np.linspace(-9.0, 9.0, 1201)  # the domain grew by one at each end
    m = [measures(e, e + 0.5, e + 3.5, e + 4.0, 0.1, 0.1) for e in edges]
    X, s = secant_state((X2, state(X2, edges[1], depths[1]), m[1]),
                        (X1, state(X1, edges[0], depths[0]), m[0]), m[2], 1.0)
    inside = np.abs(X) < 7.5
    assert np.max(np.abs(s - state(X, edges[2], depths[2]))[inside]) < 2e-3  # the interpolation between nodes
    outside = np.abs(X) > 8.5
    assert np.array_equal(s[outside], state(X2, edges[1], depths[1])[outside])  # no change beyond the old nodes


def test_a_missing_gap_crossing_warps_on_the_peaks_alone():
    X = np.linspace(-6.0, 6.0, 601)
    old = measures(-1.0, None, None, 1.0, 0.1, 0.1)
    new = measures(-1.5, -0.2, 0.2, 1.2, 0.1, 0.1)
    warped = warp_nodes(X, old, new)
    assert np.interp(-1.0, X, warped) == pytest.approx(-1.5) and np.interp(1.0, X, warped) == pytest.approx(1.2)


def test_the_tracking_zone_covers_the_predicted_travel_with_fine_elements():
    old = measures(-4.0, -2.5, 1.8, 1.9, 0.05, 0.002)
    new = measures(-4.3, -2.6, 1.8, 1.95, 0.04, 0.0015)
    moved = travel(old, new)
    assert moved["left"] == pytest.approx(0.3) and moved["right"] == pytest.approx(0.05)
    feats = tracking_features([], new, moved)
    mesh = graded_mesh(feats, half_length_for(8.0, new), 1.0)
    for side, peak in (("left", -4.3), ("right", 1.95)):
        width = new[f"width_{side}"]
        reach = moved[side] + TRACK_WIDTHS * width
        inside = (mesh.nodes > peak - reach) & (mesh.nodes < peak + reach)
        assert mesh.widths[inside].max() <= 1.05 * TRACK_ELEMENT * width
    assert misplacement(new, new) == 0.0
    assert misplacement(new, dict(new, peak_right=1.95 + 0.003)) == pytest.approx(2.0)


def test_the_domain_grows_with_the_farthest_edge():
    assert half_length_for(12.0, measures(-4.0, -2.5, 1.8, 1.9, 0.1, 0.01)) == 12.0
    assert half_length_for(12.0, measures(-8.6, -5.0, 3.0, 3.1, 0.1, 0.01)) == pytest.approx(DOMAIN_REACH * 8.6)


@pytest.mark.slow
def test_lam_30_meets_the_reference_reached_through_a_continuation_in_speed():
    """The trailing edge travels from X = -2.7 to -5.8 between lam = 3 and 30 at V0 = 1; a continuation in lam
    that lost it (the landed one) stopped at F_T* = 42 +- 5.  The reference, 74.5564 +- 0.0043, comes from
    scripts/reference_large_lam.py: a continuation in V0 from 1e-3 at lam = 30 on another mesh family
    (elements half the size, growth 0.1, a domain 2.5 times the farthest edge), Richardson at N, 2N, 4N."""
    res = solve(Problem(30.0, 1e-3, 0.1, 1.0))
    assert res.converged and res.accuracy_met, res.reason
    assert res.FT_star == pytest.approx(74.5564, rel=1e-3)
    assert abs(res.FT_star - 74.5564) <= res.error_estimate + 0.0043 + 1e-3 * 74.5564
    assert res.x_trailing == pytest.approx(-5.78, abs=0.01)


@pytest.mark.parametrize("lam, pulloff, zoned", [(30.0, False, True), (30.0, True, True), (10.0, False, False)])
def test_every_case_above_the_tracking_lam_is_meshed_with_zones_about_its_peaks(lam, pulloff, zoned):
    """Above TRACKING_TABOR a loaded case's levels carry the continuation's zones too: the peaks of the finer
    levels move out of the adapted mesh's fine elements (docs/model.md §4)."""
    from rollsweep.bem.materials import Material
    from rollsweep.solvers import rolling
    from rollsweep.solvers.base import settings_from

    problem = Problem(lam, 1e-3, "pulloff" if pulloff else 0.1, V0=1.0)
    feats = rolling.CaseSolver(problem, Material(1e-3), settings_from(None)).features(
        measures(-5.8, -4.0, 2.0, 2.1, 0.02, 0.005), 2.0)
    names = {f.name for f in feats}
    assert ({"track_left", "track_right"} <= names) == zoned


@pytest.mark.slow
def test_lam_30_at_v0_of_a_tenth_is_within_its_estimate_of_a_reference_on_two_other_mesh_families():
    """lam = 30, k = 1e-3, W = 0.1, V0 = 0.1. The reference, 24.1622 +- 2e-4, is the solution continued to
    m = 8 on two families built from the same features (with the tracking zones; with the elements' growth
    halved), each extrapolated at its measured order (2.0 and 1.9). Without the zones the levels converged at
    order 0.76 and the solve gave 24.2191 +- 0.020, 0.057 off (docs/model.md §4)."""
    res = solve(Problem(30.0, 1e-3, 0.1, 0.1))
    assert res.converged and res.accuracy_met, res.reason
    assert abs(res.FT_star - 24.1622) <= res.error_estimate + 2e-4
