"""The paper's figures from archives (Figs. 2, 3, 5–8) and from theory alone (Figs. 4, 9).

Each ``figN`` function takes an archive path (or nothing, for the theory
figures) and returns a matplotlib Figure; :func:`save` writes it by the file's
extension (PNG, PDF, SVG).  The sign convention is the project's: the
cylinder moves towards +X, the trailing edge is at X < 0 (the paper draws
Fig. 2 mirrored, trailing edge on the right).
"""
from __future__ import annotations

import math
import os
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


def fig2(path):
    """Pressure P(X) and the friction integrand -P dU/dX (paper Fig. 2): lam = 3 and 0.1, W = +-0.1, V0 = 1, 100."""
    plt = _pyplot()
    table = _table(path, "fig2")
    lams = sorted(set(table["lam"]), reverse=True)
    fig, axes = plt.subplots(2, len(lams), figsize=(5.5 * len(lams), 7.5), squeeze=False)
    speeds = sorted(set(table["V0"]))
    drawn = 0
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
            label = f"W = {table['W'][i]:g}, V0 = {table['V0'][i]:g}"
            axes[0, col].plot(X, P, style, color=colour, label=label)
            axes[1, col].plot(X, -P * np.gradient(U, X), style, color=colour, label=label)
            active = X[np.abs(P) > 0.01 * np.abs(P).max()]
            span = [min(span[0], active.min()), max(span[1], active.max())]
            drawn += 1
        axes[0, col].set_title(f"lam = {lam:g}, k = {table['k'][0]:g}")
        axes[0, col].set_ylabel("P = p/sigma0")
        axes[1, col].set_ylabel("-P dU/dX")
        for ax in axes[:, col]:
            if np.isfinite(span[0]):
                pad = 0.15 * (span[1] - span[0])
                ax.set_xlim(span[0] - pad, span[1] + pad)
            ax.set_xlabel("X = x/beta (trailing edge X < 0, rolling towards +X)")
            ax.axhline(0.0, color="0.7", lw=0.5)
            if ax.get_legend_handles_labels()[0]:
                ax.legend(fontsize=8)
    if not drawn:
        raise ArchiveError(f"{path}: no stored P and U fields (configs/fig2.yaml keeps them)")
    fig.tight_layout()
    return fig


def _alpha_fits(table):
    return {(f.lam, f.k, f.W): f for f in fits.fit_table(table)}


def fig3(path):
    """F_T* against V0 with the PB lines of eqs. 21 (slope 1) and 22 (slope 1/2) (paper Fig. 3).

    Eq. 21's line uses the exact alpha of the low-speed limit (one relaxed
    solve per curve on the plane, :func:`rollsweep.science.fits.add_exact_alpha`),
    eq. 22's the fitted one.
    """
    plt = _pyplot()
    table = _table(path, "fig3")
    fitted = _alpha_fits(table)
    fits.add_exact_alpha([f for f in fitted.values() if f.W != PULLOFF and f.W > 0],
                         archive.header(path)["settings"].get("material"))
    lams = sorted(set(table["lam"]))
    ncols = min(2, len(lams))
    nrows = math.ceil(len(lams) / ncols)
    fig, axes = plt.subplots(nrows, ncols, figsize=(5.5 * ncols, 4.2 * nrows), squeeze=False)
    for ax, lam in zip(axes.flat, lams):
        sel = (table["lam"] == lam) & ~table["pulloff"]
        for W in sorted(set(table["W"][sel]), reverse=True):
            for k in sorted(set(table["k"][sel])):
                idx = np.flatnonzero(sel & (table["W"] == W) & (table["k"] == k))
                idx = idx[np.argsort(table["V0"][idx])]
                V0, F = table["V0"][idx], table["FT_star"][idx]
                style = "-" if W > 0 else "--"
                ax.loglog(V0, F, style, color="black", marker="o", ms=2.5, label=f"W = {W:g}")
                fit = fitted.get((lam, k, W))
                if fit is None:
                    continue
                alpha_low = fit.alpha_exact if fit.alpha_exact is not None else fit.alpha_low
                if alpha_low is not None and W > 0:
                    ax.loglog(V0, theory.friction_star_low(V0, lam, alpha_low), "-", color="tab:blue", lw=1,
                              label=f"eq. 21, alpha = {alpha_low:.4g}" + (" (exact)" if fit.alpha_exact else ""))
                if fit.alpha_mid is not None and W > 0:
                    ax.loglog(V0, theory.friction_star_intermediate(V0, lam, W, fit.alpha_mid), "--",
                              color="tab:red", lw=1, label=f"eq. 22, alpha = {fit.alpha_mid:.3g}")
        top = np.nanmax(table["FT_star"][sel])
        ax.set_ylim(top * 1e-4, top * 3)
        ax.set_title(f"lam = {lam:g}, k = {table['k'][sel][0]:g}")
        ax.set_xlabel("V0 = v tau/a0")
        ax.set_ylabel("F_T*")
        ax.legend(fontsize=7)
    for ax in axes.flat[len(lams):]:
        ax.set_visible(False)
    fig.tight_layout()
    return fig


