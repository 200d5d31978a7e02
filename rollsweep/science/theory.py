"""Persson–Brener (PB) crack theory for rolling friction (docs/model.md §6, paper eqs. 17–27).

The trailing edge of the contact is an opening crack running at the rolling
speed v; PB give its energy release rate G_trailing = Delta_gamma y with
y = c(v)/c0 the size of the cut-off zone (stress sigma_c = alpha sigma0) in
units of its static value c0 = E* Delta_gamma / (2 pi sigma_c^2).  For a
material with compliance 1/E(w) = 1/E_inf + sum_i S_i/(1 - i w tau_i)
(relaxed compliance 1/E0 = 1/E_inf + sum S_i), y solves

    y = 1 / [1 - sum_i w_i g(y c0 / (2 pi v tau_i))],  g(z) = sqrt(1 + z^2) - z,

with weights w_i = E0 S_i (sum w_i = 1 - k); for the standard linear solid
(one term, w = 1 - k, u = 2 pi v tau/c0 = v/v0) this is the paper's eq. 17,

    y = 1 / [1 - (1 - k)(sqrt(1 + (y/u)^2) - y/u)].

The leading edge closes with G_leading ~ Delta_gamma/y, so the rolling
friction per unit length is f_T = G_trailing - G_leading = Delta_gamma (y - 1/y).

The left side y [1 - sum w_i g(y r_i/u)] - 1 increases with y, is <= 0 at
y = 1 and >= 0 at y = 1/k: the root is bracketed for every u in [0, inf]
and k in (0, 1], and found by Brent's method.
"""
from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq

from ..bem.materials import Material, sls_spectrum

#: relative tolerance of the root y.
Y_RTOL = 1e-13


def _g(z):
    """sqrt(1 + z^2) - z without cancellation for large z."""
    return 1.0 / (np.sqrt(1.0 + z * z) + z)


def trailing_release_rate(u, spectrum):
    """y = G_trailing/Delta_gamma = c(v)/c0 at u = v/v0 (paper eq. 17; section 4.1 for a spectrum).

    Parameters
    ----------
    u : float or array_like
        v/v0 >= 0 (0 gives 1, infinity gives 1/k).
    spectrum : Material or float
        A compliance spectrum (:class:`rollsweep.bem.materials.Material`, times
        relative to the reference time of u), or k for the standard linear solid.
    """
    spectrum = spectrum if isinstance(spectrum, Material) else sls_spectrum(spectrum)
    u_arr = np.asarray(u, dtype=float)
    out = np.array([_solve_y(float(v), spectrum) for v in u_arr.ravel()]).reshape(u_arr.shape)
    return out if out.ndim else float(out)


def _solve_y(u, spectrum):
    if not u >= 0:
        raise ValueError(f"u must be >= 0, got {u}")
    k = spectrum.k
    if u == 0:
        return 1.0
    if math.isinf(u):
        return 1.0 / k
    w, r = spectrum.weights, 1.0 / spectrum.times

    def excess(y):
        return y * (1.0 - float(np.sum(w * _g(y * r / u)))) - 1.0

    lo, hi = 1.0, 1.0 / k
    if excess(lo) >= 0:
        return lo
    if excess(hi) <= 0:
        return hi
    return brentq(excess, lo, hi, xtol=1e-300, rtol=Y_RTOL, maxiter=500)


def friction_over_gamma(u, spectrum):
    """f_T/Delta_gamma = y - 1/y (G_trailing - G_leading with G_leading = Delta_gamma/y)."""
    y = np.asarray(trailing_release_rate(u, spectrum))
    f = y - 1.0 / y
    return f if f.ndim else float(f)


def low_speed_asymptote(u, k):
    """f_T/Delta_gamma -> (1 - k) u for u << 1 (eq. 18; ~u when k << 1)."""
    return (1.0 - k) * np.asarray(u, dtype=float)


def intermediate_asymptote(u, k=None):
    """f_T/Delta_gamma -> u^(1/2) for 1 << u << 1/k (eq. 18)."""
    return np.sqrt(np.asarray(u, dtype=float))


def high_speed_limit(k):
    """f_T/Delta_gamma -> 1/k - k for u -> infinity (glassy crack)."""
    return 1.0 / k - k


def speed_ratio(V0, tabor, load, alpha):
    """u = v/v0 = 4 pi^2 alpha^2 lam^2 V with V = 2 sqrt|W| V0/sqrt(pi) (docs/model.md §6)."""
    V = 2.0 * math.sqrt(abs(load)) * np.asarray(V0, dtype=float) / math.sqrt(math.pi)
    return 4.0 * math.pi ** 2 * alpha ** 2 * tabor ** 2 * V


def friction_star(V0, tabor, load, k, alpha):
    """F_T* of PB: (sqrt(pi)/(2 sqrt|W|)) (y - 1/y) at u = speed_ratio(V0, lam, W, alpha)."""
    f = friction_over_gamma(speed_ratio(V0, tabor, load, alpha), k)
    return 0.5 * math.sqrt(math.pi) / math.sqrt(abs(load)) * np.asarray(f)


def friction_star_low(V0, tabor, alpha):
    """Low-speed line: F_T* = (2 pi)^2 alpha^2 lam^2 V0 (independent of W)."""
    return (2.0 * math.pi) ** 2 * alpha ** 2 * tabor ** 2 * np.asarray(V0, dtype=float)


def friction_star_intermediate(V0, tabor, load, alpha):
    """Intermediate line: F_T* = pi sqrt(2 pi) alpha lam |W|^(-1/4) pi^(-1/4) V0^(1/2)."""
    return (math.pi * math.sqrt(2.0 * math.pi) * alpha * tabor * abs(load) ** -0.25 * math.pi ** -0.25
            * np.sqrt(np.asarray(V0, dtype=float)))
