"""A converged solution on one mesh, and what is measured on it (shared by the solver and the pull-off search)."""
from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ..bem.contact import contact_measures
from ..bem.equations import BemSystem
from ..errors import NumericalFailure
from ..model import friction_star_factor, gap_from_logy, lj_pressure


class SolveFailure(NumericalFailure):
    """A level could not be solved (carries the reason)."""


class TaborStall(SolveFailure):
    """The continuation in lam stopped short of its target: at lam = ``tabor``, where ``level`` was the last
    state solved (not pickled: the solver catches it in the same process)."""

    def __init__(self, tabor, level=None):
        super().__init__(f"continuation in lam stalled at lam = {tabor:.4g}")
        self.tabor, self.level = tabor, level

    def __reduce__(self):
        return TaborStall, (self.tabor,)


class RouteStall(SolveFailure):
    """A loaded case's route failed after its cold start at a route load had succeeded: ``reached`` =
    (that load, the Level solved there at the goal's lam), a loaded state on the same branch (not pickled:
    the solver catches it in the same process)."""

    def __init__(self, message, reached=None):
        super().__init__(message)
        self.reached = reached

    def __reduce__(self):
        return RouteStall, (str(self),)


@dataclass
class Level:
    """A converged solution on one mesh."""

    system: BemSystem
    s: np.ndarray
    approach: float
    load: float
    iterations: int
    #: sign of det B of the solve's bordered Jacobian (under load control > 0 on the stable branch); 0: not kept
    det_sign: int = 0

    @property
    def mesh(self):
        return self.system.mesh

    def guess(self):
        """(X, s, Delta): what a neighbouring solve interpolates from."""
        return self.mesh.nodes, self.s, self.approach

    @cached_property
    def friction(self):
        """(F_T*, F_T* moment) of this level (:func:`friction`)."""
        return friction(self)

    def observed(self, functional, *args):
        """``functional(self, *args)``, computed once per level (the refinement asks again as levels are added)."""
        cache = self.__dict__.setdefault("_observed", {})
        key = (functional, *map(id, args))
        if key not in cache:
            cache[key] = functional(self, *args)
        return cache[key]


def measure(level):
    """:func:`contact_measures` of a level."""
    return measure_state(level.system, level.s)


def measure_state(system, s):
    """:func:`contact_measures` of the state ``s`` on ``system`` (a level's, or a point of a traced curve)."""
    H, _ = gap_from_logy(s, system.tabor)
    return contact_measures(system.mesh.nodes, system.pressure(s), H)


def guess_measures(guess, tabor):
    """:func:`contact_measures` of a guess (X, s, Delta) carried from another mesh."""
    X, s, _ = guess
    H, _ = gap_from_logy(s, tabor)
    return contact_measures(X, lj_pressure(np.exp(s)), H)


def friction(level):
    """F_T* from -int P dU/dX dX (eq. 14) and from the moment form int P X dX."""
    system = level.system
    X, widths = system.mesh.nodes, system.mesh.widths
    P = system.pressure(level.s)
    slope = system.coupling * (system.D @ P)
    factor = friction_star_factor(system.tabor, level.load)
    return -factor * float(widths @ (P * slope)), factor * float(widths @ (P * X))
