"""The Persson–Brener prefactor alpha from computed F_T*(V0) (paper section 3.1, eqs. 21–22).

alpha links the cut-off stress of PB theory to the LJ cohesive stress,
sigma_c = alpha sigma0.  For each group of cases sharing (lam, k, W) it is
found three ways:

* ``alpha_low`` from the low-speed line F_T* = (2 pi)^2 alpha^2 lam^2 V0 (eq. 21),
  over the lowest run of speeds whose local slope d ln F_T*/d ln V0 is 1
  within :data:`SLOPE_BAND`;
* ``alpha_mid`` from the intermediate line
  F_T* = pi sqrt(2 pi) alpha lam |W|^(-1/4) pi^(-1/4) V0^(1/2) (eq. 22), over the
  longest run below the friction peak whose local slope is 1/2 within the band;
* ``alpha_pb`` from a least-squares fit (in ln F_T*) of the full PB curve
  (:func:`rollsweep.science.theory.friction_star`) over the speeds up to the peak,
  where the crack picture holds (paper, footnote 1).

Each line is also fitted with a free slope (``slope_low``, ``slope_mid``),
and every fit reports its V0 range and the rms residual of ln F_T*.

Beside the fits, ``alpha_exact`` is eq. 21's alpha without a fit: the exact
limit c = lim F_T*/V0 of the group from one relaxed solve
(:func:`rollsweep.solvers.lowspeed.low_speed_limit`), alpha = sqrt(c)/(2 pi lam).
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Optional

import numpy as np
from scipy.optimize import minimize_scalar

from ..model import PULLOFF
from . import theory

#: a local slope within this distance of 1 (or 1/2) belongs to the low (intermediate) regime.
SLOPE_BAND = 0.15
#: fewest points a regime needs.
MIN_POINTS = 3


@dataclass
class AlphaFit:
    """alpha of one (lam, k, W) group; None (with a note) where a regime is not found."""

    lam: float
    k: float
    W: object
    points: int
    alpha_low: Optional[float] = None
    low_V0_min: Optional[float] = None
    low_V0_max: Optional[float] = None
    slope_low: Optional[float] = None
    residual_low: Optional[float] = None
    alpha_mid: Optional[float] = None
    mid_V0_min: Optional[float] = None
    mid_V0_max: Optional[float] = None
    slope_mid: Optional[float] = None
    residual_mid: Optional[float] = None
    alpha_pb: Optional[float] = None
    pb_V0_min: Optional[float] = None
    pb_V0_max: Optional[float] = None
    alpha_exact: Optional[float] = None
    FT_over_V0_limit: Optional[float] = None
    limit_error: Optional[float] = None
    residual_pb: Optional[float] = None
    V0_peak: Optional[float] = None
    FT_peak: Optional[float] = None
    note: str = ""

    def as_dict(self):
        return asdict(self)


#: rms residual of ln F_T* above which the full Persson-Brener fit is flagged as poor (a 20 % misfit).
POOR_FIT_RMS = 0.2


def local_slopes(V0, F):
    """d ln F / d ln V0 by (non-uniform) central differences."""
    return np.gradient(np.log(F), np.log(V0))


def _runs(mask):
    """(start, stop) of the runs of True in a boolean array."""
    runs, start = [], None
    for i, m in enumerate(mask):
        if m and start is None:
            start = i
        elif not m and start is not None:
            runs.append((start, i))
            start = None
    if start is not None:
        runs.append((start, len(mask)))
    return runs


def _line_fit(lnV, lnF):
    slope, intercept = np.polyfit(lnV, lnF, 1)
    return float(slope)


def fit_group(V0, FT, W, tabor, k, load_label=None):
    """Fit alpha three ways for one group (arrays over V0; W may vary, as for pull-off cases).

    Parameters
    ----------
    V0, FT, W : array_like
        Speeds, computed F_T* (> 0) and loads of the group's converged cases.
    tabor, k : float
    load_label : object
        What to report as the group's W (a number or ``"pulloff"``).
    """
    V0, FT, W = (np.asarray(a, dtype=float) for a in (V0, FT, W))
    order = np.argsort(V0)
    V0, FT, W = V0[order], FT[order], W[order]
    fit = AlphaFit(tabor, k, load_label if load_label is not None else float(W[0]), int(V0.size))
    if V0.size < MIN_POINTS:
        fit.note = f"only {V0.size} converged cases with F_T* > 0"
        return fit
    peak = int(np.argmax(FT))
    fit.V0_peak, fit.FT_peak = float(V0[peak]), float(FT[peak])
    slopes = local_slopes(V0, FT)
    notes = []
    low = [r for r in _runs(np.abs(slopes - 1.0) < SLOPE_BAND) if r[1] - r[0] >= MIN_POINTS]
    if low:
        a, b = low[0]
        alphas = np.sqrt(FT[a:b] / theory.friction_star_low(V0[a:b], tabor, 1.0))
        fit.alpha_low, fit.residual_low = _geometric_mean_and_residual(alphas, power=2)
        fit.low_V0_min, fit.low_V0_max = float(V0[a]), float(V0[b - 1])
        fit.slope_low = _line_fit(np.log(V0[a:b]), np.log(FT[a:b]))
    else:
        notes.append("no low-speed regime of slope 1")
    rising = np.arange(V0.size) <= peak
    mid = [r for r in _runs((np.abs(slopes - 0.5) < SLOPE_BAND) & rising) if r[1] - r[0] >= MIN_POINTS]
    if mid:
        a, b = max(mid, key=lambda r: r[1] - r[0])
        line = np.array([theory.friction_star_intermediate(v, tabor, w, 1.0) for v, w in zip(V0[a:b], W[a:b])])
        fit.alpha_mid, fit.residual_mid = _geometric_mean_and_residual(FT[a:b] / line, power=1)
        fit.mid_V0_min, fit.mid_V0_max = float(V0[a]), float(V0[b - 1])
        fit.slope_mid = _line_fit(np.log(V0[a:b]), np.log(FT[a:b]))
    else:
        notes.append("no intermediate regime of slope 1/2 below the peak")
    fit.alpha_pb, fit.residual_pb = fit_full_curve(V0[rising], FT[rising], W[rising], tabor, k)
    fit.pb_V0_min, fit.pb_V0_max = float(V0[0]), float(V0[peak])
    if peak in (0, V0.size - 1):
        edge = "first" if peak == 0 else "last"
        notes.append(f"the friction peak is not bracketed: the largest F_T* is at the {edge} speed of the grid "
                     f"(V0 = {V0[peak]:.3g}); extend V0 to find it")
    if fit.residual_pb is not None and fit.residual_pb > POOR_FIT_RMS:
        notes.append(f"poor Persson-Brener fit: rms of ln F_T* = {fit.residual_pb:.2f} > {POOR_FIT_RMS}")
    fit.note = "; ".join(notes)
    return fit


def _geometric_mean_and_residual(alphas, power):
    """The least-squares alpha in ln F (F proportional to alpha^power) and the rms residual of ln F."""
    ln = np.log(alphas)
    centre = float(np.mean(ln))
    return math.exp(centre), float(np.sqrt(np.mean((power * (ln - centre)) ** 2)))


def fit_full_curve(V0, FT, W, tabor, k):
    """(alpha, rms residual of ln F_T*) of the full PB curve (eq. 17) fitted to F_T*(V0) by least squares in ln F_T*."""
    def misfit(ln_alpha):
        model = np.array([theory.friction_star(v, tabor, w, k, math.exp(ln_alpha)) for v, w in zip(V0, W)])
        return float(np.mean((np.log(FT) - np.log(model)) ** 2))

    grid = np.linspace(math.log(1e-3), math.log(1e3), 61)
    best = grid[int(np.argmin([misfit(g) for g in grid]))]
    step = grid[1] - grid[0]
    res = minimize_scalar(misfit, bounds=(best - step, best + step), method="bounded", options={"xatol": 1e-10})
    return math.exp(res.x), math.sqrt(res.fun)


def fit_table(table):
    """alpha for every (lam, k, W) group of an archive's scalar table (:func:`rollsweep.sweeps.archive.read_table`)."""
    ok = (table["status"] == "ok") & np.isfinite(table["FT_star"]) & (table["FT_star"] > 0)
    groups = {}
    for i in np.flatnonzero(ok):
        label = PULLOFF if table["pulloff"][i] else float(table["W"][i])
        groups.setdefault((float(table["lam"][i]), float(table["k"][i]), label), []).append(i)
    fits = []
    for (tabor, k, label), idx in sorted(groups.items(), key=lambda item: (item[0][0], item[0][1], str(item[0][2]))):
        idx = np.array(idx)
        fits.append(fit_group(table["V0"][idx], table["FT_star"][idx], table["W"][idx], tabor, k, label))
    return fits


