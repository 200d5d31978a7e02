"""Accuracy against cost: error of F_T* versus wall time for each resolution setting and method.

Cases: lam = 0.1, 1, 3; W = +-0.1; V0 = 0.01, 1, 100; k = 1e-3 (18 cases).
Reference: rollsweep at tol = 1e-6 (Richardson extrapolation over graded
meshes refined down to an estimated error of 1e-6 relative), whose own
estimate is printed beside it.  Methods:

- ``auto tol=...``: rollsweep's resolution control (graded meshes, Richardson
  with measured order), cold start, at tol = 1e-2, 1e-3, 1e-4;
- ``uniform N=...``: the paper's uniform mesh on L = 16 (finest-mesh value,
  no extrapolation), N = 250, 500, 1000, 2000.

Prints a table (median and worst relative error, median and total time per
method) plus one line per case, and saves the error-time plot.

    python scripts/bench_accuracy.py [--plot bench_accuracy.png] [--quick]
"""
from __future__ import annotations

import argparse
import itertools
import os
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from rollsweep import Problem, solve  # noqa: E402

CASES = [dict(lam=lam, W=W, V0=V0, k=1e-3)
         for lam, W, V0 in itertools.product((0.1, 1.0, 3.0), (0.1, -0.1), (0.01, 1.0, 100.0))]


def methods(quick):
    auto = [(f"auto tol={tol:g}", dict(tol=tol)) for tol in ((1e-2, 1e-3) if quick else (1e-2, 1e-3, 1e-4))]
    sizes = (250, 500) if quick else (250, 500, 1000, 2000)
    return auto + [(f"uniform N={n}", dict(N=n, L=16.0)) for n in sizes]


def timed(problem, **kwargs):
    t0 = time.perf_counter()
    res = solve(problem, **kwargs)
    return res, time.perf_counter() - t0


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--plot", default="docs/bench_accuracy.png")
    parser.add_argument("--quick", action="store_true", help="fewer methods, for a smoke run")
    parser.add_argument("--ref-tol", type=float, default=1e-6)
    args = parser.parse_args()
    table = {name: [] for name, _ in methods(args.quick)}
    print(f"{'lam':>4s} {'W':>5s} {'V0':>6s} {'reference F_T*':>16s} {'ref. est.':>9s} | "
          + " ".join(f"{name:>16s}" for name in table))
    for case in CASES:
        problem = Problem(case["lam"], case["k"], case["W"], case["V0"])
        ref, _ = timed(problem, tol=args.ref_tol)
        row = []
        for name, kwargs in methods(args.quick):
            res, seconds = timed(problem, **kwargs)
            err = abs(res.FT_star - ref.FT_star) / abs(ref.FT_star) if res.converged else np.nan
            table[name].append((err, seconds, res.N))
            row.append(f"{err:8.1e}/{seconds:6.2f}s")
        rel_est = ref.error_estimate / abs(ref.FT_star)
        print(f"{case['lam']:4g} {case['W']:5g} {case['V0']:6g} {ref.FT_star:16.9g} {rel_est:9.1e} | " + " ".join(row),
              flush=True)
    print(f"\n{'method':18s} {'median err':>10s} {'worst err':>10s} {'failed':>6s} {'median s':>9s} {'total s':>8s} "
          f"{'median N':>8s}")
    for name, rows in table.items():
        err, sec, n = (np.array(v, dtype=float) for v in zip(*rows))
        print(f"{name:18s} {np.nanmedian(err):10.1e} {np.nanmax(err):10.1e} {int(np.isnan(err).sum()):6d} "
              f"{np.median(sec):9.3f} {sec.sum():8.1f} {np.median(n):8.0f}")
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(7, 5))
        for name, rows in table.items():
            err, sec, _ = zip(*rows)
            ax.loglog(sec, np.maximum(err, 1e-12), "o" if name.startswith("auto") else "s", label=name, alpha=0.7)
        ax.set_xlabel("wall time per case [s]")
        ax.set_ylabel("relative error of $F_T^*$")
        ax.set_title("lam = 0.1, 1, 3; W = +-0.1; V0 = 0.01, 1, 100; k = 1e-3")
        ax.legend(fontsize=8)
        ax.grid(True, which="both", alpha=0.3)
        fig.tight_layout()
        fig.savefig(args.plot, dpi=120)
        print(f"plot saved to {args.plot}")
    except ImportError:  # pragma: no cover
        print("matplotlib missing: no plot")


if __name__ == "__main__":
    main()
