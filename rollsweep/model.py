"""Dimensionless model: parameters, conversions and the Lennard-Jones law.

Everything inside rollsweep is dimensionless (docs/model.md §2):
lengths along the surface in units of beta = (R^2 dgamma / E*)^(1/3), gaps and
deflections in units of beta^2/R, pressure in units of sigma0.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Optional, Union

import numpy as np

from .errors import InputError

#: zeta = 9 sqrt(3)/16, so that dgamma = zeta sigma0 epsilon for the LJ 3-9 law.
ZETA = 9.0 * math.sqrt(3.0) / 16.0
#: amplitude 3 sqrt(3)/2 of the LJ 3-9 law in units of sigma0 (peak tension is -1).
LJ_AMPLITUDE = 1.5 * math.sqrt(3.0)
#: JKR line-contact pull-off load under load control, -(3/4)(4 pi)^(1/3).
JKR_PULLOFF_LOAD = -0.75 * (4.0 * math.pi) ** (1.0 / 3.0)

PULLOFF = "pulloff"

Load = Union[float, str]


def hertz_half_width(load):
    """Hertz half-width a0/beta = (2/sqrt(pi)) sqrt(|W|) (docs/model.md §2)."""
    return 2.0 / math.sqrt(math.pi) * math.sqrt(abs(load))


def jkr_half_width(load, k=1.0):
    """JKR line-contact half-width A/beta on the stable branch (docs/model.md §5).

    Solves W = (pi/(4k)) A^2 - sqrt(2 pi A/k) for A >= (2k/pi)^(1/3), the
    half-width at the pull-off; k = E0/E* ratio of the modulus in use (1 for
    the relaxed, k for the instantaneous modulus E0/k).
    """
    from scipy import optimize

    a_pulloff = (2.0 * k / math.pi) ** (1.0 / 3.0)

    def excess(A):
        return math.pi / (4.0 * k) * A * A - math.sqrt(2.0 * math.pi * A / k) - load

    if excess(a_pulloff) > 0:
        raise ValueError(f"load {load} is below the JKR pull-off load")
    upper = 2.0 * a_pulloff + 2.0 * math.sqrt(abs(load) * k)
    while excess(upper) < 0:
        upper *= 2.0
    return optimize.brentq(excess, a_pulloff, upper)


def speed_from_V0(V0, load):
    """V = v tau / beta from V0 = v tau / a0, i.e. V = V0 a0/beta (paper eq. 16)."""
    return V0 * hertz_half_width(load)


def V0_from_speed(V, load):
    """Inverse of :func:`speed_from_V0`."""
    return V / hertz_half_width(load)


def friction_star_factor(tabor, load):
    """Factor c with F_T* = c * (-int P dU/dX dX) = (sqrt(pi)/2) lam / sqrt(|W|) (eq. 14)."""
    return 0.5 * math.sqrt(math.pi) * tabor / math.sqrt(abs(load))


def lj_pressure(y):
    """Lennard-Jones 3-9 pressure P = p/sigma0 as a function of y = h/epsilon.

    P(y) = -(3 sqrt(3)/2) (y^-3 - y^-9), compressive positive; y = 1 + zeta lam H
    (docs/model.md §2, the corrected eq. 8).
    """
    y3 = y ** -3
    return -LJ_AMPLITUDE * (y3 - y3 ** 3)


def lj_pressure_dlogy(y):
    """dP/d(ln y) = y dP/dy = -(3 sqrt(3)/2) (-3 y^-3 + 9 y^-9)."""
    y3 = y ** -3
    return -LJ_AMPLITUDE * (-3.0 * y3 + 9.0 * y3 ** 3)


def lj_pressure_d2logy(y):
    """d^2P/d(ln y)^2 = -(3 sqrt(3)/2) (9 y^-3 - 81 y^-9) (the fold solver's second derivatives)."""
    y3 = y ** -3
    return -LJ_AMPLITUDE * (9.0 * y3 - 81.0 * y3 ** 3)


def require_finite(where, value):
    """``value`` as a finite float; :class:`InputError` naming ``where`` otherwise."""
    try:
        value = float(value)
    except (TypeError, ValueError):
        raise InputError(where, f"must be a number, got {value!r}") from None
    if not math.isfinite(value):
        raise InputError(where, f"must be finite, got {value}")
    return value


@dataclass(frozen=True)
class Problem:
    """One steady rolling case in the paper's four dimensionless groups.

    Parameters
    ----------
    lam : float
        Maugis-Tabor parameter lam = sigma0 (R/(dgamma E*^2))^(1/3) (corrected eq. 2), in (0, 100].
    k : float
        Modulus ratio E0/E_inf in (0, 1]; k = 1 is the elastic solid.
    W : float or "pulloff"
        Dimensionless load W = lam int P dX (> 0 rolling on, < 0 rolling under),
        or ``"pulloff"`` for the minimum load of the stable branch.
    V0 : float, optional
        Dimensionless speed v tau / a0 (eq. 16), a0 from |W|, > 0.  For a
        pull-off case a0 is that of the pull-off load, so V = V0 a0/beta is
        found with it.
    V : float, optional
        Instead of V0: the speed V = v tau / beta > 0, held fixed.  This is the
        pull-off at a given speed v; V0 is then known only with the answer
        (:meth:`V0_at`).  With a numeric W, V0 = V beta/a0(W) is set here.

    Raises
    ------
    InputError
        A parameter out of its domain, or both or neither of V0 and V, named
        as the CLI names it.
    """

    lam: float
    k: float
    W: Load
    V0: Optional[float] = None
    V: Optional[float] = None

    def __post_init__(self):
        if (self.V0 is None) == (self.V is None):
            raise InputError("V0", "give the speed as V0 or as V, not " + ("neither" if self.V0 is None else "both"))
        lam, k, W = check_tabor(self.lam), check_k(self.k), check_load(self.W)
        if self.V is None:
            V0, V = check_V0(self.V0), None
        else:
            V = check_held_speed(self.V)
            V0 = None if W == PULLOFF else V0_from_speed(V, W)
        for name, value in zip(("lam", "k", "W", "V0", "V"), (lam, k, W, V0, V)):
            object.__setattr__(self, name, value)

    def __repr__(self):
        speed = f"V0={self.V0!r}" if self.V is None else f"V={self.V!r}"
        return f"Problem(lam={self.lam!r}, k={self.k!r}, W={self.W!r}, {speed})"

    @property
    def tabor(self) -> float:
        """lam, by the name the solver modules use."""
        return self.lam

    @property
    def load(self) -> Load:
        """W, by the name the solver modules use."""
        return self.W

    @property
    def pulloff(self) -> bool:
        """True when the load is the pull-off load, to be found."""
        return isinstance(self.W, str)

    @property
    def fixed_speed(self) -> bool:
        """True when V is given and held (a pull-off at a given speed)."""
        return self.V is not None

    def speed(self, load):
        """V = v tau/beta of the case when it carries ``load``: the V given, else V0 a0(load)/beta (eq. 16)."""
        return self.V if self.V is not None else speed_from_V0(self.V0, load)

    def V0_at(self, load):
        """V0 = v tau/a0 of the case when it carries ``load``: the V0 given, else V beta/a0(load)."""
        return self.V0 if self.V is None else V0_from_speed(self.V, load)

    def at_load(self, load, speed=None):
        """The same case at W = ``load``, its speed given as here (V0, so that V follows the load; or the V
        held), or with ``speed`` held at V = ``speed``."""
        if speed is not None:
            return replace(self, W=load, V0=None, V=speed)
        return replace(self, W=load, V0=None) if self.fixed_speed else replace(self, W=load)


def is_pulloff(value):
    """True for the spellings of the pull-off load: "pulloff", "pull-off", "pull_off" (any case)."""
    return isinstance(value, str) and value.strip().lower() in (PULLOFF, "pull-off", "pull_off")


def parse_load(value, where="W"):
    """A load given as number or ``"pulloff"``; returns float or ``PULLOFF``."""
    if is_pulloff(value):
        return PULLOFF
    return require_finite(where, value)


#: largest lam the BEM accepts: beyond it the cohesive zones (width ~ 1/lam^2) are narrower than the
#: meshes resolve within the element cap.
TABOR_MAX = 100.0


def check_tabor(value, where="lam", bem=True):
    """lam as a float; :class:`InputError` unless finite, > 0 and (for the BEM, ``bem``) at most TABOR_MAX."""
    tabor = require_finite(where, value)
    if tabor <= 0:
        raise InputError(where, f"lam must be > 0, got {tabor:g}")
    if bem and tabor > TABOR_MAX:
        raise InputError(where, f"lam must be <= {TABOR_MAX:g} (the BEM's range: the cohesive zones narrow as "
                                f"1/lam^2), got {tabor:g}; beyond it the Persson-Brener estimate with the "
                                "large-lam alpha is there when asked for (--asymptotic; incline.asymptotic in a spec)")
    return tabor


def check_k(value, where="k"):
    """k = E0/E_inf as a float; :class:`InputError` unless in (0, 1]."""
    k = require_finite(where, value)
    if not 0 < k <= 1:
        raise InputError(where, f"k must be in (0, 1], got {k:g}")
    return k


def check_load(value, where="W"):
    """W as a non-zero float, or ``PULLOFF``."""
    load = parse_load(value, where)
    if load != PULLOFF and load == 0:
        raise InputError(where, "W must be non-zero (V0 and F_T* are scaled by sqrt(|W|)); "
                                "use a small load or 'pulloff'")
    return load


def check_V0(value, where="V0"):
    """V0 = v tau/a0 as a float; :class:`InputError` unless finite and > 0."""
    V0 = require_finite(where, value)
    if V0 <= 0:
        raise InputError(where, f"V0 must be > 0, got {V0:g}")
    return V0


def check_speed(value, where="V"):
    """V = v tau/beta as a float; :class:`InputError` unless finite and >= 0."""
    V = require_finite(where, value)
    if V < 0:
        raise InputError(where, f"V must be >= 0, got {V:g}")
    return V


def check_held_speed(value, where="V"):
    """V = v tau/beta of a case given by its speed, as a float; :class:`InputError` unless finite and > 0."""
    V = require_finite(where, value)
    if V <= 0:
        raise InputError(where, f"V must be > 0, got {V:g} (V -> 0 is the relaxed solid: the elastic k = 1)")
    return V


def validate_problem(tabor, k, load, V0, names=("lam", "k", "W", "V0")):
    """(lam, k, W, V0) checked; :class:`InputError` names the first parameter out of its domain."""
    n_lam, n_k, n_W, n_V0 = names
    return check_tabor(tabor, n_lam), check_k(k, n_k), check_load(load, n_W), check_V0(V0, n_V0)


def gap_from_logy(s, tabor):
    """H = (h/eps - 1)/(zeta lam) from s = ln(h/eps), and dH/ds."""
    y = np.exp(s)
    zl = ZETA * tabor
    return (y - 1.0) / zl, y / zl


def logy_from_gap(H, tabor):
    """s = ln(1 + zeta lam H); H must satisfy 1 + zeta lam H > 0."""
    return np.log1p(ZETA * tabor * np.asarray(H, dtype=float))
