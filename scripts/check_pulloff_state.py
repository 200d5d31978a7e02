"""A viscoelastic pull-off checked on meshes it was not found on.

The pull-off found with both edges pinned (rollsweep.solvers.two_edge) is the
minimum of W(c), each solve on a mesh family built about the pinned peaks with
the cylinder's axis free.  Here its finest state is carried to the solver's
graded family built from the state's own measures (no pinned core, the axis
fixed at X = 0) at m = 8, 5.66 and 4, finest first, each at its Delta under
displacement control, and the fold of W(Delta) is then found on that mesh by
the solver's extended system (rollsweep.solvers.pulloff.PulloffSearch.fold).
The folds' loads are extrapolated over the three meshes.

W at the pinned state's own Delta is not a check: there W(Delta) is a
near-cusp, and at lam = 20, V0 = 1 it still rises 7.5e-4 per 1e-3 of Delta
on the graded meshes, 9e-5 above their fold.

    python scripts/check_pulloff_state.py --lam 20 30 --V0 0.1 1
"""
from __future__ import annotations

import argparse
import time

from rollsweep import Problem, solve
from rollsweep.bem.adapt import interpolate_state
from rollsweep.bem.equations import Constraint
from rollsweep.bem.materials import Material
from rollsweep.bem.mesh import graded_mesh
from rollsweep.errors import NumericalFailure
from rollsweep.model import logy_from_gap
from rollsweep.solvers.base import settings_from
from rollsweep.solvers.level import guess_measures
from rollsweep.solvers.richardson import extrapolate
from rollsweep.solvers.rolling import CaseSolver

#: the solver's features at these multipliers, solved finest first, each from the last (from the pinned state
#: itself Newton did not converge at m = 4, at lam = 20, V0 = 0.1 and 1)
MULTIPLIERS = (4.0, 4.0 * 2.0 ** 0.5, 8.0)


def folds_on_graded_meshes(res, tabor, k, centre=0.0):
    """(N, W of the fold) of the state of ``res`` on the graded meshes of MULTIPLIERS about ``centre``, finest
    first, each started from the last one's state at that Delta (W None where Newton or the fold search fails)."""
    X, s, approach = res.fields.X, logy_from_gap(res.fields.H, tabor), res.Delta
    owner = CaseSolver(Problem(tabor, k, "pulloff", V=res.V), Material(k), settings_from(None))
    measures = guess_measures((X, s, approach), tabor)
    folds = []
    for m in reversed(MULTIPLIERS):
        mesh = graded_mesh(owner.features(measures, res.V), 0.5 * res.L, m, centre=centre)
        system = owner.system(tabor, mesh, res.V)
        out = system.newton(interpolate_state(mesh, tabor, X, s, approach), approach,
                            Constraint.displacement_control(approach), patience=40)
        if not out.converged:
            folds.insert(0, (mesh.size, None))
            continue
        X, s = mesh.nodes, out.s  # (the next mesh starts at the same Delta: the fold's may lie past its cusp)
        try:
            fold = owner.pulloff.fold(tabor, mesh, (mesh.nodes, out.s, approach))
        except NumericalFailure:
            folds.insert(0, (mesh.size, None))
            continue
        folds.insert(0, (mesh.size, fold.load))
    return folds


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--lam", type=float, nargs="+", required=True)
    ap.add_argument("--V0", type=float, nargs="+", required=True)
    ap.add_argument("--k", type=float, default=1e-3)
    ap.add_argument("--same-domain", action="store_true",
                    help="centre the domain where the pinned meshes had it (default: on the axis)")
    args = ap.parse_args()
    print("| lam | V0 | W_po ± estimate (s) | fold of W on graded meshes m = 4, 5.66, 8 (N) | extrapolated | "
          "difference |")
    print("|---|---|---|---|---|---|")
    for tabor in args.lam:
        for V0 in args.V0:
            t0 = time.perf_counter()
            res = solve(Problem(tabor, args.k, "pulloff", V0=V0), fields=True)
            seconds = time.perf_counter() - t0
            if not res.converged:
                print(f"| {tabor:g} | {V0:g} | failed: {res.reason} | | | |", flush=True)
                continue
            centre = 0.5 * (res.fields.X[0] + res.fields.X[-1]) if args.same_domain else 0.0
            loads = folds_on_graded_meshes(res, tabor, args.k, centre)
            cells = ", ".join(f"{W:.7f} ({n})" if W is not None else f"failed ({n})" for n, W in loads)
            if all(W is not None for _, W in loads):
                value, error, _ = extrapolate([W for _, W in loads], 2.0 ** 0.5)
                tail = f"{value:.7f} ± {error:.1e} | {res.W - value:+.1e}"
            elif all(W is not None for _, W in loads[-2:]):  # the two finest, at the solver's order 2
                coarse, fine = (W for _, W in loads[-2:])
                value = fine + (fine - coarse)
                tail = f"{value:.7f} (two meshes, order 2) | {res.W - value:+.1e}"
            else:
                tail = " | "
            print(f"| {tabor:g} | {V0:g} | {res.W:.7f} ± {res.W_error_estimate:.1e} ({seconds:.0f}) | {cells} | "
                  f"{tail} |", flush=True)


if __name__ == "__main__":
    main()
