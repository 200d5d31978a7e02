"""The elastic pull-off with the contact's edges pinned (rollsweep.solvers.pinned)."""
import functools

import numpy as np
import pytest

from rollsweep import Problem, solve
from rollsweep.bem.adapt import domain_half_length
from rollsweep.bem.materials import Material
from rollsweep.bem.mesh import Feature, graded_mesh
from rollsweep.model import JKR_PULLOFF_LOAD
from rollsweep.solvers import pinned, rolling
from rollsweep.solvers.base import settings_from
from rollsweep.solvers.level import measure


def test_the_pinned_edge_constraint_holds_s_at_the_edge_to_the_gap_of_the_largest_tension():
    mesh = graded_mesh([Feature(-1.0, 1.0, 0.05), Feature(0.8, 0.8, 0.002)], 3.0, 1.0)
    edge = 0.8003
    constraint = pinned.pinned_edge(mesh, edge)
    assert constraint.a == 0.0 and constraint.b == 0.0
    assert constraint.row.sum() == pytest.approx(1.0) and np.count_nonzero(constraint.row) == 2
    s = 2.0 * mesh.nodes  # linear in X: interpolated exactly
    assert constraint.value(0.0, 0.0, s) == pytest.approx(2.0 * edge - pinned.PEAK_LOG_GAP)
    # y^6 = 3 is where the LJ tension is largest
    y = np.exp(pinned.PEAK_LOG_GAP)
    assert y ** 6 == pytest.approx(3.0)


def test_the_meshes_of_a_branch_are_symmetric_about_edges_at_plus_minus_a():
    base = {"peak_left": -2.1, "peak_right": 2.2, "gap_left": -1.5, "gap_right": 1.6, "width_left": 1e-3,
            "width_right": 1.2e-3, "pmin_left": -1.0, "pmin_right": -1.0, "centre": 0.05}
    branch = pinned.PinnedBranch(owner=None, tabor=20.0, speed=1.0, half=6.0, multiplier=1.0, base=base)
    m = branch.measures_at(1.075)
    assert (m["peak_left"], m["peak_right"]) == (-1.075, 1.075)
    assert m["gap_right"] == pytest.approx(1.55 * 1.075 / 2.15) and m["gap_left"] == -m["gap_right"]
    assert m["width_left"] == m["width_right"] == 1e-3 and m["centre"] == 0.0


@functools.lru_cache(maxsize=None)
def pulloff(tabor, pinned_above=rolling.PINNED_TABOR):
    saved = rolling.PINNED_TABOR
    rolling.PINNED_TABOR = pinned_above
    try:
        return solve(Problem(tabor, 1.0, "pulloff", V0=1.0))
    finally:
        rolling.PINNED_TABOR = saved


def test_the_pinned_pulloff_at_lam_5_meets_a_tight_tolerance_within_the_direct_folds_estimate():
    # measured: pinned -1.737118 +- 3.4e-7, its levels at order 2; directly (the fold of one fixed mesh per level)
    # -1.737889 +- 7.3e-4, its levels carrying the lattice noise
    res, direct = pulloff(5.0), pulloff(5.0, pinned_above=10.0)
    assert res.converged and res.accuracy_met and direct.converged, (res.reason, direct.reason)
    assert res.W_error_estimate < 1e-5
    assert abs(res.W - direct.W) < 1.5 * direct.W_error_estimate
    assert 2e-3 < abs(res.W / JKR_PULLOFF_LOAD - 1.0) < 6e-3


def test_a_solve_with_its_edges_pinned_has_its_tensile_peaks_there():
    settings = settings_from(None)
    cs = rolling.CaseSolver(Problem(5.0, 1.0, "pulloff", V0=1.0), Material(1.0), settings)
    start = cs.cold_start(domain_half_length(5.0, cs.speed_load, settings.tol))  # the coarse march's minimum
    m = measure(start)
    edge = pinned.half_width(m)
    assert abs(m["peak_right"] + m["peak_left"]) < 0.05 * m["width_right"]  # symmetric
    branch = pinned.PinnedBranch.like(cs, start.system, cs.pulloff.edge_base)
    moved = branch.solve(0.98 * edge, (*start.guess(), m))
    assert moved is not None and moved.load > start.load  # the minimum is at the start's edge
    found = measure(moved.level)
    assert found["peak_right"] == pytest.approx(0.98 * edge, abs=0.05 * found["width_right"])


