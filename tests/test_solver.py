"""The rolling solver against what is known exactly (docs/model.md §5).

Tolerances come from the convergence studies in scripts/bench_accuracy.py and
the limits themselves, not from what the code happens to print.
"""
import functools
import math

import numpy as np
import pytest

from rollsweep import Problem, solve
from rollsweep.model import JKR_PULLOFF_LOAD, jkr_half_width


@pytest.fixture(scope="module")
def reference_case():
    """lam = 3, k = 1e-3, W = 0.1, V0 = 1 at the default tolerance and converged (tol 1e-5)."""
    problem = Problem(3.0, 1e-3, 0.1, 1.0)
    return solve(problem, fields=True), solve(problem, tol=1e-5)


def test_elastic_rolling_has_no_friction_and_a_mirror_symmetric_pressure():
    res = solve(Problem(3.0, 1.0, 0.5, 1.0), fields=True)
    assert res.converged
    assert abs(res.FT_star) < 1e-10 and abs(res.FT_star_moment) < 1e-10
    X, P = res.fields.X, res.fields.P
    assert X == pytest.approx(-X[::-1], abs=1e-12)
    assert P == pytest.approx(P[::-1], abs=1e-10 * np.abs(P).max())
    assert res.x_trailing == pytest.approx(-res.x_leading, abs=1e-10)


@pytest.mark.parametrize("case", [(0.1, 1e-3, 0.1, 1.0), (0.1, 1e-3, -0.1, 1.0), (3.0, 0.5, 1.0, 0.01),
                                  (1.0, 1e-3, -0.5, 100.0),
                                  pytest.param((10.0, 1e-4, 0.1, 0.03), marks=pytest.mark.slow)])
def test_viscoelastic_rolling_resists(case):
    res = solve(Problem(*case))
    assert res.converged and res.FT_star > 0 and res.FT_star_moment > 0


@functools.lru_cache(maxsize=None)
def _jkr_pulloff_error(tabor):
    res = solve(Problem(tabor, 1.0, "pulloff", 1.0))
    assert res.converged and res.pulloff and res.W < 0
    return abs(res.W / JKR_PULLOFF_LOAD - 1.0)


def test_pulloff_approaches_jkr_as_lambda_grows():
    assert _jkr_pulloff_error(1.0) > _jkr_pulloff_error(3.0)


#: the elastic pull-off at lam = 10 on another family than the default's (scripts/reference_pulloff.py: the edges
#: pinned at y = 1.5, every growth rate halved, multipliers 1 to 2.83: -1.74185138, -1.74185741, -1.74186039,
#: -1.74186188, order 2); the default lay 1.6e-7 from it with an estimate of 1.6e-7 (at lam = 20-100, 1.0-1.2
#: times its estimate)
PULLOFF_LAM_10 = -1.7418633
PULLOFF_LAM_10_ERROR = 2e-8


@pytest.mark.slow
def test_pulloff_at_lam_10_is_within_one_percent_of_jkr():
    assert _jkr_pulloff_error(3.0) > _jkr_pulloff_error(10.0)
    assert _jkr_pulloff_error(10.0) < 0.01


def test_pulloff_at_lam_10_meets_tol_against_a_finer_reference():
    """The default pull-off (the edges pinned, lam = 10, k = 1) lies within tol of the reference, and within
    three times its own estimate of it, which says it meets tol."""
    res = solve(Problem(10.0, 1.0, "pulloff", 1.0))
    assert res.converged and res.accuracy_met
    assert abs(res.W - PULLOFF_LAM_10) <= 1e-3 * abs(PULLOFF_LAM_10) + PULLOFF_LAM_10_ERROR
    assert abs(res.W - PULLOFF_LAM_10) <= 3.0 * res.W_error_estimate + PULLOFF_LAM_10_ERROR
    assert res.W_error_estimate <= 1e-3 * abs(res.W)


@pytest.mark.slow
def test_viscoelastic_pulloff_at_lam_5_converges_along_its_fold():
    """lam = 5, k = 1e-3, V0 = 1: the previous path (continued at W = 0, unloaded) failed with "Newton did not
    converge"; along the fold with the folds found directly it meets tol, and the pull-off lies between those of
    lam = 3 and 10 (-3.3043 and -6.3520)."""
    res = solve(Problem(5.0, 1e-3, "pulloff", 1.0))
    assert res.converged and res.accuracy_met, res.reason
    assert -6.3520 < res.W < -3.3043 and res.W_error_estimate <= 1e-3 * abs(res.W)


