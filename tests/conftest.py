import os

import pytest
from click.testing import CliRunner

# one BLAS thread: the tests run dense LAPACK on small matrices, where threads only add overhead
os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")


def export(path):
    """The rows of ``rollsweep export`` of an archive without the wall-time column (equal across runs)."""
    import csv
    import io

    from rollsweep.sweeps.reports import write_csv

    buffer = io.StringIO()
    write_csv(path, buffer)
    rows = list(csv.DictReader(io.StringIO(buffer.getvalue())))
    for row in rows:
        del row["seconds"]
    return rows


def invoke(args):
    """Run the CLI in this process (click's CliRunner): exit code, stdout and stderr apart."""
    from rollsweep.cli import main

    return CliRunner().invoke(main, [str(a) for a in args])


@pytest.fixture(scope="session")
def stored_state():
    """A loader of a state the solver reached, stored in tests/data as its mesh, state and system parameters:
    ``stored_state(name)`` gives (BemSystem, s, Delta)."""
    from pathlib import Path

    import numpy as np

    from rollsweep.bem.equations import BemSystem
    from rollsweep.bem.materials import Material
    from rollsweep.bem.mesh import Mesh

    def load(name):
        data = np.load(Path(__file__).with_name("data") / name)
        system = BemSystem(Mesh(data["boundaries"]), float(data["tabor"]), Material(float(data["k"])),
                           float(data["speed"]))
        return system, data["s"], float(data["approach"])

    return load


@pytest.fixture
def in_tmp(tmp_path, monkeypatch):
    """Run the test in its own empty working directory."""
    monkeypatch.chdir(tmp_path)
    return tmp_path


def pytest_terminal_summary(terminalreporter):
    """One line saying whether the real-SLURM tests ran (for the CI log)."""
    outcomes = {}
    for outcome in ("passed", "failed", "skipped"):
        for report in terminalreporter.stats.get(outcome, []):
            if "test_slurm.py" in getattr(report, "nodeid", "") and report.when in ("call", "setup"):
                outcomes.setdefault(outcome, set()).add(report.nodeid)
    if outcomes:
        counts = ", ".join(f"{len(ids)} {outcome}" for outcome, ids in sorted(outcomes.items()))
        terminalreporter.write_line(f"real-SLURM tests (tests/test_slurm.py): {counts}")
