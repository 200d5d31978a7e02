"""Large lam against a reference reached by another path on another mesh family.

The default solver reaches (lam, W, V0) by a continuation in lam at the
target speed, on the graded family of :mod:`rollsweep.bem.adapt`.  The
reference here instead

1. solves the case at the slow speed V0_START (environment variable, default
   1e-3: the solid nearly relaxed, so the contact is almost symmetric and its
   edges barely move with lam; at lam = 100, where the default fails at
   V0 = 1e-3 and 1e-2, 0.1);
2. continues in V0 up to the target at fixed lam, following the edges with
   :class:`rollsweep.bem.tracking.EdgePath` (the trailing edge travels several
   contact half-widths on the way);
3. solves on a second mesh family: the same features with elements REF_SIZE
   times smaller and a growth rate REF_GROWTH instead of 0.25, on a domain
   REF_REACH times the farthest edge, at multipliers 1, 2 and 4 (ratio 2), and
   extrapolates F_T* with the measured order.

Its error is the Richardson correction, or the gap between the two friction
formulas (eq. 14 and the moment form), whichever is larger.

    python scripts/reference_large_lam.py [--lam 10 30] [--W 0.1] [--V0 1] [--json out.json]
"""
from __future__ import annotations

import argparse
import json
import math
import os
import time
from dataclasses import replace

os.environ.setdefault("OMP_NUM_THREADS", "2")

import numpy as np  # noqa: E402

from rollsweep import Problem, solve  # noqa: E402
from rollsweep.bem.adapt import features_from_solution, interpolate_state  # noqa: E402
from rollsweep.bem.equations import BemSystem, Constraint  # noqa: E402
from rollsweep.bem.materials import Material  # noqa: E402
from rollsweep.bem.mesh import Mesh, graded_mesh  # noqa: E402
from rollsweep.bem.tracking import EdgePath, tracking_features, travel, warp_nodes  # noqa: E402
from rollsweep.model import logy_from_gap, speed_from_V0  # noqa: E402
from rollsweep.solvers.level import Level, friction, measure  # noqa: E402
from rollsweep.solvers.richardson import richardson  # noqa: E402

K = 1e-3
#: the slow start of the continuation in V0.
V0_START = float(os.environ.get("V0_START", "1e-3"))
#: the reference family: element sizes of the default features times REF_SIZE ...
REF_SIZE = 0.5
#: ... growing at REF_GROWTH away from them ...
REF_GROWTH = 0.1
#: ... on a domain of REF_REACH times the farthest tensile peak.
REF_REACH = 2.5
#: largest factor on V0 per step.
V0_STEP = 1.5


def reference_features(measures, speed, margins=None):
    feats = [replace(f, size=REF_SIZE * f.size, growth=REF_GROWTH) for f in features_from_solution(measures, speed)]
    return tracking_features(feats, measures, margins)


def newton_level(lam, material, mesh, speed, load, guess):
    system = BemSystem(mesh, lam, material, speed)
    s0 = interpolate_state(mesh, lam, *guess)
    out = system.newton(s0, guess[2], Constraint.load_control(load), max_iter=80)
    if not out.converged or out.det_sign <= 0:
        raise RuntimeError(out.reason or "unstable branch")
    return Level(system, out.s, out.approach, out.load, out.iterations)


