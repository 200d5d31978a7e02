"""Sweep specs: expansion, case identity, and a catalogue of malformed specs with their messages.

Every malformed spec must give one line ``rollsweep: error: <where>: <what>``,
exit code 2, no traceback, and create or touch no archive.
"""
import csv
import io
import re
import textwrap

import pytest
from click.testing import CliRunner

from rollsweep.cli import main
from rollsweep.errors import InputError
from rollsweep.model import V0_from_speed
from rollsweep.sweeps.cases import case_from_key, held_speed_key
from rollsweep.sweeps.driver import run_sweep
from rollsweep.sweeps.reports import write_csv
from rollsweep.sweeps.spec import parse_spec

GOOD = """
name: good
grid:
  lam: [0.1, 1]
  k: 0.001
  W: [0.1, pulloff]
  V0: {logspace: [-1, 1, 3]}
"""


def test_grid_expands_to_the_cartesian_product_sorted_and_unique():
    spec = parse_spec(GOOD + "cases:\n  - {lam: 1, k: 0.001, W: 0.1, V0: 1}\n  - {lam: 2, k: 0.5, W: -1, V0: 3}\n")
    assert len(spec.cases) == 2 * 2 * 3 + 1  # the first listed case is a grid point
    assert list(spec.cases) == sorted(spec.cases)
    assert spec.cases[0].key == "lam=0.1;k=0.001;W=0.1;V0=0.1"
    assert spec.cases[-1].key == "lam=2;k=0.5;W=-1;V0=3"
    pulloff = [c for c in spec.cases if c.values["W"] == "pulloff"]
    assert len(pulloff) == 6 and all(c.sort_key > d.sort_key for c in pulloff for d in spec.cases
                                     if d.values["W"] == 0.1 and d.params[:2] == c.params[:2])


def test_keys_round_trip_and_logspace_points_match_hand_written_ones():
    spec = parse_spec("grid: {lam: 3, k: 0.001, W: -0.1, V0: {logspace: [-3, 3, 61]}}")
    for case in spec.cases:
        assert case_from_key(case.key) == case
    by_hand = parse_spec("cases: [{lam: 3, k: 1e-3, W: -0.1, V0: 0.001}, {lam: 3.0, k: 0.001, W: -0.1, V0: 1000}]")
    assert set(by_hand.cases) <= set(spec.cases)


def test_defaults_and_fingerprints():
    spec = parse_spec(GOOD)
    assert spec.output == "results/good.h5"
    assert spec.settings.fields == ("P", "U")
    assert spec.settings.solver == {"tol": 1e-3, "atol": 1e-6, "N": None, "L": None}
    same = parse_spec(GOOD.replace("[0.1, 1]", "[1, 0.1]"))
    assert same.fingerprint == spec.fingerprint
    more = parse_spec(GOOD.replace("[-1, 1, 3]", "[-1, 1, 5]"))
    assert more.fingerprint != spec.fingerprint and more.settings.fingerprint == spec.settings.fingerprint
    stricter = parse_spec(GOOD + "solver: {tol: 1e-4}\n")
    assert stricter.settings.fingerprint != spec.settings.fingerprint
    assert stricter.settings.differences(spec.settings.as_dict()) == [
        "solver.tol = 0.001 in the archive, 0.0001 in the spec"]


def test_a_list_of_grids_is_their_union():
    spec = parse_spec("grid:\n  - {lam: 1, k: 0.001, W: pulloff, V0: [1, 2]}\n  - {lam: [1, 3], k: 0.001, W: -1.5, V0: 1}\n")
    assert len(spec.cases) == 4
    with pytest.raises(InputError, match=r"grid\[1\]\.k: k must be in \(0, 1\], got 2"):
        parse_spec("grid:\n  - {lam: 1, k: 0.001, W: 1, V0: 1}\n  - {lam: 1, k: 2, W: 1, V0: 1}\n")
    with pytest.raises(InputError, match="grid: empty list"):
        parse_spec("grid: []\n")


def test_path_sweep():
    spec = parse_spec("path: {W_max: 2}\ngrid: {lam: [1, 3], k: 0.001, V: [0, 1]}")
    assert spec.settings.kind == "path" and len(spec.cases) == 4
    assert spec.settings.path == {"W_max": 2.0, "max_points": 1000}
    assert spec.cases[0].key == "lam=1;k=0.001;V=0"


