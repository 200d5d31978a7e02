"""Barquins' inclined-plane experiment: the steady speed of a cylinder rolling down an incline.

A cylinder of weight f per unit length rests on (or hangs under) a plane
inclined at an angle theta.  The plane carries the normal load
w = +-f cos(theta) (docs/model.md §2: w > 0 on the plane, < 0 under it), and
gravity drives the cylinder along the plane with f sin(theta).  It rolls at
a steady speed v where the rolling friction balances that drive:

    f_T(v; w) = f sin(theta).

In the dimensionless units of docs/model.md §2 this is
F_T*(V0) = f sin(theta) R / (L a0), with L = (E* R dgamma^2)^(1/3) the load
unit and a0 the Hertz half-width of w; the speed follows as v = V0 a0/tau.

F_T*(V0) is bell-shaped (docs/model.md §6), so the balance has two roots:
the low-speed one, on the rising side, is stable (a faster cylinder meets
more friction and slows down), and the high-speed one, on the falling side,
is unstable.  When f sin(theta) exceeds the peak friction there is no steady
rolling: the cylinder accelerates.  Under the plane, when f cos(theta) exceeds
the adhesive pull-off force at rest, the cylinder cannot hang there at all: it
falls off.  Both are normal answers, not failures.

The cylinder starts from rest, where the solid is relaxed (modulus E0), so
"falls off" compares the load with the elastic pull-off of E0 (k = 1):
rolling faster would hold more (the pull-off grows with V0), but a cylinder
released from rest never gets there.

The roots are bracketed on a scan in ln V0 that starts from the low-speed
limit F_T* = c V0 (one relaxed solve gives c, :func:`rollsweep.low_speed_limit`)
and are then refined by Brent's method on ln F_T* - ln F_target; every
evaluation is a BEM solve to ``tol``, warm-started from the nearest solution.
"""
from __future__ import annotations

import functools
import math
import time
from dataclasses import dataclass
from typing import ClassVar, Optional

import numpy as np
from scipy import optimize

from ..errors import InputError, NumericalFailure, is_below_pulloff
from ..model import JKR_PULLOFF_LOAD, PULLOFF, Problem, check_k, check_load, check_tabor
from ..solvers import Method
from ..solvers.base import SolverResult

#: step of the bracketing scan in log10 V0 (a factor of 2 in speed).
SCAN_STEP = math.log10(2.0)
#: the scan looks for the roots in this range of log10 V0.
LOG_V0_RANGE = (-7.0, 7.0)
#: the roots are refined to this accuracy in log10 V0 (relative to the BEM tolerance, below).
ROOT_XTOL_PER_TOL = 0.5


