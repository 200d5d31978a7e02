"""Adhesion-free steady rolling on the viscoelastic half-plane (Hunter 1961): bulk dissipation only.

A rigid cylinder rolls on the standard linear solid (or a Prony material) with
hard, frictionless contact and no adhesion.  In units of the relaxed Hertz
half-width a0 (lengths), a0^2/R (deflections) and E0* a0/R (pressure) the
problem has no load parameter left:

    gap     h(xi) = -Delta + xi^2/2 + (2/pi) int K(xi - eta) q(eta) d eta >= 0,
    q >= 0, q h = 0,  int q d xi = pi/4   (w = pi a0^2 E0*/(4R), Hertz),

with the kernel K of docs/model.md §3 at the speed V0 = v tau/a0.  The
friction coefficient follows as mu R/a0 = -(4/pi) int q du/dxi d xi, or from the
moment of the pressure, (4/pi) int q xi d xi (equal in the continuum because
h' = 0 where q > 0), and equals F_T*/W of the adhesive problem at large W.

Two methods, the first preferred:

* ``edge-fitted``: the contact is one interval [a, b], meshed exactly; on it h = 0
  and the load fix q and Delta, and (a, b) are found by a root solve making
  the inverse-square-root part of q vanish at both ends (zero stress
  intensity: a smooth punch with no adhesion cannot pull).  The answer is
  accepted only if q >= 0 on the interval and h >= 0 outside; it converges
  smoothly (order about 2), so Richardson extrapolation over meshes refined
  by 2 gives the answer and its error estimate.
* ``active set`` (the fallback): on a uniform mesh over the contact found on a
  coarse mesh (plus a margin), solve with h = 0 on a set of elements, drop
  elements with q < 0, add elements with h < 0, repeat.  The edges move by
  whole elements, so the convergence in N is irregular (0.1-1% at V0 ~ 0.1-1
  for small k); ``accuracy_met`` says when the estimate misses ``tol``.

Limits: V0 -> 0 is the relaxed Hertz contact (a/a0 = 1, no friction);
V0 -> inf the instantaneous one (a/a0 = sqrt k, no friction).
"""
from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from typing import ClassVar, Optional

import numpy as np
from scipy import linalg, special

from ..bem.kernel import influence_matrices, uniform_influence_matrices
from ..bem.materials import Material
from ..bem.mesh import uniform_mesh
from ..errors import InputError, NumericalFailure
from ..model import check_k, check_V0
from ..timelimit import check_time_limit
from .base import SolverResult, guarded, settings_from
from .richardson import RestartFiner, estimate_with_check, extrapolate, refine

#: half-length of the coarse search domain, in units of a0.
SEARCH_HALF_LENGTH = 1.6
#: finer search meshes (elements, half-length) for contacts narrower than MIN_SEARCH_ELEMENTS elements.
FINE_SEARCH = ((1600, 0.6), (1600, 0.15))
MIN_SEARCH_ELEMENTS = 20
#: elements of the coarse search mesh and of the first Richardson level.
SEARCH_ELEMENTS = 400
FIRST_ELEMENTS = 100
#: the refined domain extends the contact by this fraction of its width on each side.
MARGIN = 0.15
#: finest mesh allowed.
MAX_ELEMENTS = 1600
#: the load integral int q d xi of the Hertz contact of half-width a0.
LOAD = math.pi / 4.0

#: an edge-fitted pressure may dip this far below 0 (relative) in its end elements (the fit of the
#: end behaviour from two elements), no further; measured -3e-3 on the coarsest level at V0 = 1.
NEGATIVE_PRESSURE = 1e-2
#: elements of the first edge-fitted level, and of the finest.
EDGE_FIRST_ELEMENTS = 64
EDGE_MAX_ELEMENTS = 2048


class ContactFailure(NumericalFailure):
    """The hard-contact interval could not be found on a mesh (carries the reason)."""


