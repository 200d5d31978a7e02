"""Stress test: cold-start solves over the whole parameter range.

Samples (lam, k, W, V0) log-uniformly over lam in [0.05, 10], k in [1e-4, 1],
V0 in [1e-5, 1e5] and W from pull-off to 10 on both signs (W > 0 log-uniform
in [1e-2, 10]; W < 0 a log-uniform fraction in [0.01, 0.95] of the relaxed
pull-off load; W = pulloff for a tenth), adds the corners of the box, solves each case
from a cold start at the default tolerance in worker processes, and reports
the convergence rate, failures by reason, the NaN count among converged
cases and the worst error indicators.

    python scripts/stress.py --cases 500 --jobs 2 --out stress.json
"""
from __future__ import annotations

import argparse
import collections
import itertools
import json
import math
import os
import time
from concurrent.futures import ProcessPoolExecutor, as_completed

import numpy as np

RANGE = {"lam": (0.05, 10.0), "k": (1e-4, 1.0), "V0": (1e-5, 1e5), "absW": (1e-2, 10.0)}

#: relaxed (elastic, k = 1) pull-off loads measured with rollsweep (`rollsweep solve --k 1 --W pulloff`).
#: Viscoelasticity only raises |W_po|, so a tensile load -f |W_po,el(lam)|, 0 < f < 1, is always above
#: the pull-off: negative loads are sampled that way, inside the range "from pull-off to 10".
ELASTIC_PULLOFF = ((0.05, -0.5409), (0.1, -0.7566), (0.2, -1.0374), (0.5, -1.4428), (1.0, -1.6354),
                   (2.0, -1.7100), (5.0, -1.7400), (10.0, -1.7437))


def elastic_pulloff(lam):
    lams, loads = zip(*ELASTIC_PULLOFF)
    return float(np.interp(math.log(lam), np.log(lams), loads))


def sample_cases(n, seed, pulloff_fraction=0.1):
    """Corners of the box, then random log-uniform cases; a fraction at W = pulloff."""
    rng = np.random.default_rng(seed)
    cases = []
    for lam, k, V0, W in itertools.product(RANGE["lam"], RANGE["k"], RANGE["V0"], (10.0, 0.01, -0.01, -0.9)):
        if W == -0.9:
            W = 0.9 * elastic_pulloff(lam)
        cases.append({"lam": lam, "k": k, "W": W, "V0": V0})
    for lam, k, V0 in itertools.product(RANGE["lam"], RANGE["k"], RANGE["V0"]):
        cases.append({"lam": lam, "k": k, "W": "pulloff", "V0": V0})

    def logu(lo, hi):
        return float(math.exp(rng.uniform(math.log(lo), math.log(hi))))

    while len(cases) < n:
        case = {"lam": logu(*RANGE["lam"]), "k": min(1.0, logu(*RANGE["k"])), "V0": logu(*RANGE["V0"])}
        if rng.uniform() < pulloff_fraction:
            case["W"] = "pulloff"
        elif rng.uniform() < 0.5:
            case["W"] = logu(*RANGE["absW"])
        else:
            case["W"] = -logu(0.01, 0.95) * abs(elastic_pulloff(case["lam"]))
        cases.append(case)
    return cases[:n] if n >= len(cases) else cases


def run_case(case, tol):
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    from rollsweep import Problem, solve

    t0 = time.perf_counter()
    try:
        res = solve(Problem(case["lam"], case["k"], case["W"], case["V0"]), tol=tol)
        out = res.to_json_dict()
    except Exception as exc:  # the solver promises not to raise: count it if it does
        out = {"converged": False, "reason": f"EXCEPTION {type(exc).__name__}: {exc}"}
    out["case"] = case
    out["wall"] = time.perf_counter() - t0
    return out


def reason_class(reason):
    """Group failure reasons by their text without numbers."""
    import re

    return re.sub(r"[-+]?\d[\d.e+-]*", "#", reason or "")[:90]


