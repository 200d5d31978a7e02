"""The archive at scale: commit cost against archive size, and info / export / xarray at 1e3 ... 1e5 cases.

Streams synthetic case records -- every scalar of ``rollsweep solve --json``
and fields X, P, U of ``--points`` values each, smooth like real ones so that
gzip sees realistic data -- through the archive layer's own commit path
(``archive.create`` and ``archive.commit``, as the sweep driver calls them),
in batches of ``--batch`` cases.  At each checkpoint it times:

* the commit of one more batch (the median and the largest of the last few);
* ``rollsweep info`` (``reports.summarize``) and ``rollsweep export``
  (``reports.write_csv``) on the archive, and opening it with xarray
  (``xr.open_dataset(engine="h5netcdf")``, what the module docstring promises);
* the size of the archive on disk (with its part files, where it has them).

``--direct`` builds each checkpoint's archive with one commit of all its cases
and then times single batch commits on it: the only way to measure a layout
whose commits copy the whole archive (streaming 1e5 cases through it would
take hours).

    python scripts/bench_archive.py [--sizes 1000 10000 100000] [--batch 500] [--points 1000]
                                    [--direct] [--out /tmp/bench-archive] [--json results.json]
"""
from __future__ import annotations

import argparse
import io
import json
import os
import shutil
import time
from pathlib import Path

import numpy as np

from rollsweep.solvers.result import SolveResult
from rollsweep.sweeps import archive
from rollsweep.sweeps.reports import summarize, write_csv
from rollsweep.sweeps.spec import parse_spec
from rollsweep.sweeps.tasks import CaseRecord

SPEC = """
name: bench-archive
grid:
  lam: {linspace: [0.1, 3, 10]}
  k: {logspace: [-3, 0, 10]}
  W: {linspace: [0.05, 2, 10]}
  V0: {logspace: [-3, 3, 100]}
solver: {tol: 1e-3}
store: {fields: [P, U]}
"""


def synthetic_record(case, rng, points):
    """A plausible ok record: every JSON key of a rolling result, and smooth fields X, P, U."""
    lam, k, W, V0 = case.params
    scalars = {key: float(rng.uniform(0.1, 2.0)) for key in SolveResult.JSON_KEYS}
    scalars.update(lam=lam, k=k, W=W, V0=V0, converged=True, accuracy_met=True, pulloff=False, reason="",
                   iterations=int(rng.integers(20, 400)), N=points, order=2.0)
    X = np.linspace(-8.0, 8.0, points)
    a = rng.uniform(0.5, 2.0)
    P = np.where(np.abs(X) < a, np.sqrt(np.clip(1 - (X / a) ** 2, 0, None)), -0.1 * np.exp(-(np.abs(X) - a)))
    U = -np.log1p(X ** 2) * rng.uniform(0.5, 1.5)
    return CaseRecord(case.key, "ok", "", scalars, {"X": X, "P": P, "U": U}, "bench", time.time())


def disk_bytes(path):
    """The archive file and whatever the layout keeps beside it (part files)."""
    total = path.stat().st_size
    for sibling in path.parent.glob(path.name + ".*"):
        if sibling.is_dir():
            total += sum(f.stat().st_size for f in sibling.rglob("*") if f.is_file())
        elif sibling.is_file() and not sibling.name.endswith(".lock"):
            total += sibling.stat().st_size
    return total


def time_readers(path):
    out = {}
    t0 = time.perf_counter()
    summarize(path)
    out["info_s"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    rows = write_csv(path, io.StringIO())
    out["export_s"] = time.perf_counter() - t0
    out["export_rows"] = rows
    try:
        import xarray as xr

        t0 = time.perf_counter()
        with xr.open_dataset(path, engine="h5netcdf") as ds:
            n = int(ds.sizes["case"])
        out["xarray_open_s"] = time.perf_counter() - t0
        out["xarray_cases"] = n
    except ImportError:
        out["xarray_open_s"] = None
    out["size_MB"] = disk_bytes(path) / 1e6
    return out


def commit_batches(path, batches, run):
    times = []
    for batch in batches:
        t0 = time.perf_counter()
        archive.commit(path, batch, runs=[run])
        times.append(time.perf_counter() - t0)
    return times


def fresh(path, spec):
    for old in [path, *path.parent.glob(path.name + ".*")]:
        if old.is_dir():
            shutil.rmtree(old)
        elif old.exists():
            old.unlink()
    archive.create(path, spec)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[1000, 10000, 100000])
    parser.add_argument("--batch", type=int, default=500)
    parser.add_argument("--points", type=int, default=1000)
    parser.add_argument("--direct", action="store_true", help="build each size in one commit, then time commits")
    parser.add_argument("--out", default="/tmp/bench-archive")
    parser.add_argument("--json", default=None)
    args = parser.parse_args()
    spec = parse_spec(SPEC)
    cases = list(spec.cases)
    rng = np.random.default_rng(20261215)
    out_dir = Path(args.out)
    out_dir.mkdir(parents=True, exist_ok=True)
    path = out_dir / "bench.h5"
    run = ("0001", {"index": 1, "status": "running", "started": archive.now_iso()})
    results = []
    if args.direct:
        for n in args.sizes:
            fresh(path, spec)
            batch = min(args.batch, n // 6)
            start = n - 3 * batch  # built in one commit, then three timed batch commits reach n
            t0 = time.perf_counter()
            archive.commit(path, [synthetic_record(c, rng, args.points) for c in cases[:start]], runs=[run])
            build = time.perf_counter() - t0
            extra = [[synthetic_record(c, rng, args.points) for c in cases[start + i * batch:start + (i + 1) * batch]]
                     for i in range(3)]
            times = commit_batches(path, extra, run)
            row = {"cases": n, "build_s": build, "commit_median_s": float(np.median(times)),
                   "commit_max_s": float(max(times)), **time_readers(path)}
            results.append(row)
            print(json.dumps(row), flush=True)
    else:
        fresh(path, spec)
        done, recent = 0, []
        t_start = time.perf_counter()
        for n in sorted(args.sizes):
            while done < n:
                batch = [synthetic_record(c, rng, args.points) for c in cases[done:min(n, done + args.batch)]]
                recent += commit_batches(path, [batch], run)
                done += len(batch)
            window = recent[-10:]
            row = {"cases": n, "stream_s": time.perf_counter() - t_start, "commits": len(recent),
                   "commit_median_s": float(np.median(window)), "commit_max_s": float(max(window)),
                   "commit_max_all_s": float(max(recent)), **time_readers(path)}
            results.append(row)
            print(json.dumps(row), flush=True)
        if hasattr(archive, "compact"):  # the end of a run: the parts folded into one file
            t0 = time.perf_counter()
            archive.compact(path)
            results[-1]["compact_s"] = time.perf_counter() - t0
            results[-1]["after_compact"] = time_readers(path)
            print("compacted:", json.dumps({k: results[-1][k] for k in ("compact_s", "after_compact")}), flush=True)
    print(f"\n{'cases':>7} {'commit median':>14} {'commit max':>11} {'info':>8} {'export':>8} {'xarray':>8} "
          f"{'size MB':>9}")
    for r in results:
        xa = "-" if r.get("xarray_open_s") is None else f"{r['xarray_open_s']:.2f}"
        print(f"{r['cases']:7d} {r['commit_median_s']:13.3f}s {r['commit_max_s']:10.3f}s {r['info_s']:7.2f}s "
              f"{r['export_s']:7.2f}s {xa:>7}s {r['size_MB']:9.1f}")
    if args.json:
        Path(args.json).write_text(json.dumps(results, indent=1))


if __name__ == "__main__":
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    main()