def continue_in_speed(lam, load, V0_target, start, material):
    """From the solved ``start`` (at V0_START) to V0_target in steps of at most V0_STEP, edges tracked."""
    level, V0 = start, V0_START
    m = measure(level)
    half = max(0.5 * level.mesh.length, REF_REACH * max(abs(m["peak_left"]), abs(m["peak_right"])))
    path = EdgePath(V0, m, level.approach, width_power=0.0)
    factor = V0_STEP
    steps = 0
    while V0 < V0_target * (1 - 1e-12):
        trial = min(V0_target, V0 * factor)
        predicted, approach = path.predict(trial)
        half = max(half, REF_REACH * max(abs(predicted["peak_left"]), abs(predicted["peak_right"])))
        speed = speed_from_V0(trial, load)
        mesh = graded_mesh(reference_features(predicted, speed, travel(path.last, predicted)), half, 1.0)
        guess = (warp_nodes(level.mesh.nodes, path.last, predicted), level.s, approach)
        try:
            level = newton_level(lam, material, mesh, speed, load, guess)
        except RuntimeError:
            factor = math.sqrt(factor)
            if factor < 1.001:
                raise
            continue
        V0 = trial
        path.add(V0, measure(level), level.approach)
        factor = min(1.2 * factor, V0_STEP)
        steps += 1
    return level, half, steps


def reference(lam, load, V0):
    t0 = time.perf_counter()
    material = Material(K)
    start = solve(Problem(lam=lam, k=K, W=load, V0=V0_START), tol=1e-3, fields=True)
    if not start.converged:
        raise SystemExit(f"lam = {lam:g}: the start at V0 = {V0_START:g} failed ({start.reason}); "
                         "set V0_START to a speed the default solves")
    fields = start.fields
    s = logy_from_gap(fields.H, lam)
    speed0 = speed_from_V0(V0_START, load)
    mesh0 = Mesh(np.concatenate([[fields.X[0] - 0.5 * fields.widths[0]], fields.X + 0.5 * fields.widths]))
    level = newton_level(lam, material, mesh0, speed0, load, (fields.X, s, start.Delta))
    level, half, steps = continue_in_speed(lam, load, V0, level, material)
    m = measure(level)
    speed = speed_from_V0(V0, load)
    feats = reference_features(m, speed)
    values, moments, sizes = [], [], []
    for mult in (1.0, 2.0, 4.0):
        level = newton_level(lam, material, graded_mesh(feats, half, mult), speed, load, level.guess())
        f, fm = friction(level)
        values.append(f)
        moments.append(fm)
        sizes.append(level.mesh.size)
    value, err, order = richardson(values, 2.0)
    err = max(err, abs(values[-1] - moments[-1]))
    return {"lam": lam, "W": load, "V0": V0, "FT_star": value, "error": err, "order": order, "N": sizes,
            "levels": values, "moments": moments, "V0_steps": steps, "L": 2 * half,
            "seconds": time.perf_counter() - t0}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--lam", type=float, nargs="+", default=[10.0, 30.0])
    ap.add_argument("--W", type=float, default=0.1)
    ap.add_argument("--V0", type=float, default=1.0)
    ap.add_argument("--tol", type=float, default=1e-3)
    ap.add_argument("--json")
    args = ap.parse_args()
    rows = []
    for lam in args.lam:
        ref = reference(lam, args.W, args.V0)
        t0 = time.perf_counter()
        res = solve(Problem(lam=lam, k=K, W=args.W, V0=args.V0), tol=args.tol)
        seconds = time.perf_counter() - t0
        rel = abs(res.FT_star - ref["FT_star"]) / abs(ref["FT_star"])
        rows.append({"reference": ref, "default": res.to_json_dict(), "default_seconds": seconds,
                     "relative_error": rel})
        print(f"lam = {lam:g}, W = {args.W:g}, V0 = {args.V0:g}: reference {ref['FT_star']:.6g} +- {ref['error']:.2g}"
              f" (order {ref['order']}, N = {ref['N']}, L = {ref['L']:.3g}, {ref['V0_steps']} V0 steps, "
              f"{ref['seconds']:.0f} s); default (tol {args.tol:g}) {res.FT_star:.6g} +- {res.error_estimate:.2g} "
              f"(N = {res.N}, {seconds:.1f} s): error {rel:.2e} (estimate/reference "
              f"{res.error_estimate / ref['FT_star']:.2e})", flush=True)
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(rows, fh, indent=1)


if __name__ == "__main__":
    main()