@dataclass(kw_only=True)
class InclineResult(SolverResult):
    """The steady rolling of a cylinder down an incline (a result of :mod:`rollsweep.solvers.base`'s contract).

    Attributes
    ----------
    angle_deg, weight_N_per_m : float
        theta and f.
    under : bool
        The cylinder hangs under the plane (w < 0).
    lam, k, W : float
        The dimensionless case (W = w/L, w = +-f cos theta).
    V0, v_m_per_s : float
        The stable (low-speed) root; NaN when there is none.
    f_T_N_per_m : float
        The friction at that speed, f sin theta to the tolerance.
    FT_star, FT_target : float
        F_T* at the root, and the F_T* the balance asks for.
    stable : bool
        True when a stable steady speed exists (the returned root is the low-speed one).
    accelerates : bool
        f sin theta exceeds the peak friction: no steady rolling.
    falls_off : bool
        Under the plane, f cos theta exceeds the pull-off force at rest: the cylinder detaches.
    pulloff_W, pulloff_f_N_per_m : float
        When it falls off: the pull-off load at rest (the elastic one of E0, k = 1),
        dimensionless and as a force per unit length; NaN otherwise.
    unstable_V0, unstable_v_m_per_s : float
        The other (high-speed, unstable) root; NaN when not found within :data:`LOG_V0_RANGE`.
    peak_FT_star, peak_V0, peak_f_T_N_per_m : float
        The largest friction on the scan and where it is (refined when the cylinder accelerates).
    v_error_estimate : float
        Estimated absolute error of v from the F_T* error estimate and the curve's slope.
    converged : bool
        Every BEM solve converged; False with ``reason`` otherwise.
    reason : str
        Why it failed, which root is returned, or the caveats.
    solves : int
        BEM solves used (also ``iterations``, the method's unit of work).
    method : str
        ``"bem"``, or ``"persson-brener"`` for the asymptotic estimate (``asymptotic=True``).
    seconds : float
        Wall time.
    """

    JSON_KEYS: ClassVar[tuple] = (
        "angle_deg", "weight_N_per_m", "under", "lam", "k", "W", "V0", "v_m_per_s", "f_T_N_per_m", "FT_star",
        "FT_target", "stable", "accelerates", "falls_off", "pulloff_W", "pulloff_f_N_per_m", "unstable_V0",
        "unstable_v_m_per_s", "peak_FT_star", "peak_V0", "peak_f_T_N_per_m", "v_error_estimate", "converged",
        "reason", "method", "solves", "iterations", "seconds")

    angle_deg: float
    weight_N_per_m: float
    under: bool
    lam: float
    k: float
    W: float
    FT_target: float
    V0: float = math.nan
    v_m_per_s: float = math.nan
    f_T_N_per_m: float = math.nan
    FT_star: float = math.nan
    stable: bool = False
    accelerates: bool = False
    falls_off: bool = False
    pulloff_W: float = math.nan
    pulloff_f_N_per_m: float = math.nan
    unstable_V0: float = math.nan
    unstable_v_m_per_s: float = math.nan
    peak_FT_star: float = math.nan
    peak_V0: float = math.nan
    peak_f_T_N_per_m: float = math.nan
    v_error_estimate: float = math.nan
    solves: int = 0
    method: str = "bem"
    accuracy_met: Optional[bool] = None   # no estimate of its own beyond v_error_estimate

    def summary(self):
        """The text ``rollsweep incline`` prints."""
        side = "under" if self.under else "on"
        head = (f"theta = {self.angle_deg:g} deg, f = {self.weight_N_per_m:g} N/m {side} the plane: "
                f"lam = {self.lam:.4g}, k = {self.k:g}, W = {self.W:.4g}, F_T* needed = {self.FT_target:.4g}")
        if not self.converged:
            return f"{head}\nnot converged: {self.reason}"
        if self.falls_off:
            return f"{head}\n{self.reason}"
        if self.accelerates:
            return (f"{head}\nno steady rolling: the cylinder accelerates (f sin theta is above the peak friction "
                    f"{self.peak_f_T_N_per_m:.4g} N/m, F_T* = {self.peak_FT_star:.4g} at V0 = {self.peak_V0:.3g})")
        root = (f"{head}\nv = {self.v_m_per_s:.5g} +- {self.v_error_estimate:.2g} m/s (stable, low-speed root; "
                f"V0 = {self.V0:.5g}), f_T = {self.f_T_N_per_m:.5g} N/m")
        if self.method != "bem":
            return (f"{root}\nPersson-Brener estimate, not a BEM solve ({self.solves} evaluations): it has no "
                    "friction peak, so no unstable root; the +- includes its measured error")
        other = ("not found" if math.isnan(self.unstable_v_m_per_s)
                 else f"{self.unstable_v_m_per_s:.4g} m/s (V0 = {self.unstable_V0:.4g})")
        return (f"{root}\nunstable (high-speed) root: {other}; peak friction {self.peak_f_T_N_per_m:.4g} N/m "
                f"near V0 = {self.peak_V0:.3g}; {self.solves} BEM solves")