def test_point_sweep_given_by_the_speed_held():
    """V in place of V0: a numeric load is the case at V0 = V beta/a0(W); a pull-off holds V (keyed by it)."""
    spec = parse_spec("grid: {lam: 2, k: 0.001, W: [0.1, pulloff], V: [0.5, 1.5]}")
    assert spec.settings.held_speed is True and len(spec.cases) == 4
    loaded = sorted(c.values["V0"] for c in spec.cases if c.values["W"] != "pulloff")
    assert loaded == pytest.approx([V0_from_speed(0.5, 0.1), V0_from_speed(1.5, 0.1)], rel=1e-11)
    pulloffs = [c.values for c in spec.cases if c.values["W"] == "pulloff"]
    assert sorted(p["V0"] for p in pulloffs) == pytest.approx([held_speed_key(0.5), held_speed_key(1.5)], rel=1e-11)
    held = [spec.settings.solver_values(p) for p in pulloffs]
    assert sorted(h["V"] for h in held) == pytest.approx([0.5, 1.5], rel=1e-11) and all("V0" not in h for h in held)
    assert parse_spec(GOOD).settings.held_speed is None  # a V0 sweep keeps its fingerprint
    assert parse_spec("cases: [{lam: 2, k: 0.001, W: pulloff, V: 1}]").settings.held_speed is True


def test_a_held_speed_pulloff_sweep_rolls_at_the_speed_given(tmp_path):
    spec = parse_spec("grid: {lam: 2, k: 0.001, W: [0.1, pulloff], V: 1.5}\nstore: {fields: []}\n")
    path = tmp_path / "held.h5"
    assert run_sweep(spec, path, jobs=1, progress=False).exit_code == 0
    buffer = io.StringIO()
    write_csv(path, buffer)
    rows = {r["pulloff"]: r for r in csv.DictReader(io.StringIO(buffer.getvalue()))}
    assert sorted(rows) == ["false", "true"] and all(r["status"] == "ok" for r in rows.values())
    pulloff, loaded = rows["true"], rows["false"]
    assert float(pulloff["W"]) < 0 and float(pulloff["V"]) == pytest.approx(1.5, rel=1e-12)  # at the V given
    assert float(pulloff["V0"]) == pytest.approx(V0_from_speed(1.5, float(pulloff["W"])), rel=1e-9)  # and the V0 found
    assert float(loaded["V"]) == pytest.approx(1.5, rel=1e-9)


POINT = "grid: {lam: 1, k: 0.1, W: 1, V0: 1}\n"