def test_pulloff_at_a_given_speed_is_the_pulloff_at_the_V0_it_implies():
    """Round trip lam = 3, k = 1e-3: the pull-off at V0 = 1 gives (W, V); held at that V, the pull-off is the same
    load to the two error estimates, every Richardson level at that V exactly, and V0 comes back as 1 (relative
    error half that of W, as V0 = V beta/a0(W) and a0 ~ sqrt|W|)."""
    at_V0 = solve(Problem(3.0, 1e-3, "pulloff", 1.0))
    held = solve(Problem(3.0, 1e-3, "pulloff", V=at_V0.V))
    assert at_V0.accuracy_met and held.converged and held.accuracy_met, held.reason
    assert held.V == at_V0.V
    assert abs(held.W - at_V0.W) <= at_V0.W_error_estimate + held.W_error_estimate
    assert abs(held.V0 - 1.0) <= 0.5 * (at_V0.W_error_estimate + held.W_error_estimate) / abs(at_V0.W) + 1e-7
    assert abs(held.FT_star - at_V0.FT_star) <= held.error_estimate + at_V0.error_estimate


@pytest.mark.slow
def test_viscoelastic_pulloff_is_the_lowest_load_beyond_a_shallow_internal_fold():
    """lam = 9, k = 1e-3 at the held V = 2.574: the branch from compression has a minimum of W at -5.2037 and a
    maximum 9e-4 above it, then falls to -5.8667 (one mesh with elements of 0.004, a third of a peak width, over
    all the edges cross: ``scripts/trace_branch.py``).  Unloaded under load control the cylinder snaps through the
    internal fold, so the pull-off is the lowest load; the continuation along the fold alone stopped at -5.2038."""
    res = solve(Problem(9.0, 1e-3, "pulloff", V=2.574))
    assert res.converged and res.accuracy_met, res.reason
    assert res.W == pytest.approx(-5.8667, rel=1e-3)


@pytest.mark.slow
def test_viscoelastic_pulloff_above_lam_10_is_the_lowest_load_beyond_a_deep_internal_fold():
    """lam = 20, k = 1e-3 at the held V = 3.602: the branch has a minimum of W at -8.8326, a maximum at -8.7591
    and its lowest load at -10.1898 (one mesh with elements of 0.005 over all the edges cross,
    ``scripts/trace_branch.py``; the solver's pull-off at V0 = 1 that sets this V agreed with it to 5e-5).  The
    fold continued in lam from the lowest one at lam = 10 is the first; before, the case failed outright."""
    res = solve(Problem(20.0, 1e-3, "pulloff", V=3.602))
    assert res.converged and res.accuracy_met, res.reason
    assert res.W == pytest.approx(-10.1898, rel=5e-4)


@pytest.mark.slow
def test_a_tensile_load_beyond_an_internal_fold_is_carried_and_one_below_the_lowest_load_refused():
    """Same branch (lam = 9, k = 1e-3, V = 2.574): unloading meets the internal fold at -5.20 first; W = -5.5 lies
    on the stable part beyond it, and W = -6 below the branch's lowest load, -5.8667, which the refusal names."""
    carried = solve(Problem(9.0, 1e-3, -5.5, V=2.574))
    assert carried.converged and carried.accuracy_met, carried.reason
    refused = solve(Problem(9.0, 1e-3, -6.0, V=2.574))
    assert not refused.converged and "load below pull-off" in refused.reason
    assert float(refused.reason.split("minimum load ")[1].split()[0]) == pytest.approx(-5.8667, rel=2e-3)


def test_a_pulloff_whose_load_estimate_misses_tol_is_not_accurate(monkeypatch):
    """accuracy_met counts the pull-off load's estimate, not only F_T*'s (zero for an elastic solid)."""
    from rollsweep.solvers import rolling

    monkeypatch.setattr(rolling.CaseSolver, "pulloff_load_met", lambda self, levels: False)
    monkeypatch.setattr(rolling, "MAX_ELEMENTS", 400)  # refinement ends at the size cap
    res = solve(Problem(1.0, 1.0, "pulloff", 1.0))
    assert res.converged and not res.accuracy_met and "pull-off load error estimate" in res.reason


