"""A solved case against references on two other mesh families built from its own solution.

The default solve's levels are one graded family (:mod:`rollsweep.bem.adapt`).
Here the finest solution is carried onto two other families, built from the
features of that solution itself (its peaks where they converged):

- ``zones``: the same features plus the continuation's fine zone about each
  tensile peak (:func:`rollsweep.bem.tracking.tracking_features`);
- ``growth/2``: the same features with the elements' growth rate halved.

Each family is solved under load control at the multipliers given (they must
grow by one ratio), each level warm-started from the one before. F_T* is
extrapolated from the last three levels at its measured order
(:func:`rollsweep.solvers.richardson.richardson`).
On the low-speed path, the friction is taken from the dissipation form there
as well. A family whose last differences do not shrink is reported without a
reference. The script prints the levels, each family's reference, and the default's
error against them next to its own estimate.

    python scripts/reference_families.py --lam 30 --V0 0.1 --W 0.1
    python scripts/reference_families.py --lam 100 --V0 1 --W 0.1 --multipliers 1 1.414 2 2.828 4 5.657
"""
from __future__ import annotations

import argparse
import math
import time
from dataclasses import replace

from rollsweep import Problem, solve
from rollsweep.bem.adapt import GROWTH, features_from_solution, interpolate_state
from rollsweep.bem.contact import contact_measures
from rollsweep.bem.equations import BemSystem, Constraint
from rollsweep.bem.materials import Material
from rollsweep.bem.mesh import graded_mesh
from rollsweep.bem.tracking import tracking_features
from rollsweep.model import logy_from_gap
from rollsweep.solvers.base import settings_from
from rollsweep.solvers.level import Level, friction
from rollsweep.solvers.lowspeed import spectral_friction
from rollsweep.solvers.richardson import richardson
from rollsweep.solvers.rolling import is_low_speed


def families(result, low_speed):
    """The two reference families' features, from the measures of ``result``'s finest solution."""
    f = result.fields
    measures = contact_measures(f.X, f.P, f.H)
    base = features_from_solution(measures, math.inf if low_speed else result.V, result.k == 1.0)
    return {"zones": tracking_features(base, measures),
            "growth/2": [replace(feat, growth=GROWTH / 2) for feat in base]}


def solve_family(result, feats, multipliers, low_speed):
    """(multiplier, N, F_T*, seconds) of each level of one family, or a reason where a level fails."""
    material = Material(result.k)
    f = result.fields
    guess = (f.X, logy_from_gap(f.H, result.lam), result.Delta)
    rows = []
    for m in multipliers:
        start = time.perf_counter()
        mesh = graded_mesh(feats, 0.5 * result.L, m)
        system = BemSystem(mesh, result.lam, material, result.V)
        out = system.newton(interpolate_state(mesh, result.lam, *guess), guess[2],
                            Constraint.load_control(result.W), max_iter=60)
        if not out.converged or out.det_sign <= 0:
            return rows, f"m = {m:g}: {out.reason or 'an unstable state'}"
        level = Level(system, out.s, out.approach, out.load, out.iterations)
        value = spectral_friction(level, material)[0] if low_speed else friction(level)[0]
        rows.append((m, mesh.size, value, time.perf_counter() - start))
        guess = level.guess()
    return rows, None


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--lam", type=float, required=True)
    ap.add_argument("--V0", type=float, required=True)
    ap.add_argument("--W", type=float, required=True, help="a load (not a pull-off)")
    ap.add_argument("--k", type=float, default=1e-3)
    ap.add_argument("--multipliers", type=float, nargs="+", default=[2, 2.828, 4, 5.657, 8])
    args = ap.parse_args()
    problem = Problem(args.lam, args.k, args.W, V0=args.V0)
    start = time.perf_counter()
    result = solve(problem, fields=True)
    seconds = time.perf_counter() - start
    print(f"default: {result.FT_star:.7g} +- {result.error_estimate:.2g} (order {result.order}), "
          f"N = {result.N}, {seconds:.1f} s, met: {result.accuracy_met}")
    low_speed = is_low_speed(problem, Material(args.k), abs(args.W), settings_from(None))
    for name, feats in families(result, low_speed).items():
        rows, failure = solve_family(result, feats, args.multipliers, low_speed)
        for m, n, value, secs in rows:
            print(f"  {name:9s} m = {m:6.3f}  N = {n:5d}  F_T* = {value:.7f}  ({secs:.1f} s)")
        if failure:
            print(f"  {name}: stopped at {failure}")
        if len(rows) < 3:
            continue
        ratio = rows[-1][0] / rows[-2][0]  # the multipliers' ratio (sqrt 2 by default)
        reference, correction, order = richardson([r[2] for r in rows[-3:]], ratio)
        if order is None:
            print(f"  {name}: the last differences do not shrink: no reference")
            continue
        error = abs(result.FT_star - reference)
        print(f"  {name}: reference {reference:.7g} +- {correction:.1g} (order {order:.2f}); default's error "
              f"{error:.2g} against its estimate {result.error_estimate:.2g} ({error / result.error_estimate:.2f}x)")


if __name__ == "__main__":
    main()
