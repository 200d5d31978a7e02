"""The pull-off point found directly: the fold of W(Delta) by an extended (Moore-Spence) system.

Under displacement control the gap equations F(s, Delta) = 0 are regular at
the pull-off, and the load W(s) = lam w.P(s) has a minimum there.  Its slope
is dW/dDelta = q.phi with q = lam w P'(s) and phi = ds/dDelta solving
J phi = -dF/dDelta = -1.  The pull-off is therefore the solution of

    F(s, Delta) = 0,     J(s) phi + 1 = 0,     q(s).phi = 0

in the 2N + 1 unknowns (s, Delta, phi) (Moore and Spence's extended system
for a fold, written with the displacement-controlled tangent as the null
vector of the load-controlled bordered matrix).  Newton on it converges
quadratically, and each iteration costs one LU factorisation of J and four
solves with it: the block elimination below never forms the 2N + 1 matrix.
The second derivatives it needs are diagonal in s except for the kernel
term: d(J phi)/ds = diag(H'' phi) - (2 lam/pi) G diag(P'' phi).

At the solution the eliminated pivot r.b + q.f equals d^2W/dDelta^2, so a
converged fold with a positive pivot is a minimum of W(Delta) (the pull-off
under load control) and not a maximum.

Writing the null vector as phi = ds/dDelta fails where Delta turns at nearly
the same point as W (a near-cusp of the curve W(Delta)): J is then nearly
singular and phi huge.  :func:`solve_fold_arclength` writes it instead as the
null vector v = (v_s, v_Delta) of the load-controlled bordered matrix
[[J, 1], [q, 0]], normalised by l.v = 1, which stays regular there:

    F(s, Delta) = 0,     J v_s + v_Delta 1 = 0,     q.v_s = 0,     l.v = 1

in the 2N + 2 unknowns (s, Delta, v_s, v_Delta) (Moore and Spence's system for
the fold of the load-controlled equations).  Measured at lam = 63, k = 1e-3,
V = 5.29 on the solver's mesh (N = 1070): the smallest singular value of J
was 1.3e-7 and v_Delta 6e-5.  From that fold, for lam smaller by 2 and 3 %,
the Delta form diverged (also with 40 iterations) and the arclength form
converged in 19 and 24 iterations.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import linalg

from ..model import gap_from_logy, lj_pressure_d2logy
from ..timelimit import check_time_limit
from .equations import STEP_TOL, Constraint

#: Newton iterations on the extended system before it gives up (from a state on F = 0 near the fold it
#: converges quadratically in 3-6).
FOLD_MAX_ITER = 12
#: largest update of s in one iteration: the step along the tangent is a linear extrapolation, and from a start
#: far from the fold the full step leaves the solution manifold (Newton then diverges towards compression).
FOLD_MAX_STEP = 0.5
#: a state farther than this from the start (largest change of s) is another branch: the iteration gives up.
FOLD_MAX_TRAVEL = 3.0
#: Newton iterations of the arclength form (:func:`solve_fold_arclength`): near a cusp its basin is small and the
#: first iterations are damped (at lam = 63, k = 1e-3, V = 5.29: 14 from a tangent predictor 0.2 % away in lam,
#: 19 and 24 from the fold itself 2 and 3 % away; the continuation's secant predictor keeps it closer).
ARCLENGTH_MAX_ITER = 20


@dataclass
class FoldOutcome:
    """What one Newton solve of the extended system produced.

    Attributes
    ----------
    s, approach, load : the state at the fold, its Delta and W (the pull-off load on this mesh).
    tangent : ndarray
        The branch's direction in s there: phi = ds/dDelta (:func:`solve_fold`),
        or the s part of the null vector v (:func:`solve_fold_arclength`).
    curvature : float
        d^2W/dDelta^2 (:func:`solve_fold`), or d^2W/dsigma^2 along the branch
        with the arclength sigma scaled by l.v = 1 (:func:`solve_fold_arclength`),
        at the last iterate: > 0 at a load minimum.
    converged : bool
    iterations : int
    reason : str
    """

    s: np.ndarray
    approach: float
    load: float
    tangent: np.ndarray
    curvature: float
    converged: bool
    iterations: int
    reason: str = ""


def _hessian_action(system, vector, dH, d2P):
    """d(J(s) phi)/ds = diag(H'' phi) - (2 lam/pi) G diag(P'' phi), with H'' = H' for H = (e^s - 1)/(zeta lam)."""
    M = system.G * (-system.coupling * d2P * vector)[None, :]
    M[np.diag_indices_from(M)] += dH * vector
    return M