class FrictionCurve:
    """F_T*(V0) at fixed (lam, k, W) by BEM solves, cached and warm-started from the nearest one.

    With ``asymptotic`` the Persson-Brener estimate of
    :mod:`rollsweep.science.asymptotic` stands in for the BEM (lam beyond 100).
    """

    def __init__(self, lam, k, W, tol, material=None, asymptotic=False):
        self.lam, self.k, self.W, self.tol, self.material = lam, k, W, tol, material
        self.asymptotic = asymptotic
        self.solved = {}   # log10 V0 -> SolveResult (or AsymptoticResult)

    def __call__(self, x):
        """The SolveResult at log10 V0 = x (NumericalFailure when it does not converge)."""
        from ..solvers.rolling import solve

        x = float(x)
        if x in self.solved:
            return self.solved[x]
        if self.asymptotic:
            self.solved[x] = self._estimate(x)
            return self.solved[x]
        near = min(self.solved, key=lambda y: abs(y - x), default=None)
        initial = self.solved[near] if near is not None and abs(near - x) <= 1.0 else None
        result = solve(Problem(self.lam, self.k, self.W, 10.0 ** x), tol=self.tol, fields=True, initial=initial,
                       material=self.material)
        if not result.converged:
            raise NumericalFailure(f"the BEM did not converge at V0 = {10.0 ** x:.4g}: {result.reason}")
        self.solved[x] = result
        return result

    def _estimate(self, x):
        from .asymptotic import V0_MAX, persson_brener_estimate

        if 10.0 ** x > V0_MAX:
            raise NumericalFailure(f"the root lies above V0 = {V0_MAX:g}, beyond the Persson-Brener estimate's "
                                   "range (near the friction peak)")
        return persson_brener_estimate(self.lam, self.k, self.W, 10.0 ** x, self.material)

    def low_speed_slope(self):
        """c = lim F_T*/V0: one relaxed BEM solve, or the estimate's own low-speed line."""
        from ..solvers.lowspeed import low_speed_limit

        if self.asymptotic:
            from .asymptotic import persson_brener_estimate

            return persson_brener_estimate(self.lam, self.k, self.W, 1e-9, self.material).FT_star / 1e-9
        limit = low_speed_limit(self.lam, self.k, self.W, material=self.material, tol=self.tol)
        if not limit.converged:
            raise NumericalFailure(f"low-speed limit: {limit.reason}")
        return limit.FT_star_over_V0

    def friction(self, x):
        return self(x).FT_star

    @property
    def solves(self):
        return len(self.solved)


#: how the CLI names the inputs of :func:`incline_case` in its errors: weight, angle, and the options setting lam and k.
CLI_NAMES = ("--weight", "--angle", "--sigma0", "--Einf")


def incline_case(system, weight, angle_deg, under=False, where=CLI_NAMES, asymptotic=False):
    """(lam, k, W, F_target) of a cylinder of weight ``weight`` [N/m] on an incline of ``angle_deg``.

    ``where`` names the weight, the angle and what sets lam and k, as the caller
    spells them (:data:`CLI_NAMES`, or a spec's keys).  With ``asymptotic`` lam
    may exceed the BEM's range.
    """
    weight = _positive_finite(weight, where[0])
    angle = _finite(angle_deg, where[1])
    if not 0.0 < angle < 90.0:
        raise InputError(where[1], f"the inclination must be in (0, 90) degrees, got {angle:g}")
    theta = math.radians(angle)
    w = (-1.0 if under else 1.0) * weight * math.cos(theta)
    W = system.load(w)
    lam = check_tabor(system.tabor, where[2], bem=not asymptotic)   # only the BEM is limited in lam
    k, W = check_k(system.k, where[3]), check_load(W, where[0])
    target = weight * math.sin(theta) / system.friction_force(1.0, W)   # f_T = F_T* L a0/R
    return lam, k, W, float(target)