def fig4(path=None, k=1e-3):
    """PB friction f_T/Delta_gamma against u = v/v0 for the SLS (paper Fig. 4), with the asymptotes of eq. 18."""
    plt = _pyplot()
    u = np.logspace(-4, 6, 301)
    fig, ax = plt.subplots(figsize=(5.5, 4.2))
    ax.loglog(u, theory.friction_over_gamma(u, k), color="black", label=f"PB, k = {k:g}")
    ax.loglog(u, theory.low_speed_asymptote(u, k), "-", color="tab:blue", lw=1, label="(1 - k) u")
    ax.loglog(u, theory.intermediate_asymptote(u), "--", color="tab:red", lw=1, label="u^(1/2)")
    ax.axhline(theory.high_speed_limit(k), color="0.6", lw=0.8, ls=":", label="1/k - k")
    ax.set_ylim(1e-4, 3.0 / k)
    ax.set_xlabel("u = v/v0")
    ax.set_ylabel("f_T/Delta_gamma = G_trailing/Delta_gamma - Delta_gamma/G_trailing")
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def _alpha_axes(plt, xlabel, log_x=True):
    fig, ax = plt.subplots(figsize=(5.8, 4.4))
    if log_x:
        ax.set_xscale("log")
    ax.set_xlabel(xlabel)
    ax.set_ylabel("alpha = sigma_c/sigma0")
    return fig, ax


def _plot_alpha(ax, x, group, colour, label, filled=True):
    markers = (("alpha_low", "o", "eq. 21"), ("alpha_mid", "s", "eq. 22"), ("alpha_pb", "^", "full PB"))
    for attr, marker, what in markers:
        xs = [xv for xv, f in zip(x, group) if getattr(f, attr) is not None]
        ys = [getattr(f, attr) for f in group if getattr(f, attr) is not None]
        if xs:
            ax.plot(xs, ys, marker=marker, ls="-" if attr == "alpha_pb" else "none", color=colour,
                    mfc=colour if filled else "none", label=f"{label}, {what}")


def _alpha_figure(path, figure, xlabel, group_of, x_of, label_of, filled_of=lambda group: True):
    """alpha of every (lam, k, W) group of an archive, one series per ``group_of`` value, against ``x_of``."""
    plt = _pyplot()
    all_fits = [f for f in fits.fit_table(_table(path, figure)) if f.W != PULLOFF]
    fig, ax = _alpha_axes(plt, xlabel)
    for n, key in enumerate(sorted({group_of(f) for f in all_fits})):
        group = sorted((f for f in all_fits if group_of(f) == key), key=x_of)
        _plot_alpha(ax, [x_of(f) for f in group], group, COLOURS[n % len(COLOURS)], label_of(key),
                    filled=filled_of(key))
    ax.legend(fontsize=6, ncol=2)
    fig.tight_layout()
    return fig


def fig5(path):
    """alpha against the load |W| (paper Fig. 5); filled W > 0 (on), open W < 0 (under)."""
    return _alpha_figure(path, "fig5", "|W|", lambda f: (f.lam, -np.sign(f.W)), lambda f: abs(f.W),
                         lambda g: f"lam = {g[0]:g}, W {'>' if g[1] < 0 else '<'} 0", lambda g: g[1] < 0)


