"""The elastic pull-off against a reference on another mesh family with another pinned gap, and against JKR.

The default solve (:mod:`rollsweep.solvers.pinned`) pins the contact's edges
at the gap of the Lennard-Jones law's largest tension (y^6 = 3) and meshes
about them with the solver's features.  The reference here changes both:

- the edges are pinned at another gap, y = ``--pin-gap`` (1.5 by default,
  outside the peak), so a, every mesh and the place of the lattice about the
  peak differ;
- every feature's elements grow at half the rate away from it (``growth/2``,
  as in scripts/reference_families.py);
- the levels are refined further (multipliers 1 to 2.83 by default), and the
  reference is their Richardson extrapolation at the measured order.

Only the continuum problem is shared, so the distance between the two is a
check of the default's error estimate.  Each lam also prints its distance
from JKR's -(3/4)(4 pi)^(1/3), the lam -> infinity limit.

    python scripts/reference_pulloff.py --lam 10 30 100
"""
from __future__ import annotations

import argparse
import math
import time
from dataclasses import replace

from rollsweep import Problem, solve
from rollsweep.bem.adapt import domain_half_length
from rollsweep.bem.materials import Material
from rollsweep.model import JKR_PULLOFF_LOAD
from rollsweep.solvers.base import settings_from
from rollsweep.solvers.comoving import core_features
from rollsweep.solvers.level import measure
from rollsweep.solvers.pinned import PinnedBranch
from rollsweep.solvers.richardson import extrapolate
from rollsweep.solvers.rolling import CaseSolver


class ReferenceBranch(PinnedBranch):
    """A pinned branch on the growth/2 family, pinned at another gap."""

    def features_at(self, edge):
        return [replace(feat, growth=0.5 * feat.growth)
                for feat in core_features(self.owner, self.measures_at(edge), self.speed)]


def reference(tabor, multipliers, pin_gap):
    """(W_ref, its error, the levels, seconds) of the elastic pull-off at ``tabor`` on the reference family."""
    start_time = time.perf_counter()
    settings = settings_from(None)
    cs = CaseSolver(Problem(tabor, 1.0, "pulloff", V0=1.0), Material(1.0), settings)
    start = cs.cold_start(domain_half_length(tabor, cs.speed_load, settings.tol))  # the default's coarse minimum
    guess, loads = None, []
    for multiplier in multipliers:
        branch = ReferenceBranch(cs, tabor, start.system.speed, 0.5 * start.mesh.length, multiplier,
                                 cs.pulloff.edge_base)
        branch.pin = math.log(pin_gap)
        first = branch.first((*start.guess(), measure(start)) if guess is None else guess)
        level = branch.minimum(branch.bracket_near(first))
        best = min(branch.samples, key=lambda smp: smp.load)
        guess = best.guess()
        loads.append(level.load)
        print(f"    m = {multiplier:.3g}: N = {level.mesh.size}, W = {level.load:.8f}", flush=True)
    ratio = multipliers[1] / multipliers[0]
    value, error = extrapolate(loads, ratio)[:2]
    return value, error, loads, time.perf_counter() - start_time


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--lam", type=float, nargs="+", default=[10.0, 30.0])
    ap.add_argument("--multipliers", type=float, nargs="+", default=[1.0, 1.414, 2.0, 2.828])
    ap.add_argument("--pin-gap", type=float, default=1.5, help="y = h/eps the reference pins at its edges")
    args = ap.parse_args()
    rows = []
    for tabor in args.lam:
        t0 = time.perf_counter()
        default = solve(Problem(tabor, 1.0, "pulloff", V0=1.0))
        t_default = time.perf_counter() - t0
        print(f"lam = {tabor:g}: default {default.W:.8f} +- {default.W_error_estimate:.1e} ({t_default:.1f} s); "
              "reference levels:", flush=True)
        ref, ref_err, _, t_ref = reference(tabor, args.multipliers, args.pin_gap)
        rows.append((tabor, default, t_default, ref, ref_err, t_ref))
    print("\n| lam | default W_po +- estimate (s) | reference +- its estimate (s) | default - reference "
          "| JKR error of the default | of the reference |")
    print("|---|---|---|---|---|---|")
    for tabor, default, t_default, ref, ref_err, t_ref in rows:
        print(f"| {tabor:g} | {default.W:.7f} +- {default.W_error_estimate:.1e} ({t_default:.1f}) "
              f"| {ref:.7f} +- {ref_err:.1e} ({t_ref:.1f}) | {default.W - ref:+.1e} "
              f"| {abs(default.W / JKR_PULLOFF_LOAD - 1):.2e} | {abs(ref / JKR_PULLOFF_LOAD - 1):.2e} |")


if __name__ == "__main__":
    main()
