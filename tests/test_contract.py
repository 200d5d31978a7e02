"""The solver contract: settings validated once, the registry, results, and numerical failure versus bugs."""
import json
import math
import pickle

import pytest

from rollsweep import METHODS, InputError, Problem, SolverSettings, get_method, solve, solve_adhesionless
from rollsweep.errors import NumericalFailure
from rollsweep.solvers.base import MAX_UNIFORM_ELEMENTS, MIN_UNIFORM_ELEMENTS, SolverResult, guarded

CASE = Problem(1.0, 0.01, 0.5, 1.0)


@pytest.mark.parametrize("kwargs, where, message", [
    (dict(tol=-1), "tol", "must be in (0, 1), got -1"),
    (dict(tol=1), "tol", "must be in (0, 1), got 1"),
    (dict(tol=math.nan), "tol", "must be finite, got nan"),
    (dict(tol="x"), "tol", "must be a number, got 'x'"),
    (dict(atol=0), "atol", "must be > 0, got 0"),
    (dict(atol=math.nan), "atol", "must be finite"),
    (dict(N=3), "N", f"must be in [{MIN_UNIFORM_ELEMENTS}, {MAX_UNIFORM_ELEMENTS:,}] elements, got 3"),
    (dict(N=10_000_000), "N", "got 10000000"),
    (dict(N=100.5), "N", "expected an integer, got 100.5"),
    (dict(L=-5), "L", "must be > 0, got -5"),
    (dict(L=math.inf), "L", "must be finite"),
])
def test_bad_settings_raise_input_error_before_any_work(kwargs, where, message):
    with pytest.raises(InputError) as info:
        solve(CASE, **kwargs)
    assert info.value.where == where and message in info.value.message
    with pytest.raises(InputError) as named:
        SolverSettings(**kwargs, names={where: f"solver.{where}"})
    assert str(named.value).startswith(f"solver.{where}: ")


def test_every_solver_validates_its_own_parameters():
    with pytest.raises(InputError, match="k must be in"):
        solve_adhesionless(2.0, 1.0)
    with pytest.raises(InputError, match="V0 must be > 0"):
        solve_adhesionless(0.1, -1.0)
    with pytest.raises(InputError, match="^N: not used by the adhesion-free solver"):
        solve_adhesionless(0.1, 1.0, settings=SolverSettings(N=64))
    with pytest.raises(InputError, match="V must be >= 0"):
        get_method("load_curve").solve({"lam": 1.0, "k": 0.1, "V": -1.0})
    with pytest.raises(InputError, match="lam must be > 0"):
        get_method("load_curve").solve({"lam": 0.0, "k": 0.1, "V": 1.0})


def test_settings_accept_what_they_should_and_judge_accuracy():
    s = SolverSettings(tol=1e-2, atol=1e-4, N=64, L=20)
    assert (s.tol, s.atol, s.N, s.L, s.uniform) == (1e-2, 1e-4, 64, 20.0, True)
    assert s.met(1.0, 0.01) and not s.met(1.0, 0.011)
    assert s.met(0.0, 1e-4) and not s.met(0.0, 2e-4)  # the absolute floor near 0
    assert SolverSettings(N=64.0).N == 64 and isinstance(SolverSettings(N=64.0).N, int)


def test_the_registry_names_each_method_and_its_parameters():
    assert set(METHODS) == {"rolling", "adhesionless", "load_curve", "low_speed_limit"}
    assert get_method("rolling").parameters == ("lam", "k", "W", "V0")
    with pytest.raises(InputError, match="unknown solver 'fem' \\(expected one of rolling, adhesionless"):
        get_method("fem")
    with pytest.raises(InputError, match="missing V0"):
        get_method("adhesionless").solve({"k": 0.1})
    from rollsweep.science.incline import INCLINE_METHOD  # the science layer's method, on the same contract

    for method in (*METHODS.values(), INCLINE_METHOD):
        assert issubclass(method.result_type, SolverResult)
        assert {"converged", "reason", "iterations", "seconds"} <= set(method.result_type.JSON_KEYS)
    # a traced curve has no error estimate: its accuracy_met is None and not a column
    assert "accuracy_met" in METHODS["rolling"].result_type.JSON_KEYS
    assert "accuracy_met" not in METHODS["load_curve"].result_type.JSON_KEYS


def test_a_method_from_the_registry_gives_the_library_answer():
    direct = solve(CASE)
    via = get_method("rolling").solve({"lam": 1.0, "k": 0.01, "W": 0.5, "V0": 1.0})
    assert via.FT_star == direct.FT_star and via.converged and via.accuracy_met
    assert isinstance(via, METHODS["rolling"].result_type)


def test_numerical_failure_is_an_answer_and_a_bug_is_raised():
    class Result(SolverResult):
        JSON_KEYS = ("converged", "reason", "x")
        x = math.nan

    res = Result()
    with guarded(res):
        raise NumericalFailure("Newton did not converge")
    assert not res.converged and res.reason == "Newton did not converge" and res.seconds >= 0
    assert json.loads(json.dumps(res.to_json_dict())) == {"converged": False, "reason": "Newton did not converge",
                                                          "x": None}
    with pytest.raises(TypeError):
        with guarded(Result()):
            raise TypeError("a bug")
    failure = pickle.loads(pickle.dumps(NumericalFailure("why")))
    assert str(failure) == "why"
    from rollsweep.solvers.level import RouteStall, TaborStall

    # the solver's own failures keep their message across processes, and leave the state they carry behind
    stall = pickle.loads(pickle.dumps(RouteStall("from W = 1: stalled", (1.0, object()))))
    assert isinstance(stall, NumericalFailure) and str(stall) == "from W = 1: stalled" and stall.reached is None
    assert str(pickle.loads(pickle.dumps(TaborStall(12.5, object())))) == "continuation in lam stalled at lam = 12.5"


def test_a_load_below_pull_off_is_a_non_converged_result_with_its_reason():
    res = solve(Problem(1.0, 1.0, -5.0, 1.0))
    assert not res.converged and "load below pull-off" in res.reason and res.iterations > 0


def test_problem_takes_the_papers_names_and_results_print_short():
    from rollsweep import Problem, solve

    problem = Problem(lam=1.0, k=0.01, W=0.5, V0=1.0)
    assert repr(problem) == "Problem(lam=1.0, k=0.01, W=0.5, V0=1.0)"
    result = solve(problem)
    assert repr(result).startswith("SolveResult(lam=1, k=0.01, W=0.5, V0=1: FT_star=") and "\n" not in repr(result)
    assert result.summary().splitlines()[1].startswith("F_T*        = ")
    failed = solve(Problem(lam=1.0, k=0.01, W=-50.0, V0=1.0))
    assert "not converged: load below pull-off" in repr(failed) and "not converged" in failed.summary()


def test_a_hand_set_mesh_whose_estimate_misses_the_tolerance_says_so_in_its_reason():
    from rollsweep import Problem, solve

    coarse = solve(Problem(lam=1.0, k=1e-3, W=0.1, V0=1.0), N=64, L=16.0)
    assert coarse.converged and not coarse.accuracy_met
    assert coarse.reason.startswith("hand-set mesh N = 64: ")
