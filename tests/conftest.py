import os

import pytest
from click.testing import CliRunner

# one BLAS thread: the tests run dense LAPACK on small matrices, where threads only add overhead
os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")


def invoke(args):
    """Run the CLI in this process (click's CliRunner): exit code, stdout and stderr apart."""
    from rollsweep.cli import main

    return CliRunner().invoke(main, [str(a) for a in args])


@pytest.fixture
def in_tmp(tmp_path, monkeypatch):
    """Run the test in its own empty working directory."""
    monkeypatch.chdir(tmp_path)
    return tmp_path