def test_contact_half_width_approaches_jkr_as_lambda_grows():
    """Half the distance between the tensile peaks (the crack tips) against JKR's A(W)."""
    for load in (0.01, 1.0):
        errors = []
        for tabor in (3.0, 10.0):
            res = solve(Problem(tabor, 1.0, load, 1.0))
            errors.append(abs(0.5 * (res.x_leading - res.x_trailing) / jkr_half_width(load) - 1.0))
        assert errors[1] < errors[0] and errors[1] < 0.015


def test_compressive_half_width_approaches_hertz_at_large_load():
    """A -> a0/beta = 2 sqrt(W/pi) once the load dwarfs the adhesive forces."""
    errors = []
    for load in (10.0, 100.0):
        res = solve(Problem(1.0, 1.0, load, 1.0))
        errors.append(abs(0.5 * (res.x_leading_gap - res.x_trailing_gap) / (2 * math.sqrt(load / math.pi)) - 1))
    assert errors[1] < 0.5 * errors[0] and errors[1] < 0.03


def test_relaxed_limit_is_the_elastic_solution_with_E0():
    slow = solve(Problem(1.0, 0.5, "pulloff", 1e-4))
    elastic = solve(Problem(1.0, 1.0, "pulloff", 1.0))
    assert slow.W == pytest.approx(elastic.W, rel=1e-3)
    assert abs(slow.FT_star) < 1e-3


def test_instantaneous_limit_is_the_elastic_solution_with_E_inf():
    """With E* -> E*/k: lam -> lam k^(2/3) and W -> W k^(-1/3) (docs/model.md §5)."""
    k = 0.5
    fast = solve(Problem(1.0, k, "pulloff", 1e4))
    elastic = solve(Problem(1.0 * k ** (2 / 3), 1.0, "pulloff", 1.0))
    assert fast.W == pytest.approx(k ** (-1 / 3) * elastic.W, rel=1e-3)
    assert abs(fast.FT_star) < 1e-2


def test_default_tolerance_is_met_against_a_converged_reference(reference_case):
    res, ref = reference_case
    assert res.converged and res.accuracy_met and ref.accuracy_met
    error = abs(res.FT_star - ref.FT_star)
    assert error <= 1e-3 * abs(ref.FT_star)
    assert error <= 2.0 * res.error_estimate  # the estimate is honest within a factor of 2
    assert ref.error_estimate < 1e-5 * abs(ref.FT_star)


def test_the_two_friction_formulas_agree_in_the_limit(reference_case):
    """-int P U' and int P X differ by discretisation error only: converged, they agree to 1e-5."""
    _, ref = reference_case
    assert ref.FT_star == pytest.approx(ref.FT_star_moment, rel=1e-5)


def test_mesh_convergence_is_second_order_at_V0_1(reference_case):
    """docs/model.md §5: once the mesh resolves the cohesive zone and V, the order is 2.

    The graded family of the converged reference (elements all scaled by 1/m)
    measures its own order over its last three levels.
    """
    _, ref = reference_case
    assert ref.order == pytest.approx(2.0, abs=0.25)


def test_uniform_mesh_error_estimate_brackets_the_reference(reference_case):
    """An explicit uniform mesh (the paper's) reports its own error from N/4, N/2, N."""
    _, ref = reference_case
    res = solve(Problem(3.0, 1e-3, 0.1, 1.0), N=1000, L=16.0)
    assert res.converged and res.N == 1000 and res.L == pytest.approx(16.0)
    assert abs(res.FT_star - ref.FT_star) <= res.error_estimate


def test_warm_start_from_a_neighbouring_speed(reference_case):
    previous, _ = reference_case
    cold = solve(Problem(3.0, 1e-3, 0.1, 1.3))
    warm = solve(Problem(3.0, 1e-3, 0.1, 1.3), initial=previous)
    assert warm.converged and warm.iterations < cold.iterations
    assert warm.FT_star == pytest.approx(cold.FT_star, rel=1e-3)


def test_load_below_pulloff_fails_with_a_reason_and_no_nan():
    res = solve(Problem(1.0, 1.0, -5.0, 1.0))
    assert not res.converged and "pull-off" in res.reason
    assert all(v is None or isinstance(v, (bool, str)) or math.isfinite(v)
               for v in res.to_json_dict().values() if not isinstance(v, str))
    assert math.isnan(res.FT_star) and res.to_json_dict()["FT_star"] is None  # NaN, null in JSON