def solve_fold(system, s0, approach0, max_iter=FOLD_MAX_ITER, tol=STEP_TOL):
    """Newton on the extended system F = 0, J phi + 1 = 0, q.phi = 0 from (s0, Delta0).

    Parameters
    ----------
    system : BemSystem
        The discrete equations (one mesh, lam, V).
    s0, approach0 : ndarray, float
        A state near the fold; it need not solve F = 0.
    max_iter, tol : int, float
        As in :meth:`BemSystem.newton`: converged when the largest update of s
        is below ``tol`` (and that of Delta below ``tol`` (1 + |Delta|)).

    Returns
    -------
    FoldOutcome
        Not converged (with a reason) when Newton fails or ends on a maximum of W.

    Notes
    -----
    The updates of (s, Delta, phi) are scaled together so that no |ds|
    exceeds FOLD_MAX_STEP, and a state that has travelled more than
    FOLD_MAX_TRAVEL from the start ends the iteration.  Block elimination
    with the LU of J: ds = a + dDelta b, dphi = e + dDelta f, and dDelta from
    the last row.
    """
    s = np.array(s0, dtype=float)
    approach = float(approach0)
    phi = system.displacement_tangent(*system.residual(s, approach)[2:])  # J(s0)^-1 (-1)
    ones = np.ones(system.size)

    def newton_step(s, phi, F, dP, dH):
        linear = _Linearisation(system, s, phi, dP, dH)
        return linear.solve(F, linear.J @ phi + ones, float(linear.q @ phi))

    return _extended_newton(system, s, approach, phi, newton_step, lambda phi: phi, _DELTA_FORM, max_iter, tol)


class _Linearisation:
    """The extended system linearised at (s, phi): its Jacobian applied by block elimination (module docstring).

    For residuals (rF, rJ, rq) of the three blocks, :meth:`solve` returns the
    (ds, dDelta, dphi) of

        J ds + dDelta 1 = -rF,    M ds + J dphi = -rJ,    r.ds + q.dphi = -rq,

    with M = d(J phi)/ds and r = d(q.phi)/ds, and the pivot r.b + q.f
    (d^2W/dDelta^2 at a fold): ds = a + dDelta b, dphi = e + dDelta f.
    """

    def __init__(self, system, s, phi, dP, dH):
        d2P = lj_pressure_d2logy(np.exp(s))
        self.q = system.weights * dP
        self.r = system.weights * d2P * phi
        self.J = system.gap_jacobian(dP, dH)
        self.M = _hessian_action(system, phi, dH, d2P)
        self.lu = linalg.lu_factor(self.J, check_finite=False)
        self.b = linalg.lu_solve(self.lu, -np.ones(system.size), check_finite=False)
        self.f = linalg.lu_solve(self.lu, -(self.M @ self.b), check_finite=False)
        self.pivot = float(self.r @ self.b + self.q @ self.f)

    def solve(self, rF, rJ, rq):
        """(ds, dDelta, dphi, pivot) for the residuals; ZeroDivisionError on a degenerate pivot."""
        if self.pivot == 0.0 or not math.isfinite(self.pivot):
            raise ZeroDivisionError("degenerate fold")
        a = linalg.lu_solve(self.lu, -rF, check_finite=False)
        e = linalg.lu_solve(self.lu, -(rJ + self.M @ a), check_finite=False)
        dD = -float(rq + self.r @ a + self.q @ e) / self.pivot
        return a + dD * self.b, dD, e + dD * self.f, self.pivot


