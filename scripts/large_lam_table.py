"""The large-lam table of an archive (configs/large_lam.yaml): F_T*, its estimate, accuracy and time per case.

Prints a Markdown table with one row per (lam, W) and one column per V0
(F_T* +- estimate, a mark when the tolerance was missed, the failure reason
when a case failed), then the time of each case, and per lam the median
time of the pull-offs against that of the loaded cases.

    rollsweep run configs/large_lam.yaml -j 2
    python scripts/large_lam_table.py results/large_lam.h5
"""
from __future__ import annotations

import argparse
import math
from collections import defaultdict
from statistics import median

from rollsweep.sweeps.archive import read_table


def load_label(W):
    return "pull-off" if isinstance(W, float) and math.isnan(W) else f"{W:g}"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("archive")
    args = ap.parse_args()
    table = read_table(args.archive)
    rows = defaultdict(dict)
    times = defaultdict(dict)
    speeds = sorted(set(float(v) for v in table["V0"]))
    for i in range(len(table["key"])):
        pulloff = bool(table["pulloff"][i]) if "pulloff" in table else False
        lam, V0 = float(table["lam"][i]), float(table["V0"][i])
        label = "pull-off" if pulloff else f"{float(table['W'][i]):g}"
        if table["status"][i] != "ok":
            cell = f"failed: {table['reason'][i]}"
        else:
            value, err = float(table["FT_star"][i]), float(table["error_estimate"][i])
            cell = f"{value:.5g} ± {err:.1g}" + ("" if table["accuracy_met"][i] else " (missed)")
            if pulloff:
                cell += f", W = {float(table['W'][i]):.8g} ± {float(table['W_error_estimate'][i]):.1g}"
        rows[(lam, label)][V0] = cell
        times[(lam, label)][V0] = float(table["seconds"][i])
    head = "| lam | W | " + " | ".join(f"V0 = {v:g}" for v in speeds) + " |"
    rule = "|---|---|" + "---|" * len(speeds)
    print(head, rule, sep="\n")
    for (lam, label), cells in sorted(rows.items(), key=lambda kv: (kv[0][0], kv[0][1] == "pull-off", kv[0][1])):
        print(f"| {lam:g} | {label} | " + " | ".join(cells.get(v, "") for v in speeds) + " |")
    print("\nseconds per case\n", head, rule, sep="\n")
    for (lam, label), cells in sorted(times.items(), key=lambda kv: (kv[0][0], kv[0][1] == "pull-off", kv[0][1])):
        print(f"| {lam:g} | {label} | " + " | ".join(f"{cells[v]:.1f}" if v in cells else "" for v in speeds)
              + " |")
    print("\nmedian seconds: pull-off against loaded cases")
    for lam in sorted({lam for lam, _ in times}):
        loaded = [t for (l2, label), c in times.items() if l2 == lam and label != "pull-off" for t in c.values()]
        pulls = [t for (l2, label), c in times.items() if l2 == lam and label == "pull-off" for t in c.values()]
        if loaded and pulls:
            print(f"lam = {lam:g}: pull-off {median(pulls):.1f} s, loaded {median(loaded):.1f} s, "
                  f"ratio {median(pulls) / median(loaded):.1f}")


if __name__ == "__main__":
    main()