def add_exact_alpha(fits, material_options=None):
    """Set ``alpha_exact`` (and the limit c with its error) of every fit from its low-speed limit.

    ``material_options`` is a sweep's ``material:`` block (None: the SLS of each k).
    A limit that does not converge leaves the fit's exact alpha None, with a note.
    """
    from ..bem.materials import material_from_settings
    from ..solvers.lowspeed import low_speed_limit

    for fit in fits:
        limit = low_speed_limit(fit.lam, fit.k, fit.W, material=material_from_settings(material_options, fit.k))
        if limit.converged:
            fit.alpha_exact, fit.FT_over_V0_limit, fit.limit_error = (limit.alpha_low, limit.FT_star_over_V0,
                                                                      limit.error_estimate)
        else:
            fit.note = "; ".join(filter(None, [fit.note, f"low-speed limit: {limit.reason}"]))
    return fits


def fit_archive(path, store=True, exact=True):
    """Fit every group of an archive; with ``exact``, add each group's exact alpha of eq. 21;
    with ``store``, keep the table as ``/analysis/alpha`` in the archive."""
    from ..sweeps import archive
    from ..sweeps.journal import ArchiveLock

    fits = fit_table(archive.read_table(path, "point", "fit-alpha (F_T* against V0)"))
    if exact:
        add_exact_alpha(fits, archive.header(path)["settings"].get("material"))
    if store:
        rows = []
        for f in fits:
            row = f.as_dict()
            row["pulloff"] = row["W"] == PULLOFF
            row["W"] = None if row["pulloff"] else row["W"]
            rows.append(row)
        with ArchiveLock(path):
            archive.store_analysis(path, "alpha", rows, attrs={"slope_band": SLOPE_BAND, "min_points": MIN_POINTS,
                                                               "method": "rollsweep.science.fits (eqs. 21, 22, 17)"})
    return fits