def summarise(results):
    n = len(results)
    ok = [r for r in results if r.get("converged")]
    failed = [r for r in results if not r.get("converged")]
    nan_count = sum(1 for r in ok for key in ("FT_star", "FT_star_moment", "W", "Delta")
                    if r.get(key) is None or not math.isfinite(r[key]))
    lines = [f"cases: {n}   converged: {len(ok)} ({100.0 * len(ok) / max(n, 1):.1f}%)   "
             f"failed: {len(failed)}   NaN among converged: {nan_count}"]
    not_met = [r for r in ok if not r.get("accuracy_met")]
    lines.append(f"accuracy target met: {len(ok) - len(not_met)} of {len(ok)} converged")
    by_reason = collections.Counter(reason_class(r.get("reason")) for r in failed)
    for reason, count in by_reason.most_common():
        lines.append(f"  failed x{count}: {reason}")
    if ok:
        def rel_err(r):
            return r["error_estimate"] / max(abs(r["FT_star"]), 1e-6)

        def gap(r):
            return abs(r["FT_star"] - r["FT_star_moment"]) / max(abs(r["FT_star"]), 1e-6)

        lines.append("worst relative error estimates:")
        for r in sorted(ok, key=rel_err, reverse=True)[:5]:
            lines.append(f"  {rel_err(r):.2e}  N={r['N']:5d}  {r['case']}")
        lines.append("worst disagreement of the two friction formulas (relative):")
        for r in sorted(ok, key=gap, reverse=True)[:5]:
            lines.append(f"  {gap(r):.2e}  {r['case']}")
        walls = np.array([r["wall"] for r in results])
        lines.append(f"wall time per case: median {np.median(walls):.2f} s, 90% {np.percentile(walls, 90):.2f} s, "
                     f"max {walls.max():.1f} s")
        lines.append("slowest case and misses by region (lam below/above 3, W a load or pull-off, decade of V0):")
        regions = collections.defaultdict(list)
        for r in results:
            c = r["case"]
            lam_part = "lam<=3" if c["lam"] <= 3 else "lam>3"
            load_part = "pulloff" if c["W"] == "pulloff" else ("W>0" if c["W"] > 0 else "W<0")
            regions[(lam_part, load_part, int(math.floor(math.log10(c["V0"]))))].append(r)
        for key in sorted(regions):
            rs = regions[key]
            slowest = max(rs, key=lambda r: r["wall"])
            missed = sum(1 for r in rs if not (r.get("converged") and r.get("accuracy_met")))
            lines.append(f"  {key[0]:7s} {key[1]:8s} V0~1e{key[2]:+d}: {len(rs):3d} cases, {missed} not met, "
                         f"slowest {slowest['wall']:6.2f} s {slowest['case']}")
    for r in failed[:30]:
        lines.append(f"  FAILED {r['case']}: {r.get('reason')}")
    return "\n".join(lines)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--cases", type=int, default=500)
    parser.add_argument("--seed", type=int, default=20261214)
    parser.add_argument("--jobs", type=int, default=os.cpu_count())
    parser.add_argument("--tol", type=float, default=1e-3)
    parser.add_argument("--out", default=None, help="write every result as JSON here")
    args = parser.parse_args()
    cases = sample_cases(args.cases, args.seed)
    t0 = time.perf_counter()
    results = []
    with ProcessPoolExecutor(args.jobs) as pool:
        futures = [pool.submit(run_case, c, args.tol) for c in cases]
        for i, fut in enumerate(as_completed(futures), 1):
            results.append(fut.result())
            if i % 25 == 0:
                print(f"  {i}/{len(cases)} done, {sum(not r['converged'] for r in results)} failed, "
                      f"{time.perf_counter() - t0:.0f} s", flush=True)
    print(summarise(results))
    print(f"total wall time {time.perf_counter() - t0:.0f} s on {args.jobs} workers")
    if args.out:
        with open(args.out, "w") as fh:
            json.dump(results, fh, indent=1)


if __name__ == "__main__":
    main()
