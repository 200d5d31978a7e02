"""Experiment (not yet the solver's route): a viscoelastic pull-off with both edges pinned and the cylinder free.

Steady rolling on a homogeneous half-plane is invariant under a shift along X,
so the two tensile peaks of an asymmetric contact can both be held at fixed
points of the mesh, X = m -+ c/2, by two equations s = ln(3)/6 (the gap of the
Lennard-Jones law's largest tension), if the cylinder's axis x0 becomes an
unknown: the rigid gap is (X - x0)^2/2, and the bordered Newton system is

    [[J, 1, X - x0], [r_left, 0, 0], [r_right, 0, 0]] (ds, dDelta, dx0) = -(F, pins).

The branch is then W(c) at fixed V, each solve on the member of one mesh family
built about the two pinned peaks, as the elastic pull-off's single pin does
(:mod:`rollsweep.solvers.pinned`, whose march and Brent minimum this reuses):
no edge crosses an element, and Newton never moves one.  The march starts from
the loaded solution at W = ``--start-load`` and the same V.  With ``--V0`` the
V is made consistent with the pull-off, V = V0 a0(W_po)/beta, by ``--rounds``
fixed-point rounds (each round a new loaded start).  F_T* is taken at the
minimum of the finest level by both formulas (the moment about the axis x0).

    python scripts/pinned_viscoelastic.py --lam 20 --k 1e-3 --V 3.60203
    python scripts/pinned_viscoelastic.py --lam 100 --k 1e-3 --V0 1e-3 --W-guess -3.06 --rounds 3
"""
from __future__ import annotations

import argparse
import math
import time
from dataclasses import dataclass

import numpy as np
from scipy import linalg

from rollsweep import Problem, solve
from rollsweep.bem.adapt import interpolate_state
from rollsweep.bem.contact import contact_measures
from rollsweep.bem.equations import MAX_LOG_STEP, STEP_TOL, BemSystem
from rollsweep.bem.materials import Material
from rollsweep.bem.mesh import Mesh
from rollsweep.bem.tracking import warp_nodes
from rollsweep.model import gap_from_logy, lj_pressure, logy_from_gap, speed_from_V0
from rollsweep.solvers.base import settings_from
from rollsweep.solvers.level import Level, friction
from rollsweep.solvers.pinned import (
    MARCH_GROWTH,
    MARCH_MAX_STEP,
    MARCH_MIN_STEP,
    MARCH_STEP,
    PEAK_LOG_GAP,
    EdgeSample,
    PinnedBranch,
    interpolation_row,
)
from rollsweep.solvers.richardson import extrapolate
from rollsweep.solvers.rolling import CaseSolver

#: the march in c stops below this fraction of its start ...
MARCH_FLOOR = 1e-3
#: ... or once W has risen this fraction of |W| above the lowest load met
MARCH_RISE = 0.1


@dataclass
class ShiftedSample(EdgeSample):
    """A solve with both peaks pinned (``edge`` is their distance c) and the cylinder's axis at ``shift``."""

    shift: float = 0.0

    def guess(self):
        return (*self.level.guess(), self.measures, self.shift)


class TwoEdgeBranch(PinnedBranch):
    """The branch W(c) at one V, both tensile peaks pinned about the centre of the ``base`` contact."""

    def __init__(self, owner, tabor, speed, half, multiplier, base):
        super().__init__(owner, tabor, speed, half, multiplier, base)
        self.centre = 0.5 * (base["peak_left"] + base["peak_right"])  # the meshes are centred on the contact
        self.span = base["peak_right"] - base["peak_left"]

    def measures_at(self, edge):
        b, m = self.base, self.centre
        out = {**b, "peak_left": m - 0.5 * edge, "peak_right": m + 0.5 * edge}
        if b["gap_left"] is not None and b["gap_right"] is not None:
            scale = edge / self.span
            out["gap_left"], out["gap_right"] = m + (b["gap_left"] - m) * scale, m + (b["gap_right"] - m) * scale
        return out

    def march(self, start):
        """The bracketing triple about the lowest load of the branch below ``start``: unlike the elastic
        march it goes on past the first minimum (a viscoelastic branch has internal ones: at lam = 20, V = 3.6
        from W = 0.1 it has one at -8.83, c = 1.55, before the pull-off at -10.19, c = 0.081), until Newton
        fails, c falls below MARCH_FLOOR of its start or W has risen MARCH_RISE |W| above its lowest."""
        path, step = [start], MARCH_STEP
        while step >= MARCH_MIN_STEP and path[-1].edge > MARCH_FLOOR * start.edge:
            new = self.solve(path[-1].edge * (1.0 - step), path[-1].guess())
            if new is None:
                step *= 0.5
                continue
            path.append(new)
            lowest = min(path, key=lambda smp: smp.load)
            if new.load > lowest.load + MARCH_RISE * abs(lowest.load):
                break
            step = min(MARCH_GROWTH * step, MARCH_MAX_STEP)
        i = min(range(len(path)), key=lambda j: path[j].load)
        if not 0 < i < len(path) - 1:
            raise RuntimeError(f"no minimum of W(c) between c = {start.edge:.6g} and {path[-1].edge:.6g}")
        return path[i - 1], path[i], path[i + 1]

    def first(self, guess):
        measures = guess[3]
        return self.solve(measures["peak_right"] - measures["peak_left"], guess)

    def solve(self, edge, guess):
        mesh = self.mesh_at(edge)
        system = self.owner.system(self.tabor, mesh, self.speed)
        measures = self.measures_at(edge)
        X, s, approach, old, shift = guess
        s0 = interpolate_state(mesh, self.tabor, warp_nodes(X, old, measures), s, approach)
        rows = [interpolation_row(mesh.nodes, measures[key]) for key in ("peak_left", "peak_right")]
        out = two_edge_newton(system, s0, approach, shift, rows)
        if out is None:
            return None
        s, approach, shift, its = out
        sample = ShiftedSample(edge, Level(system, s, approach, system.load(s), its), measures, shift)
        self.samples.append(sample)
        return sample