MALFORMED = [
    # (spec text, expected part of the one-line message)
    ("grid: [1, 2\n", "spec.yaml:2:1: YAML syntax error"),
    ("name: x\ngrid:\n  lam: 1\n   k: 2\n", "spec.yaml:4:5: YAML syntax error: mapping values are not allowed"),
    ("", "spec.yaml: the spec is empty"),
    ("- 1\n- 2\n", "the spec must be a mapping of keys, got a list"),
    ("grids: {lam: 1}\n", "grids: unknown key; did you mean 'grid'?"),
    ("name: lonely\n", "the spec needs 'grid' or 'cases'"),
    ("grid: 3\n", "grid: expected a mapping, got 3"),
    ("grid: {}\n", "grid: empty grid: give lam, k, W, V0"),
    ("grid: {lam: 1, k: 0.1, W: 1}\n", "grid: missing V0"),
    ("grid: {lam: 1, k: 0.1, W: 1, V0: 1, mu: 2}\n", "grid.mu: unknown key"),
    ("grid: {lam: 1, k: 2, W: 1, V0: 1}\n", "grid.k: k must be in (0, 1], got 2"),
    ("grid: {lam: -1, k: 0.1, W: 1, V0: 1}\n", "grid.lam: lam must be > 0, got -1"),
    ("grid: {lam: [1, -3], k: 0.1, W: 1, V0: 1}\n", "grid.lam[1]: lam must be > 0, got -3"),
    ("grid: {lam: 1, k: 0.1, W: 0, V0: 1}\n", "grid.W: W must be non-zero"),
    ("grid: {lam: 1, k: 0.1, W: [1, pullof], V0: 1}\n", "grid.W[1]: expected a number or 'pulloff', got text 'pullof'"),
    ("grid: {lam: 1, k: 0.1, W: 1, V0: 0}\n", "grid.V0: V0 must be > 0, got 0"),
    ("grid: {lam: 1, k: 0.1, W: 1, V0: {logspace: [-3, 3]}}\n", "grid.V0.logspace: expected [start, stop, n]"),
    ("grid: {lam: 1, k: 0.1, W: 1, V0: {logspace: [-3, 3, 0]}}\n",
     "grid.V0.logspace[2]: the number of points must be >= 1, got 0"),
    ("grid: {lam: 1, k: 0.1, W: 1, V0: {logspace: [-3, 3, 2.5]}}\n", "grid.V0.logspace[2]: expected an integer, got 2.5"),
    ("grid: {lam: 1, k: 0.1, W: 1, V0: {geomspace: [1, 2, 3]}}\n", "grid.V0: a mapping must be {logspace"),
    ("grid: {lam: 1, k: 0.1, W: 1, V0: []}\n", "grid.V0: empty list: give at least one value"),
    ("grid: {lam: yes, k: 0.1, W: 1, V0: 1}\n", "grid.lam: expected a number, got a boolean (true)"),
    ("grid: {lam: .nan, k: 0.1, W: 1, V0: 1}\n", "grid.lam: must be finite, got nan"),
    ("grid: {lam: 1, k: 0.1, W: 1, V0: {linspace: [1, x, 3]}}\n", "grid.V0.linspace[1]: expected a number, got text 'x'"),
    ("grid:\n  lam: 1\n  k: 0.1\n  lam: 2\n  W: 1\n  V0: 1\n", "spec.yaml:4:3: YAML syntax error: duplicate key 'lam' (first on line 2)"),
    (POINT + "solver: {tol: 2}\n", "solver.tol: must be in (0, 1), got 2"),
    (POINT + "solver: {tolerance: 1e-3}\n", "solver.tolerance: unknown key; did you mean 'tol'?"),
    (POINT + "solver: {N: 4}\n", "solver.N: must be in [32, 10,000] elements, got 4"),
    (POINT + "solver: {N: 100.5}\n", "solver.N: expected an integer, got 100.5"),
    (POINT + "solver: {atol: -1}\n", "solver.atol: must be > 0, got -1"),
    (POINT + "solver: {L: 0}\n", "solver.L: must be > 0, got 0"),
    (POINT + "solver: {N: 1e12}\n", "solver.N: must be in [32, 10,000] elements, got 1000000000000"),
    (POINT + "description: [1, 2]\n", "description: expected text, got a list"),
    (POINT + "solver: [1]\n", "solver: expected a mapping, got a list"),
    (POINT + "store: {fields: [P, Q]}\n", "store.fields[1]: unknown field 'Q'"),
    (POINT + "store: {fields: 3}\n", "store.fields: expected a list of field names, got 3"),
    (POINT + "store: {field: [P]}\n", "store.field: unknown key; did you mean 'fields'?"),
    (POINT + "output: 3\n", "output: expected a file path, got 3"),
    (POINT + "output: .\n", "output: . is a directory"),
    (POINT + "name: a/b\n", "name: must not contain '/'"),
    ("cases: {lam: 1}\n", "cases: expected a list of mappings, got a mapping"),
    ("cases: []\n", "cases: empty list: give at least one case"),
    ("cases:\n  - {lam: 1, k: 0.1, V0: 1}\n", "cases[0]: missing W"),
    ("cases:\n  - {lam: 1, k: 0.1, W: 1, V0: [1, 2]}\n", "cases[0].V0: a case takes one value, got a list"),
    ("cases:\n  - {lam: 1, k: 0.1, W: 1, V0: 1}\n  - {lam: 1, k: 7, W: 1, V0: 1}\n",
     "cases[1].k: k must be in (0, 1], got 7"),
    ("cases:\n  - 3\n", "cases[0]: expected a mapping, got 3"),
    ("path: {W_max: 1}\ngrid: {lam: 1, k: 0.1, V0: 1}\n",
     "grid.V0: not a parameter of this sweep; a path sweep traces W(Delta) at fixed V"),
    ("grid: {lam: 1, k: 0.1, W: 1, V0: 1, V: 1}\n", "grid.V: this sweep gives V0: give V0 in every grid and case"),
    ("grid:\n  - {lam: 1, k: 0.1, W: 1, V: 1}\n  - {lam: 1, k: 0.1, W: 1, V0: 1}\n",
     "grid[1].V0: this sweep gives the speed V (held) in place of V0"),
    ("cases:\n  - {lam: 1, k: 0.1, W: 1, V0: 1}\n  - {lam: 1, k: 0.1, W: pulloff, V: 1}\n",
     "cases[1].V: this sweep gives V0"),
    ("grid: {lam: 1, k: 0.1, W: pulloff, V: 0}\n", "grid.V: V must be > 0, got 0"),
    ("grid: {lam: 1, k: 0.1, W: 0, V: 1}\n", "grid.W: W must be non-zero"),
    ("grid: {lam: 1, k: 0.1, W: 1, V: [1, x]}\n", "grid.V[1]: expected a number, got text 'x'"),
    ("path: {W_max: -1}\ngrid: {lam: 1, k: 0.1, V: 1}\n", "path.W_max: must be > 0"),
    ("path: {W_max: 1}\ngrid: {lam: 1, k: 0.1, V: -1}\n", "grid.V: V must be >= 0, got -1"),
    ("path: {W_max: 1}\nstore: {fields: [P]}\ngrid: {lam: 1, k: 0.1, V: 1}\n", "store.fields: a path sweep stores"),
    ("grid: {lam: {logspace: [0, 1, 1000]}, k: 0.1, W: 1, V0: {logspace: [0, 1, 1001]}}\n",
     "grid: 1,001,000 cases is more than 1,000,000"),
    (POINT + "dask: {jobqueue: {cluster: SlurmCluster}}\n", "dask.jobqueue.cluster: expected one of SLURMCluster"),
    (POINT + "dask: {scheduler: 8786}\n", "dask.scheduler: expected an address, got 8786"),
]