@dataclass(kw_only=True)
class AdhesionlessResult(SolverResult):
    """An adhesion-free rolling solution (lengths over a0).

    Attributes
    ----------
    k, V0 : float
        The case.
    mu_R_over_a0, mu_R_over_a0_moment : float
        Friction coefficient times R/a0, from -int q du/dxi and from the pressure's
        moment (Richardson-extrapolated).
    half_width, offset : float
        (x_leading - x_trailing)/2 and (x_leading + x_trailing)/2: contact half-width
        a/a0 and the shift of its centre towards the leading edge (+xi).
    x_trailing, x_leading : float
        The ends of the contact interval (Richardson-extrapolated).
    Delta : float
        Approach (over a0^2/R) on the finest mesh.
    error_estimate, order : float
        Of mu R/a0 (:func:`rollsweep.solvers.richardson.estimate_with_check`).
    N : int
        Elements of the finest mesh.
    method : str
        ``"edge-fitted"`` or ``"active set"`` (module docstring).
    X, P : array, optional
        Nodes and pressure of the finest mesh (with ``fields=True``).
    """

    JSON_KEYS: ClassVar[tuple] = (
        "k", "V0", "mu_R_over_a0", "mu_R_over_a0_moment", "half_width", "offset", "x_trailing", "x_leading",
        "Delta", "converged", "reason", "accuracy_met", "error_estimate", "order", "N", "iterations", "seconds",
        "method")

    k: float
    V0: float
    mu_R_over_a0: Optional[float] = None
    mu_R_over_a0_moment: Optional[float] = None
    half_width: Optional[float] = None
    offset: Optional[float] = None
    x_trailing: Optional[float] = None
    x_leading: Optional[float] = None
    Delta: Optional[float] = None
    error_estimate: Optional[float] = None
    order: Optional[float] = None
    N: int = 0
    method: str = ""
    X: Optional[np.ndarray] = None
    P: Optional[np.ndarray] = None


@dataclass
class ContactState:
    """The solution on one mesh."""

    q: np.ndarray
    Delta: float
    active: np.ndarray
    """Indices of the contact elements."""
    iterations: int
    mu: float
    mu_moment: float
    x_trailing: float
    x_leading: float


def _contact_pressure(G, x, w):
    """q and Delta with h = 0 at the nodes ``x`` and int q = pi/4 (G the deflection matrix, 2/pi included)."""
    n = x.size
    A = np.zeros((n + 1, n + 1))
    A[:n, :n] = G
    A[:n, n] = -1.0
    A[n, :n] = w
    sol = linalg.solve(A, np.concatenate([-0.5 * x ** 2, [LOAD]]))
    return sol[:n], float(sol[n])


def _friction(q, x, w, D):
    """mu R/a0 from -(4/pi) int q du/dxi and from the moment (4/pi) int q xi (D the slope matrix, 2/pi included)."""
    return -(4.0 / math.pi) * float(np.sum(w * q * (D @ q))), (4.0 / math.pi) * float(np.sum(w * q * x))


def contact_on_mesh(mesh, material, V0, guess=None, max_iterations=2000):
    """Solve the hard-contact problem on one mesh by moving the ends of the contact interval.

    The contact of a smooth cylinder is one interval of elements [i, j].  On
    it, h = 0 and the load fix q and Delta (a dense linear solve); then an end
    whose pressure is negative recedes past its negative elements, or, if
    none is, an end whose neighbours penetrate (h < 0) advances over them.
    A configuration seen before makes the next move a single element, so the
    iteration cannot cycle.  ``guess`` is a starting (x_trailing, x_leading).
    """
    G, D = influence_matrices(mesh.nodes, mesh.boundaries, material, V0)
    G *= 2.0 / math.pi
    D *= 2.0 / math.pi
    x, w = mesh.nodes, mesh.widths
    n_el = x.size
    lo, hi = guess if guess is not None else (-1.0, 1.0)
    i = int(np.clip(np.searchsorted(x, lo), 0, n_el - 3))
    j = int(np.clip(np.searchsorted(x, hi) - 1, i + 2, n_el - 1))
    seen = set()
    for iteration in range(1, max_iterations + 1):
        check_time_limit()
        idx = np.arange(i, j + 1)
        q = np.zeros_like(x)
        q[idx], Delta = _contact_pressure(G[i:j + 1, i:j + 1], x[idx], w[idx])
        gap = -Delta + 0.5 * x ** 2 + G @ q
        single = (i, j) in seen
        seen.add((i, j))
        step = _end_moves(q, gap, i, j, single)
        if step is None:
            return ContactState(q, Delta, idx, iteration, *_friction(q, x, w, D),
                                _edge(x[i], q[i], x[i + 1], q[i + 1], mesh.boundaries[i]),
                                _edge(x[j], q[j], x[j - 1], q[j - 1], mesh.boundaries[j + 1]))
        i, j = step
        if j - i < 2:
            raise ContactFailure("the contact shrank to fewer than 3 elements: refine the mesh")
        if i < 0 or j >= n_el:
            raise ContactFailure("the contact reached the end of the domain")
    raise ContactFailure(f"the contact interval did not settle in {max_iterations} iterations")