def incline_speed(system, weight, angle_deg, under=False, tol=1e-3, material=None, guess_V0=None, unstable=True,
                  asymptotic=False):
    """The steady speed of a cylinder rolling down an incline (module docstring).

    Parameters
    ----------
    system : rollsweep.science.physical.PhysicalSystem
        Cylinder, material and adhesion in SI units.
    weight : float
        f, weight per unit length [N/m].
    angle_deg : float
        Inclination theta in degrees, in (0, 90).
    under : bool
        The cylinder hangs under the plane.
    tol : float
        Relative accuracy of every BEM solve; the root is refined to match it.
    material : Material, optional
        A Prony (or power-law) material in place of the standard linear solid of ``system``.
    guess_V0 : float, optional
        Where the stable root is expected (a neighbouring solution's): the scan
        starts there instead of at the low-speed line.
    unstable : bool
        Also find the peak and the unstable root (False: the stable root only, as a fit needs).
    asymptotic : bool
        The Persson-Brener estimate of :mod:`rollsweep.science.asymptotic` instead of the BEM
        (lam may exceed 100; the estimate has no peak, so no unstable root; the pull-off at
        rest is JKR's).

    Returns
    -------
    InclineResult
    """
    started = time.perf_counter()
    lam, k, W, target = incline_case(system, weight, angle_deg, under, asymptotic=asymptotic)
    result = InclineResult(angle_deg=float(angle_deg), weight_N_per_m=float(weight), under=bool(under), lam=lam,
                           k=k, W=W, FT_target=target, method="persson-brener" if asymptotic else "bem")
    curve = FrictionCurve(lam, k, W, tol, material, asymptotic)
    if asymptotic and W < JKR_PULLOFF_LOAD:   # the estimate has no pull-off: the one at rest is JKR's
        _falls_off(system, result, tol, JKR_PULLOFF_LOAD)
    else:
        try:
            _find_roots(curve, target, result, ROOT_XTOL_PER_TOL * tol, guess_V0, unstable and not asymptotic)
        except NumericalFailure as exc:
            result.converged, result.reason = False, str(exc)
            if under and is_below_pulloff(exc):
                _falls_off(system, result, tol)
    if asymptotic and result.converged:
        result.reason = f"Persson-Brener estimate (not a BEM solve): {result.reason}"
    result.solves = result.iterations = curve.solves
    if result.converged:
        _to_si(system, result)
    result.seconds = time.perf_counter() - started
    return result


def _run_incline(values, settings, system, material=None, initial=None, unstable=True, asymptotic=False):
    """:class:`rollsweep.solvers.Method` entry: one case of an incline sweep, warm-started from ``initial``'s root."""
    guess = initial.V0 if initial is not None and initial.stable else None
    return incline_speed(system, values["weight"], values["angle"], bool(values["under"]), settings.tol, material,
                         guess_V0=guess, unstable=unstable, asymptotic=asymptotic)


#: the method an incline sweep runs (:data:`rollsweep.sweeps.kinds.INCLINE`), on the solvers' contract.
INCLINE_METHOD = Method("incline", ("weight", "under", "angle"), InclineResult, _run_incline,
                        "the steady speed of a cylinder rolling down an incline (a physical system's)")


def _find_roots(curve, target, result, xtol, guess_V0=None, unstable=True):
    """Bracket and refine the stable root, the peak and the unstable root of F_T*(V0) = target."""
    lo, hi = LOG_V0_RANGE
    if guess_V0 is not None:
        x = min(max(math.log10(guess_V0) - 0.25 * SCAN_STEP, lo), hi)
    else:
        # F_T* <= c V0 on the rising side (it bends down from the low-speed line): the root is at or above target/c
        x = min(max(math.log10(target / curve.low_speed_slope()) - SCAN_STEP, lo), hi)
    g = _log_gap(curve, target)
    scan = [(x, g(x))]
    while scan[-1][1] < 0:                                           # below the target: go faster
        if len(scan) >= 2 and scan[-1][1] < scan[-2][1]:             # past the peak without reaching the target
            peak_x, peak_F = _refined_peak(curve, g, scan)
            if peak_F < target:
                _no_steady_rolling(target, peak_x, peak_F, result)
                return
            # the peak between two scan points reaches the target: both roots are near it
            scan = [p for p in scan if p[0] < peak_x] + [(peak_x, g(peak_x))] + [p for p in scan if p[0] > peak_x]
            break
        if scan[-1][0] + SCAN_STEP > hi:
            raise NumericalFailure(f"F_T* stays below the target up to V0 = 1e{hi:g}")
        x = scan[-1][0] + SCAN_STEP
        scan.append((x, g(x)))
    while scan[0][1] > 0:                                            # the start was above already: go slower
        if scan[0][0] - SCAN_STEP < lo:
            raise NumericalFailure(f"F_T* is above the target down to V0 = 1e{lo:g}")
        x = scan[0][0] - SCAN_STEP
        scan.insert(0, (x, g(x)))
    a, b = next((p[0], q[0]) for p, q in zip(scan, scan[1:]) if p[1] < 0 <= q[1])
    x_root = optimize.brentq(g, a, b, xtol=xtol)
    root = curve(x_root)
    result.V0, result.FT_star = 10.0 ** x_root, root.FT_star
    result.stable, result.converged = True, True
    result.reason = "the stable (low-speed) root"
    slope = _log_slope(curve, a, b)
    result.v_error_estimate = (root.error_estimate / abs(root.FT_star)) / max(slope, 1e-3)   # relative, in v
    # the falling side: the peak (on the scan) and the unstable root
    above = b                                   # the last speed above the target (g >= 0)
    peak = max((x_root, root.FT_star), (b, curve.friction(b)), key=lambda p: p[1])
    while unstable:
        x = above + 2 * SCAN_STEP
        if x > hi:
            result.reason += f"; no unstable root below V0 = 1e{hi:g}"
            break
        value = g(x)
        if target * math.exp(value) > peak[1]:
            peak = (x, target * math.exp(value))
        if value < 0:
            result.unstable_V0 = 10.0 ** optimize.brentq(g, above, x, xtol=xtol)
            break
        above = x
    if unstable:
        result.peak_V0, result.peak_FT_star = 10.0 ** peak[0], peak[1]