def test_result_scalars_are_json_ready(reference_case):
    res, _ = reference_case
    d = res.to_json_dict()
    for key in ("lam", "k", "W", "V0", "V", "FT_star", "FT_star_moment", "Delta", "H0", "x_trailing",
                "x_leading", "converged", "reason", "iterations", "residual", "N", "L", "error_estimate", "seconds"):
        assert key in d
    assert d["x_trailing"] < 0 < d["x_leading"]


@pytest.mark.slow
def test_tensile_load_close_to_pull_off_at_large_lam():
    """W = -1.72 at lam = 3 lies beyond the pull-off of the cold start's trace at lam = 1 (-1.635)
    but within lam = 3's own (-1.727): the cold start continues in lam at W = 0 and unloads."""
    near = solve(Problem(3.0, 1e-3, -1.72, 1e-3))
    assert near.converged and near.accuracy_met, near.reason
    assert near.W == pytest.approx(-1.72, abs=1e-9)
    beyond = solve(Problem(3.0, 1e-3, -1.74, 1e-3))
    assert not beyond.converged and "load below pull-off" in beyond.reason


def test_of_two_solves_that_both_miss_tol_the_smaller_relative_estimate_is_kept():
    """rolling._better: a met estimate wins; when neither meets tol, the smaller relative estimate does
    (lam = 100, V0 = 0.56: the warm start's 147.6 +- 1.0 on N = 300 against the cold start's 180.8 +- 0.9)."""
    from rollsweep.solvers.result import SolveResult
    from rollsweep.solvers.rolling import _better

    def result(F, err, met, reason=""):
        return SolveResult(lam=100.0, k=1e-3, W=0.1, V0=0.56, V=0.2, FT_star=F, error_estimate=err, converged=True,
                           accuracy_met=met, reason=reason, iterations=10, seconds=1.0)

    kept = _better(result(147.6, 1.0, False), result(180.8, 0.9, False), "warm start fell short", "cold start")
    assert kept.FT_star == 180.8 and kept.reason.startswith("warm start fell short (error estimate 1.00e+00)")
    assert kept.iterations == 20 and kept.seconds == 2.0
    first = _better(result(180.8, 0.9, False, "error estimate 9e-1 above tolerance"), result(147.6, 1.0, False),
                    "x", "the other path")
    assert first.FT_star == 180.8
    assert first.reason == "error estimate 9e-1 above tolerance; the other path tried too (error estimate 1.00e+00)"
    failed = SolveResult(lam=100.0, k=1e-3, W=0.1, V0=0.56, V=0.2, converged=False, reason="Newton did not converge")
    assert _better(result(180.8, 0.9, False), failed, "x", "y").reason == "y tried too (Newton did not converge)"
    again = SolveResult(lam=100.0, k=1e-3, W=0.1, V0=0.56, V=0.2, converged=False, reason="Newton did not converge")
    assert _better(again, failed, "x", "y").reason == "Newton did not converge"  # the same failure, said once
    assert _better(result(180.8, 0.9, False), result(150.0, 0.1, True), "x", "y").FT_star == 150.0


def test_a_solve_held_to_one_friction_path_takes_that_path_alone(monkeypatch):
    """``path`` picks the friction path and makes no retry: at lam = 1, k = 1e-2, W = 0.5, V0 = 1e-2 the automatic
    choice is the low-speed path, and "graded" gives the pressure-slope friction on meshes graded on V instead,
    the same F_T* within the two estimates; an unknown path is refused naming the keyword."""
    from rollsweep.errors import InputError
    from rollsweep.solvers import rolling

    calls = []
    once = rolling._solve_once
    monkeypatch.setattr(rolling, "_solve_once", lambda *a, **k: calls.append(k["low_speed"]) or once(*a, **k))
    problem = Problem(lam=1, k=1e-2, W=0.5, V0=1e-2)
    auto = solve(problem)
    assert calls == [None]
    calls.clear()
    held = {path: solve(problem, path=path) for path in ("low-speed", "graded")}
    assert calls == [True, False]
    assert held["low-speed"].FT_star == auto.FT_star
    assert held["graded"].FT_star != auto.FT_star
    assert abs(held["graded"].FT_star - auto.FT_star) <= held["graded"].error_estimate + auto.error_estimate
    with pytest.raises(InputError, match="path"):
        solve(problem, path="fast")


