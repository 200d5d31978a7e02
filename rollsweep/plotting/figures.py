"""The paper's figures from archives (Figs. 2, 3, 5–8) and from theory alone (Figs. 4, 9), and beyond them.

``alpha-lam`` carries the paper's Fig. 6 to lam = 100 (alpha and the friction peak).

Each ``figN`` function takes an archive path (or nothing, for the theory
figures) and returns a matplotlib Figure; :func:`draw` also returns the notes
on what the archive lacks for the figure (one line each, which ``rollsweep
plot`` prints), and :func:`save` writes a figure by the file's extension (PNG,
PDF, SVG).  Labels are mathtext with the symbols of docs/model.md.  The sign convention is the project's: the
cylinder moves towards +X, the trailing edge is at X < 0 (the paper draws
Fig. 2 mirrored, trailing edge on the right).
"""
from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..bem.materials import power_law_spectrum
from ..errors import ArchiveError, InputError
from ..model import PULLOFF
from ..science import fits, theory
from ..sweeps import archive

#: line colours by position in a list of groups.
COLOURS = ("black", "tab:blue", "tab:red", "tab:green", "tab:orange", "tab:purple", "tab:brown", "tab:gray",
           "tab:olive", "tab:cyan")
FORMATS = (".png", ".pdf", ".svg")
#: a panel with more curves than this has an unreadable legend: the archive is not the figure's sweep.
MAX_CURVES = 8

#: axis labels shared by the figures (mathtext).
V0_LABEL = r"$V_0 = v\tau/a_0$"
ALPHA_LABEL = r"$\alpha = \sigma_c/\sigma_0$"
FT_LABEL = r"$F_T^*$"


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _table(path, figure):
    table = archive.read_table(path, "point", figure)
    ok = table["status"] == "ok"
    if not ok.any():
        raise ArchiveError(f"{path}: no converged case to plot for {figure}")
    return {name: values[ok] for name, values in table.items()}


def _require(table, condition, what, path):
    if not np.any(condition):
        raise ArchiveError(f"{path}: {what} (run the figure's config, configs/)")


def fig2(path, notes=None):
    """Pressure P(X) and the friction integrand -P dU/dX (paper Fig. 2): lam = 3 and 0.1, W = +-0.1, V0 = 1, 100."""
    notes = [] if notes is None else notes
    plt = _pyplot()
    table = _table(path, "fig2")
    lams = sorted(set(table["lam"]), reverse=True)
    fig, axes = plt.subplots(2, len(lams), figsize=(5.5 * len(lams), 7.5), squeeze=False, layout="constrained")
    speeds = sorted(set(table["V0"]))
    drawn = 0
    _note_crowded(notes, path, "fig2", {f"lam = {lam:g}": np.count_nonzero(table["lam"] == lam) for lam in lams})
    for col, lam in enumerate(lams):
        span = [np.inf, -np.inf]
        for i in np.flatnonzero(table["lam"] == lam):
            try:
                f = archive.fields_of(path, table["key"][i])
            except ArchiveError:
                continue
            if "P" not in f or "U" not in f:
                continue
            X, P, U = f["X"], f["P"], f["U"]
            colour = COLOURS[1 + speeds.index(table["V0"][i]) % (len(COLOURS) - 1)]
            style = "-" if table["W"][i] > 0 else "--"
            label = rf"$W = {table['W'][i]:g}$, $V_0 = {table['V0'][i]:g}$"
            axes[0, col].plot(X, P, style, color=colour, label=label)
            axes[1, col].plot(X, -P * np.gradient(U, X), style, color=colour, label=label)
            active = X[np.abs(P) > 0.01 * np.abs(P).max()]
            span = [min(span[0], active.min()), max(span[1], active.max())]
            drawn += 1
        axes[0, col].set_title(rf"$\lambda = {lam:g}$, $k = {table['k'][0]:g}$")
        axes[0, col].set_ylabel(r"$P = p/\sigma_0$")
        axes[1, col].set_ylabel(r"$-P\,\mathrm{d}U/\mathrm{d}X$")
        for ax in axes[:, col]:
            if np.isfinite(span[0]):
                pad = 0.15 * (span[1] - span[0])
                ax.set_xlim(span[0] - pad, span[1] + pad)
            ax.set_xlabel(r"$X = x/\beta$ (rolling towards $+X$, trailing edge at $X < 0$)")
            ax.axhline(0.0, color="0.7", lw=0.5)
            if ax.get_legend_handles_labels()[0]:
                ax.legend(fontsize=8)
    if not drawn:
        raise ArchiveError(f"{path}: no stored P and U fields (configs/fig2.yaml keeps them)")
    return fig