@pytest.mark.slow
def test_the_elastic_pulloff_approaches_jkr_like_lam_to_the_minus_two_up_to_lam_100():
    # measured (k = 1, V0 = 1): JKR errors 1.04e-3, 1.25e-4 and 1.26e-5 at lam = 10, 30 and 100, with estimates
    # of 2e-7 to 2.4e-6 in W; lam^-2 gives ratios 9 and 11.1.  On the meshes that moved with the edges lam = 100
    # failed and its fallback lay 6.8e-4 from JKR
    errors = {}
    for tabor in (10.0, 30.0, 100.0):
        res = pulloff(tabor)
        assert res.converged and res.accuracy_met, res.reason
        assert res.W_error_estimate < 1e-5
        assert "bracketing" not in res.reason
        errors[tabor] = abs(res.W / JKR_PULLOFF_LOAD - 1.0)
    assert 6.0 < errors[10.0] / errors[30.0] < 12.0
    assert 7.0 < errors[30.0] / errors[100.0] < 15.0
    assert errors[100.0] < 2e-5


@pytest.mark.slow
def test_a_pinned_pulloff_warm_started_from_another_lam_builds_its_meshes_for_its_own_peaks():
    # measured: lam = 25 from the lam = 15 result -1.7433593 +- 6.2e-7, cold -1.7433588 +- 9.2e-7; with the
    # family built for the guess's (lam = 15) peak widths it was -1.743458 +- 6.1e-4
    neighbour = solve(Problem(15.0, 1.0, "pulloff", V0=1.0), fields=True)
    warm = solve(Problem(25.0, 1.0, "pulloff", V0=1.0), initial=neighbour)
    cold = pulloff(25.0)
    assert warm.converged and warm.accuracy_met, warm.reason
    assert warm.W_error_estimate < 1e-5
    assert abs(warm.W - cold.W) < warm.W_error_estimate + cold.W_error_estimate + 1e-7


class _AnalyticBranch(pinned.PinnedBranch):
    """A branch whose W(c) is a given function: each solve is one evaluation, counted."""

    def __init__(self, load):
        self.load_of, self.samples = load, []

    def solve(self, edge, guess):
        sample = pinned.EdgeSample(edge, _Point(self.load_of(edge)), {})
        self.samples.append(sample)
        return sample


class _Point:
    def __init__(self, load):
        self.load = load

    def guess(self):
        return ()


def _start(branch, edge):
    return branch.solve(edge, None)


@pytest.mark.parametrize("offset", [0.0, 3e-5, -2e-4])
def test_the_parabolas_find_a_minimum_next_to_a_neighbours_in_a_few_solves_to_the_brent_tolerance(offset):
    """W = -10 + 165 (c - c*)^2/2 + 400 (c - c*)^3 (the two-edge branch at lam = 20, V0 = 1e3 near c* = 0.206):
    from a start up to 1e-3 c* off, the lowest sample lies where W is within MINIMUM_RTOL |W| of the minimum,
    after at most 6 solves (bracket and Brent took 8)."""
    c_star = 0.206

    def load(c):
        return -10.0 + 82.5 * (c - c_star) ** 2 + 400.0 * (c - c_star) ** 3

    branch = _AnalyticBranch(load)
    found = branch.parabola_minimum(_start(branch, c_star * (1.0 + offset)))
    assert found is not None
    assert found.load - (-10.0) < pinned.MINIMUM_RTOL * 10.0
    assert len(branch.samples) <= 6


def test_the_parabolas_give_way_to_the_bracket_where_w_is_not_convex():
    """W(c) concave about the start (a maximum between two minima): no parabola, and minimum_near brackets and
    finds the lower minimum next to it by Brent."""
    def load(c):
        return -(c - 1.0) ** 2 + 50.0 * (c - 1.0) ** 4

    branch = _AnalyticBranch(load)
    assert branch.parabola_minimum(_start(branch, 1.0)) is None
    found = branch.minimum_near(branch.samples[0])
    assert abs(abs(min(branch.samples, key=lambda smp: smp.load).edge - 1.0) - 0.1) < 1e-4
    assert found.load == pytest.approx(-0.005, abs=1e-8)