def _edge(x1, q1, x2, q2, fallback):
    """Where q vanishes, from the end element (x1, q1) and its neighbour, as q^2 linear in x.

    Near the edge of a smooth contact the pressure goes as the square root of
    the distance; the estimate is kept within one element of x1.
    """
    if not (q2 > q1 > 0):
        return float(fallback)
    shift = (x2 - x1) * q1 * q1 / (q2 * q2 - q1 * q1)
    limit = abs(x2 - x1)
    return float(x1 - math.copysign(min(abs(shift), limit), x2 - x1))


def _end_moves(q, gap, i, j, single):
    """The next interval [i, j], or None when q >= 0 on it and h >= 0 outside."""
    tol = 1e-13 * max(1.0, float(np.max(np.abs(q))))
    left_recede = _run_length(q[i:j + 1] < -tol)
    right_recede = _run_length((q[i:j + 1] < -tol)[::-1])
    if left_recede or right_recede:
        if single:
            return (i + 1, j) if left_recede else (i, j - 1)
        cap = max(1, (j - i) // 4)  # never jump over most of the contact at once
        return i + min(left_recede, cap), j - min(right_recede, cap)
    gap_tol = 1e-12 * max(1.0, float(np.max(np.abs(gap))))
    left_advance = _run_length((gap[:i] < -gap_tol)[::-1])
    right_advance = _run_length(gap[j + 1:] < -gap_tol)
    if left_advance or right_advance:
        if single:
            return (i - 1, j) if left_advance else (i, j + 1)
        cap = max(1, (j - i) // 4)
        return i - min(left_advance, cap), j + min(right_advance, cap)
    return None


def _run_length(mask):
    """How many leading entries of ``mask`` are True."""
    off = np.flatnonzero(~mask)
    return int(off[0]) if off.size else int(mask.size)


def _interval_state(a, b, n, material, V0):
    """q, Delta and the friction with contact on exactly [a, b] (n equal elements)."""
    mesh = uniform_mesh(n, b - a, centre=0.5 * (a + b))
    G, D = uniform_influence_matrices(n, 0.5 * (b - a) / n, material, V0)  # Toeplitz: O(n) kernel values
    x, w = mesh.nodes, mesh.widths
    q, Delta = _contact_pressure((2.0 / math.pi) * G, x, w)
    return mesh, ContactState(q, Delta, np.arange(n), 1, *_friction(q, x, w, (2.0 / math.pi) * D), float(a), float(b))


def _end_intensities(q, h):
    """The coefficients A of q ~ A/sqrt(d) + B sqrt(d) at both ends, from the two end elements (d = h/2, 3h/2)."""
    d1, d2 = 0.5 * h, 1.5 * h
    M = np.array([[d1 ** -0.5, d1 ** 0.5], [d2 ** -0.5, d2 ** 0.5]])
    return np.array([np.linalg.solve(M, q[:2])[0], np.linalg.solve(M, q[::-1][:2])[0]])


def _edge_fitted(material, V0, n, guess):
    """(mesh, state) of the contact interval whose ends carry no stress intensity; None if not admissible."""
    from scipy import optimize

    evaluations = [0]

    def intensities(ends):
        a, b = ends
        if not b - a > 1e-6:
            return np.array([1.0, 1.0])
        _, state = _interval_state(a, b, n, material, V0)
        evaluations[0] += 1
        return _end_intensities(state.q, (b - a) / n) / math.sqrt(b - a)

    root = optimize.root(intensities, guess, method="hybr", options={"xtol": 1e-12})
    if not root.success:
        return None
    a, b = root.x
    mesh, state = _interval_state(a, b, n, material, V0)
    state.iterations = evaluations[0]
    scale = float(np.max(np.abs(state.q)))
    if state.q.min() < -NEGATIVE_PRESSURE * scale:
        return None
    width = b - a
    outside = np.concatenate([a - width * np.geomspace(1e-3, 0.5, 40), b + width * np.geomspace(1e-3, 0.5, 40)])
    G, _ = influence_matrices(outside, mesh.boundaries, material, V0)
    gap = -state.Delta + 0.5 * outside ** 2 + (2.0 / math.pi) * G @ state.q
    if gap.min() < -1e-9 * max(1.0, abs(state.Delta)):
        return None
    return mesh, state


class _NotApplicable(Exception):
    """The edge-fitted interval is not admissible at this resolution (the active set takes over)."""


def _edge_fitted_levels(material, V0, guess, settings):
    """Richardson levels of the edge-fitted solution, or None when the method does not apply."""
    first_guess = guess

    def solve_elements(n, levels):
        found = _edge_fitted(material, V0, n, (levels[-1][0].x_trailing, levels[-1][0].x_leading) if levels
                             else first_guess)
        if found is None:
            if levels or n >= 4 * EDGE_FIRST_ELEMENTS:
                raise _NotApplicable
            raise RestartFiner  # too coarse to start from: begin the sequence finer
        mesh, state = found
        return state, mesh

    schedule = itertools.takewhile(lambda n: n <= EDGE_MAX_ELEMENTS,
                                   (EDGE_FIRST_ELEMENTS * 2 ** i for i in itertools.count()))
    try:
        return refine(schedule, solve_elements, _friction_estimate, lambda est: settings.met(est.value, est.error),
                      min_levels=3)
    except _NotApplicable:
        return None


def solve_adhesionless(k, V0, tol=None, atol=None, material=None, fields=False, settings=None):
    """Steady adhesion-free rolling at V0 = v tau/a0 (Hunter's problem) to a relative accuracy ``tol``.

    Parameters
    ----------
    k : float
        E0/E_inf in (0, 1] (the material's, when ``material`` is given).
    V0 : float
        v tau/a0 > 0.
    tol, atol : float, optional
        Relative accuracy asked of mu R/a0 and its absolute floor (1e-3, 1e-6).
    material : Material, optional
        A Prony material instead of the standard linear solid of k.
    fields : bool
        Keep the nodes and pressure of the finest mesh (``X``, ``P``).
    settings : SolverSettings, optional
        tol and atol as one value; a uniform mesh (N, L) is not used by this method.

    Returns
    -------
    AdhesionlessResult
        A case that cannot be solved numerically is returned with
        ``converged`` False and its reason.
    """
    settings = settings_from(settings, tol=tol, atol=atol)
    if settings.N is not None or settings.L is not None:
        raise InputError("N" if settings.N is not None else "L",
                         "not used by the adhesion-free solver (its meshes fit the contact interval)")
    material = material or Material(check_k(k))
    res = AdhesionlessResult(k=float(material.k), V0=check_V0(V0))
    with guarded(res):
        coarse = _search(material, res.V0)
        res.iterations += coarse.iterations
        guess = (coarse.x_trailing, coarse.x_leading)
        levels, res.method = _edge_fitted_levels(material, res.V0, guess, settings), "edge-fitted"
        if levels is None:
            levels, res.method = _active_set_levels(material, res.V0, coarse, settings), "active set"
        _fill(res, levels, settings, fields)
    return res


def _fill(res, levels, settings, fields):
    res.iterations += sum(state.iterations for state, _ in levels)
    est = _friction_estimate(levels)
    xt, _, _ = extrapolate([s.x_trailing for s, _ in levels], 2.0)
    xl, _, _ = extrapolate([s.x_leading for s, _ in levels], 2.0)
    finest, mesh = levels[-1]
    res.mu_R_over_a0, res.mu_R_over_a0_moment = est.value, est.check
    res.error_estimate, res.order = est.error, est.order
    res.x_trailing, res.x_leading = xt, xl
    res.half_width, res.offset = 0.5 * (xl - xt), 0.5 * (xl + xt)
    res.Delta = finest.Delta
    res.N = mesh.size
    res.converged = True
    res.accuracy_met = settings.met(est.value, est.error)
    if not res.accuracy_met:
        res.reason = f"error estimate {est.error:.2e} above tolerance at N = {mesh.size}"
    if fields:
        res.X, res.P = mesh.nodes.copy(), finest.q.copy()


def _friction_estimate(levels):
    """mu R/a0 from -int q u' with the moment form as check, Richardson over levels refined by 2."""
    return estimate_with_check([state.mu for state, _ in levels], [state.mu_moment for state, _ in levels], 2.0)


def _active_set_levels(material, V0, coarse, settings):
    """Richardson levels of the active-set solution on uniform meshes over the coarse contact plus a margin."""
    width = coarse.x_leading - coarse.x_trailing
    left, right = coarse.x_trailing - MARGIN * width, coarse.x_leading + MARGIN * width

    def solve_elements(n, levels):
        mesh = uniform_mesh(n, right - left, centre=0.5 * (left + right))
        guess = (levels[-1][0].x_trailing, levels[-1][0].x_leading) if levels else (coarse.x_trailing,
                                                                                     coarse.x_leading)
        return contact_on_mesh(mesh, material, V0, guess=guess), mesh

    return refine((FIRST_ELEMENTS * 2 ** i for i in itertools.count()), solve_elements, _friction_estimate,
                  lambda est: settings.met(est.value, est.error), min_levels=3,
                  last=lambda level: 2 * level[1].size > MAX_ELEMENTS)


def _search(material, V0):
    """The contact on a coarse search mesh, from guesses between the relaxed and the instantaneous Hertz widths.

    A start far wider than the contact can recede past it on a coarse mesh; a
    narrower start then finds it.  A contact of a few elements only (the
    glassy contact, half-width sqrt k) is searched again on a finer, shorter
    mesh (:data:`FINE_SEARCH`).
    """
    failure = None
    for elements, half_length in ((SEARCH_ELEMENTS, SEARCH_HALF_LENGTH),) + FINE_SEARCH:
        mesh = uniform_mesh(elements, 2 * half_length)
        for half in (1.0, 0.3, 0.1, math.sqrt(material.k)):
            try:
                state = contact_on_mesh(mesh, material, V0, guess=(-half, half))
            except ContactFailure as exc:
                failure = exc
                continue
            if state.active.size >= MIN_SEARCH_ELEMENTS:
                return state
            break
    if failure is None:
        return state
    raise failure


def hertz_pressure_estimate(V0, k):
    """An estimate of g(V0, k) = mu R/a0 (paper eq. 11) in Persson's (2010) manner: the static Hertz pressure moved.

    The dissipated power of a pressure p(x - vt) on the half-plane is
    f_T = (2/pi) int_0^inf Im C(q v) |p^(q)|^2 dq with the plane-strain compliance
    C = 1/E*(w); for the Hertz pressure (p^(q) = p0 a0 pi J1(q a0)/(q a0)) and the SLS,
    Im C(w) = (1 - k) w tau/(1 + w^2 tau^2)/E0*, so

        mu R/a0 = 2 (1 - k) int_0^inf V0 J1(s)^2 / (s (1 + s^2 V0^2)) ds,

    and, with 1/(s(1 + s^2 V0^2)) = 1/s - s/(s^2 + a^2), a = 1/V0, and the integrals
    int J1^2/s = 1/2, int J1(s)^2 s/(s^2 + a^2) ds = I1(a) K1(a) (Gradshteyn 6.541.1),

        mu R/a0 = 2 (1 - k) V0 [1/2 - I1(1/V0) K1(1/V0)],

    which is (1 - k) V0 at low speed and decays as ln(V0)/V0 at high speed.  It
    is exact at low speed and lies below :func:`solve_adhesionless` elsewhere
    (0.32 against 0.557 at V0 = 1, k = 1e-3), where the real contact is
    narrower than Hertz's and shifted forward; Persson's own g, which reports
    good agreement with Hunter, is not reproduced here.
    """
    V0 = np.asarray(V0, dtype=float)
    a = 1.0 / V0
    # I1 K1 = ive kve (the exponential scalings cancel), safe for any a
    out = 2.0 * (1.0 - k) * V0 * (0.5 - special.ive(1, a) * special.kve(1, a))
    return out if out.ndim else float(out)
