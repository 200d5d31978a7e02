"""The result of one adhesive rolling solve: scalars, diagnostics and (optionally) the fields."""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import ClassVar, Optional

import numpy as np

from .base import SolverResult


@dataclass
class Fields:
    """Nodal fields of the finest mesh: X, pressure P, deflection U, gap H, element widths."""

    X: np.ndarray
    P: np.ndarray
    U: np.ndarray
    H: np.ndarray
    widths: np.ndarray

    def as_dict(self):
        return {name: getattr(self, name) for name in ("X", "P", "U", "H", "widths")}


@dataclass(kw_only=True)
class SolveResult(SolverResult):
    """One steady rolling solution (the common attributes are :class:`~rollsweep.solvers.base.SolverResult`'s).

    Attributes
    ----------
    lam, k, W, V0, V : float
        Parameters; W is the load actually carried (the pull-off load when
        ``pulloff``), V = v tau/beta.
    FT_star, FT_star_moment : float
        F_T* = -(sqrt(pi)/2)(lam/sqrt|W|) int P dU/dX dX (eq. 14), and the same
        from the moment form (sqrt(pi)/2)(lam/sqrt|W|) int P X dX; both
        Richardson-extrapolated when the resolution is chosen automatically.
    Delta, H0 : float
        Approach and central gap H(0).
    x_trailing, x_leading : float
        Positions of the tensile-pressure peaks behind (X < 0) and ahead of the contact.
    x_trailing_gap, x_leading_gap : float or None
        Outermost points where H crosses 0 (P changes sign); None without contact.

    The float results of a case that did not converge are NaN (``order`` is
    None when no order was measured), as in the archive's table.
    P_max, P_min : float
    converged : bool
        Every Newton solve converged on the physical branch.
    accuracy_met : bool
        error_estimate <= tol * max(|FT_star|, atol/tol).
    iterations : int
        Newton iterations in total (continuation included).
    residual : float
        max |F_i| of the gap equations at the finest solution (units of H).
    N, L : int, float
        Elements and domain length of the finest mesh.
    error_estimate : float
        A posteriori estimate of |F_T* error|: the larger of the Richardson
        estimate (measured order) and |FT_star - FT_star_moment|.
    order : float or None
        Observed convergence order of F_T*.
    pulloff : bool
        The load is the pull-off load (minimum of W on the physical branch).
    W_error_estimate : float or None
        For pull-off cases, the estimated error of W (Richardson, as for F_T*).
    """

    def __repr__(self):
        head = f"lam={self.lam:g}, k={self.k:g}, W={_load_text(self)}, {_speed_text(self, '=', with_V=False)}"
        if not self.converged:
            return f"SolveResult({head}: not converged: {self.reason})"
        met = "" if self.accuracy_met else ", accuracy not met"
        return f"SolveResult({head}: FT_star={self.FT_star:.6g} +- {self.error_estimate:.2g}, N={self.N}{met})"

    def summary(self):
        """The text ``rollsweep solve`` prints: parameters, F_T* and its estimate, the contact, the cost."""
        head = f"lam = {self.lam:g}, k = {self.k:g}, W = {_load_text(self)}, {_speed_text(self, ' = ', with_V=True)}"
        if not self.converged:
            return f"{head}\nnot converged: {self.reason}"
        lines = [
            head,
            f"F_T*        = {self.FT_star:.6g} +- {self.error_estimate:.2g}"
            + (f" (order {self.order:.2f})" if self.order is not None else ""),
            f"F_T* moment = {self.FT_star_moment:.6g}",
            f"Delta = {self.Delta:.6g}, H(0) = {self.H0:.6g}",
            f"tensile peaks at X = {self.x_trailing:.5g} (trailing), {self.x_leading:.5g} (leading)",
        ]
        if self.x_trailing_gap is not None and self.x_leading_gap is not None:
            lines.append(f"compressive contact (H < 0) from X = {self.x_trailing_gap:.5g} to {self.x_leading_gap:.5g}")
        lines.append(f"N = {self.N}, L = {self.L:.4g}, {self.iterations} Newton iterations, {self.seconds:.3f} s"
                     + ("" if self.accuracy_met else f"; {self.reason}"))
        return "\n".join(lines)

    #: the scalar keys of ``rollsweep solve --json``, in order.
    JSON_KEYS: ClassVar[tuple] = (
        "lam", "k", "W", "V0", "V", "FT_star", "FT_star_moment", "Delta", "H0",
        "x_trailing", "x_leading", "x_trailing_gap", "x_leading_gap", "P_max", "P_min",
        "converged", "reason", "accuracy_met", "iterations", "residual", "N", "L", "error_estimate",
        "order", "seconds", "pulloff", "W_error_estimate",
    )

    lam: float
    k: float
    W: Optional[float]
    V0: float
    V: Optional[float]
    FT_star: Optional[float] = math.nan
    FT_star_moment: Optional[float] = math.nan
    Delta: Optional[float] = math.nan
    H0: Optional[float] = math.nan
    x_trailing: Optional[float] = math.nan
    x_leading: Optional[float] = math.nan
    x_trailing_gap: Optional[float] = math.nan
    x_leading_gap: Optional[float] = math.nan
    P_max: Optional[float] = math.nan
    P_min: Optional[float] = math.nan
    residual: Optional[float] = math.nan
    N: int = 0
    L: float = 0.0
    error_estimate: Optional[float] = math.nan
    order: Optional[float] = None
    pulloff: bool = False
    W_error_estimate: Optional[float] = math.nan
    fields: Optional[Fields] = field(default=None, repr=False)


def _speed_text(result, eq, with_V):
    """V0 (and, ``with_V``, V) as printed; a pull-off at a given V that was not found has V only."""
    if result.V is not None and math.isnan(result.V0):
        return f"V{eq}{result.V:.6g}"
    if with_V and result.V is not None:
        return f"V0{eq}{result.V0:g} (V{eq}{result.V:.4g})"
    return f"V0{eq}{result.V0:g}"


def _load_text(result):
    """W as printed: the number (marked when it is the pull-off load), or "pull-off" when not found."""
    if result.W is None:
        return "pull-off"
    return f"{result.W:.6g}" + (" (pull-off)" if result.pulloff else "")