def two_edge_newton(system, s, approach, shift, rows, max_iter=40):
    """Newton on F = 0 with the rigid gap about ``shift`` and both ``rows`` pinned at PEAK_LOG_GAP:
    (s, Delta, x0, iterations), or None."""
    X, n = system.mesh.nodes, system.size
    for it in range(1, max_iter + 1):
        F, _, dP, dH = system.residual(s, approach)
        F = F + 0.5 * X ** 2 - 0.5 * (X - shift) ** 2  # the system's rigid gap is about X = 0
        A = np.zeros((n + 2, n + 2))
        system.gap_jacobian(dP, dH, out=A[:n, :n])
        A[:n, n], A[:n, n + 1] = 1.0, X - shift
        A[n, :n], A[n + 1, :n] = rows
        rhs = -np.concatenate([F, [rows[0] @ s - PEAK_LOG_GAP, rows[1] @ s - PEAK_LOG_GAP]])
        delta = linalg.solve(A, rhs, check_finite=False)
        step = float(np.max(np.abs(delta[:n])))
        if not math.isfinite(step):
            return None
        alpha = min(1.0, MAX_LOG_STEP / step) if step > 0 else 1.0
        s, approach, shift = s + alpha * delta[:n], approach + alpha * delta[n], shift + alpha * delta[n + 1]
        if step < STEP_TOL:
            return s, approach, shift, it
    return None


def axis_level(sample):
    """The sample's Level on its mesh moved so that the cylinder's axis is at X = 0 (what F_T* is taken in)."""
    level = sample.level
    mesh = Mesh(level.mesh.boundaries - sample.shift, multiplier=level.mesh.multiplier)
    system = BemSystem(mesh, level.system.tabor, level.system.material, level.system.speed,
                       (level.system.G, level.system.D))
    return Level(system, level.s, level.approach, level.load, level.iterations)


def pulloff_at(tabor, k, speed, start_load, multipliers):
    """(W_po extrapolated, its estimate, the levels' loads, F_T* and its moment form on the finest, seconds)."""
    t0 = time.perf_counter()
    start = solve(Problem(tabor, k, start_load, V=speed), fields=True)
    if not start.converged:
        raise RuntimeError(f"the loaded start failed: {start.reason}")
    fields = start.fields
    s_start = logy_from_gap(fields.H, tabor)
    base = contact_measures(fields.X, lj_pressure(np.exp(s_start)), gap_from_logy(s_start, tabor)[0])
    owner = CaseSolver(Problem(tabor, k, "pulloff", V=speed), Material(k), settings_from(None))
    t_start = time.perf_counter() - t0
    loads, guess, best = [], (fields.X, s_start, start.Delta, base, 0.0), None
    for multiplier in multipliers:
        branch = TwoEdgeBranch(owner, tabor, speed, 0.5 * start.L, multiplier, base)
        first = branch.first(guess)
        triple = branch.march(first) if best is None else branch.bracket_near(first)
        branch.minimum(triple)
        best = min(branch.samples, key=lambda smp: smp.load)
        guess = best.guess()
        loads.append(best.load)
        print(f"    m = {multiplier:.3g}: N = {best.level.mesh.size}, W = {best.load:.7f}, c = {best.edge:.6f}, "
              f"x0 = {best.shift:.5f}, {len(branch.samples)} solves", flush=True)
    value, error = extrapolate(loads, multipliers[1] / multipliers[0])[:2]
    ft, moment = friction(axis_level(best))
    return value, error, loads, ft, moment, t_start, time.perf_counter() - t0


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--lam", type=float, required=True)
    ap.add_argument("--k", type=float, required=True)
    speed = ap.add_mutually_exclusive_group(required=True)
    speed.add_argument("--V", type=float, help="the speed V, held")
    speed.add_argument("--V0", type=float, help="V0: V = V0 a0(W_po)/beta, by fixed-point rounds")
    ap.add_argument("--W-guess", type=float, default=None, help="the pull-off load that sets the first V (--V0)")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--start-load", type=float, default=0.1)
    ap.add_argument("--multipliers", type=float, nargs="+", default=[0.5, 0.707, 1.0, 1.414])
    args = ap.parse_args()
    load = args.W_guess
    speeds = [args.V] if args.V is not None else []
    for _ in range(1 if args.V is not None else args.rounds):
        V = speeds[-1] if args.V is not None else speed_from_V0(args.V0, load)
        print(f"lam = {args.lam:g}, k = {args.k:g}, V = {V:.7g}:", flush=True)
        value, error, loads, ft, moment, t_start, seconds = pulloff_at(args.lam, args.k, V, args.start_load,
                                                                       args.multipliers)
        print(f"  W_po = {value:.7f} +- {error:.1e}; F_T* = {ft:.6f} (moment form {moment:.6f}) on the finest; "
              f"{seconds:.1f} s ({t_start:.1f} s the loaded start)", flush=True)
        if args.V0 is not None:
            print(f"  V0 a0(W_po)/beta = {speed_from_V0(args.V0, value):.7g}", flush=True)
        load = value


if __name__ == "__main__":
    main()