def format_fits(fits):
    """A readable table of alpha fits."""
    def num(v, fmt=".4g"):
        return "-" if v is None else format(v, fmt)

    def span(a, b):
        return "" if a is None else f"[{a:.3g}, {b:.3g}]"

    lines = [f"{'lam':>6} {'k':>8} {'W':>8} | {'alpha_exact':>11} | {'alpha_low':>9} {'V0 range':>18} {'slope':>6} | "
             f"{'alpha_mid':>9} {'V0 range':>18} {'slope':>6} | {'alpha_pb':>8} {'rms':>6} | {'V0_peak':>7}"]
    for f in fits:
        W = f.W if isinstance(f.W, str) else f"{f.W:g}"
        lines.append(f"{f.lam:>6g} {f.k:>8g} {W:>8} | {num(f.alpha_exact, '.5g'):>11} | "
                     f"{num(f.alpha_low):>9} {span(f.low_V0_min, f.low_V0_max):>18} "
                     f"{num(f.slope_low, '.3f'):>6} | {num(f.alpha_mid):>9} {span(f.mid_V0_min, f.mid_V0_max):>18} "
                     f"{num(f.slope_mid, '.3f'):>6} | {num(f.alpha_pb):>8} {num(f.residual_pb, '.3f'):>6} | "
                     f"{num(f.V0_peak, '.3g'):>7}" + (f"  ({f.note})" if f.note else ""))
    return "\n".join(lines)
