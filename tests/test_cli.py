"""`rollsweep solve`: output formats, fields file, and one-line errors with exit code 2."""
import json
import subprocess
import sys

import numpy as np
import pytest
from conftest import invoke

FAST_CASE = ["--lam", "1", "--k", "0.01", "--W", "0.5", "--V0", "1"]


def test_the_installed_command_runs_as_a_user_would_run_it():
    """The one subprocess test of the CLI: the entry point, exit codes and streams of a real process."""
    out = subprocess.run([sys.executable, "-m", "rollsweep", "solve", *FAST_CASE, "--json"], capture_output=True,
                         text=True)
    assert out.returncode == 0 and json.loads(out.stdout)["converged"] is True, out.stderr
    bad = subprocess.run([sys.executable, "-m", "rollsweep", "solve", "--lam", "0", "--k", "1", "--W", "1",
                          "--V0", "1"], capture_output=True, text=True)
    assert bad.returncode == 2 and bad.stdout == ""
    assert bad.stderr.strip() == "rollsweep: error: --lam: lam must be > 0, got 0"


def test_json_output_has_the_documented_keys():
    out = invoke(["solve", *FAST_CASE, "--json"])
    assert out.exit_code == 0, out.stderr
    data = json.loads(out.stdout)
    for key in ("lam", "k", "W", "V0", "V", "FT_star", "FT_star_moment", "Delta", "H0", "x_trailing",
                "x_leading", "converged", "reason", "iterations", "N", "L", "error_estimate", "seconds"):
        assert key in data
    assert data["converged"] is True and data["FT_star"] > 0


def test_readable_summary_and_fields_file(tmp_path):
    path = tmp_path / "case.npz"
    result = invoke(["solve", *FAST_CASE, "--fields", str(path)])
    assert result.exit_code == 0, result.output
    assert "F_T*" in result.output and "tensile peaks" in result.output
    with np.load(path) as f:
        assert {"X", "P", "U", "H", "widths", "FT_star"} <= set(f.files)
        assert f["X"].shape == f["P"].shape == f["U"].shape == f["H"].shape
    assert not list(tmp_path.glob("*.tmp-*"))


def test_pulloff_is_accepted_as_a_load():
    out = invoke(["solve", "--lam", "1", "--k", "1", "--W", "pulloff", "--V0", "1", "--json"])
    data = json.loads(out.stdout)
    assert out.exit_code == 0 and data["pulloff"] is True and data["W"] < 0


def test_explicit_uniform_mesh():
    out = invoke(["solve", *FAST_CASE, "--N", "200", "--L", "20", "--json"])
    data = json.loads(out.stdout)
    assert data["N"] == 200 and data["L"] == pytest.approx(20.0)


@pytest.mark.parametrize("args, needle", [
    (["--lam", "0", "--k", "0.1", "--W", "1", "--V0", "1"], "--lam"),
    (["--lam", "-2", "--k", "0.1", "--W", "1", "--V0", "1"], "--lam"),
    (["--lam", "1", "--k", "0", "--W", "1", "--V0", "1"], "--k"),
    (["--lam", "1", "--k", "1.5", "--W", "1", "--V0", "1"], "--k"),
    (["--lam", "1", "--k", "0.1", "--W", "0", "--V0", "1"], "--W"),
    (["--lam", "1", "--k", "0.1", "--W", "1", "--V0", "0"], "--V0"),
    (["--lam", "1", "--k", "0.1", "--W", "1", "--V0", "-1"], "--V0"),
    (["--lam", "nan", "--k", "0.1", "--W", "1", "--V0", "1"], "--lam"),
    (["--lam", "1", "--k", "inf", "--W", "1", "--V0", "1"], "--k"),
    (["--lam", "1", "--k", "0.1", "--W", "inf", "--V0", "1"], "--W"),
    (["--lam", "1", "--k", "0.1", "--W", "heavy", "--V0", "1"], "--W"),
    (["--lam", "1", "--k", "0.1", "--W", "1", "--V0", "1", "--tol", "0"], "--tol"),
    (["--lam", "1", "--k", "0.1", "--W", "1", "--V0", "1", "--N", "3"], "--N"),
    (["--lam", "1", "--k", "0.1", "--W", "1", "--V0", "1", "--L", "-5"], "--L"),
    (["--lam", "1", "--k", "0.1", "--W", "1", "--V0", "1", "--bogus"], "--bogus"),
    (["--lam", "1", "--k", "0.1", "--V0", "1"], "--W"),
    (["--lam", "x", "--k", "0.1", "--W", "1", "--V0", "1"], "--lam"),
])
def test_bad_input_gives_one_line_naming_the_option_and_exit_2(args, needle, tmp_path):
    fields = tmp_path / "never.npz"
    out = invoke(["solve", *args, "--fields", str(fields)])
    assert out.exit_code == 2
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("rollsweep: error:") and needle in lines[0]
    assert "Traceback" not in out.stderr and out.stdout == ""
    assert not fields.exists()


def test_a_case_that_cannot_be_solved_exits_1_with_its_reason():
    out = invoke(["solve", "--lam", "1", "--k", "1", "--W", "-5", "--V0", "1", "--json"])
    data = json.loads(out.stdout)
    assert out.exit_code == 1 and data["converged"] is False and "pull-off" in data["reason"]


def test_verbose_logs_the_solvers_progress_on_stderr_and_leaves_stdout_alone():
    """``rollsweep -v`` logs each Richardson level (time-stamped) on stderr; the JSON on stdout is unchanged."""
    import logging

    logger = logging.getLogger("rollsweep")
    handlers, level = list(logger.handlers), logger.level
    try:
        out = invoke(["-v", "solve", *FAST_CASE, "--json"])
    finally:
        logger.handlers[:], logger.level = handlers, level
    assert out.exit_code == 0, out.stderr
    data = json.loads(out.stdout)
    lines = [line for line in out.stderr.splitlines() if "Richardson level" in line]
    assert len(lines) >= 4 and lines[-1].startswith("[") and " s] rollsweep.solvers.rolling: lam = 1:" in lines[-1]
    assert f"N = {data['N']}," in lines[-1]