def _alpha_fits(table):
    return {(f.lam, f.k, f.W): f for f in fits.fit_table(table)}


def fig3(path, notes=None):
    """F_T* against V0 with the PB lines of eqs. 21 (slope 1) and 22 (slope 1/2) (paper Fig. 3).

    Eq. 21's line uses the exact alpha of the low-speed limit (one relaxed
    solve per curve on the plane, :func:`rollsweep.science.fits.add_exact_alpha`),
    eq. 22's the fitted one.  Each line is drawn over the speeds where it
    stays below the curve's peak (it is the slow-speed side of the bell).
    """
    notes = [] if notes is None else notes
    plt = _pyplot()
    table = _table(path, "fig3")
    fitted = _alpha_fits(table)
    fits.add_exact_alpha([f for f in fitted.values() if f.W != PULLOFF and f.W > 0],
                         archive.header(path)["settings"].get("material"))
    lams = sorted(set(table["lam"]))
    ncols = min(2, len(lams))
    nrows = math.ceil(len(lams) / ncols)
    fig, axes = plt.subplots(nrows, ncols, figsize=(5.5 * ncols, 4.2 * nrows), squeeze=False, layout="constrained")
    lines, curves = 0, {}
    for ax, lam in zip(axes.flat, lams):
        sel = (table["lam"] == lam) & ~table["pulloff"]
        ks = sorted(set(table["k"][sel]))
        groups = [(W, k) for W in sorted(set(table["W"][sel]), reverse=True) for k in ks]
        curves[f"lam = {lam:g}"] = len(groups)
        top = np.nanmax(table["FT_star"][sel])
        for W, k in groups:
            idx = np.flatnonzero(sel & (table["W"] == W) & (table["k"] == k))
            if not idx.size:
                continue
            idx = idx[np.argsort(table["V0"][idx])]
            V0, F = table["V0"][idx], table["FT_star"][idx]
            on = W > 0
            # on the plane: solid, filled circles; under it: dashed, open squares; one colour per k
            colour = ("black" if on else "0.45") if len(ks) == 1 else COLOURS[ks.index(k) % len(COLOURS)]
            ax.loglog(V0, F, "-" if on else "--", color=colour, marker="o" if on else "s", ms=3,
                      mfc=colour if on else "white",
                      label=rf"$W = {W:g}$" + ("" if len(ks) == 1 else rf", $k = {k:g}$") + ("" if on else " (under)"))
            fit = fitted.get((lam, k, W))
            if fit is None or not on:
                continue
            bound = 1.5 * np.nanmax(F)
            alpha_low = fit.alpha_exact if fit.alpha_exact is not None else fit.alpha_low
            if alpha_low is not None:
                line = theory.friction_star_low(V0, lam, alpha_low)
                keep = line <= bound
                ax.loglog(V0[keep], line[keep], "-", color="tab:blue", lw=1,
                          label=rf"eq. 21, $\alpha = {alpha_low:.4g}$" + (" (exact)" if fit.alpha_exact else ""))
                lines += 1
            if fit.alpha_mid is not None:
                line = theory.friction_star_intermediate(V0, lam, W, fit.alpha_mid)
                keep = line <= bound
                ax.loglog(V0[keep], line[keep], "-.", color="tab:red", lw=1,
                          label=rf"eq. 22, $\alpha = {fit.alpha_mid:.3g}$")
                lines += 1
        ax.set_ylim(top * 1e-4, top * 3)
        ax.set_title(rf"$\lambda = {lam:g}$" + (rf", $k = {ks[0]:g}$" if len(ks) == 1 else ""))
        ax.set_xlabel(V0_LABEL)
        ax.set_ylabel(FT_LABEL)
        ax.legend(fontsize=7)
    for ax in axes.flat[len(lams):]:
        ax.set_visible(False)
    _note_crowded(notes, path, "fig3", curves)
    if not lines:
        notes.append(f"{path}: no curve on the plane spans enough speeds for a Persson-Brener line "
                     "(configs/fig3.yaml has 61 speeds from 1e-3 to 1e3)")
    return fig