def fig6(path):
    """alpha against lam (paper Fig. 6)."""
    return _alpha_figure(path, "fig6", "lam (Maugis-Tabor)", lambda f: -f.W, lambda f: f.lam,
                         lambda g: f"W = {-g:g}", lambda g: g < 0)


def fig7(path):
    """alpha against 1/k (paper Fig. 7)."""
    return _alpha_figure(path, "fig7", "1/k = E_inf/E0", lambda f: (f.lam, f.W), lambda f: 1.0 / f.k,
                         lambda g: f"lam = {g[0]:g}, W = {g[1]:g}")


def contact_width(table):
    """2A: the distance between the trailing and the leading tensile-stress peaks (the crack tips)."""
    return table["x_leading"] - table["x_trailing"]


def fig8(path):
    """The contact width 2A near pull-off against V0 (paper Fig. 8), with V0^(1/30) and V0^(0.55/3) guides.

    Dashed: at the (speed-dependent) pull-off load; solid: at each fixed tensile load of the archive.
    """
    plt = _pyplot()
    table = _table(path, "fig8")
    tensile = table["pulloff"] | (table["W"] < 0)
    _require(table, tensile, "no pull-off or tensile-load cases", path)
    fig, ax = plt.subplots(figsize=(5.8, 4.4))
    for n, lam in enumerate(sorted(set(table["lam"][tensile]))):
        loads = [(PULLOFF, table["pulloff"])] + [
            (W, ~table["pulloff"] & (table["W"] == W)) for W in sorted(set(table["W"][tensile & ~table["pulloff"]]))]
        for load, chosen in loads:
            idx = np.flatnonzero(chosen & (table["lam"] == lam))
            if not idx.size:
                continue
            idx = idx[np.argsort(table["V0"][idx])]
            ax.loglog(table["V0"][idx], contact_width(table)[idx], "o" + ("--" if load == PULLOFF else "-"),
                      ms=3, color=COLOURS[n + 1],
                      label=f"lam = {lam:g}, " + ("W = pull-off" if load == PULLOFF else f"W = {load:g}"))
    V0 = np.logspace(-3, 3, 50)
    ref = float(np.median(contact_width(table)[tensile]))
    ax.loglog(V0, ref * V0 ** (1 / 30), ":", color="black", lw=1, label="V0^(1/30) (paper)")
    ax.loglog(V0, ref * V0 ** (0.55 / 3), "--", color="0.5", lw=1, label="V0^(0.55/3) (Barquins)")
    ax.set_xlabel("V0 = v tau/a0")
    ax.set_ylabel("2A = (x_leading - x_trailing)/beta")
    ax.legend(fontsize=6)
    fig.tight_layout()
    return fig


def fig9(path=None, k=1e-3, tau1=1e-6, tau2=1.0):
    """PB friction for a power-law spectrum, s = 0, 0.25, 0.5, 0.75 (paper Fig. 9), with the paper's guide lines."""
    plt = _pyplot()
    u = np.logspace(-4, 8, 241)
    fig, ax = plt.subplots(figsize=(5.8, 4.4))
    for n, s in enumerate((0.0, 0.25, 0.5, 0.75)):
        ax.loglog(u, theory.friction_over_gamma(u, power_law_spectrum(k, s, tau1, tau2)),
                  color=COLOURS[n], label=f"s = {s:g}")
    for line, label in ((10 * u, "10 u"), (4 * np.sqrt(u), "4 u^(1/2)"), (u ** 0.25, "u^(1/4)")):
        ax.loglog(u, line, "--", color="black", lw=0.8, label=label)
    ax.set_ylim(1e-4, 3.0 / k)
    ax.set_xlabel(f"u = v/v0, v0 = c0/(2 pi tau2); tau1 = {tau1:g} s, tau2 = {tau2:g} s, k = {k:g}")
    ax.set_ylabel("f_T/Delta_gamma")
    ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


FIGURES = {"fig2": fig2, "fig3": fig3, "fig4": fig4, "fig5": fig5, "fig6": fig6, "fig7": fig7, "fig8": fig8,
           "fig9": fig9}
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
    fig.savefig(tmp, dpi=150)
    os.replace(tmp, output)