def _refined_peak(curve, g, scan):
    """(log10 V0, F_T*) of the friction peak the scan has passed, refined by Brent's method."""
    lo = LOG_V0_RANGE[0]
    while len(scan) < 3 or scan[0][1] >= scan[1][1]:                  # the scan began past the peak: go slower
        if scan[0][0] - SCAN_STEP < lo:
            break
        scan.insert(0, (scan[0][0] - SCAN_STEP, g(scan[0][0] - SCAN_STEP)))
    best = max(range(len(scan)), key=lambda i: scan[i][1])
    bracket = tuple(scan[i][0] for i in range(max(best - 1, 0), min(best + 2, len(scan))))
    peak_x = scan[best][0]
    if len(bracket) == 3:
        peak_x = float(optimize.minimize_scalar(lambda x: -curve.friction(x), bracket=bracket, method="brent",
                                                options={"xtol": 1e-3}).x)
    return peak_x, curve.friction(peak_x)


def _no_steady_rolling(target, peak_x, peak_F, result):
    result.peak_V0, result.peak_FT_star = 10.0 ** peak_x, peak_F
    result.accelerates, result.stable, result.converged = True, False, True
    result.reason = (f"no steady rolling: the friction needed (F_T* = {target:.4g}) exceeds the peak "
                     f"F_T* = {peak_F:.4g} at V0 = {result.peak_V0:.3g}; the cylinder accelerates")


def _falls_off(system, result, tol, rest_load=None):
    """Mark ``result`` as falling off when its load is below the pull-off at rest (module docstring).

    The scan failed because some state at the load is not attached; the
    elastic pull-off of E0 (``rest_load``, or solved for) decides whether that
    is the cylinder falling off (the load beyond it) or a numerical failure
    (left as it is).
    """
    from ..solvers.rolling import solve

    if rest_load is None:
        rest = solve(Problem(result.lam, 1.0, PULLOFF, 1.0), tol=tol)
        if not rest.converged:
            result.reason += f"; the pull-off at rest did not converge either: {rest.reason}"
            return
        rest_load = rest.W
    if result.W >= rest_load:
        result.reason += f" (the load is above the pull-off at rest, W = {rest_load:.5g}: a numerical failure)"
        return
    result.falls_off, result.stable, result.converged = True, False, True
    result.pulloff_W = float(rest_load)
    result.pulloff_f_N_per_m = float(-system.load_per_length(rest_load))
    result.reason = (f"the cylinder falls off: f cos theta = {-system.load_per_length(result.W):.4g} N/m exceeds "
                     f"the pull-off force at rest {result.pulloff_f_N_per_m:.4g} N/m "
                     f"(W = {result.W:.4g} against W_po = {rest_load:.5g}); no steady rolling under the plane")


def _log_gap(curve, target):
    return lambda x: math.log(curve.friction(x) / target)