def solve_fold_arclength(system, s0, approach0, max_iter=ARCLENGTH_MAX_ITER, tol=STEP_TOL):
    """Newton on the arclength form of the extended system (module docstring) from (s0, Delta0).

    Parameters and stopping rule as :func:`solve_fold`.  The normalisation l
    is the unit tangent (phi, 1)/|(phi, 1)| of the displacement-controlled
    equations at the start, which points along the near-null vector of J
    where J is nearly singular, and the first v is l itself.

    Returns
    -------
    FoldOutcome
        ``tangent`` is v_s, ``curvature`` d^2W/dsigma^2 (l.v = 1).

    Notes
    -----
    Block elimination with the LU of K = [[J, 1], [l_s, l_Delta]], which is
    regular at the fold when l.v != 0: the update of (s, Delta) is
    x_p + mu t with K x_p = (-F, 0) and K t = (0, 1), that of v follows
    linearly in mu, and mu comes from the row of q.v_s, whose pivot is
    d^2W/dsigma^2.
    """
    s = np.array(s0, dtype=float)
    approach = float(approach0)
    try:
        phi = system.displacement_tangent(*system.residual(s, approach)[2:])
    except (linalg.LinAlgError, ValueError):
        return _failed(system, s, approach, np.zeros_like(s), math.nan, 0, "singular gap Jacobian")
    norm_row = np.append(phi, 1.0)
    norm_row /= np.linalg.norm(norm_row)

    def newton_step(s, v, F, dP, dH):
        linear = _ArclengthLinearisation(system, s, v, norm_row, dP, dH)
        dx, dv, curvature = linear.solve(F, linear.J @ v[:-1] + v[-1], float(linear.q @ v[:-1]),
                                         float(norm_row @ v) - 1.0)
        return dx[:-1], dx[-1], dv, curvature

    return _extended_newton(system, s, approach, norm_row.copy(), newton_step, lambda v: v[:-1], _ARCLENGTH_FORM,
                            max_iter, tol)


class _ArclengthLinearisation:
    """The arclength form of the extended system linearised at (s, v) (:func:`solve_fold_arclength`).

    For residuals (rF, rJ, rq, rl) of its four blocks, :meth:`solve` returns
    the (dx, dv, pivot) of

        J ds + dDelta 1 = -rF,    M ds + J dv_s + dv_Delta 1 = -rJ,
        r.ds + q.dv_s = -rq,      l.dv = -rl,

    with x = (s, Delta), M = d(J v_s)/ds and r = d(q.v_s)/ds.
    """

    def __init__(self, system, s, v, norm_row, dP, dH):
        n = system.size
        d2P = lj_pressure_d2logy(np.exp(s))
        self.q = system.weights * dP
        self.r = system.weights * d2P * v[:-1]
        self.J = system.gap_jacobian(dP, dH)
        self.M = _hessian_action(system, v[:-1], dH, d2P)
        K = np.empty((n + 1, n + 1))
        K[:n, :n] = self.J
        K[:n, n] = 1.0
        K[n] = norm_row
        self.lu = linalg.lu_factor(K, check_finite=False)
        self.t = self._solve(np.zeros(n), 1.0)  # the tangent of F = 0 with l.t = 1
        self.dv_t = self._solve(-(self.M @ self.t[:-1]), 0.0)
        self.pivot = float(self.r @ self.t[:-1] + self.q @ self.dv_t[:-1])

    def _solve(self, top, bottom):
        return linalg.lu_solve(self.lu, np.append(top, bottom), check_finite=False)

    def solve(self, rF, rJ, rq, rl):
        """(dx, dv, pivot) for the residuals; ZeroDivisionError on a degenerate pivot."""
        if self.pivot == 0.0 or not math.isfinite(self.pivot):
            raise ZeroDivisionError("degenerate fold")
        x_p = self._solve(-rF, 0.0)
        dv_p = self._solve(-(rJ + self.M @ x_p[:-1]), -rl)
        mu = -float(rq + self.r @ x_p[:-1] + self.q @ dv_p[:-1]) / self.pivot
        return x_p + mu * self.t, dv_p + mu * self.dv_t, self.pivot


