"""Benchmark of the sweep engine on a Fig. 3-size sweep (4 lam x 2 load signs x 61 V0 = 488 cases).

Measures, in one process and on one machine (ratios side by side):

* wall time at -j 1 and -j 2, and the parallel efficiency T1 / (2 T2);
* archive overhead per case: the parent's time in the journal and in commits;
* the gain of warm-start chains over independent cold solves (segments of
  one case), and how far apart the two answers are compared with their error
  estimates;
* with ``--only-j2``, the textbook method (dense cold-start Newton on a
  uniform mesh, N = 2000, L = 16) timed in the same run: its lower bound, ten
  dense Newton iterations a case (``bench_speed.newton_iteration_seconds``;
  every cold start needs more), for the whole sweep on 2 workers, and with
  ``--textbook-sample M`` the full ``bench_speed.textbook_solve`` on M cases
  spread over the sweep (slow: its Delta stepping takes minutes a case at small lam).

Usage: python scripts/bench_sweep.py [--out results/bench_sweep] [--n-speeds 61] [--scalars-only]
                                     [--only-j2] [--textbook-sample 24]
"""
import argparse
import json
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor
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


def _textbook(params):
    sys.path.insert(0, str(Path(__file__).parent))
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    from bench_speed import textbook_solve

    lam, k, W, V0 = params
    t0 = time.perf_counter()
    try:
        ft, _ = textbook_solve(lam, k, W, V0, n=2000, length=16.0)
    except Exception as exc:  # a case the textbook method cannot do still cost its time
        ft = repr(exc)
    return time.perf_counter() - t0, ft


def textbook_estimate(spec, size):
    """Seconds the textbook method would take for the whole sweep on 2 workers, from ``size`` of its cases.

    The sample is spread evenly over the case list (lam, then W, then V0), so it
    visits every chain at a different speed.
    """
    cases = list(spec.cases)
    picks = np.unique(np.linspace(0, len(cases) - 1, size).round().astype(int))
    sample = [cases[i].params for i in picks]
    with ProcessPoolExecutor(2) as pool:
        outcomes = list(pool.map(_textbook, sample))
    times = [t for t, _ in outcomes]
    return {"sample": len(sample), "cases": [dict(zip(("lam", "k", "W", "V0"), p), seconds=t, FT_star=ft)
                                             for p, (t, ft) in zip(sample, outcomes)],
            "mean_case_s": float(np.mean(times)), "sweep_j2_s": float(np.mean(times)) * len(cases) / 2}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="results/bench_sweep")
    parser.add_argument("--n-speeds", type=int, default=61)
    parser.add_argument("--scalars-only", action="store_true", help="store no fields (store: {fields: []})")
    parser.add_argument("--only-j2", action="store_true", help="only the -j 2 run (and the textbook sample)")
    parser.add_argument("--textbook-sample", type=int, default=0, metavar="M",
                        help="time the textbook method on M cases spread over the sweep")
    args = parser.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    text = SPEC.format(n=args.n_speeds)
    if args.scalars_only:
        text = text.replace("store: {fields: [P, U]}", "store: {fields: []}")
    spec = parse_spec(text)
    print(f"{len(spec.cases)} cases")
    results = {}
    if args.only_j2:
        results["j2"], _ = timed_run(spec, out / "j2.h5", jobs=2)
        print("-j 2 ", results["j2"], flush=True)
        sys.path.insert(0, str(Path(__file__).parent))
        from bench_speed import newton_iteration_seconds

        iteration = min(newton_iteration_seconds(2000) for _ in range(5))
        bound = 10 * iteration * len(spec.cases) / 2
        results["textbook_lower_bound"] = {"newton_iteration_s": iteration, "sweep_j2_s": bound,
                                           "ratio": bound / results["j2"]["wall_s"]}
        print("textbook lower bound", results["textbook_lower_bound"], flush=True)
        if args.textbook_sample:
            results["textbook"] = textbook_estimate(spec, args.textbook_sample)
            results["textbook"]["ratio"] = results["textbook"]["sweep_j2_s"] / results["j2"]["wall_s"]
            print("textbook", results["textbook"], flush=True)
        (out / "bench_sweep.json").write_text(json.dumps(results, indent=1))
        return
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