def _log_slope(curve, a, b):
    """d ln F_T*/d ln V0 at the root, from the bracket's end points."""
    return (math.log(curve.friction(b)) - math.log(curve.friction(a))) / ((b - a) * math.log(10.0))


def _to_si(system, result):
    """The SI speeds and forces of a solved result (:class:`rollsweep.science.physical.PhysicalSystem`)."""
    result.peak_f_T_N_per_m = float(system.friction_force(result.peak_FT_star, result.W))
    if not result.stable:
        return
    result.v_m_per_s = float(system.velocity(result.V0, result.W))
    result.v_error_estimate *= result.v_m_per_s
    result.f_T_N_per_m = float(system.friction_force(result.FT_star, result.W))
    result.unstable_v_m_per_s = float(system.velocity(result.unstable_V0, result.W))


def incline_sweep(system, weight, angles, sides=("on", "under"), tol=1e-3, material=None, jobs=1, progress=False,
                  asymptotic=False, time_limit=None):
    """InclineResults for every angle and side, solved on ``jobs`` worker processes (theta sweep, Fig. 1b);
    each (angle, side) within ``time_limit`` seconds when given (:mod:`rollsweep.timelimit`)."""
    cases = [(float(a), side == "under") for side in sides for a in angles]
    speed = functools.partial(_incline_speed_within, time_limit, asymptotic=asymptotic)
    if jobs == 1:
        from tqdm import tqdm

        return [speed(system, weight, a, u, tol, material)
                for a, u in tqdm(cases, disable=not progress, desc="incline")]
    from ..sweeps.executors import ProcessPool

    pool = ProcessPool(jobs)
    try:
        futures = [pool.submit(speed, system, weight, a, u, tol, material) for a, u in cases]
        results = [f.result() for f in futures]
    except BaseException:
        pool.abort()
        raise
    pool.close()
    return results


def _incline_speed_within(seconds, *args, **kwargs):
    """:func:`incline_speed` under a wall-clock limit of ``seconds`` (None: none); a solve past it makes the
    case not converged, with the limit in its reason."""
    from ..timelimit import time_limit

    with time_limit(seconds):
        return incline_speed(*args, **kwargs)


def _finite(value, where):
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating)) or not math.isfinite(value):
        raise InputError(where, f"expected a finite number, got {value!r}")
    return float(value)


def _positive_finite(value, where):
    value = _finite(value, where)
    if value <= 0:
        raise InputError(where, f"must be > 0, got {value:g}")
    return value


# --- fitting model parameters to measured (theta, v, side) points ---------------------------------------------

#: the parameters of a PhysicalSystem a fit may adjust (all positive: fitted in ln).
FIT_PARAMETERS = ("R", "E0", "Einf", "tau", "dgamma", "sigma0")
#: the ln-v residual given to a measured point where the model has no steady rolling (it accelerates).
ACCELERATES_RESIDUAL = 5.0


@dataclass
class InclineFit:
    """A least-squares fit of model parameters to measured steady speeds.

    Attributes
    ----------
    parameters : dict
        Fitted values, by name.
    uncertainty : dict
        One-sigma uncertainties from the Jacobian of the ln-v residuals at the
        optimum, scaled by the residual variance (the usual linearised estimate).
    residuals : list of float
        ln(v_model / v_measured) per point, at the optimum.
    rms : float
        Root mean square of ``residuals``.
    points : list of dict
        The data with the model's speed at the optimum.
    evaluations : int
        Model evaluations (each one incline solve per point).
    converged : bool
    reason : str
    """

    parameters: dict
    uncertainty: dict
    residuals: list
    rms: float
    points: list
    evaluations: int
    converged: bool
    reason: str = ""


