"""The wall-clock limit on a solve (rollsweep.timelimit): a failed case with its reason, never a hang.

The limits here are far below one Newton iteration, so every check after
the first one's start fails: the tests are deterministic and take no time.
The real case (lam = 100, k = 0.1, W = 0.1, V0 = 1e-3, which runs for over
half an hour) stopped 0.01 s after a limit of 20 s (docs/measurements.md).
"""
import json
import pickle
import time

import numpy as np
import pytest
from conftest import invoke

from rollsweep import Problem, solve
from rollsweep.errors import InputError, TimeLimitExceeded
from rollsweep.sweeps import archive
from rollsweep.sweeps.driver import run_sweep
from rollsweep.sweeps.spec import parse_spec
from rollsweep.timelimit import check_time_limit, time_limit

TINY = 1e-9


def test_a_solve_past_its_limit_is_a_failed_result_with_that_reason():
    with time_limit(TINY):
        time.sleep(1e-3)
        res = solve(Problem(1.0, 1e-3, 0.1, 1.0))
    assert not res.converged and not res.accuracy_met
    assert res.reason == "time limit of 1e-09 s exceeded" and np.isnan(res.FT_star)
    unlimited = solve(Problem(1.0, 1e-3, 0.1, 1.0))
    assert unlimited.converged and unlimited.accuracy_met  # the limit ends with its block


def test_the_limit_is_not_a_numerical_failure_and_no_fallback_swallows_it():
    """A continuation that catches its failures to try shorter steps, or a route that falls back to another,
    must not catch the limit: the case stops at once, with the limit as its reason."""
    from rollsweep.errors import NumericalFailure

    assert not issubclass(TimeLimitExceeded, NumericalFailure)
    with time_limit(TINY):
        time.sleep(1e-3)
        res = solve(Problem(20.0, 1e-3, "pulloff", 1.0))  # routes and fallbacks, seconds when unlimited
    assert res.reason == "time limit of 1e-09 s exceeded" and res.seconds < 1.0


def test_limits_nest_and_the_earlier_deadline_holds():
    with time_limit(3600):
        check_time_limit()
        with time_limit(TINY):
            time.sleep(1e-3)
            with pytest.raises(TimeLimitExceeded), time_limit(3600):
                check_time_limit()
        check_time_limit()  # the outer limit again


def test_the_error_pickles_for_worker_processes_and_says_what_happened():
    exc = pickle.loads(pickle.dumps(TimeLimitExceeded(600.0)))
    assert isinstance(exc, TimeLimitExceeded) and exc.seconds == 600.0
    assert str(exc) == "time limit of 600 s exceeded"


@pytest.mark.parametrize("bad", [0, -1.0, float("inf"), float("nan"), True, "60"])
def test_a_limit_that_is_not_a_positive_number_is_refused(bad):
    with pytest.raises(InputError, match="--time-limit: must be a positive number of seconds"):
        with time_limit(bad, "--time-limit"):
            pass


def test_solve_command_reports_the_limit_as_a_failed_case_and_refuses_a_bad_one():
    args = ["solve", "--lam", "1", "--k", "0.001", "--W", "0.1", "--V0", "1", "--json"]
    out = invoke([*args, "--time-limit", TINY])
    data = json.loads(out.stdout)
    assert out.exit_code == 1 and data["converged"] is False and data["reason"] == "time limit of 1e-09 s exceeded"
    bad = invoke([*args, "--time-limit", "0"])
    assert bad.exit_code == 2 and "--time-limit" in bad.stderr and len(bad.stderr.strip().splitlines()) == 1


def test_a_sweep_archives_the_cases_past_the_limit_as_failed_and_retries_them_without_it(tmp_path):
    spec = parse_spec("name: t\ngrid: {lam: 1, k: 0.001, W: [0.1, 0.5], V0: 1}\nstore: {fields: []}\n")
    path = tmp_path / "t.h5"
    report = run_sweep(spec, path, jobs=1, progress=False, time_limit=TINY)
    assert (report.ok, report.failed, report.exit_code) == (0, 2, 1)
    table = archive.read_table(path)
    assert list(table["reason"]) == ["time limit of 1e-09 s exceeded"] * 2 and np.isnan(table["FT_star"]).all()
    assert archive.runs(path)[-1]["time_limit"] == TINY
    retry = run_sweep(spec, path, jobs=1, progress=False, retry_failed=True)
    assert (retry.ran, retry.ok, retry.exit_code) == (2, 2, 0)
    assert "time_limit" not in archive.runs(path)[-1]


@pytest.mark.parametrize("jobs", ["1", "2"])
def test_incline_gives_each_angle_the_limit_and_reports_it(jobs):
    """In this process and in worker processes (-j 2): each (angle, side) is a case of its own."""
    out = invoke(["incline", "--weight", "2", "--angle", "2", "--angle", "5", "--R", "0.01", "--E0", "1e6",
                  "--Einf", "1e9", "--nu", "0.5", "--tau", "0.01", "--dgamma", "0.05", "--sigma0", "6e4", "--json",
                  "-j", jobs, "--time-limit", TINY])
    rows = json.loads(out.stdout)
    assert out.exit_code == 1 and len(rows) == 2
    assert all(not r["converged"] and "time limit of 1e-09 s exceeded" in r["reason"] for r in rows)
