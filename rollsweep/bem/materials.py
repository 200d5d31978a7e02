"""Materials: the compliance spectrum of the substrate, in units of the relaxed compliance 1/E0.

The standard linear solid (one retarded term, ``k = E0/E_inf``), a Prony
series (several retardation times) and a power-law spectrum discretised in
ln tau (paper section 4.1) are all a :class:`Material`: an instantaneous
fraction k plus weighted retarded terms.  The BEM kernel
(:mod:`rollsweep.bem.kernel`) sums its retarded part over the terms, and the
Persson-Brener theory (:mod:`rollsweep.science.theory`) sums its crack
functions over the same terms.
"""
from __future__ import annotations

import math

import numpy as np

from ..errors import InputError
from ..model import check_k

#: quadrature points per decade of relaxation times for a continuous spectrum.
POINTS_PER_DECADE = 24


class Material:
    """Compliance spectrum in units of 1/E0: instantaneous part k plus retarded terms.

    Parameters
    ----------
    k : float
        E0/E_inf, the instantaneous compliance fraction.
    weights, times : sequence of float, optional
        Prony terms (w_m, tau_m/tau): compliance fractions and retardation
        times relative to the reference time tau; they must satisfy
        k + sum w_m = 1.  Default: the standard linear solid, one term of
        weight 1 - k and time 1.
    """

    def __init__(self, k, weights=None, times=None):
        self.k = float(k)
        if weights is None:
            weights, times = [1.0 - self.k], [1.0]
        self.weights = np.asarray(weights, dtype=float)
        self.times = np.asarray(times, dtype=float)
        if abs(self.k + self.weights.sum() - 1.0) > 1e-12:
            raise ValueError("k + sum(weights) must be 1")

    def terms(self, V):
        """(w_m, V_m) pairs with a non-zero weight, V_m = V tau_m/tau."""
        return [(w, V * t) for w, t in zip(self.weights, self.times) if w > 0]

    def loss_compliance(self, omega):
        """Im C(w) in units of the relaxed compliance: sum_m w_m w t_m / (1 + (w t_m)^2) (w in units of 1/tau)."""
        omega = np.asarray(omega, dtype=float)
        out = np.zeros_like(omega)
        for weight, time in zip(self.weights, self.times):
            wt = omega * time
            out += weight * wt / (1.0 + wt * wt)
        return out


def sls_spectrum(k):
    """The standard linear solid: one term of weight 1 - k at tau_ref = tau."""
    return Material(check_k(k))


def power_law_spectrum(k, s, tau1, tau2, points_per_decade=POINTS_PER_DECADE):
    """The power-law spectrum S(tau) = S0 tau^-s on [tau1, tau2] (paper section 4.1), discretised.

    S0 follows from 1/E0 = 1/E_inf + int S dtau (docs/model.md §6); the
    times are given relative to tau2 (so u = 2 pi v tau2/c0, as in the paper's
    Fig. 9).  The integral over ln tau is done by Gauss-Legendre quadrature
    with ``points_per_decade`` nodes per decade.
    """
    k = check_k(k)
    check_power_law(tau1, tau2, s=s)
    decades = math.log10(tau2 / tau1)
    n = max(8, int(math.ceil(points_per_decade * decades)))
    x, w = np.polynomial.legendre.leggauss(n)
    ln_tau = 0.5 * (math.log(tau2) - math.log(tau1)) * x + 0.5 * (math.log(tau2) + math.log(tau1))
    tau = np.exp(ln_tau)
    density = tau ** (1.0 - s)  # S(tau) dtau = S0 tau^(1-s) dln(tau)
    weights = (1.0 - k) * w * density / np.sum(w * density)
    return Material(k, weights, tau / tau2)


def prony_spectrum(k, weights, times):
    """A Prony series: relative weights (scaled to sum 1 - k) and times relative to the reference time."""
    k = check_k(k)
    check_prony(weights, times)
    weights = np.asarray(weights, dtype=float)
    return Material(k, (1.0 - k) * weights / weights.sum(), np.asarray(times, dtype=float))


def material_from_settings(options, k):
    """The Material of a spec's ``material:`` block (:func:`rollsweep.sweeps.spec.parse_spec`) at E0/E_inf = k."""
    if options is None:
        return Material(k)
    if "prony" in options:
        return prony_spectrum(k, options["prony"]["weights"], options["prony"]["times"])
    p = options["power_law"]
    return power_law_spectrum(k, p["s"], p["tau1"], p["tau2"], points_per_decade=p["points_per_decade"])


def check_prony(weights, times, where="prony"):
    """:class:`InputError` unless the Prony terms are usable: as many weights as times, weights >= 0
    and not all zero, times > 0 (``where`` prefixes the key in the message)."""
    if len(weights) != len(times):
        raise InputError(where, f"{len(weights)} weights but {len(times)} times")
    if len(weights) == 0 or any(w < 0 for w in weights) or sum(weights) <= 0:
        raise InputError(f"{where}.weights", "weights must be >= 0 and not all zero")
    if any(t <= 0 for t in times):
        raise InputError(f"{where}.times", "times must be > 0")


def check_power_law(tau1, tau2, where="power_law", s=None):
    """:class:`InputError` unless 0 < tau1 < tau2 (the span of a power-law spectrum) and 0 <= s < 1.

    The exponent's range is PB's (paper section 4.1): E(omega) rises as omega^(1-s).
    """
    if not 0 < tau1 < tau2:
        raise InputError(f"{where}.tau1", f"need 0 < tau1 < tau2, got {tau1:g} and {tau2:g}")
    if s is not None and not 0 <= s < 1:
        raise InputError(f"{where}.s", f"must be in [0, 1) (E(omega) rises as omega^(1-s)), got {s:g}")