def read_incline_data(path):
    """Measured points from a CSV with the columns theta_deg, v_m_per_s and side (on or under)."""
    import csv

    points = []
    with open(path, newline="", encoding="utf-8") as fh:
        reader = csv.DictReader(fh)
        missing = [c for c in ("theta_deg", "v_m_per_s", "side") if c not in (reader.fieldnames or [])]
        if missing:
            raise InputError(str(path), f"missing column(s) {', '.join(missing)} (expected theta_deg, v_m_per_s, side)")
        for line, row in enumerate(reader, start=2):
            where = f"{path}:{line}"
            try:
                theta, v = float(row["theta_deg"]), float(row["v_m_per_s"])
            except (TypeError, ValueError):
                raise InputError(where, "theta_deg and v_m_per_s must be numbers") from None
            side = (row["side"] or "").strip().lower()
            if side not in ("on", "under"):
                raise InputError(where, f"side must be 'on' or 'under', got {row['side']!r}")
            if not (math.isfinite(theta) and 0 < theta < 90 and math.isfinite(v) and v > 0):
                raise InputError(where, f"need 0 < theta_deg < 90 and v_m_per_s > 0, got {theta:g}, {v:g}")
            points.append({"theta_deg": theta, "v_m_per_s": v, "side": side})
    if not points:
        raise InputError(str(path), "no data rows")
    return points


def fit_incline(system, weight, points, names, tol=1e-3, material=None):
    """Fit the parameters ``names`` of ``system`` to measured steady speeds by least squares in ln v.

    The residual of a point is ln(v_model/v_measured); parameters are fitted in
    ln (all are positive).  tau only rescales the speed (v ~ 1/tau at fixed
    dimensionless case), so it costs no solve: the model is solved at the
    other parameters and rescaled.  Each point's solve starts from its root
    of the previous evaluation.
    """
    from dataclasses import replace as replace_field

    names = list(dict.fromkeys(names))
    bad = [n for n in names if n not in FIT_PARAMETERS]
    if bad or not names:
        raise InputError("--fit", f"choose among {', '.join(FIT_PARAMETERS)}, got {', '.join(bad) or 'none'}")
    if len(names) >= len(points):
        raise InputError("--fit", f"{len(names)} parameter(s) need more than {len(points)} point(s)")
    start = np.log([getattr(system, n) for n in names])
    guesses, solved, count = {}, {}, [0]

    def speeds(params):
        trial = replace_field(system, **dict(zip(names, np.exp(params))))
        key = tuple(round(float(p), 12) for n, p in zip(names, params) if n != "tau")
        if key not in solved:
            base = replace_field(trial, tau=system.tau)   # solve at the reference tau, rescale below
            out = []
            for i, pt in enumerate(points):
                r = incline_speed(base, weight, pt["theta_deg"], pt["side"] == "under", tol, material,
                                  guess_V0=guesses.get(i), unstable=False)
                if not r.converged:
                    raise NumericalFailure(f"point {i + 1} (theta = {pt['theta_deg']:g}): {r.reason}")
                if r.stable:
                    guesses[i] = r.V0
                out.append(r.v_m_per_s)
            count[0] += 1
            solved[key] = np.array(out)
        return solved[key] * system.tau / trial.tau

    measured = np.log([pt["v_m_per_s"] for pt in points])

    def residuals(params):
        v = speeds(params)
        return np.where(np.isfinite(v), np.log(np.where(np.isfinite(v), v, 1.0)) - measured, ACCELERATES_RESIDUAL)

    try:
        found = optimize.least_squares(residuals, start, method="lm", diff_step=1e-3, xtol=1e-6, ftol=1e-8)
    except NumericalFailure as exc:
        return InclineFit({}, {}, [], math.nan, points, count[0], False, str(exc))
    res = residuals(found.x)
    dof = max(len(points) - len(names), 1)
    variance = float(res @ res) / dof
    try:
        cov = np.linalg.inv(found.jac.T @ found.jac) * variance
        sigma_ln = np.sqrt(np.diag(cov))
    except np.linalg.LinAlgError:
        sigma_ln = np.full(len(names), math.inf)
    values = np.exp(found.x)
    v_model = speeds(found.x)
    out_points = [dict(pt, v_model_m_per_s=float(v)) for pt, v in zip(points, v_model)]
    return InclineFit({n: float(v) for n, v in zip(names, values)},
                      {n: float(v * s) for n, v, s in zip(names, values, sigma_ln)},
                      [float(r) for r in res], float(np.sqrt(np.mean(res ** 2))), out_points, count[0],
                      bool(found.success), found.message)
