"""The discrete BEM equations and Newton's method on them (docs/model.md §4).

Unknowns are s_i = ln(h_i/eps) = ln(1 + zeta lam H_i) at the element midpoints,
which keeps 1 + zeta lam H > 0 by construction and tames the stiff repulsive
wall of the Lennard-Jones law, plus the approach Delta.  The N gap equations

    F_i = H_i + Delta - X_i^2/2 - (2 lam/pi) sum_j G_ij P(H_j) = 0

are closed by one scalar constraint

    a (W(s) - W*) + b (Delta - Delta*) = 0,     W(s) = lam sum_j w_j P_j,

which is load control (a, b) = (1, 0), displacement control (0, 1), or the
pseudo-arclength condition of a continuation step.  The bordered Jacobian is
dense and small (graded meshes keep N in the hundreds), so it is factorised
with LAPACK; once Newton's updates are small the factorisation is kept for
the last iterations (chord steps), which then cost one residual each.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional

import numpy as np
from scipy import linalg

from ..model import gap_from_logy, lj_pressure, lj_pressure_dlogy
from ..timelimit import check_time_limit
from .kernel import influence_matrices, uniform_influence_matrices
from .materials import Material

#: Newton stops when the largest update of s = ln(h/eps) is below this.
STEP_TOL = 1e-10
#: Largest allowed update of s in one iteration (a factor e^1.5 on the gap).
MAX_LOG_STEP = 1.5
#: Once an update is below this, the next ones reuse its factorised Jacobian (chord steps) ...
CHORD_STEP = 1e-3
#: ... for as long as each shrinks the update by at least this factor.
CHORD_CONTRACTION = 0.1
#: a system within this of another's V in ln V may be made from that one's influence matrices and their
#: derivatives in ln V, to first order (:meth:`BemSystem.at_nearby_speed`): the terms left out are of the order of
#: its square, 1e-12 of the matrices
LINEAR_SPEED_STEP = 1e-6


@dataclass
class Constraint:
    """a (W - load) + b (Delta - approach) + row.(s - state) = 0 (the last term only when ``row`` is given: the
    pseudo-arclength condition with the state in the arclength, :func:`rollsweep.bem.continuation.follow_curve`)."""

    a: float
    b: float
    load: float = 0.0
    approach: float = 0.0
    row: Optional[np.ndarray] = None
    state: Optional[np.ndarray] = None

    def value(self, W, approach, s):
        """The constraint's residual at (s, Delta) with load W."""
        g = self.a * (W - self.load) + self.b * (approach - self.approach)
        return g if self.row is None else g + float(self.row @ (s - self.state))

    @classmethod
    def load_control(cls, load):
        return cls(1.0, 0.0, load=load)

    @classmethod
    def displacement_control(cls, approach):
        return cls(0.0, 1.0, approach=approach)


@dataclass
class NewtonOutcome:
    """What one Newton solve produced."""

    s: np.ndarray
    approach: float
    load: float
    converged: bool
    iterations: int
    step: float
    reason: str = ""
    #: sign of the determinant of the bordered Jacobian at the last iterate; under
    #: load control det B > 0 marks the physical branch (see :meth:`BemSystem.newton`).
    det_sign: int = 0


