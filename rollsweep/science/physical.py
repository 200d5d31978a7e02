"""Physical units at the edge: a cylinder and a rubber in SI units, to and from the dimensionless groups.

Everything inside rollsweep is dimensionless (docs/model.md §2); this
module is the only place where SI units appear.  With E* = E0/(1 - nu^2)
the relaxed plane-strain modulus:

=====================  ==========================================================
beta                   (R^2 Delta_gamma / E*)^(1/3)                      [m]
lam                    sigma0 (R / (Delta_gamma E*^2))^(1/3)                [-]
load scale             (E* R Delta_gamma^2)^(1/3)                         [N/m]
W                      w / load scale                                      [-]
a0                     sqrt(4 |w| R / (pi E*)) = (2/sqrt pi) beta sqrt|W|   [m]
V0                     v tau / a0                                          [-]
V                      v tau / beta = V0 a0/beta                           [-]
f_T                    F_T* load scale a0/R                                 [N/m]
epsilon                Delta_gamma / (zeta sigma0)                          [m]
=====================  ==========================================================

(The paper's eq. 13 carries misprints; these follow docs/model.md §8.)
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from ..errors import InputError
from ..model import PULLOFF, ZETA, parse_load

#: the parameters of a physical system, with units, in the order of the CLI.
PARAMETERS = {"R": "m", "E0": "Pa", "Einf": "Pa", "nu": "-", "tau": "s", "dgamma": "J/m^2", "sigma0": "Pa"}


@dataclass(frozen=True)
class PhysicalSystem:
    """A rigid cylinder of radius R on a standard linear solid with LJ adhesion, in SI units.

    Parameters
    ----------
    R : float
        Cylinder radius [m].
    E0, Einf : float
        Relaxed and instantaneous Young's moduli [Pa], 0 < E0 <= Einf.
    nu : float
        Poisson's ratio, in [0, 0.5].
    tau : float
        Retardation (creep) time [s] of the compliance form (docs/model.md §1).
    dgamma : float
        Work of adhesion Delta_gamma [J/m^2].
    sigma0 : float
        Peak cohesive stress of the LJ law [Pa].
    """

    R: float
    E0: float
    Einf: float
    nu: float
    tau: float
    dgamma: float
    sigma0: float

    def __post_init__(self):
        for name in PARAMETERS:
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                raise InputError(name, f"expected a finite number, got {value!r}")
            if name != "nu" and value <= 0:
                raise InputError(name, f"must be > 0, got {value:g}")
        if not 0 <= self.nu <= 0.5:
            raise InputError("nu", f"Poisson's ratio must be in [0, 0.5], got {self.nu:g}")
        if self.Einf < self.E0:
            raise InputError("Einf", f"the instantaneous modulus must be >= E0 = {self.E0:g}, got {self.Einf:g}")

    @property
    def E_star(self):
        """Relaxed plane-strain modulus E0/(1 - nu^2) [Pa]."""
        return self.E0 / (1.0 - self.nu ** 2)

    @property
    def k(self):
        return self.E0 / self.Einf

    @property
    def beta(self):
        return (self.R ** 2 * self.dgamma / self.E_star) ** (1.0 / 3.0)

    @property
    def tabor(self):
        """Maugis-Tabor parameter lam (docs/model.md §2, with the square on E* of eq. 2 restored)."""
        return self.sigma0 * (self.R / (self.dgamma * self.E_star ** 2)) ** (1.0 / 3.0)

    @property
    def load_scale(self):
        """(E* R Delta_gamma^2)^(1/3) [N/m]: W = w / load_scale."""
        return (self.E_star * self.R * self.dgamma ** 2) ** (1.0 / 3.0)

    @property
    def epsilon(self):
        """Equilibrium distance of the LJ law, Delta_gamma/(zeta sigma0) [m]."""
        return self.dgamma / (ZETA * self.sigma0)

    def load(self, w):
        """W from the load per unit length w [N/m] (> 0 compressive)."""
        return w / self.load_scale

    def load_per_length(self, W):
        """w [N/m] from W."""
        return W * self.load_scale

    def hertz_half_width(self, w):
        """a0 = sqrt(4 |w| R/(pi E*)) [m] (w a number or an array)."""
        return np.sqrt(4.0 * np.abs(w) * self.R / (math.pi * self.E_star))

    def speed(self, v, w):
        """V0 = v tau/a0 from the speed v [m/s] at the load w [N/m]."""
        return v * self.tau / self.hertz_half_width(w)

    def retardation_length(self, v):
        """V = v tau/beta [-] from the speed v [m/s]: the distance rolled in one retardation time, in units of
        beta (the V of a pull-off at a given speed)."""
        return v * self.tau / self.beta

    def velocity(self, V0, W):
        """v [m/s] from V0 at the load W."""
        return V0 * self.hertz_half_width(self.load_per_length(W)) / self.tau

    def friction_force(self, FT_star, W):
        """f_T [N/m] from F_T* at the load W: f_T = F_T* (E* R Delta_gamma^2)^(1/3) a0/R."""
        return FT_star * self.load_scale * self.hertz_half_width(self.load_per_length(W)) / self.R

    def length(self, X):
        """x [m] from X = x/beta."""
        return X * self.beta

    def pressure(self, P):
        """p [Pa] from P = p/sigma0."""
        return P * self.sigma0

    def as_dict(self):
        return asdict(self)


def dimensionless_case(system, w, v, where=("w", "v")):
    """The rolling method's parameters of a case given as the load per length w [N/m] (or "pulloff") and the
    speed v [m/s].

    A loaded case is (lam, k, W, V0).  A pull-off case holds the speed v: its
    a0, and so its V0, depend on the pull-off load still to be found, so it
    is given as (lam, k, "pulloff", V = v tau/beta) and the solver finds V0
    with the load.  Errors name ``where``.

    Returns
    -------
    dict
        ``lam``, ``k``, ``W`` and either ``V0`` or ``V``.
    """
    load = parse_load(w, where[0])
    if load != PULLOFF and load == 0:
        raise InputError(where[0], "the load per length must be non-zero (or 'pulloff')")
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise InputError(where[1], f"expected a finite speed, got {v!r}")
    if v <= 0:
        raise InputError(where[1], f"the speed must be > 0, got {v:g}")
    if load == PULLOFF:
        return {"lam": system.tabor, "k": system.k, "W": PULLOFF, "V": float(system.retardation_length(v))}
    return {"lam": system.tabor, "k": system.k, "W": system.load(load), "V0": float(system.speed(v, load))}


def results_per_length(system, W, V0, FT_star, contact_width):
    """Load w [N/m], speed v [m/s], a0 [m], friction f_T [N/m], mu = f_T/|w| and the contact width [m].

    From the dimensionless load, speed, F_T* and contact width (numbers, or
    arrays of a sweep's table).
    """
    w = system.load_per_length(W)
    f_T = system.friction_force(FT_star, W)
    return {"w": w, "v": system.velocity(V0, W), "a0": system.hertz_half_width(w), "f_T": f_T,
            "mu": f_T / np.abs(w), "contact_width": system.length(contact_width)}


def results_in_si(system, result):
    """The results of a :class:`rollsweep.solvers.result.SolveResult` in SI units (a JSON-ready dict)."""
    out = {"beta": system.beta, "epsilon": system.epsilon, "lam": system.tabor, "k": system.k}
    if result.W is None or not result.converged:
        return out
    si = results_per_length(system, result.W, result.V0, result.FT_star, result.x_leading - result.x_trailing)
    out.update({name: float(value) for name, value in si.items()})
    return out


def system_from_mapping(values, prefix="physical"):
    """A PhysicalSystem from a mapping with exactly the keys of :data:`PARAMETERS` (errors name ``prefix.key``)."""
    if not isinstance(values, dict):
        raise InputError(prefix, "expected a mapping of " + ", ".join(PARAMETERS))
    unknown = [key for key in values if key not in PARAMETERS]
    if unknown:
        raise InputError(f"{prefix}.{unknown[0]}", f"unknown key (expected {', '.join(PARAMETERS)})")
    missing = [key for key in PARAMETERS if key not in values]
    if missing:
        raise InputError(prefix, f"missing {', '.join(missing)}")
    converted = {}
    for key in PARAMETERS:
        value = values[key]
        if isinstance(value, str):
            try:
                value = float(value)
            except ValueError:
                pass
        converted[key] = value
    try:
        return PhysicalSystem(**converted)
    except InputError as exc:
        raise InputError(f"{prefix}.{exc.where}", exc.message) from None
