"""Friction at low speed: the dissipation form on a smooth pressure, and the exact limit of F_T*/V0.

Why.  With piecewise-constant pressure elements the friction -int P U' dX
is an O(V) difference of O(1) quantities, and the jumps of the discrete
pressure at the element ends dissipate spuriously in the retarded kernel:
once the elements are longer than V the relative error grows like h/V (the
order drops to one, docs/model.md §5).  The dissipated power does not
have that defect.  For a pressure p(x - vt) on the half-plane

    -int P U' dX = lam (2/pi) int_0^inf Im C(s V) |P^(s)|^2 ds       (docs/model.md §4)

with Im C(w) = sum_m w_m w t_m / (1 + (w t_m)^2) (SLS: one term, w = 1 - k,
t = 1).  Evaluated on a *smooth* reconstruction of the solution (a cubic
spline of the gap H through the nodes, then the Lennard-Jones law), the
spectrum has no spurious tail and the formula is accurate for any V on a
mesh that resolves the pressure but not V.  The spline of P itself is the
second formula that the error estimate compares with.

The limit.  As V -> 0, Im C(sV) -> (sum_m w_m t_m) s V and the pressure
tends to the relaxed (elastic, modulus E0) one, P0; with V = V0 a0/beta and
F_T* = (sqrt(pi)/2)(lam/sqrt|W|)(-int P U') the friction is linear in V0:

    F_T*/V0 -> c = (2/pi) (sum_m w_m t_m) lam^2 int_0^inf s |P0^(s)|^2 ds,

so one relaxed solve gives c, and the Persson-Brener prefactor of eq. 21
follows exactly, alpha_low = sqrt(c)/(2 pi lam), with no fit.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar, Optional

import numpy as np

from ..model import ZETA, friction_star_factor, gap_from_logy, lj_pressure
from .base import SolverResult

#: the reconstruction is sampled at this fraction of the smallest element ...
SAMPLES_PER_ELEMENT = 4
#: ... but no finer than this (in units of beta), and on at most 2^MAX_LOG2_SAMPLES points.
MIN_SAMPLE_SPACING = 1e-5
MAX_LOG2_SAMPLES = 21
#: the samples are padded with zeros to twice at least 2^MIN_LOG2_TRANSFORM points: the integrals over s are
#: taken on that spacing of s and on twice it, and extrapolated (:func:`spacing_extrapolated`).  Padded only
#: to twice the samples, six stress cases at lam <= 1.5 and |W| >= 1.3 (large (W/lam)^2) missed the tolerance
#: by the extrapolation the check counts; from 2^20 the stress run took 3 times as long
MIN_LOG2_TRANSFORM = 18


def pressure_spectra(X, H, P, widths, tabor):
    """(s, |P^(s)|^2 from the spline of H, the same from the spline of P) on s >= 0.

    The reconstructions are sampled on a uniform grid over the elements'
    span, padded with zeros (the pressure vanishes outside the domain) to
    twice at least 2^MIN_LOG2_TRANSFORM points, and transformed by the FFT:
    the transform is then sampled at s spaced 2 pi/(padded length), and its
    even samples are the transform padded half as far.
    """
    from scipy.interpolate import CubicSpline

    lo, hi = X[0] - 0.5 * widths[0], X[-1] + 0.5 * widths[-1]
    spacing = max(float(np.min(widths)) / SAMPLES_PER_ELEMENT, MIN_SAMPLE_SPACING)
    n = 2 ** min(MAX_LOG2_SAMPLES, math.ceil(math.log2((hi - lo) / spacing)))
    x = np.linspace(lo, hi, n, endpoint=False)
    dx = x[1] - x[0]
    from_gap = lj_pressure(1.0 + ZETA * tabor * CubicSpline(X, H)(x))
    from_pressure = CubicSpline(X, P)(x)
    size = 2 * max(n, 2 ** MIN_LOG2_TRANSFORM)
    s = 2.0 * math.pi * np.fft.rfftfreq(size, dx)
    return s, tuple(np.abs(np.fft.rfft(f, size) * dx) ** 2 for f in (from_gap, from_pressure))


def level_spectra(level):
    """:func:`pressure_spectra` of a solved level (its nodes, gap, pressure and widths)."""
    system = level.system
    H, _ = gap_from_logy(level.s, system.tabor)
    return pressure_spectra(system.mesh.nodes, H, system.pressure(level.s), system.mesh.widths, system.tabor)


def dissipation_friction(s, spectra, tabor, load, speed, material):
    """(F_T*, its check) from :func:`pressure_spectra` by the dissipation form, integrated with
    :func:`loss_weights`: F_T* from the spline of H, extrapolated in the spacing of s
    (:func:`spacing_extrapolated`); the check from the spline of P on the finer spacing, not extrapolated, so
    that the gap between the two, which the error estimate counts, covers the extrapolation as well.

    At high speed the integral's error in the spacing is not quite O(ds^2): at lam = 1, k = 1e-2, V0 = 1e5,
    pull-off, its steps fell by 3.2-3.4 per halving, not 4 (product integration, 2.1e-7 to 5.9e-9 over four
    halvings from the domain's spacing), so the extrapolation leaves a fraction of its own correction.
    """
    first, moment = loss_integrals(s, speed, material)
    fine = _weights_from(first, moment, np.diff(s))
    coarse = _weights_from(*_merged_pairs(first, moment, np.diff(s)), np.diff(s[::2]))
    factor = friction_star_factor(tabor, load) * tabor * 2.0 / math.pi
    from_gap, from_pressure = spectra
    value = spacing_extrapolated(float(fine @ from_gap), float(coarse @ from_gap[::2]))
    return factor * value, factor * float(fine @ from_pressure)


def spacing_extrapolated(fine, coarse):
    """An integral over s from the spacing ds (``fine``) and 2 ds (``coarse``), its O(ds^2) error removed.

    Both rules here (product integration, the sum of s Q ds) err by
    O(ds^2) Q(0), the Euler-Maclaurin term at s = 0, and Q(0) = (W/lam)^2
    is largest at pull-off.  At lam = 12, k = 1e-3, V0 = 1e-3, pull-off,
    on the finest level, the domain's own spacing (2 pi/12) left 4.5e-5
    (1.5e-4 relative), against an estimate from the levels of 7e-7, and
    padded four times further 2.8e-6: the O(ds^2) law.  Extrapolated from
    those two, it agrees within 1e-8 with the plain sum extrapolated the same
    way, whose error has the other sign.
    """
    return (4.0 * fine - coarse) / 3.0


def loss_weights(s, speed, material):
    """Weights q_j with int_0^s_max Im C(s V) Q(s) ds = sum_j q_j Q(s_j) for Q linear between the (uniform)
    s_j: product integration, exact in Im C.

    Why.  Im C(sV) peaks at s = 1/V_m.  At high speed that is far below the
    FFT's spacing 2 pi/L, and a sum of Im C Q ds at the samples misses the
    part of the integral below the first sample, which grows with Q(0) =
    (W/lam)^2: at lam = 100, k = 0.1, V0 = 1e5 the pull-off's levels gave
    3.857e-5 where the pressure gives 2.255e-4 (docs/model.md §4).
    """
    first, moment = loss_integrals(s, speed, material)
    return _weights_from(first, moment, np.diff(s))


def loss_integrals(s, speed, material):
    """(int Im C(sV) ds, int Im C(sV) (s - s0) ds) over each interval [s0, s1] of ``s``, in closed form.

    Per term, with a = V_m and Im C = w a s/(1 + a^2 s^2); written so that
    neither loses digits when a s is small.
    """
    s = np.asarray(s, dtype=float)
    s0, s1 = s[:-1], s[1:]
    h = s1 - s0
    first_sum, moment_sum = np.zeros_like(h), np.zeros_like(h)
    for weight, a in material.terms(speed):
        # int a s/(1 + a^2 s^2) ds over [s0, s1]
        first = np.log1p(a * a * (s1 * s1 - s0 * s0) / (1.0 + a * a * s0 * s0)) / (2.0 * a)
        # int a s^2/(1 + a^2 s^2) ds = h a s0 s1/(1 + a^2 s0 s1) + (u - arctan u)/a^2, u = a h/(1 + a^2 s0 s1)
        u = a * h / (1.0 + a * a * s0 * s1)
        second = h * a * s0 * s1 / (1.0 + a * a * s0 * s1) + _u_minus_arctan(u) / (a * a)
        first_sum += weight * first
        moment_sum += weight * (second - s0 * first)  # int a s (s - s0)/(1 + a^2 s^2) ds
    return first_sum, moment_sum


def _merged_pairs(first, moment, h):
    """:func:`loss_integrals` over pairs of neighbouring intervals (the spacing doubled), from those of each:
    the second interval's moment is moved from its own start to the pair's."""
    return first[0::2] + first[1::2], moment[0::2] + moment[1::2] + h[0::2] * first[1::2]


def _weights_from(first, moment, h):
    """The product-integration weights of :func:`loss_weights` from the intervals' :func:`loss_integrals`."""
    weights = np.zeros(len(h) + 1)
    weights[:-1] += first - moment / h
    weights[1:] += moment / h
    return weights


def _u_minus_arctan(u):
    """u - arctan(u) for u >= 0, by its series below 0.01 (where the difference would lose digits)."""
    small = u < 1e-2
    out = u - np.arctan(u)
    v = u[small]
    v2 = v * v
    out[small] = v * v2 * (1.0 / 3.0 - v2 * (1.0 / 5.0 - v2 * (1.0 / 7.0 - v2 * (1.0 / 9.0 - v2 / 11.0))))
    return out


def fields_friction(fields, tabor, load, speed, material):
    """:func:`dissipation_friction` of a result's fields (``SolveResult.fields``)."""
    s, spectra = pressure_spectra(fields.X, fields.H, fields.P, fields.widths, tabor)
    return dissipation_friction(s, spectra, tabor, load, speed, material)


def spectral_friction(level, material):
    """(F_T*, the same from the other reconstruction) of a level by the dissipation form (module docstring)."""
    system = level.system
    s, spectra = level_spectra(level)
    return dissipation_friction(s, spectra, system.tabor, level.load, system.speed, material)


def low_speed_slope(material):
    """sum_m w_m t_m: Im C(w) ~ this times w as w -> 0."""
    return float(sum(weight * time for weight, time in material.terms(1.0)))


def limit_coefficients(level, material):
    """(c, c from the other reconstruction): lim F_T*/V0 from a level of the *relaxed* problem."""
    system = level.system
    s, spectra = level_spectra(level)
    ds = s[1] - s[0]
    factor = 2.0 / math.pi * low_speed_slope(material) * system.tabor ** 2
    return tuple(factor * spacing_extrapolated(float(np.sum(s * Q)) * ds, float(np.sum(s[::2] * Q[::2])) * 2 * ds)
                 for Q in spectra)


def alpha_from_limit(c, tabor):
    """alpha of eq. 21 from c = lim F_T*/V0: F_T* = (2 pi)^2 alpha^2 lam^2 V0."""
    return math.sqrt(c) / (2.0 * math.pi * tabor) if c is not None and c >= 0 else None


@dataclass(kw_only=True)
class LowSpeedLimit(SolverResult):
    """The low-speed limit of the friction of one (lam, k, W) (module docstring).

    Attributes
    ----------
    lam, k : float
    W : float or None
        The load of the relaxed solution (the relaxed pull-off load for a pull-off case).
    pulloff : bool
    FT_star_over_V0 : float
        c = lim F_T*/V0 (Richardson-extrapolated over the graded family).
    error_estimate, order : float
        Of c: the larger of the Richardson estimate and the gap between the two reconstructions.
    alpha_low : float
        sqrt(c)/(2 pi lam), the exact prefactor of eq. 21.
    N : int
        Elements of the finest relaxed mesh.
    """

    JSON_KEYS: ClassVar[tuple] = ("lam", "k", "W", "pulloff", "FT_star_over_V0", "error_estimate", "order",
                                  "alpha_low", "converged", "reason", "accuracy_met", "iterations", "N", "seconds")

    lam: float
    k: float
    W: Optional[float] = None
    pulloff: bool = False
    FT_star_over_V0: Optional[float] = None
    error_estimate: Optional[float] = None
    order: Optional[float] = None
    alpha_low: Optional[float] = None
    N: int = 0


def low_speed_limit(tabor, k, load, material=None, tol=None, atol=None, settings=None):
    """c = lim F_T*/V0 as V0 -> 0 and the exact alpha of eq. 21, from one relaxed solve (module docstring).

    Parameters
    ----------
    tabor, k : float
        lam and E0/E_inf.
    load : float or "pulloff"
        W; for "pulloff" the relaxed pull-off load (the limit's own).
    material : Material, optional
        A Prony material instead of the standard linear solid of k (its
        sum_m w_m t_m sets the slope).
    tol, atol, settings
        As for :func:`rollsweep.solve`: the accuracy asked of c.

    Returns
    -------
    LowSpeedLimit
    """
    from ..bem.adapt import domain_half_length
    from ..bem.materials import Material
    from ..model import Problem, check_k
    from .base import guarded, settings_from
    from .richardson import estimate_with_check, extrapolate
    from .rolling import LEVEL_RATIO, CaseSolver

    settings = settings_from(settings, tol=tol, atol=atol)
    if settings.uniform:
        from ..errors import InputError

        raise InputError("N", "the low-speed limit is converged on its own graded meshes; give tol, not N")
    material = material or Material(check_k(k))
    relaxed = Problem(tabor, 1.0, load, 1.0)  # V0 does not enter a relaxed solid

    def coefficient(levels):
        pairs = [level.observed(limit_coefficients, material) for level in levels]
        return estimate_with_check([p[0] for p in pairs], [p[1] for p in pairs], LEVEL_RATIO)

    cs = CaseSolver(relaxed, Material(1.0), settings, observable=coefficient, require_order=True)
    res = LowSpeedLimit(lam=relaxed.tabor, k=float(material.k), pulloff=relaxed.pulloff,
                        W=None if relaxed.pulloff else relaxed.load)
    with guarded(res):
        half = domain_half_length(relaxed.tabor, cs.speed_load, settings.tol)
        levels = cs.graded_levels(half, None)
        est = coefficient(levels)
        res.FT_star_over_V0, res.error_estimate, res.order = est.value, est.error, est.order
        res.alpha_low = alpha_from_limit(est.value, relaxed.tabor)
        res.W = extrapolate([lvl.load for lvl in levels], LEVEL_RATIO)[0] if relaxed.pulloff else levels[-1].load
        res.N = levels[-1].mesh.size
        res.converged = True
        res.accuracy_met = cs.accepts(est)
        res.reason = "; ".join(cs.notes + ([] if res.accuracy_met else
                                           [f"error estimate {est.error:.2e} not met with a measured order "
                                            f"at N = {res.N}"]))
    res.iterations = cs.iterations
    return res