def fig4(path=None, k=1e-3, notes=None):
    """PB friction f_T/Delta_gamma against u = v/v0 for the SLS (paper Fig. 4), with the asymptotes of eq. 18."""
    plt = _pyplot()
    u = np.logspace(-4, 6, 301)
    fig, ax = plt.subplots(figsize=(5.5, 4.2), layout="constrained")
    ax.loglog(u, theory.friction_over_gamma(u, k), color="black",
              label=rf"PB, $k = {k:g}$: $G_t/\Delta\gamma - \Delta\gamma/G_t$")
    ax.loglog(u, theory.low_speed_asymptote(u, k), "-", color="tab:blue", lw=1, label=r"$(1 - k)\,u$")
    ax.loglog(u, theory.intermediate_asymptote(u), "--", color="tab:red", lw=1, label=r"$u^{1/2}$")
    ax.axhline(theory.high_speed_limit(k), color="0.5", lw=0.8, ls=":", label=r"$1/k - k$")
    ax.set_ylim(1e-4, 3.0 / k)
    ax.set_xlabel(r"$u = v/v_0$")
    ax.set_ylabel(r"$f_T/\Delta\gamma$")
    ax.legend(fontsize=8)
    return fig


def _alpha_axes(plt, xlabel, log_x=True):
    fig, ax = plt.subplots(figsize=(7.6, 4.6), layout="constrained")
    if log_x:
        ax.set_xscale("log")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ALPHA_LABEL)
    return fig, ax


#: how each alpha of :class:`rollsweep.science.fits.AlphaFit` is drawn: (attribute, marker, line, legend).
ALPHA_METHODS = (("alpha_low", "o", "none", "eq. 21 (slope 1)"), ("alpha_mid", "s", "none", "eq. 22 (slope 1/2)"),
                 ("alpha_pb", "^", "-", "full PB"))


def _plot_alpha(ax, x, group, colour, filled=True):
    """The three alphas of one series: colour for the series, marker for the method."""
    for attr, marker, line, _ in ALPHA_METHODS:
        xs = [xv for xv, f in zip(x, group) if getattr(f, attr) is not None]
        ys = [getattr(f, attr) for f in group if getattr(f, attr) is not None]
        if xs:
            ax.plot(xs, ys, marker=marker, ls=line, color=colour, mfc=colour if filled else "white", ms=6)


def _alpha_legends(ax, series):
    """Two legends right of the panel, clear of the data: the series (colour; filled on, open under) and the methods."""
    from matplotlib.lines import Line2D

    first = ax.legend(handles=[Line2D([], [], color=c, marker="o", ls="-", mfc=c if filled else "white", label=label)
                               for label, c, filled in series], fontsize=7, loc="upper left",
                      bbox_to_anchor=(1.02, 1.0), title="series", title_fontsize=7)
    ax.add_artist(first)
    ax.legend(handles=[Line2D([], [], color="0.3", marker=m, ls=line, label=label)
                       for _, m, line, label in ALPHA_METHODS], fontsize=7, loc="lower left",
              bbox_to_anchor=(1.02, 0.0), title="alpha from", title_fontsize=7)


