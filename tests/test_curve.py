"""The load-approach curve W(Delta) by pseudo-arclength through its folds."""
import numpy as np
import pytest

from rollsweep import Problem, solve
from rollsweep.solvers.load_curve import load_curve


@pytest.fixture(scope="module")
def elastic_curve():
    return load_curve(3.0, 1.0, 0.5, load_max=1.0)


def test_curve_passes_the_jump_in_folds_and_reaches_the_load(elastic_curve):
    c = elastic_curve
    assert c.converged and c.W[-1] >= 1.0
    # Delta turns back and forth across the jump-in (an S in the (Delta, W) plane)
    turns = np.count_nonzero(np.diff(np.sign(np.diff(c.Delta))) != 0)
    assert turns >= 2


def test_curve_minimum_is_the_pulloff_load(elastic_curve):
    pulloff = solve(Problem(3.0, 1.0, "pulloff", 1.0))
    assert elastic_curve.pulloff_load == pytest.approx(pulloff.W, rel=5e-3)


def test_stable_branch_is_the_rising_part_after_the_minimum(elastic_curve):
    c = elastic_curve
    first = np.flatnonzero(c.stable)[0]
    assert c.W[first - 1] == c.W.min()
    # it rises, up to lattice-trapping wiggles of the edges well below 1% of the pull-off load
    falls = -np.diff(c.W[first:])
    assert falls.max() < 0.01 * abs(c.W.min())
    assert c.W[-1] - c.W[first] > 2.0


def test_elastic_curve_has_no_friction_and_viscoelastic_one_has(elastic_curve):
    assert np.max(np.abs(elastic_curve.friction)) < 1e-9
    c = load_curve(1.0, 1e-3, 0.3, load_max=0.5)
    assert c.converged and np.all(c.friction[c.stable] > 0)
