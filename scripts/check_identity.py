"""Bit-for-bit identity of results across a refactoring.

Solves a fixed list of cases -- the 18 of ``bench_accuracy.py`` (default
resolution and a uniform mesh), pull-off cases, tensile loads near the
pull-off, warm starts, a Prony material, adhesion-free cases (both methods)
and a traced load-approach curve -- and writes every scalar result (wall
times left out) with a SHA-256 of the fields.  Run it before and after a
change and compare:

    python scripts/check_identity.py --save before.json      # on the old tree
    python scripts/check_identity.py --compare before.json   # on the new one

The comparison is exact: floats by their repr, arrays by their bytes.
It imports only what both layouts provide (``rollsweep.solve``/``Problem``
and, where the facade lacks them, the old module paths).
"""
from __future__ import annotations

import argparse
import hashlib
import itertools
import json
import os
import sys
from concurrent.futures import ProcessPoolExecutor

os.environ.setdefault("OMP_NUM_THREADS", "1")

BENCH = [("point", dict(lam=lam, k=1e-3, W=W, V0=V0), {})
         for lam, W, V0 in itertools.product((0.1, 1.0, 3.0), (0.1, -0.1), (0.01, 1.0, 100.0))]
UNIFORM = [("point", dict(lam=lam, k=1e-3, W=0.1, V0=1.0), dict(N=500, L=16.0)) for lam in (0.1, 3.0)]
PULLOFF = [("point", dict(lam=lam, k=k, W="pulloff", V0=V0), {})
           for lam, k, V0 in ((1.0, 1e-3, 1.0), (3.0, 1e-3, 0.1), (0.5, 1.0, 1.0), (2.0, 1e-2, 10.0))]
NEAR_PULLOFF = [("point", dict(lam=3.0, k=1e-3, W=-1.72, V0=1e-3), {}),
                ("point", dict(lam=3.0, k=1e-3, W=-1.74, V0=1e-3), {}),
                ("point", dict(lam=1.0, k=1e-3, W=-1.5, V0=0.1), {})]
STRESS = [("point", dict(lam=lam, k=k, W=W, V0=V0), {})
          for lam, k, W, V0 in ((0.05, 1e-4, 10.0, 1e-4), (0.05, 1.0, -0.3, 1e4), (6.0, 0.03, 0.02, 3.0),
                                (0.3, 0.5, 2.0, 0.05), (10.0, 1e-3, 0.1, 1.0), (1.5, 1e-4, -1.0, 30.0))]
OTHER = [("warm", dict(lam=2.0, k=1e-3, W=0.1, V0=(0.5, 0.7, 1.0)), {}),
         ("prony", dict(lam=1.0, k=1e-3, W=0.1, V0=1.0), {}),
         ("hunter", dict(k=1e-3, V0=1.0), {}), ("hunter", dict(k=1e-3, V0=0.01), {}),
         ("hunter", dict(k=1e-4, V0=1.0), {}), ("hunter", dict(k=0.1, V0=100.0), {}),
         ("curve", dict(lam=1.0, k=1e-3, V=0.5), dict(load_max=1.0))]
CASES = BENCH + UNIFORM + PULLOFF + NEAR_PULLOFF + STRESS + OTHER
#: keys that measure time, not the answer
TIMING = {"seconds"}


def _digest(*arrays):
    h = hashlib.sha256()
    for a in arrays:
        if a is not None:
            h.update(a.tobytes())
    return h.hexdigest()[:16]


def _clean(d):
    return {k: (repr(v) if isinstance(v, float) else v) for k, v in d.items() if k not in TIMING}


def _api():
    import rollsweep

    api = {"solve": rollsweep.solve, "Problem": rollsweep.Problem}
    try:
        api["solve_adhesionless"] = rollsweep.solve_adhesionless
        api["load_curve"] = rollsweep.load_curve
        api["Material"] = rollsweep.Material
    except AttributeError:  # the layout before the subpackages
        from rollsweep.curve import load_curve
        from rollsweep.hunter import solve_adhesionless
        from rollsweep.kernel import Material

        api.update(solve_adhesionless=solve_adhesionless, load_curve=load_curve, Material=Material)
    return api


def _problem(api, p):
    return api["Problem"](p["lam"], p["k"], p["W"], p["V0"])


def run(case):
    kind, p, opts = case
    api = _api()
    if kind == "point":
        res = api["solve"](_problem(api, p), fields=True, **opts)
        return _clean(res.to_json_dict()) | {"fields": _digest(res.fields.P, res.fields.U) if res.fields else None}
    if kind == "warm":
        out, previous = [], None
        for V0 in p["V0"]:
            res = api["solve"](_problem(api, p | {"V0": V0}), initial=previous, fields=True)
            out.append(_clean(res.to_json_dict()))
            previous = res
        return out
    if kind == "prony":
        w = 1.0 - p["k"]
        material = api["Material"](p["k"], weights=(0.3 * w, 0.7 * w), times=(0.1, 1.0))
        res = api["solve"](_problem(api, p), material=material)
        return _clean(res.to_json_dict())
    if kind == "hunter":
        res = api["solve_adhesionless"](p["k"], p["V0"], fields=True)
        d = res.to_json_dict()
        d.pop("method", None)  # renamed ("edges" -> "edge-fitted"); the numbers must not move
        return _clean(d) | {"fields": _digest(res.X, res.P)}
    curve = api["load_curve"](p["lam"], p["k"], p["V"], **opts)
    return _clean(curve.to_json_dict()) | {"arrays": _digest(*(curve.arrays()[n].astype(float)
                                                               for n in sorted(curve.arrays())))}


def label(case):
    kind, p, opts = case
    return f"{kind} " + " ".join(f"{k}={v}" for k, v in (p | opts).items())


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    group = parser.add_mutually_exclusive_group(required=True)
    group.add_argument("--save", metavar="JSON")
    group.add_argument("--compare", metavar="JSON")
    parser.add_argument("--jobs", type=int, default=os.cpu_count())
    args = parser.parse_args()
    with ProcessPoolExecutor(args.jobs) as pool:
        results = {label(c): r for c, r in zip(CASES, pool.map(run, CASES))}
    if args.save:
        with open(args.save, "w") as fh:
            json.dump(results, fh, indent=1)
        print(f"{len(results)} cases saved to {args.save}")
        return 0
    with open(args.compare) as fh:
        before = json.load(fh)
    changed = 0
    print(f"{'case':60s} {'F_T* / mu / W_po':>22s}  identical")
    for name, after in results.items():
        same = before.get(name) == after
        changed += not same
        head = after[-1] if isinstance(after, list) else after
        value = head.get("FT_star") or head.get("mu_R_over_a0") or head.get("W_pulloff") or head.get("reason")
        print(f"{name:60s} {str(value)[:22]:>22s}  {'yes' if same else 'NO'}")
        if not same:
            old = before.get(name)
            for key in sorted(set(after if isinstance(after, dict) else {}) | set(old or {})):
                if isinstance(after, dict) and (old or {}).get(key) != after.get(key):
                    print(f"    {key}: {(old or {}).get(key)!r} -> {after.get(key)!r}")
    print(f"{len(results) - changed} of {len(results)} identical")
    return 1 if changed else 0


if __name__ == "__main__":
    sys.exit(main())
