"""One rule for every command: bad input -- an unusable output path, a bad value, a missing backend --
gives one line on stderr, exit code 2, no traceback, and writes nothing."""
import pytest
from conftest import invoke

from rollsweep.sweeps.driver import run_sweep
from rollsweep.sweeps.spec import parse_spec

SPEC = "name: tiny\ngrid: {lam: [1], k: 0.01, W: [0.5], V0: [1]}\nsolver: {tol: 1e-3}\n"


@pytest.fixture(scope="module")
def workspace(tmp_path_factory):
    root = tmp_path_factory.mktemp("bad-input")
    (root / "spec.yaml").write_text(SPEC)
    (root / "a-file").write_text("not a directory")
    run_sweep(parse_spec(SPEC), root / "tiny.h5", jobs=1, progress=False)
    return root


#: what kind of output path, and the path (relative to the workspace unless absolute)
BAD_PATHS = {
    "missing directory": "no-such-dir/sub/out.x",
    "parent is a file": "a-file/out.x",
    "a directory": ".",
    "unwritable directory": "/proc/1/out.x",
}
#: commands that write a file, with {out} for it; those that create missing directories say so
WRITERS = {
    "solve --fields": (["solve", "--lam", "1", "--k", "0.01", "--W", "0.5", "--V0", "1", "--fields", "{out}"], False),
    "run -o": (["run", "spec.yaml", "-o", "{out}", "-j", "1", "--no-progress"], True),
    "export --csv": (["export", "tiny.h5", "--csv", "{out}"], False),
    "plot -o": (["plot", "fig4", "-o", "{out}"], True),
    "merge OUTPUT": (["merge", "{out}", "tiny.h5"], True),
}
CASES = [(command, kind) for command, (_, makes_parents) in WRITERS.items() for kind in BAD_PATHS
         if not (makes_parents and kind == "missing directory")]

#: bad values and missing backends: (arguments, what the one line must say)
BAD_VALUES = [
    (["solve", "--lam", "1e300", "--k", "0.01", "--W", "0.5", "--V0", "1"], "lam must be <= 100"),
    (["solve", "--lam", "1", "--k", "0.01", "--W", "0.5", "--V0", "1", "--N", "10000000"], "--N"),
    (["solve", "--lam", "1", "--k", "0.01", "--W", "0.5", "--V0", "1", "--tol", "-1"], "--tol"),
    (["solve", "--lam", "nan", "--k", "0.01", "--W", "0.5", "--V0", "1"], "--lam"),
    (["theory", "pb", "--k", "0.001", "--u", "nan"], "--u"),
    (["theory", "pb", "--k", "0.001", "--u", "1", "--s", "2"], "--s"),
    (["theory", "pb", "--k", "0.001", "--u-logspace", "0", "inf", "3"], "--u-logspace"),
    (["info", "missing.h5"], "no such archive"),
    (["fit-alpha", "missing.h5"], "no such archive"),
    (["export", "spec.yaml", "--csv", "-"], "not a readable HDF5 file"),
    # click's own checks, in the same "WHERE: what" form
    (["solve", "--lam", "abc", "--k", "0.01", "--W", "0.5", "--V0", "1"], "--lam: 'abc' is not a valid float"),
    (["solve", "--k", "0.01", "--W", "0.5", "--V0", "1"], "--lam: missing option"),
    (["solve", "--lmb", "1"], "--lmb: no such option (did you mean --lam"),
    (["plot", "fig10", "-o", "x.png"], "FIGURE: 'fig10' is not one of"),
    (["plot", "fig3", "-o", "x.png"], "ARCHIVE: missing argument"),
    (["run", "spec.yaml", "-j", "0"], "-j / --jobs: 0 is not in the range"),
]


def _check_one_line(result):
    lines = result.stderr.strip().splitlines()
    assert result.exit_code == 2, (result.exit_code, result.stderr)
    assert len(lines) == 1 and lines[0].startswith("rollsweep: error: "), result.stderr
    # one style: "WHERE: what is wrong", never click's "Invalid value for '--x': ..." or a closing full stop
    where, colon, what = lines[0].removeprefix("rollsweep: error: ").split(" (see '")[0].partition(": ")
    assert colon and where and what and not what.endswith("."), lines[0]
    assert not any(phrase in lines[0] for phrase in ("Invalid value", "Missing option", "Missing argument", "Error"))
    assert "Traceback" not in result.stderr and result.exception is None or isinstance(result.exception, SystemExit)
    return lines[0]


@pytest.mark.parametrize("command,kind", CASES, ids=[f"{c} / {k}" for c, k in CASES])
def test_an_unusable_output_path_is_refused_in_one_line_before_any_work(workspace, monkeypatch, command, kind):
    monkeypatch.chdir(workspace)
    before = sorted(p.name for p in workspace.iterdir())
    out = BAD_PATHS[kind]
    args, _ = WRITERS[command]
    line = _check_one_line(invoke([a.replace("{out}", out) for a in args]))
    assert out.split("/")[0] in line or kind == "a directory"
    assert sorted(p.name for p in workspace.iterdir()) == before  # nothing written, not even a lock


@pytest.mark.parametrize("args,says", BAD_VALUES, ids=[" ".join(a[:2]) + f" [{s}]" for a, s in BAD_VALUES])
def test_a_bad_value_is_refused_in_one_line(workspace, monkeypatch, args, says):
    monkeypatch.chdir(workspace)
    assert says in _check_one_line(invoke(args))


def test_a_missing_mpi_library_is_refused_in_one_line(workspace, monkeypatch):
    import importlib

    monkeypatch.chdir(workspace)
    real = importlib.import_module

    def no_mpi_library(name, *args):  # what mpi4py raises when it finds no libmpi
        if name.startswith("mpi4py"):
            raise RuntimeError("cannot load MPI library\nlibmpi.so.40: cannot open shared object file")
        return real(name, *args)

    monkeypatch.setattr(importlib, "import_module", no_mpi_library)
    line = _check_one_line(invoke(["run", "spec.yaml", "-o", "mpi.h5", "--executor", "mpi"]))
    assert "mpi needs an MPI library" in line and not (workspace / "mpi.h5").exists()


def test_the_missing_directories_of_run_plot_and_merge_are_created(workspace, monkeypatch):
    monkeypatch.chdir(workspace)
    assert invoke(["plot", "fig4", "-o", "made/here/fig4.png"]).exit_code == 0
    assert (workspace / "made" / "here" / "fig4.png").exists()
