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
    ax_cont.plot(wave.xi[sel], wave.R[sel], "b-", label="R(xi)")
    ax_cont.plot(wave.xi[sel], wave.S[sel], "g--", label="S(xi)")
    ax_cont.set_xlabel("xi")
    ax_cont.legend()
    i = np.arange(-int(window), int(window) + 1)
    ax_lattice.plot(i, wave.R_at(i), "bo-", ms=3, label="R_i")
    ax_lattice.plot(i, wave.S_at(i), "go--", ms=3, label="S_i")
    ax_lattice.set_xlabel("i")
    ax_lattice.legend()
    ax_cont.set_title(f"nu={wave.nu:g}, c={wave.c:g}: amplitude {wave.amplitude:.6g}, "
                      f"tail {wave.tail_amplitude:.3g}", fontsize=8)


def plot_release(release, axes):
    """Fig. 2 panels: Delta_i(t), d_i(t) (top: linear, bottom: log10 |.|)."""
    t = release.snapshot_t
    for col, (field, name) in enumerate(((release.snapshot_strain, "Delta_i(t)"),
                                         (release.snapshot_inner_strain, "d_i(t)"))):
        f = np.nan_to_num(np.asarray(field))
        i = np.arange(f.shape[1])
        ax = axes[0][col]
        m = ax.pcolormesh(i, t, f, shading="auto")
        ax.figure.colorbar(m, ax=ax)
        ax.set_title(name)
        ax.set_xlabel("i")
        ax.set_ylabel("t")
        ins = ax.inset_axes([0.62, 0.05, 0.35, 0.3])
        ins.plot(t, f.max(axis=1), "k-")
        ins.set_title("max", fontsize=6)
        ins.tick_params(labelsize=5)
        ins2 = ax.inset_axes([0.05, 0.62, 0.35, 0.3])
        ins2.plot(i, f[0], "b-", lw=0.6)
        ins2.plot(i, f[-1], "r-", lw=0.6)
        ins2.tick_params(labelsize=5)
        ax = axes[1][col]
        m = ax.pcolormesh(i, t, np.log10(np.abs(f) + 1e-16), shading="auto", vmin=-8)
        ax.figure.colorbar(m, ax=ax)
        ax.set_title(f"log10 |{name}|")
        ax.set_xlabel("i")
        ax.set_ylabel("t")


def plot_wave(wave, release, path) -> Path:
    """Both figures for one wave in one PNG (``nanoptera wave --plot``)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(3, 2, figsize=(11, 12))
    plot_profiles(wave, axes[0][0], axes[0][1])
    plot_release(release, axes[1:])
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _fig1(out_dir: Path, quick: bool) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from nanoptera.waves import solve_wave

    wave = solve_wave(0.05, 1.0)
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    plot_profiles(wave, axes[0], axes[1])
    fig.tight_layout()
    path = Path(out_dir) / "fig1.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return [path]


def _fig2(out_dir: Path, quick: bool) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from nanoptera.waves import solve_wave, verify

    wave = solve_wave(0.05, 1.0)
    rel = verify(wave, t_end=40.0 if quick else 120.0, n_snapshots=81 if quick else 241)
    fig, axes = plt.subplots(2, 2, figsize=(11, 8))
    plot_release(rel, axes)
    fig.suptitle(f"nu=0.05, c=1 released: speed {rel.speed:.8f}, amplitude drift {rel.amplitude_drift:.2g}",
                 fontsize=9)
    fig.tight_layout()
    path = Path(out_dir) / "fig2.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return [path]


FIGURES = {"fig1": _fig1, "fig2": _fig2}