@pytest.fixture
def in_tmp(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    return tmp_path


def invoke(args):
    return CliRunner().invoke(main, args)


@pytest.mark.parametrize("text, message", MALFORMED, ids=[f"bad{i:02d}" for i in range(len(MALFORMED))])
def test_malformed_spec_gives_one_line_exit_2_and_no_archive(text, message, in_tmp):
    (in_tmp / "spec.yaml").write_text(text)
    result = invoke(["run", "spec.yaml", "-j", "1", "--no-progress"])
    assert result.exit_code == 2, result.output
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("rollsweep: error: ") and message in lines[0], lines[0]
    assert "Traceback" not in result.output
    assert sorted(p.name for p in in_tmp.iterdir()) == ["spec.yaml"]  # nothing created


def test_the_catalogues_cover_every_key_a_spec_can_have():
    """A key added to the spec without a malformed case of its own fails here."""
    from test_incline import BAD_INCLINE
    from test_material import BAD_MATERIAL
    from test_physical import BAD_PHYSICAL

    from rollsweep.sweeps.spec import TOP_KEYS

    tested = {re.split(r"[.:\[]", message, maxsplit=1)[0] for _, message in MALFORMED + BAD_PHYSICAL + BAD_MATERIAL + BAD_INCLINE}
    assert set(TOP_KEYS) <= tested, f"no malformed case for {sorted(set(TOP_KEYS) - tested)}"
    solver_keys = {m.split(":")[0] for _, m in MALFORMED if m.startswith("solver.")}
    assert {"solver.tol", "solver.atol", "solver.N", "solver.L"} <= solver_keys


@pytest.mark.parametrize("args, message", [
    (["--shard", "3/2"], "--shard: expected I/N with 0 <= I < N, got '3/2'"),
    (["--shard", "one/two"], "--shard: expected I/N with integers"),
    (["-j", "0"], "-j / --jobs: 0 is not in the range"),
    (["--executor", "slurm"], "--executor: 'slurm' is not one of"),
    (["--scheduler", "tcp://x:1"], "--scheduler: only with --executor dask"),
])
def test_bad_run_options(args, message, in_tmp):
    (in_tmp / "spec.yaml").write_text(POINT)
    result = invoke(["run", "spec.yaml", *args])
    assert result.exit_code == 2 and message in result.stderr, result.stderr
    assert len(result.stderr.strip().splitlines()) == 1
    assert not (in_tmp / "results").exists()


def test_missing_spec_file(in_tmp):
    result = invoke(["run", "nowhere.yaml"])
    assert result.exit_code == 2 and "cannot read nowhere.yaml" in result.stderr


def test_input_error_names_where_and_pickles():
    import pickle

    with pytest.raises(InputError) as info:
        parse_spec(textwrap.dedent("""
            grid: {lam: 1, k: 0, W: 1, V0: 1}
        """))
    err = pickle.loads(pickle.dumps(info.value))
    assert err.where == "grid.k" and str(err) == "grid.k: k must be in (0, 1], got 0"