def test_a_richardson_level_that_fails_from_the_previous_level_is_solved_from_the_adapted_one(monkeypatch):
    """The adapted level lies on another mesh than the family's m = 1 where adapt's last re-solve failed or its
    features had not settled; a finer level that Newton cannot reach from the family's m = 1 is then started
    from the adapted level (lam = 10, k = 1e-3, W = 1, V0 = 1e-3 failed at m = 1.41 without it)."""
    from types import SimpleNamespace

    from rollsweep.bem.materials import Material
    from rollsweep.solvers import rolling
    from rollsweep.solvers.base import settings_from
    from rollsweep.solvers.level import SolveFailure

    cs = rolling.CaseSolver(Problem(3.0, 1e-3, 0.1, V0=1.0), Material(1e-3), settings_from(None))
    previous, adapted = SimpleNamespace(guess=lambda: "previous"), SimpleNamespace(guess=lambda: "adapted")
    starts = []

    def solve_level(stage, mesh, guess, cold=True):
        starts.append(guess)
        if guess == "previous":
            raise SolveFailure("Newton did not converge in 40 iterations")
        return ("solved from", guess)

    monkeypatch.setattr(cs, "solve_level", solve_level)
    assert cs._family_level("mesh", previous, adapted) == ("solved from", "adapted")
    assert starts == ["previous", "adapted"]
    starts.clear()
    with pytest.raises(SolveFailure):  # from the adapted level itself there is no second start
        cs._family_level("mesh", previous, previous)
    assert starts == ["previous"]


def test_a_low_speed_case_retried_on_meshes_graded_on_v_keeps_the_dissipation_form(monkeypatch):
    """Where the low-speed path falls short, the retry on meshes graded on V takes F_T* from the dissipation
    form, not from the pressure (whose levels converge far more slowly there at large lam): at lam = 1,
    k = 1e-2, W = 0.5, V0 = 1e-2, with the low-speed path made to fail, the retry meets the tolerance, says what
    it did, and agrees with the low-speed path's own answer and with the pressure's friction on meshes graded on
    V (the path held to "graded") within the two estimates, its own the smaller."""
    from rollsweep.solvers import rolling
    from rollsweep.solvers.level import SolveFailure

    problem = Problem(lam=1, k=1e-2, W=0.5, V0=1e-2)
    auto = solve(problem)
    graded = solve(problem, path="graded")
    levels = rolling.CaseSolver.graded_levels

    def low_speed_fails(self, half, guess):
        if self.low_speed:
            raise SolveFailure("made to fail")
        return levels(self, half, guess)

    monkeypatch.setattr(rolling.CaseSolver, "graded_levels", low_speed_fails)
    retried = solve(problem)
    assert retried.converged and retried.accuracy_met
    assert retried.reason.startswith("low-speed path fell short (made to fail): meshes graded on V, F_T* by the "
                                     "dissipation form")
    assert abs(retried.FT_star - auto.FT_star) <= retried.error_estimate + auto.error_estimate
    assert abs(retried.FT_star - graded.FT_star) <= retried.error_estimate + graded.error_estimate
    # measured: 0.0522844 +- 3.1e-7 on N = 347 against the pressure's 0.0522765 +- 4.1e-5 on N = 490
    assert retried.FT_star != graded.FT_star and retried.error_estimate < graded.error_estimate