def solve_fold_either(system, s0, approach0, max_iter=FOLD_MAX_ITER, arclength=True):
    """:func:`solve_fold`, and where it fails the arclength form from the same start (:func:`solve_fold_arclength`;
    not with ``arclength`` False).

    The Delta form stays first: where it converges the two agree, and it is
    the one the solver's measured folds were found with.  Its failures at a
    near-cusp cost one or two arclength solves (lam = 100, k = 1e-3, V0 = 1:
    the continuation along the fold, which had stalled at lam = 63.08 with
    the Delta form alone, went from lam = 10 to 100 in 13 steps).

    Returns
    -------
    FoldOutcome
        Its iterations count both solves.
    """
    direct = solve_fold(system, s0, approach0, max_iter=max_iter)
    if direct.converged or not arclength:
        return direct
    arc = solve_fold_arclength(system, s0, approach0)
    arc.iterations += direct.iterations
    if not arc.converged:
        arc.reason = f"{direct.reason}; arclength form: {arc.reason}"
    return arc


def fold_tabor_tangent(system, s, approach):
    """(ds/d ln lam, dDelta/d ln lam) along the fold of W at fixed V: the predictor of a continuation in lam.

    Differentiating the extended system in lam at a fold (F = 0, J phi + 1 = 0,
    q.phi = 0) gives the same linear system as a Newton step, with the
    residuals replaced by lam times their lam-derivatives.  With
    H = (e^s - 1)/(zeta lam), H' = e^s/(zeta lam), the coupling 2 lam/pi and
    q = lam w P' (G and V do not depend on lam):

        lam dF/dlam        = -H - U,
        lam d(J phi)/dlam  = -H' phi - (2 lam/pi) G (P' phi),
        lam d(q.phi)/dlam  = q.phi (= 0 at the fold).

    Parameters
    ----------
    system : BemSystem
    s, approach : ndarray, float
        A fold on this system (:func:`solve_fold`).

    Returns
    -------
    (ndarray, float)
        The tangent; a state at lam e^t is predicted as (s + t ds, Delta + t dDelta).

    Raises
    ------
    numpy.linalg.LinAlgError, ZeroDivisionError
        A singular J or a degenerate fold.
    """
    _, _, dP, dH = system.residual(s, approach)
    H, _ = gap_from_logy(s, system.tabor)
    phi = system.displacement_tangent(dP, dH)
    linear = _Linearisation(system, s, phi, dP, dH)
    rF = -H - system.deflection(s)
    rJ = -dH * phi - system.coupling * (system.G @ (dP * phi))
    ds, dD, _, _ = linear.solve(rF, rJ, float(linear.q @ phi))
    return ds, dD


def fold_near(system, s0, approach0, max_iter=FOLD_MAX_ITER, arclength=True):
    """The fold of W nearest a guess: the extended system from the guess itself, else from F = 0 at its Delta.

    A guess carried over from a neighbouring mesh or V (a Richardson level, an
    iterate of the secant on V) is close to the fold, and the extended system
    converges from it in 2-7 iterations; the displacement-controlled solve at
    the guess's Delta often fails there, because at a sharp fold (d^2W/dDelta^2
    ~ 1e5 at lam = 8, k = 1e-3, V0 = 1) the new mesh's branch turns back in
    Delta just short of it (measured on the 35 fold searches of that case: 20
    failed from F = 0 at the guess's Delta, 5 from the guess itself, all of
    them steps in lam by 1.6).  A guess far from F = 0 (a gap residual of order
    10 at a step in lam without a predictor) makes the extended system wander;
    the displacement-controlled solve is robust there, and from its solution
    the extended system converges quadratically.

    Each solve of the extended system is :func:`solve_fold_either`: the Delta
    form, then (with ``arclength``) the arclength one.

    Returns
    -------
    FoldOutcome
        Its iterations count every solve tried.
    """
    direct = solve_fold_either(system, s0, approach0, max_iter=max_iter, arclength=arclength)
    if direct.converged:
        return direct
    start = system.newton(s0, approach0, Constraint.displacement_control(approach0))
    if not start.converged:
        return FoldOutcome(start.s, start.approach, start.load, np.zeros_like(start.s), math.nan, False,
                           direct.iterations + start.iterations, f"no state at the guess's approach: {start.reason}")
    out = solve_fold_either(system, start.s, start.approach, max_iter=max_iter, arclength=arclength)
    out.iterations += direct.iterations + start.iterations
    return out


