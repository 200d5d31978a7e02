"""Benchmark of the sweep engine on a Fig. 3-size sweep (4 lam x 2 load signs x 61 V0 = 488 cases).

Measures, in one process and on one machine (ratios side by side):

* wall time at -j 1 and -j 2, and the parallel efficiency T1 / (2 T2);
* archive overhead per case: the parent's time in the journal and in commits;
* the gain of warm-start chains over independent cold solves (segments of
  one case), and how far apart the two answers are compared with their error
  estimates.

Usage: python scripts/bench_sweep.py [--out results/bench_sweep] [--n-speeds 61]
"""
import argparse
import json
import time
from pathlib import Path

import numpy as np

from rollsweep.sweeps import archive
from rollsweep.sweeps.driver import run_sweep
from rollsweep.sweeps.spec import parse_spec

SPEC = """
name: bench-fig3
grid:
  lam: [0.1, 1, 2, 3]
  k: 0.001
  W: [0.1, -0.1]
  V0: {{logspace: [-3, 3, {n}]}}
solver: {{tol: 1e-3}}
store: {{fields: [P, U]}}
"""


def timed_run(spec, path, **kwargs):
    if path.exists():
        path.unlink()
    t0 = time.perf_counter()
    report = run_sweep(spec, path, progress=False, **kwargs)
    wall = time.perf_counter() - t0
    table = archive.read_table(path)
    return {"wall_s": wall, "cases": report.ran, "ok": report.ok, "failed": report.failed,
            "solve_s": float(np.nansum(table["seconds"])), "archive_s": report.archive_seconds,
            "commits": report.commits, "archive_ms_per_case": 1e3 * report.archive_seconds / max(report.ran, 1),
            "accuracy_met": int(table["accuracy_met"].sum()), "size_MB": path.stat().st_size / 1e6}, table


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="results/bench_sweep")
    parser.add_argument("--n-speeds", type=int, default=61)
    args = parser.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    spec = parse_spec(SPEC.format(n=args.n_speeds))
    print(f"{len(spec.cases)} cases")
    results = {}
    results["j1"], warm = timed_run(spec, out / "j1.h5", jobs=1)
    print("-j 1 ", results["j1"], flush=True)
    results["j2"], _ = timed_run(spec, out / "j2.h5", jobs=2)
    print("-j 2 ", results["j2"], flush=True)
    results["cold_j1"], cold = timed_run(spec, out / "cold.h5", jobs=1, segment_cases=1)
    print("cold ", results["cold_j1"], flush=True)
    both = (warm["status"] == "ok") & (cold["status"] == "ok")
    rel = np.abs(warm["FT_star"] - cold["FT_star"])[both] / np.maximum(np.abs(cold["FT_star"][both]), 1e-6)
    ratio = (np.abs(warm["FT_star"] - cold["FT_star"]) /
             np.maximum(warm["error_estimate"] + cold["error_estimate"], 1e-12))[both]
    results["summary"] = {
        "parallel_efficiency": results["j1"]["wall_s"] / (2 * results["j2"]["wall_s"]),
        "speedup_j2": results["j1"]["wall_s"] / results["j2"]["wall_s"],
        "warm_gain_wall": results["cold_j1"]["wall_s"] / results["j1"]["wall_s"],
        "warm_gain_solve": results["cold_j1"]["solve_s"] / results["j1"]["solve_s"],
        "warm_cold_rel_diff_median": float(np.median(rel)), "warm_cold_rel_diff_max": float(rel.max()),
        "warm_cold_diff_over_estimates_max": float(ratio.max()),
        "archive_share_j1": results["j1"]["archive_s"] / results["j1"]["wall_s"],
    }
    for key, value in results["summary"].items():
        print(f"{key:36s} {value:.4g}")
    (out / "bench_sweep.json").write_text(json.dumps(results, indent=1))


if __name__ == "__main__":
    main()
