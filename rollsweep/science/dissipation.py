"""Friction from the power dissipated in the bulk (docs/model.md §4, the third friction formula).

A pressure p(x - vt) moving over the half-plane does work at the rate
f_T v = -v int p du/dx dx, all of it dissipated in the bulk.  With
u = (2c/pi) K * p (c = lam in the adhesive units of docs/model.md, 1 in the
adhesion-free units of :mod:`rollsweep.solvers.adhesionless`), the Fourier transform
p^(s) = int p e^(-isx) dx, and the retarded compliance of the material
(in units of the relaxed one)

    Im C(w) = sum_m w_m w tau_m / (1 + (w tau_m)^2),    w = s V,

Parseval's theorem gives

    -int p du/dx dx = c (2/pi) int_0^inf Im C(s V) |p^(s)|^2 ds.

The instantaneous part of the compliance (k) and the real part drop out:
they store energy and give it back.  For piecewise-constant pressure
elements p^ is exact element by element.
"""
from __future__ import annotations

import math

import numpy as np
from scipy import integrate


def pressure_transform_squared(s, boundaries, pressure):
    """|p^(s)|^2 of piecewise-constant pressure on elements [boundaries[j], boundaries[j+1]]."""
    if s == 0:
        return float(np.sum(pressure * np.diff(boundaries))) ** 2
    phase = np.exp(-1j * s * boundaries)
    return float(abs(np.sum(pressure * (phase[1:] - phase[:-1]) / (-1j * s))) ** 2)


def dissipation_integral(boundaries, pressure, material, V, decades_below=4):
    """I = (2/pi) int_0^inf Im C(sV) |p^(s)|^2 ds, so that -int p du/dx dx = c I.

    The integral runs up to 200 over the smallest element width (beyond it
    the integrand of a piecewise-constant pressure falls as s^-3); pieces a
    tenth of a decade long keep quad on the oscillations of p^.
    """
    boundaries = np.asarray(boundaries, dtype=float)
    pressure = np.asarray(pressure, dtype=float)
    length = boundaries[-1] - boundaries[0]
    s_max = 200.0 / float(np.min(np.diff(boundaries)))
    s_min = 10.0 ** (-decades_below) / length

    def integrand(s):
        return float(material.loss_compliance(s * V)) * pressure_transform_squared(s, boundaries, pressure)

    points = np.concatenate([[0.0], np.logspace(math.log10(s_min), math.log10(s_max),
                                                int(10 * math.log10(s_max / s_min)) + 1)])
    total = sum(integrate.quad(integrand, a, b, limit=200)[0] for a, b in zip(points[:-1], points[1:]))
    return 2.0 / math.pi * total