def _alpha_figure(path, figure, xlabel, group_of, x_of, label_of, filled_of=lambda group: True, notes=None,
                  x_name="the x axis"):
    """alpha of every (lam, k, W) group of an archive, one series per ``group_of`` value, against ``x_of``."""
    notes = [] if notes is None else notes
    plt = _pyplot()
    all_fits = [f for f in fits.fit_table(_table(path, figure)) if f.W != PULLOFF]
    fig, ax = _alpha_axes(plt, xlabel)
    keys = sorted({group_of(f) for f in all_fits})
    series = []
    for n, key in enumerate(keys):
        group = sorted((f for f in all_fits if group_of(f) == key), key=x_of)
        colour = COLOURS[n % len(COLOURS)]
        _plot_alpha(ax, [x_of(f) for f in group], group, colour, filled=filled_of(key))
        series.append((label_of(key), colour, filled_of(key)))
    _note_crowded(notes, path, figure, {"the panel": len(keys)})
    xs = {x_of(f) for f in all_fits}
    if len(xs) < 3:
        notes.append(f"{path}: {figure} plots alpha against {x_name}, and the archive holds {len(xs)} value(s) "
                     f"of it (configs/{figure}.yaml)")
    if not any(f.alpha_low or f.alpha_mid or f.alpha_pb for f in all_fits):
        notes.append(f"{path}: no curve spans enough speeds to fit alpha (configs/{figure}.yaml)")
    if series:
        _alpha_legends(ax, series)
    return fig


def fig5(path, notes=None):
    """alpha against the load |W| (paper Fig. 5); filled W > 0 (on), open W < 0 (under)."""
    return _alpha_figure(path, "fig5", r"$|W|$", lambda f: (f.lam, -np.sign(f.W)), lambda f: abs(f.W),
                         lambda g: rf"$\lambda = {g[0]:g}$, $W {'>' if g[1] < 0 else '<'} 0$", lambda g: g[1] < 0,
                         notes=notes, x_name="|W|")


def fig6(path, notes=None):
    """alpha against lam (paper Fig. 6)."""
    return _alpha_figure(path, "fig6", r"$\lambda$ (Maugis$-$Tabor)", lambda f: -f.W, lambda f: f.lam,
                         lambda g: rf"$W = {-g:g}$", lambda g: g < 0, notes=notes, x_name="lam")


def fig7(path, notes=None):
    """alpha against 1/k (paper Fig. 7)."""
    return _alpha_figure(path, "fig7", r"$1/k = E_\infty/E_0$", lambda f: (f.lam, f.W), lambda f: 1.0 / f.k,
                         lambda g: rf"$\lambda = {g[0]:g}$, $W = {g[1]:g}$", notes=notes, x_name="1/k")


def stored_or_fitted_alphas(path, figure, notes):
    """The alpha fits of an archive's groups on the plane or under it (no pull-off groups).

    The table ``rollsweep fit-alpha`` stores (``/analysis/alpha``, with the
    exact alpha of eq. 21) when the archive has one; otherwise the fits of
    :func:`rollsweep.science.fits.fit_table`, without the exact alpha, and a note.
    """
    try:
        rows = archive.read_analysis(path, "alpha")
    except ArchiveError:
        notes.append(f"{path}: no stored alpha table; run 'rollsweep fit-alpha {path}' first to add the exact "
                     f"alpha of eq. 21 (one relaxed solve per lam) to {figure}")
        return [f for f in fits.fit_table(_table(path, figure)) if f.W != PULLOFF]
    names = set(fits.AlphaFit.__dataclass_fields__)
    return [fits.AlphaFit(**{key: value for key, value in row.items() if key in names})
            for row in rows if not row.get("pulloff")]


