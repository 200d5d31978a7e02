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
#: the transform's padding is doubled, from twice the samples, until the integrals over s, extrapolated in the
#: spacing of s, agree from (ds, 2 ds) and (2 ds, 4 ds) to a fraction of their value (:func:`spacing_converged`):
#: SPACING_SHARE of the tolerance in a solve, SPACING_RTOL where none is given; but no further than
#: 2^MAX_LOG2_TRANSFORM points
SPACING_SHARE = 0.01
SPACING_RTOL = 1e-6
MAX_LOG2_TRANSFORM = 23


@dataclass(frozen=True)
class SampledPressure:
    """The two smooth reconstructions of a level's pressure on a uniform grid of spacing ``dx``.

    ``from_gap`` is the Lennard-Jones pressure of the cubic spline of H,
    ``from_pressure`` the cubic spline of P; both vanish outside the grid.
    """

    dx: float
    from_gap: np.ndarray
    from_pressure: np.ndarray

    def spectra(self, size):
        """(s, |P^(s)|^2 of each reconstruction) on s >= 0, the samples padded with zeros to ``size`` points:
        s is spaced 2 pi/(size dx), and its even samples are the transform padded half as far."""
        s = 2.0 * math.pi * np.fft.rfftfreq(size, self.dx)
        return s, tuple(np.abs(np.fft.rfft(f, size) * self.dx) ** 2 for f in (self.from_gap, self.from_pressure))


def sampled_pressure(X, H, P, widths, tabor):
    """:class:`SampledPressure` of nodes X with gap H, pressure P and element ``widths``: sampled over the
    elements' span at a fraction of the smallest element (module constants)."""
    from scipy.interpolate import CubicSpline

    lo, hi = X[0] - 0.5 * widths[0], X[-1] + 0.5 * widths[-1]
    spacing = max(float(np.min(widths)) / SAMPLES_PER_ELEMENT, MIN_SAMPLE_SPACING)
    n = 2 ** min(MAX_LOG2_SAMPLES, math.ceil(math.log2((hi - lo) / spacing)))
    x = np.linspace(lo, hi, n, endpoint=False)
    from_gap = lj_pressure(1.0 + ZETA * tabor * CubicSpline(X, H)(x))
    return SampledPressure(x[1] - x[0], from_gap, CubicSpline(X, P)(x))


def level_samples(level):
    """:func:`sampled_pressure` of a solved level (its nodes, gap, pressure and widths)."""
    system = level.system
    H, _ = gap_from_logy(level.s, system.tabor)
    return sampled_pressure(system.mesh.nodes, H, system.pressure(level.s), system.mesh.widths, system.tabor)


def spacing_converged(samples, integrals, rtol=SPACING_RTOL):
    """(integral from the spline of H, the same from the spline of P, the spacing's residual) of
    int_0^inf K(s) |P^(s)|^2 ds, with ``integrals(s)`` the :func:`loss_integrals` of K over each interval.

    Each integral is product-integrated on the spacing ds of s and on 2 ds
    and extrapolated (:func:`spacing_extrapolated`); the same from 2 ds and
    4 ds differs from it by at least the extrapolation's own residual, and
    the padding is doubled until that difference is within ``rtol`` of the
    value.  The residual is returned so that an estimate can count it.

    Why adaptive.  The spacing error grows with Q(0) = (W/lam)^2 and with V:
    a fixed padding of twice the samples left six stress cases at lam <=
    1.5, |W| >= 1.3 outside tolerance, and a fixed 2^19 points cost the
    low-speed cases 1.8 times their time (docs/measurements.md).
    """
    size = 2 * len(samples.from_gap)
    while True:
        s, spectra = samples.spectra(size)
        h = np.diff(s)
        fine = (*integrals(s), h)
        coarse = (*_merged_pairs(*fine), h[::2] + h[1::2])
        coarsest = (*_merged_pairs(*coarse), coarse[2][::2] + coarse[2][1::2])
        weights = [_weights_from(*level) for level in (fine, coarse, coarsest)]
        from_gap, from_pressure = spectra
        f1, f2, f4 = (float(w @ from_gap[::step]) for w, step in zip(weights, (1, 2, 4)))
        p1, p2 = (float(w @ from_pressure[::step]) for w, step in zip(weights, (1, 2)))  # the check: no residual
        value, previous = spacing_extrapolated(f1, f2), spacing_extrapolated(f2, f4)
        residual = abs(value - previous)
        if residual <= rtol * abs(value) or size >= 2 ** MAX_LOG2_TRANSFORM:
            return value, spacing_extrapolated(p1, p2), residual
        size *= 2


def with_residual(value, check, residual):
    """``check`` moved ``residual`` further from ``value``: the gap between the two, which the error estimate
    counts, then holds the spacing's residual as well as the difference of the reconstructions."""
    return check + math.copysign(residual, check - value)


def dissipation_friction(samples, tabor, load, speed, material, rtol=SPACING_RTOL):
    """(F_T*, its check) of :class:`SampledPressure` by the dissipation form: the spline of H against the
    spline of P, both integrated by :func:`spacing_converged` with the :func:`loss_integrals` of Im C(sV).

    At high speed the integral's error in the spacing is not quite O(ds^2): at lam = 1, k = 1e-2, V0 = 1e5,
    pull-off, its steps fell by 3.2-3.4 per halving, not 4 (product integration, 2.1e-7 to 5.9e-9 over four
    halvings from the domain's spacing), so the extrapolation leaves a fraction of its own correction, which
    the residual of :func:`spacing_converged` bounds.
    """
    value, check, residual = spacing_converged(samples, lambda s: loss_integrals(s, speed, material), rtol)
    factor = friction_star_factor(tabor, load) * tabor * 2.0 / math.pi
    return factor * value, factor * with_residual(value, check, residual)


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
    return _weights_from(*loss_integrals(s, speed, material), np.diff(s))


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


def linear_loss_integrals(s):
    """(int s ds, int s (s - s0) ds) over each interval [s0, s1] of ``s``: :func:`loss_integrals` of the
    low-speed limit Im C(w) -> w, per unit slope."""
    s = np.asarray(s, dtype=float)
    s0, h = s[:-1], np.diff(s)
    return h * (s0 + 0.5 * h), h * h * (s0 / 2.0 + h / 3.0)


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
    samples = sampled_pressure(fields.X, fields.H, fields.P, fields.widths, tabor)
    return dissipation_friction(samples, tabor, load, speed, material)


def spectral_friction(level, material, rtol=SPACING_RTOL):
    """(F_T*, the same from the other reconstruction) of a level by the dissipation form (module docstring),
    the integral over s to ``rtol`` (:func:`spacing_converged`)."""
    system = level.system
    return dissipation_friction(level_samples(level), system.tabor, level.load, system.speed, material, rtol)


def low_speed_slope(material):
    """sum_m w_m t_m: Im C(w) ~ this times w as w -> 0."""
    return float(sum(weight * time for weight, time in material.terms(1.0)))


def limit_coefficients(level, material, rtol=SPACING_RTOL):
    """(c, c from the other reconstruction): lim F_T*/V0 from a level of the *relaxed* problem, the integral
    of s |P0^(s)|^2 taken by :func:`spacing_converged` (to ``rtol``) like the dissipation form's."""
    value, check, residual = spacing_converged(level_samples(level), linear_loss_integrals, rtol)
    factor = 2.0 / math.pi * low_speed_slope(material) * level.system.tabor ** 2
    return factor * value, factor * with_residual(value, check, residual)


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
        pairs = [level.observed(limit_coefficients, material, cs.spacing_rtol) for level in levels]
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