@dataclass(frozen=True)
class _FormWording:
    """How the failures of one form of the extended system read in a FoldOutcome's reason."""

    singular: str
    degenerate: str
    maximum: str
    solver: str


_DELTA_FORM = _FormWording("singular gap Jacobian", "degenerate fold (d2W/dDelta2 = 0)",
                           "the fold found is a maximum of W(Delta)", "fold Newton")
_ARCLENGTH_FORM = _FormWording("singular bordered Jacobian", "degenerate fold (d2W/dsigma2 = 0)",
                               "the fold found is a maximum of W", "arclength fold Newton")


def _extended_newton(system, s, approach, extra, newton_step, tangent_of, wording, max_iter, tol):
    """The Newton iteration shared by both forms of the extended system (:func:`solve_fold`,
    :func:`solve_fold_arclength`) from (s, Delta) and the extra unknowns ``extra`` (phi, or v).

    ``newton_step(s, extra, F, dP, dH)`` returns (ds, dDelta, dextra, pivot) or raises LinAlgError /
    ValueError (a singular matrix) or ZeroDivisionError (a degenerate pivot); ``tangent_of(extra)`` is the
    FoldOutcome's tangent.  The updates are scaled together so that no |ds| exceeds FOLD_MAX_STEP, a state
    farther than FOLD_MAX_TRAVEL from the start ends the iteration, and a converged fold with a pivot <= 0
    (a maximum of W) is refused.
    """
    start = s.copy()
    curvature = math.nan
    step = math.inf
    for it in range(1, max_iter + 1):
        check_time_limit()
        F, _, dP, dH = system.residual(s, approach)
        try:
            ds, dD, dextra, curvature = newton_step(s, extra, F, dP, dH)
        except (linalg.LinAlgError, ValueError):
            return _failed(system, s, approach, tangent_of(extra), curvature, it, wording.singular)
        except ZeroDivisionError:
            return _failed(system, s, approach, tangent_of(extra), curvature, it, wording.degenerate)
        if not (np.all(np.isfinite(ds)) and math.isfinite(dD) and np.all(np.isfinite(dextra))):
            return _failed(system, s, approach, tangent_of(extra), curvature, it, "non-finite Newton step")
        step = float(np.max(np.abs(ds)))
        alpha = min(1.0, FOLD_MAX_STEP / step) if step > 0 else 1.0
        s, approach, extra = s + alpha * ds, approach + alpha * dD, extra + alpha * dextra
        if np.max(np.abs(s - start)) > FOLD_MAX_TRAVEL:
            return _failed(system, s, approach, tangent_of(extra), curvature, it, "the extended system left the branch")
        if step < tol and abs(dD) < tol * (1.0 + abs(approach)):
            if curvature <= 0.0:
                return _failed(system, s, approach, tangent_of(extra), curvature, it, wording.maximum)
            return FoldOutcome(s, approach, system.load(s), tangent_of(extra), curvature, True, it)
    return _failed(system, s, approach, tangent_of(extra), curvature, max_iter,
                   f"{wording.solver} did not converge in {max_iter} iterations (last |ds| = {step:.2e})")


def _failed(system, s, approach, phi, curvature, iterations, reason):
    return FoldOutcome(s, approach, system.load(s), phi, curvature, False, iterations, reason)