def alpha_lam(path, notes=None):
    """alpha and the friction peak against lam up to the BEM's limit (issue 10, beyond the paper's Fig. 6).

    Left: the exact alpha of eq. 21 (dashed), the fitted alphas of eqs. 21 and 22
    and of the full PB curve (markers), one colour per (k, W).  Right: the
    peak friction F_T* and the speed V0 where it is, against lam.
    """
    notes = [] if notes is None else notes
    plt = _pyplot()
    groups = {}
    for f in stored_or_fitted_alphas(path, "alpha-lam", notes):
        groups.setdefault((f.k, f.W), []).append(f)
    if not groups:
        raise ArchiveError(f"{path}: no groups on or under the plane to plot (configs/alpha-lam.yaml)")
    fig, (left, right) = plt.subplots(1, 2, figsize=(10.5, 4.4), layout="constrained")
    peak_speed = right.twinx()
    series = []
    for n, key in enumerate(sorted(groups)):
        group = sorted(groups[key], key=lambda f: f.lam)
        colour = COLOURS[n % len(COLOURS)]
        exact = [(f.lam, f.alpha_exact) for f in group if f.alpha_exact is not None]
        if exact:
            left.plot(*zip(*exact), "--", color=colour, lw=1.5)
        _plot_alpha(left, [f.lam for f in group], group, colour)
        peaks = [(f.lam, f.FT_peak, f.V0_peak) for f in group if f.FT_peak is not None]
        if peaks:
            lam, FT, V0 = zip(*peaks)
            right.loglog(lam, FT, "o-", color=colour, ms=5)
            peak_speed.loglog(lam, V0, "x:", color=colour, ms=6)
        series.append((rf"$k = {key[0]:g}$, $W = {key[1]:g}$", colour, True))
        unbracketed = [f.lam for f in group if f.note and "not bracketed" in f.note]
        if unbracketed:
            notes.append(f"{path}: the friction peak is at the edge of the speeds at lam = "
                         f"{', '.join(f'{x:g}' for x in unbracketed)} (k = {key[0]:g}, W = {key[1]:g}): "
                         "the plotted peak is a lower bound there")
    left.set_xscale("log")
    left.set_xlabel(r"$\lambda$ (Maugis$-$Tabor)")
    left.set_ylabel(ALPHA_LABEL)
    from matplotlib.lines import Line2D

    left.legend(handles=[Line2D([], [], color="0.3", ls="--", label="exact, eq. 21 (low-speed limit)")]
                + [Line2D([], [], color="0.3", marker=m, ls=line, label=label) for _, m, line, label in ALPHA_METHODS]
                + [Line2D([], [], color=c, ls="-", label=label) for label, c, _ in series], fontsize=7)
    right.set_xlabel(r"$\lambda$ (Maugis$-$Tabor)")
    right.set_ylabel(r"peak $F_T^*$ (circles)")
    peak_speed.set_ylabel(r"$V_0$ at the peak (crosses)")
    _note_crowded(notes, path, "alpha-lam", {"the panels": len(groups)})
    return fig


def contact_width(table):
    """2A: the distance between the trailing and the leading tensile-stress peaks (the crack tips)."""
    return table["x_leading"] - table["x_trailing"]


def fig8(path, notes=None):
    """The contact width 2A near pull-off against V0 (paper Fig. 8), with V0^(1/30) and V0^(0.55/3) guides.

    Dashed: at the (speed-dependent) pull-off load; solid: at each fixed tensile load of the archive.
    """
    notes = [] if notes is None else notes
    plt = _pyplot()
    table = _table(path, "fig8")
    tensile = table["pulloff"] | (table["W"] < 0)
    _require(table, tensile, "no pull-off or tensile-load cases", path)
    if not table["pulloff"].any():
        notes.append(f"{path}: no pull-off cases, only fixed tensile loads (configs/fig8.yaml has both)")
    fig, ax = plt.subplots(figsize=(7.6, 4.6), layout="constrained")
    curves = 0
    for n, lam in enumerate(sorted(set(table["lam"][tensile]))):
        loads = [(PULLOFF, table["pulloff"])] + [
            (W, ~table["pulloff"] & (table["W"] == W)) for W in sorted(set(table["W"][tensile & ~table["pulloff"]]))]
        for load, chosen in loads:
            idx = np.flatnonzero(chosen & (table["lam"] == lam))
            if not idx.size:
                continue
            idx = idx[np.argsort(table["V0"][idx])]
            at_pulloff = load == PULLOFF
            ax.loglog(table["V0"][idx], contact_width(table)[idx], ("o--" if at_pulloff else "s-"),
                      ms=3.5, color=COLOURS[(n + 1) % len(COLOURS)], mfc="white" if at_pulloff else None,
                      label=rf"$\lambda = {lam:g}$, " + ("pull-off" if at_pulloff else rf"$W = {load:g}$"))
            curves += 1
    _note_crowded(notes, path, "fig8", {"the panel": curves})
    V0 = np.logspace(-3, 3, 50)
    ref = float(np.median(contact_width(table)[tensile]))
    ax.loglog(V0, ref * V0 ** (1 / 30), ":", color="black", lw=1, label=r"$V_0^{1/30}$ (paper)")
    ax.loglog(V0, ref * V0 ** (0.55 / 3), "-.", color="0.4", lw=1, label=r"$V_0^{0.55/3}$ (Barquins)")
    ax.set_xlabel(V0_LABEL)
    ax.set_ylabel(r"$2A = (x_\mathrm{leading} - x_\mathrm{trailing})/\beta$")
    _plain_numbers(ax.yaxis)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1.0))
    return fig