class BemSystem:
    """Discrete equations of one (lam, material, V) on one mesh.

    Parameters
    ----------
    mesh : Mesh
    tabor : float
        Maugis-Tabor parameter lam.
    material : Material
    speed : float
        V = v tau / beta.
    matrices : (G, D), optional
        Influence matrices of this mesh, material and speed, already built
        (they do not depend on lam).
    speed_derivative : bool
        Also build the matrices' derivatives in ln V (:attr:`speed_derivatives`), for
        :meth:`at_nearby_speed`.
    """

    def __init__(self, mesh, tabor, material, speed, matrices=None, speed_derivative=False):
        self.mesh = mesh
        self.tabor = float(tabor)
        self.material = material if isinstance(material, Material) else Material(material)
        self.speed = float(speed)
        self.coupling = 2.0 * self.tabor / math.pi
        self.rigid_gap = 0.5 * mesh.nodes ** 2
        self.weights = self.tabor * mesh.widths
        #: (dG/d ln V, dD/d ln V), or None
        self.speed_derivatives = None
        if speed_derivative:
            self.G, self.D, *self.speed_derivatives = influence_matrices(mesh.nodes, mesh.boundaries,
                                                                         self.material, self.speed, True)
        elif matrices is not None:
            self.G, self.D = matrices
        elif mesh.uniform:
            self.G, self.D = uniform_influence_matrices(mesh.size, 0.5 * mesh.widths[0], self.material,
                                                        self.speed)
        else:
            self.G, self.D = influence_matrices(mesh.nodes, mesh.boundaries, self.material, self.speed)

    @property
    def size(self):
        return self.mesh.size

    def at_nearby_speed(self, speed):
        """This system at V = ``speed``, its influence matrices G + d dG/d ln V and D + d dD/d ln V with
        d = ln(``speed``/V) (:func:`rollsweep.bem.kernel.influence_matrices`), and the same derivatives; None
        when they were not built or |d| exceeds LINEAR_SPEED_STEP.

        A round on V that moves it by 1e-8 (as the last ones of a pull-off's search do) then costs no assembly
        of the matrices, which is most of a solve's time on a fine mesh."""
        if self.speed_derivatives is None:
            return None
        d = math.log(speed / self.speed)
        if abs(d) > LINEAR_SPEED_STEP:
            return None
        dG, dD = self.speed_derivatives
        system = BemSystem(self.mesh, self.tabor, self.material, speed, (self.G + d * dG, self.D + d * dD))
        system.speed_derivatives = self.speed_derivatives
        return system

    def pressure(self, s):
        return lj_pressure(np.exp(s))

    def load(self, s):
        """W = lam sum_j w_j P_j."""
        return float(self.weights @ self.pressure(s))

    def deflection(self, s):
        """U = (2 lam/pi) G P."""
        return self.coupling * (self.G @ self.pressure(s))

    def residual(self, s, approach):
        """Gap residual F(s, Delta) and the pieces of its Jacobian."""
        y = np.exp(s)
        P = lj_pressure(y)
        dP = lj_pressure_dlogy(y)
        H, dH = gap_from_logy(s, self.tabor)
        F = H + approach - self.rigid_gap - self.coupling * (self.G @ P)
        return F, P, dP, dH

    def gap_jacobian(self, dP, dH, out=None):
        """J = dF/ds = diag(dH/ds) - (2 lam/pi) G diag(dP/ds) (into ``out`` if given)."""
        n = self.size
        J = np.multiply(self.G, (-self.coupling * dP)[None, :], out=out)
        J[np.arange(n), np.arange(n)] += dH
        return J

    def bordered_matrix(self, dP, dH, constraint):
        """[[J, 1], [a lam w.P', b]] with J from :meth:`gap_jacobian`."""
        n = self.size
        A = np.empty((n + 1, n + 1))
        self.gap_jacobian(dP, dH, out=A[:n, :n])
        A[:n, n] = 1.0
        A[n, :n] = constraint.a * self.weights * dP
        if constraint.row is not None:
            A[n, :n] += constraint.row
        A[n, n] = constraint.b
        return A

    def newton(self, s0, approach0, constraint, max_iter=40, tol=STEP_TOL, chord=True, patience=0):
        """Solve F = 0 with the given constraint from (s0, Delta0).

        Globalisation: the update of s is scaled so that no |ds| exceeds
        MAX_LOG_STEP (a bounded change of every gap).  A backtracking line
        search on the residual norm was tried and rejected: on coarse meshes
        it steered Newton to other (unstable) discrete solutions than the
        plain capped step, and the continuation already keeps Newton close.
        The iteration fails with a reason when it does not converge within
        max_iter or produces non-finite values.  Once an update is below
        CHORD_STEP the Jacobian is frozen (chord steps, linear convergence with
        a rate of the order of that update) for as long as each update shrinks
        by CHORD_CONTRACTION; the tolerance on the final update is unchanged
        (``chord=False``: plain Newton, a fresh factorisation every iteration).
        With ``patience`` an iteration still converging at max_iter (its update
        below CHORD_STEP) gets up to that many more plain Newton steps: at large
        lam, on fine meshes, the last digits can take a few more than max_iter
        (the solver's load-controlled solves use it; searches that probe past
        a fold, where a failure is the expected answer, do not).

        The outcome carries the sign of det B of the bordered matrix.  Under
        load control det B = det J dW/dDelta; unlike dW/dDelta or det J alone
        it does not depend on the datum of the deflection (an additive constant
        c W in U, which the viscoelastic kernel carries and which shears the
        W(Delta) curve), and it changes sign exactly at the folds of W such as
        the pull-off point: det B < 0 on the separated branch, > 0 on the
        physical branch reached by unloading from compression.
        """
        s = np.array(s0, dtype=float)
        approach = float(approach0)
        n = self.size
        step = math.inf
        factors = None
        it = 0
        while it < max_iter or (it < max_iter + patience and step < CHORD_STEP):
            it += 1
            check_time_limit()
            F, P, dP, dH = self.residual(s, approach)
            W = float(self.weights @ P)
            g = constraint.value(W, approach, s)
            rhs = -np.append(F, g)
            frozen = chord and it <= max_iter and factors is not None and step < CHORD_STEP
            try:
                if not frozen:
                    factors = linalg.lu_factor(self.bordered_matrix(dP, dH, constraint), check_finite=False)
                delta = linalg.lu_solve(factors, rhs, check_finite=False)
            except (linalg.LinAlgError, ValueError):
                return NewtonOutcome(s, approach, W, False, it, step, "singular Jacobian")
            if not np.all(np.isfinite(delta)):
                return NewtonOutcome(s, approach, W, False, it, step, "non-finite Newton step")
            ds, dD = delta[:n], delta[n]
            previous, step = step, float(np.max(np.abs(ds)))
            if frozen and step > CHORD_CONTRACTION * previous:
                factors = None  # the frozen Jacobian has stopped contracting: refactorise next time
            if step < tol and abs(dD) < tol * (1.0 + abs(approach)):
                s, approach = s + ds, approach + dD
                return NewtonOutcome(s, approach, self.load(s), True, it, step, det_sign=_det_sign(*factors)
                                     if factors is not None else self._det_sign_at(s, approach, constraint))
            alpha = min(1.0, MAX_LOG_STEP / step) if step > 0 else 1.0
            s, approach = s + alpha * ds, approach + alpha * dD
        return NewtonOutcome(s, approach, self.load(s), False, it, step,
                             f"Newton did not converge in {it} iterations (last |ds| = {step:.2e})")

    def stable_under_load(self, s, approach):
        """True when load control is stable at (s, Delta): det B > 0 (the physical branch, :meth:`newton`)."""
        return self._det_sign_at(s, approach, Constraint.load_control(self.load(s))) > 0

    def _det_sign_at(self, s, approach, constraint):
        _, _, dP, dH = self.residual(s, approach)
        return _det_sign(*linalg.lu_factor(self.bordered_matrix(dP, dH, constraint), check_finite=False))

    def tangent(self, s, approach, direction=None, metric=None):
        """Unit tangent (dDelta, dW) of the W(Delta) curve and ds along it.

        Solves the bordered system with the previous tangent as constraint row,
        which stays regular at folds of Delta and of W.  ``direction`` is the
        previous (tDelta, tW); the new tangent is oriented along it.

        With ``metric`` (weights m_i of the state) the arclength also counts
        the state, dsigma^2 = dDelta^2 + dW^2 + sum m_i ds_i^2, and
        ``direction`` may be (tDelta, tW, ds): that stays regular where Delta and W
        turn together (a cusp of the projection onto the (Delta, W) plane),
        where the unit (dDelta, dW) tangent needs an unbounded ds.
        """
        F, P, dP, dH = self.residual(s, approach)
        tD, tW = direction[:2] if direction is not None else (1.0, 0.0)
        row = metric * direction[2] if metric is not None and direction is not None and len(direction) > 2 else None
        A = self.bordered_matrix(dP, dH, Constraint(tW, tD, row=row))
        rhs = np.zeros(self.size + 1)
        rhs[-1] = 1.0
        sol = linalg.solve(A, rhs, check_finite=False)
        ds, dD = sol[:-1], sol[-1]
        dW = float(self.weights @ (dP * ds))
        norm = math.sqrt(dD ** 2 + dW ** 2 + (float(metric @ ds ** 2) if metric is not None else 0.0))
        return ds / norm, dD / norm, dW / norm

    def displacement_tangent(self, dP, dH):
        """phi = ds/dDelta of the displacement-controlled equations, J phi = -1 (dP, dH from :meth:`residual`)."""
        return linalg.solve(self.gap_jacobian(dP, dH), -np.ones(self.size), check_finite=False)

    def load_slope(self, s, approach):
        """dW/dDelta of a displacement-controlled solution: -lam w.P' J^-1 1."""
        _, _, dP, dH = self.residual(s, approach)
        return float(self.weights @ (dP * self.displacement_tangent(dP, dH)))


def _det_sign(lu, piv):
    """Sign of det A from its LU factorisation (scipy.linalg.lu_factor)."""
    swaps = int(np.count_nonzero(piv != np.arange(piv.size)))
    return int(np.prod(np.sign(np.diag(lu)))) * (-1 if swaps % 2 else 1)