@pytest.mark.parametrize("dissipation, taken", [
    ([1.0290, 1.0285, 1.02825, 1.028125, 1.0280625], True),  # order 2, within the pressure's estimate
    ([1.0610, 1.0605, 1.06025, 1.060125, 1.0600625], False),  # converged, but 0.06 from the pressure's value
    ([1.0290, 1.0280, 1.02825, 1.028125, 1.0280625], False),  # not monotone
])
def test_the_dissipation_form_stands_in_only_where_it_meets_and_agrees(dissipation, taken):
    """CaseSolver.final_estimate: where the pressure's friction misses the tolerance, the dissipation form on the
    same levels replaces it only when it meets the tolerance with a measured order on a monotone sequence and
    lies within the two estimates of the pressure's value (the pressure here converges too slowly for an order:
    its finest value 1.025 is reported, +- 5.6e-3)."""
    from types import SimpleNamespace

    from rollsweep.solvers.base import SolverSettings
    from rollsweep.solvers.rolling import CaseSolver

    pressure = [1.0 + 0.05 * 2 ** (-0.25 * i) for i in range(5)]  # order 1/2 on the ratio sqrt(2)
    levels = [SimpleNamespace(friction=(p, p), observed=lambda f, m, rtol, d=d: (d, d))
              for p, d in zip(pressure, dissipation)]
    cs = object.__new__(CaseSolver)
    cs.settings, cs.material, cs.elastic, cs.dissipation, cs.spacing_rtol = SolverSettings(), None, False, False, 1e-5
    est, note = cs.final_estimate(levels)
    assert (note is not None) is taken
    if taken:
        assert est.value == pytest.approx(1.028, rel=1e-6) and est.error < 1e-3 * 1.028
        assert note.startswith("F_T* by the dissipation form on the same levels (from the pressure ")
    else:
        assert est.value == cs.estimate(levels).value == pressure[-1] and est.error > 5e-3


def test_a_level_whose_solve_fails_where_the_refinement_would_stop_is_tried_once_more_with_more_iterations(
        monkeypatch):
    """rolling.CaseSolver._patient_level: the fifth level's warm start made to fail in its usual 40 Newton
    iterations, the level is solved again from the fourth with LEVEL_RETRY_ITERATIONS, and the case is the
    plain one to the last bit; made to fail that way too, the refinement stops there and says so."""
    from rollsweep.solvers import rolling

    problem = Problem(3.0, 1e-3, 0.1, V0=1.0)
    plain = solve(problem)
    solve_load, sizes = rolling.CaseSolver.solve_load, []

    def failing_on_fine_levels(self, system, target, guess, cold=True, max_iter=rolling.NEWTON_ITERATIONS):
        if system.size >= limit and max_iter < allowed:
            sizes.append(system.size)
            raise rolling.SolveFailure("forced")
        return solve_load(self, system, target, guess, cold, max_iter)

    monkeypatch.setattr(rolling.CaseSolver, "solve_load", failing_on_fine_levels)
    limit, allowed = plain.N, rolling.LEVEL_RETRY_ITERATIONS  # the finest level of the plain solve
    patient = solve(problem)
    assert sizes and patient.accuracy_met and patient.FT_star == plain.FT_star and patient.N == plain.N
    allowed = math.inf
    stopped = solve(problem)
    assert "refinement stopped at N = " in stopped.reason and stopped.N < plain.N


def test_a_level_that_fails_before_three_are_solved_is_tried_once_more_with_more_iterations(monkeypatch):
    """rolling.CaseSolver._patient_level before the third level.  The second level made to fail, the sequence
    starts again at m = 1 (the adapted level); with every level after that made to fail in its usual solve
    too, each is solved again from the one before with LEVEL_RETRY_ITERATIONS, and the case is the restarted
    one to the last bit (before, a failure with fewer than three levels failed the path)."""
    from rollsweep.solvers import rolling

    problem = Problem(3.0, 1e-3, 0.1, V0=1.0)
    family_level, sizes, forced = rolling.CaseSolver._family_level, [], []

    def failing(fails):
        def family_level_or_fail(self, mesh, previous, adapted):
            sizes.append(mesh.size)
            if fails(mesh.size):
                forced.append(mesh.size)
                raise rolling.SolveFailure("forced")
            return family_level(self, mesh, previous, adapted)
        return family_level_or_fail

    monkeypatch.setattr(rolling.CaseSolver, "_family_level", failing(lambda size: False))
    solve(problem)
    second, third = sizes[1], sizes[2]  # the plain solve's levels (m = 0.71 and 1.41; m = 1 is the adapted one)
    monkeypatch.setattr(rolling.CaseSolver, "_family_level", failing(lambda size: size == second))
    restarted = solve(problem)
    forced.clear()
    monkeypatch.setattr(rolling.CaseSolver, "_family_level",
                        failing(lambda size: size == second or size >= third))
    patient = solve(problem)
    assert third in forced and len(forced) >= 3 and patient.accuracy_met, patient.reason
    assert (patient.FT_star, patient.N, patient.reason) == (restarted.FT_star, restarted.N, restarted.reason)
