"""Figures 1 and 2 of the paper: the nanopteron of nu = 0.05, c = 1 and its release.

* fig1: R and S on the continuum (left) and on the lattice sites (right).
* fig2: space-time evolution of Delta_i(t) and d_i(t) after the release on the lattice,
  with the initial/final profiles, the maximum against time, and log-scale panels
  showing the tails.

:func:`plot_wave` draws both for any wave (``nanoptera wave --plot FILE.png``).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

__all__ = ["FIGURES", "CAPTIONS", "plot_profiles", "plot_release", "plot_wave"]

CAPTIONS = {
    "fig1": "Nanopteron nu=0.05, c=1 (kappa=1): R, S on the continuum and on the lattice sites; "
            "as the paper's Fig. 1, computed by Newton-Krylov to residual 1e-12 (not the plain iteration).",
    "fig2": "The same wave released on the lattice (front tail kept): Delta_i(t), d_i(t) space-time, "
            "linear and log10 scale; it keeps speed and shape as in the paper's Fig. 2.",
}


def plot_profiles(wave, ax_cont, ax_lattice, window: float = 20.0):
    """Fig. 1 panels: continuum R, S (left) and the lattice values R_i, S_i (right)."""
    sel = np.abs(wave.xi) <= window
    ax_cont.plot(wave.xi[sel], wave.R[sel], "b-", label=r"$R(\xi)$")
    ax_cont.plot(wave.xi[sel], wave.S[sel], "g--", label=r"$S(\xi)$")
    ax_cont.set_xlabel(r"travelling-wave coordinate $\xi = i - ct$")
    ax_cont.set_ylabel(r"strain $R(\xi)$, $S(\xi)$")
    ax_cont.legend()
    i = np.arange(-int(window), int(window) + 1)
    ax_lattice.plot(i, wave.R_at(i), "bo-", ms=3, label=r"$R_i$")
    ax_lattice.plot(i, wave.S_at(i), "go--", ms=3, label=r"$S_i$")
    ax_lattice.set_xlabel(r"lattice site $i$")
    ax_lattice.set_ylabel(r"strain $R_i$, $S_i$")
    ax_lattice.legend()
    head = rf"$\nu={wave.nu:g}$, $c={wave.c:g}$"
    ax_cont.set_title(rf"{head}: continuum profiles (amplitude {wave.amplitude:.6g}, "
                      f"tail {wave.tail_amplitude:.3g})", fontsize=9)
    ax_lattice.set_title(rf"{head}: values on the lattice sites", fontsize=9)


def _core_max(t, fmax, speed):
    """Running maximum of the core over one site-passage time 1/c (the envelope of the
    lattice maximum, which oscillates with period 1/c as the core moves between sites)."""
    period = 1.0 / speed if np.isfinite(speed) and speed > 0 else 1.0
    dt = float(np.median(np.diff(t))) if t.size > 1 else period
    win = period + 0.5 * dt
    return np.array([np.max(fmax[(t <= tk) & (t >= tk - win)]) for tk in t])


def plot_release(release, axes):
    """Fig. 2 panels: Delta_i(t), d_i(t) (top: linear, bottom: log10 |.|)."""
    t = np.asarray(release.snapshot_t)
    for col, (field, name, sym) in enumerate(((release.snapshot_strain, r"$\Delta_i(t)$", r"\Delta"),
                                              (release.snapshot_inner_strain, r"$d_i(t)$", "d"))):
        f = np.nan_to_num(np.asarray(field))
        i = np.arange(f.shape[1])
        ax = axes[0][col]
        m = ax.pcolormesh(i, t, f, shading="auto")
        ax.figure.colorbar(m, ax=ax, label=name)
        ax.set_title(f"strain {name} (outer contacts)" if col == 0 else f"strain {name} (attachments)",
                     fontsize=10)
        ax.set_xlabel(r"lattice site $i$")
        ax.set_ylabel(r"time $t$")
        # right inset: the maximum over the sites against time
        fmax = f.max(axis=1)
        env = _core_max(t, fmax, release.speed)
        ins = ax.inset_axes([0.62, 0.1, 0.35, 0.27])
        ins.plot(t, fmax, ".", color="0.55", ms=2, label="at snapshots")
        ins.plot(t, env, "r-", lw=1.0, label="core peak")
        lo, hi = float(np.min(fmax)), float(np.max(fmax))
        pad = 0.1 * (hi - lo) + 0.02 * hi
        ins.set_ylim(lo - pad, hi + pad)
        ins.set_title(rf"$\max_i {sym}_i(t)$", fontsize=7, pad=2)
        ins.set_xlabel("$t$", fontsize=6, labelpad=1)
        ins.tick_params(labelsize=5, pad=1)
        ins.legend(fontsize=5, loc="center right", frameon=False, handlelength=1.2)
        # left inset: initial and final profiles
        ins2 = ax.inset_axes([0.06, 0.64, 0.35, 0.27])
        ins2.plot(i, f[0], "b-", lw=0.6)
        ins2.plot(i, f[-1], "r-", lw=0.6)
        ins2.set_title(rf"${sym}_i$ at $t={t[0]:g}$ (blue), $t={t[-1]:g}$ (red)", fontsize=7, pad=2)
        ins2.set_xlabel("$i$", fontsize=6, labelpad=1)
        ins2.tick_params(labelsize=5, pad=1)
        ax = axes[1][col]
        m = ax.pcolormesh(i, t, np.log10(np.abs(f) + 1e-16), shading="auto", vmin=-8)
        ax.figure.colorbar(m, ax=ax, label=rf"$\log_{{10}}|{sym}_i(t)|$")
        ax.set_title(rf"$\log_{{10}}|{sym}_i(t)|$: the tails", fontsize=10)
        ax.set_xlabel(r"lattice site $i$")
        ax.set_ylabel(r"time $t$")


def plot_wave(wave, release, path) -> Path:
    """Both figures for one wave in one PNG (``nanoptera wave --plot``)."""
    from ._pyplot import pyplot, save

    plt = pyplot()

    fig, axes = plt.subplots(3, 2, figsize=(11, 12))
    plot_profiles(wave, axes[0][0], axes[0][1])
    plot_release(release, axes[1:])
    fig.tight_layout()
    return save(fig, path)


def _fig1(out_dir: Path, quick: bool) -> list[Path]:
    from ._pyplot import pyplot, save

    plt = pyplot()

    from nanoptera.waves import solve_wave

    wave = solve_wave(0.05, 1.0)
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    plot_profiles(wave, axes[0], axes[1])
    fig.suptitle(r"Fig. 1: nanopteron $R$, $S$ of $\nu=0.05$, $c=1$ ($\kappa=1$)", fontsize=11)
    fig.tight_layout()
    return [save(fig, Path(out_dir) / "fig1.png")]


def _fig2(out_dir: Path, quick: bool) -> list[Path]:
    from ._pyplot import pyplot, save

    plt = pyplot()

    from nanoptera.waves import solve_wave, verify

    wave = solve_wave(0.05, 1.0)
    rel = verify(wave, t_end=40.0 if quick else 120.0, n_snapshots=81 if quick else 241)
    fig, axes = plt.subplots(2, 2, figsize=(11, 8))
    plot_release(rel, axes)
    fig.suptitle(rf"Fig. 2: the nanopteron of $\nu=0.05$, $c=1$ released on the lattice: "
                 f"measured speed {rel.speed:.8f}, amplitude drift {rel.amplitude_drift:.2g}", fontsize=10)
    fig.tight_layout()
    return [save(fig, Path(out_dir) / "fig2.png")]


FIGURES = {"fig1": _fig1, "fig2": _fig2}
