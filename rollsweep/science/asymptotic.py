"""Beyond the BEM's lam: the Persson-Brener estimate with alpha from the converged large-lam BEM.

The BEM resolves the cohesive zones up to lam = 100 (:data:`rollsweep.model.TABOR_MAX`);
real rubber has lam ~ 50-500.  As lam grows the cohesive zone shrinks
against the contact and the Persson-Brener crack picture (docs/model.md §6)
becomes the right one, with one number left to fix: the prefactor alpha of
the cut-off stress, sigma_c = alpha sigma0.  This module takes alpha from the
BEM where it has converged in lam (configs/alpha-lam.yaml, lam = 30 to 100)
and evaluates

    F_T* = (sqrt(pi)/(2 sqrt|W|)) (y - 1/y),   y = y(u) of eq. 17,   u = 4 pi^2 alpha^2 lam^2 V

(:func:`rollsweep.science.theory.friction_star`).  It is an estimate, not a
solve: its ``error_estimate`` is the largest deviation from the BEM measured
at lam = 30 to 100 over the same range of u (:data:`RELATIVE_ERROR_BY_U`,
``scripts/check_asymptotic.py``), and ``accuracy_met`` is None.  It is only
used when asked for (``rollsweep solve --asymptotic``, ``incline --asymptotic``).

Where it does not apply it refuses: at the pull-off load (the crack theory
has no pull-off of its own), and above :data:`V0_MAX`, where the BEM's
friction turns over at the bulk peak that the crack theory does not have.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from ..errors import InputError
from ..model import PULLOFF, check_k, check_load, check_tabor, check_V0
from ..solvers.base import SolverResult, guarded
from . import theory

#: alpha of the full Persson-Brener curve fitted (least squares in ln F_T*) to the BEM at lam = 100,
#: W = 0.1, k = 1e-3, over the 7 cases with 0.018 <= V0 <= V0_MAX that met the tolerance (rms 0.004;
#: configs/alpha-lam.yaml and scripts/check_asymptotic.py).  The exact alpha of the low-speed line is
#: 0.2580 there: one alpha cannot fit both regimes, which is most of the error below.
LARGE_LAM_ALPHA = 0.2362
#: the estimate refuses speeds above this: the BEM's friction peaks at V0 ~ 10-100 (the bulk
#: hysteresis of the contact), which the crack theory does not describe.
V0_MAX = 1.0
#: (u, relative error of F_T*), interpolated in ln u and constant beyond the ends: the largest |PB/BEM - 1|
#: measured per decade of u at lam = 30, 50 and 100, W = 0.1 and 1, k = 1e-3, V0 <= 1 (scripts/check_asymptotic.py:
#: 0.094 for u in [0.1, 1), 0.059 in [1, 10), at most 0.020 from 10 to 2.5e4), and at u -> 0 the measured
#: 0.163 of the low-speed slope against the relaxed solves' exact one.  The error at a fixed u falls as lam
#: grows (at u ~ 10: 0.013 at lam = 30, 0.009 at lam = 50), so above lam = 100 these bound it.
RELATIVE_ERROR_BY_U = ((0.1, 0.165), (1.0, 0.095), (10.0, 0.06), (100.0, 0.025))


@dataclass(kw_only=True)
class AsymptoticResult(SolverResult):
    """The Persson-Brener estimate of one case (module docstring).

    Attributes
    ----------
    lam, k, W, V0 : float
    FT_star : float
        F_T* of the crack theory with :attr:`alpha`.
    error_estimate : float
        Absolute: the relative error measured against the BEM at this u, times F_T*.
    alpha : float
        The prefactor used.
    u : float
        v/v0, the crack theory's speed (4 pi^2 alpha^2 lam^2 V).
    method : str
        ``"persson-brener"``, so that no table mixes it up with a BEM solve.
    """

    JSON_KEYS: ClassVar[tuple] = ("lam", "k", "W", "V0", "FT_star", "error_estimate", "alpha", "u", "method",
                                  "converged", "reason", "accuracy_met", "iterations", "seconds")

    lam: float
    k: float
    W: float
    V0: float
    FT_star: float = math.nan
    error_estimate: float = math.nan
    alpha: float = LARGE_LAM_ALPHA
    u: float = math.nan
    method: str = "persson-brener"
    accuracy_met: None = None

    def summary(self):
        """What ``rollsweep solve --asymptotic`` prints."""
        head = f"lam = {self.lam:g}, k = {self.k:g}, W = {self.W:g}, V0 = {self.V0:g}"
        if not self.converged:
            return f"{head}\nnot converged: {self.reason}"
        return (f"{head}\nF_T*        = {self.FT_star:.5g} +- {self.error_estimate:.2g} (Persson-Brener estimate, "
                f"alpha = {self.alpha:g}, u = v/v0 = {self.u:.4g}; not a BEM solve)\n{self.reason}")


def relative_error(u):
    """The measured relative error of the estimate at u (:data:`RELATIVE_ERROR_BY_U`, linear in ln u)."""
    us, errors = zip(*RELATIVE_ERROR_BY_U)
    return float(np.interp(math.log(max(u, 1e-300)), np.log(us), errors))


def persson_brener_estimate(tabor, k, load, V0, material=None, alpha=LARGE_LAM_ALPHA,
                            names=("lam", "k", "W", "V0")):
    """F_T* of the Persson-Brener crack theory at large lam (module docstring).

    Parameters
    ----------
    tabor, k, load, V0 : float
        lam > 0 (any: this is the route beyond the BEM's range), k in (0, 1], W != 0, 0 < V0 <= V0_MAX.
    material : Material, optional
        A Prony or power-law spectrum instead of the standard linear solid of k.
    alpha : float
        The cut-off stress prefactor (default: the converged large-lam BEM's).
    names : tuple of str
        How the caller spells lam, k, W and V0 in its errors.

    Returns
    -------
    AsymptoticResult
    """
    tabor, k, load = check_tabor(tabor, names[0], bem=False), check_k(k, names[1]), check_load(load, names[2])
    if load == PULLOFF:
        raise InputError(names[2], "the Persson-Brener estimate has no pull-off load of its own; give a load")
    V0 = check_V0(V0, names[3])
    if V0 > V0_MAX:
        raise InputError(names[3], f"the Persson-Brener estimate holds below the friction peak, V0 <= {V0_MAX:g}; "
                                   f"got {V0:g} (the BEM solves larger V0 up to lam = 100)")
    result = AsymptoticResult(lam=tabor, k=k, W=load, V0=V0, alpha=alpha)
    with guarded(result):
        result.u = float(theory.speed_ratio(V0, tabor, load, alpha))
        result.FT_star = float(theory.friction_star(V0, tabor, load, material if material is not None else k, alpha))
        result.error_estimate = relative_error(result.u) * result.FT_star
        result.iterations = 1
        result.converged = True
        result.reason = (f"an asymptotic estimate: error up to {relative_error(result.u):.1%} of F_T* at this u, "
                         "measured against the BEM at lam = 30 to 100")
    return result