def _plain_numbers(axis):
    """Tick labels 0.4, 0.6, 1, 2 on a log axis spanning less than a decade or two (not 4 x 10^-1)."""
    from matplotlib.ticker import FormatStrFormatter, LogLocator

    axis.set_major_locator(LogLocator(subs=(1.0, 2.0, 4.0, 6.0)))
    axis.set_major_formatter(FormatStrFormatter("%g"))
    axis.set_minor_formatter(FormatStrFormatter(""))


def _power_of_ten(x):
    """Mathtext for x: 10^{n} when x is a power of ten other than 1, else its %g form."""
    n = math.log10(x)
    return rf"10^{{{n:.0f}}}" if abs(n - round(n)) < 1e-12 and round(n) != 0 else f"{x:g}"


def fig9(path=None, k=1e-3, tau1=1e-6, tau2=1.0, notes=None):
    """PB friction for a power-law spectrum, s = 0, 0.25, 0.5, 0.75 (paper Fig. 9), with the paper's guide lines."""
    plt = _pyplot()
    u = np.logspace(-4, 8, 241)
    fig, ax = plt.subplots(figsize=(6.4, 4.6), layout="constrained")
    for n, s in enumerate((0.0, 0.25, 0.5, 0.75)):
        ax.loglog(u, theory.friction_over_gamma(u, power_law_spectrum(k, s, tau1, tau2)),
                  color=COLOURS[n], lw=1.6, label=rf"$s = {s:g}$")
    guides = ((10 * u, r"$10\,u$", "--"), (4 * np.sqrt(u), r"$4\,u^{1/2}$", "-."), (u ** 0.25, r"$u^{1/4}$", ":"))
    for line, label, style in guides:
        ax.loglog(u, line, style, color="0.3", lw=1, label=label)
    ax.set_ylim(1e-4, 3.0 / k)
    ax.set_xlabel(r"$u = v/v_0$, $v_0 = c_0/(2\pi\tau_2)$")
    ax.set_ylabel(r"$f_T/\Delta\gamma$")
    ax.set_title(rf"power law: $\tau_1 = {_power_of_ten(tau1)}$ s, $\tau_2 = {_power_of_ten(tau2)}$ s, "
                 rf"$k = {_power_of_ten(k)}$", fontsize=9)
    ax.legend(fontsize=7, ncol=2)
    return fig


