"""The stability chart over (nu, c): verdicts and growth rates with the anti-resonance curves."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from nanoptera._validation import check_out_path
from nanoptera.sweeps.wave_stability import VERDICT_CODES

__all__ = ["plot_stability_chart", "VERDICT_COLOURS", "cell_edges"]

#: colour of each verdict (and of a failed point), as drawn in the chart's left panel
#: (greens: a chain keeps the wave; reentry is ring-only growth, not an instability)
VERDICT_COLOURS = {"failed": "#9e9e9e", "stable": "#1b7837", "reentry": "#a6dba0",
                   "core_unstable": "#ff7f00", "tail_unstable": "#d7191c"}


def cell_edges(centers) -> np.ndarray:
    """Edges of the cells around grid ``centers`` (midpoints; the ends mirrored; one point:
    +-5 %, or +-0.005 at zero)."""
    x = np.asarray(centers, dtype=float)
    if x.size == 1:
        h = 0.05 * abs(x[0]) or 0.005
        return np.array([x[0] - h, x[0] + h])
    mid = 0.5 * (x[1:] + x[:-1])
    return np.concatenate([[x[0] - (mid[0] - x[0])], mid, [x[-1] + (x[-1] - mid[-1])]])


def _overlay(ax, chart) -> None:
    """The anti-resonance curves c_n(nu) (white, outlined), each labelled n inside the panel."""
    from matplotlib import patheffects

    outline = [patheffects.withStroke(linewidth=3, foreground="k")]
    for a in chart.antiresonances():
        inside = np.flatnonzero((a["c"] >= chart.c[0]) & (a["c"] <= chart.c[-1]))
        ax.plot(a["nu"], a["c"], "--", color="w", lw=1.5, path_effects=outline)
        k = int(inside[inside.size // 2])
        ax.annotate(f"n = {a['n']}", (a["nu"][k], a["c"][k]), xytext=(4, 4), textcoords="offset points",
                    fontsize=9, color="w", fontweight="bold", path_effects=outline)


def _verdict_panel(ax, chart, X, Y) -> list:
    """The verdicts as coloured cells (crosses: another verdict in the check box); legend handles."""
    from matplotlib.colors import BoundaryNorm, ListedColormap
    from matplotlib.patches import Patch

    names = ["failed", *VERDICT_CODES]
    code = np.where(chart.failed, -1, chart.verdict_code).astype(float)
    code[~chart.done | ((code == -1) & ~chart.failed)] = np.nan
    cmap = ListedColormap([VERDICT_COLOURS[n] for n in names])
    ax.pcolormesh(X, Y, np.ma.masked_invalid(code).T, cmap=cmap,
                  norm=BoundaryNorm(np.arange(-1.5, len(VERDICT_CODES)), cmap.N), edgecolors="w", linewidth=0.3)
    counts = chart.counts()
    handles = [Patch(color=VERDICT_COLOURS[n], label=f"{n} ({counts[n]})") for n in names]
    moved = np.argwhere(chart.box_dependent)
    if moved.size:   # the verdict differs in the check box
        handles += ax.plot(chart.nu[moved[:, 0]], chart.c[moved[:, 1]], "x", ms=5, mew=1.2, color="k",
                           label=f"another verdict at N near {chart.settings.check_L_target:g} ({len(moved)})")
    _overlay(ax, chart)
    ax.set_title("verdict", fontsize=10)
    return handles


def _growth_panel(fig, ax, chart, X, Y) -> list:
    """The growth rate on a log scale (dots: reentry points); legend handles."""
    from matplotlib.colors import LogNorm

    tol = chart.settings.growth_tol or 1e-3
    g = np.where(chart.done & np.isfinite(chart.growth_rate), chart.growth_rate, np.nan)
    top = max(float(np.nanmax(g)) if np.isfinite(g).any() else tol, 2 * tol)
    mesh = ax.pcolormesh(X, Y, np.ma.masked_invalid(np.clip(g, tol / 10, None)).T, cmap="magma_r",
                         norm=LogNorm(tol / 10, top), edgecolors="w", linewidth=0.3)
    cb = fig.colorbar(mesh, ax=ax)
    cb.set_label(rf"growth per time unit $c\,\log|\mu|$ ({chart.settings.geometry})", fontsize=9)
    cb.ax.tick_params(labelsize=8)
    cb.ax.axhline(tol, color="c", lw=1.5)
    handles = []
    kept = np.argwhere(chart.verdict == "reentry")
    if kept.size:   # ring-only growth: the chain keeps these waves
        handles += ax.plot(chart.nu[kept[:, 0]], chart.c[kept[:, 1]], "o", ms=2.5, color="#a6dba0",
                           mec="none", label="dot: reentry, ring-only growth")
    _overlay(ax, chart)
    ax.set_title(f"growth rate (cyan on the bar: the threshold {tol:g})", fontsize=10)
    return handles


def plot_stability_chart(chart, out, *, overwrite: bool = False, title: str | None = None) -> Path:
    """Draw a :class:`~nanoptera.sweeps.chart.StabilityChart`: verdicts (left) and growth (right).

    Parameters
    ----------
    chart : StabilityChart
        The chart (points not done are left white).
    out : path
        PNG file to write (an existing one only with ``overwrite``).
    overwrite : bool
    title : str, optional
        Replaces the default title.

    Returns
    -------
    pathlib.Path
        ``out``.

    Notes
    -----
    Both panels carry the anti-resonance curves c_n(nu) = sqrt(1 + 1/nu)/(2 pi n) (dashed,
    labelled n), where the canonical wave has no tail. The growth panel is c log|mu| of the
    largest multiplier outside the neutral disk, on a log scale from ``growth_tol``/10
    (points below it, stable ones included, take the lowest colour); a green dot marks a
    ``reentry`` point, whose growth is the ring's alone. With a check box
    (``ChartSettings.check_L_target``) a cross marks each point whose verdict differs there.
    """
    out = check_out_path("out", out, exist_ok=overwrite, suffix=".png")
    from ._pyplot import pyplot, save

    plt = pyplot()
    fig, (ax_v, ax_g) = plt.subplots(1, 2, figsize=(11.5, 5.2), layout="constrained")
    X, Y = cell_edges(chart.nu), cell_edges(chart.c)
    handles = _verdict_panel(ax_v, chart, X, Y) + _growth_panel(fig, ax_g, chart, X, Y)
    fig.legend(handles=handles, fontsize=8, loc="outside lower center",
               ncols=len(handles) if len(handles) <= 6 else (len(handles) + 1) // 2,
               frameon=False)
    for ax in (ax_v, ax_g):
        ax.set_xlim(X[0], X[-1])
        ax.set_ylim(Y[0], Y[-1])
        ax.set_xlabel(r"mass ratio $\nu = m/M$", fontsize=9)
        ax.set_ylabel(r"wave speed $c$", fontsize=9)
        ax.tick_params(labelsize=8)
    s = chart.settings
    box = f"N = {s.sites}" if s.sites else f"N near {s.L_target:g}"
    fig.suptitle(title or (f"Stability of the canonical-tail waves over ({chart.nu.size} x {chart.c.size}) "
                           f"(nu, c): {box}, dx = {s.dx:g}, {s.method}; dashed: anti-resonances "
                           r"$c_n = \sqrt{1 + 1/\nu}\,/\,2\pi n$"), fontsize=10)
    return save(fig, out, dpi=130)