def incline_figure(results):
    """Steady speed v against the inclination theta, on and under the plane (Barquins' Fig. 1b).

    ``results`` are :class:`rollsweep.science.incline.InclineResult`; angles
    without steady rolling (the cylinder accelerates, or falls off under the
    plane) are marked on the axis.
    """
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 4.6), layout="constrained")
    # the angles without steady rolling: a row of open markers along the bottom, one row per side
    for side, colour, marker, style, row in (("on", "black", "o", "-", 0.03), ("under", "tab:red", "s", "--", 0.08)):
        rows = sorted((r for r in results if r.under == (side == "under")), key=lambda r: r.angle_deg)
        steady = [r for r in rows if r.converged and r.stable]
        if steady:
            ax.loglog([r.angle_deg for r in steady], [r.v_m_per_s for r in steady], style, color=colour,
                      marker=marker, mfc=colour if side == "on" else "white", label=f"{side} the plane")
        fast = [r.angle_deg for r in rows if r.converged and r.accelerates]
        if fast:
            ax.plot(fast, [row] * len(fast), marker, color=colour, mfc="white", ms=7,
                    transform=ax.get_xaxis_transform(), label=f"{side}: accelerates (no steady rolling)")
        fell = [r.angle_deg for r in rows if r.converged and r.falls_off]
        if fell:
            ax.plot(fell, [row] * len(fell), "x", color=colour, ms=7, transform=ax.get_xaxis_transform(),
                    label=f"{side}: falls off (beyond the pull-off at rest)")
    if results:
        r = results[0]
        ax.set_title(rf"$f = {r.weight_N_per_m:g}$ N/m, $\lambda = {r.lam:.3g}$, $k = {r.k:g}$", fontsize=9)
    ax.set_xlabel(r"inclination $\theta$ (degrees)")
    ax.set_ylabel(r"steady rolling speed $v$ (m/s)")
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=7)
    return fig


def incline_results(path, figure="fig1b"):
    """The :class:`rollsweep.science.incline.InclineResult` of every case of an incline sweep's archive."""
    from ..science.incline import InclineResult

    table = archive.read_table(path, "incline", figure)
    results = []
    for i in range(len(table["key"])):
        row = {key: table[key][i].item() if hasattr(table[key][i], "item") else table[key][i]
               for key in InclineResult.JSON_KEYS if key in table}
        row["under"] = bool(table["under"][i])
        results.append(InclineResult(**row))
    if not results:
        raise ArchiveError(f"{path}: no cases to plot for {figure}")
    return results


def fig1b(path, notes=None):
    """Barquins' Fig. 1b from an incline sweep's archive: the steady speed against theta (:func:`incline_figure`)."""
    return incline_figure(incline_results(path))


def _note_crowded(notes, path, figure, curves):
    """One note when panels have more curves than a legend can show (the archive is not the figure's sweep).

    ``curves`` maps a panel's name to its number of curves.
    """
    crowded = {where: n for where, n in curves.items() if n > MAX_CURVES}
    if crowded:
        notes.append(f"{path}: up to {max(crowded.values())} curves a panel on {', '.join(crowded)} of {figure}; "
                     f"it is drawn for the sweep of configs/{figure}.yaml, so the legend is crowded")


@dataclass
class Drawing:
    """A drawn figure and the notes on what its archive lacks for it (empty when it suits)."""

    figure: object
    notes: list = field(default_factory=list)


def draw(name, path=None):
    """Draw figure ``name`` (a key of :data:`FIGURES`) from an archive, or from theory alone."""
    notes = []
    figure = FIGURES[name](notes=notes) if name in THEORY_FIGURES else FIGURES[name](path, notes=notes)
    return Drawing(figure, notes)


FIGURES = {"fig2": fig2, "fig3": fig3, "fig4": fig4, "fig5": fig5, "fig6": fig6, "fig7": fig7, "fig8": fig8,
           "fig9": fig9, "alpha-lam": alpha_lam, "fig1b": fig1b}
#: figures drawn from theory alone.
THEORY_FIGURES = ("fig4", "fig9")


def check_format(output):
    """``output`` as a Path, if its extension is one of :data:`FORMATS` (InputError naming -o otherwise)."""
    output = Path(output)
    if output.suffix.lower() not in FORMATS:
        raise InputError("-o", f"unknown format {output.suffix or '(none)'!r}: use {', '.join(FORMATS)}")
    return output


def save(fig, output):
    """Write a figure by the extension of ``output`` (atomically)."""
    output = check_format(output)
    output.parent.mkdir(parents=True, exist_ok=True)
    tmp = output.with_name(f".{output.stem}.tmp-{os.getpid()}{output.suffix}")
    fig.savefig(tmp, dpi=150, bbox_inches="tight", pad_inches=0.05)
    os.replace(tmp, output)
