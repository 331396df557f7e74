"""Figures of an impedance scan (analysis/scan.py).

- ``bode.png``: magnitude and phase of the dd, dq and qq entries of Z_bus, and with
  a unit of Y_unit and Z_grid, against frequency (dq frame, log axes).
- ``nyquist.png``: the eigenvalues of the return ratio Z_grid Y_unit over the scan,
  with the critical point −1 (the generalized Nyquist criterion); whole, and near −1.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from zigrid_cli.report.plots import save, subplots

ENTRIES = ((0, 0, "dd"), (0, 1, "dq"), (1, 1, "qq"))


def bode(sc, title: str, path: Path) -> Path:
    mats = [(n, getattr(sc, n)) for n in ("z_bus", "y_unit", "z_grid") if getattr(sc, n) is not None]
    fig, axes = subplots(2, len(mats), figsize=(4.2 * len(mats), 6.0), squeeze=False, sharex=True)
    for c, (name, m) in enumerate(mats):
        for i, j, lab in ENTRIES:
            axes[0][c].loglog(sc.freq_hz, np.abs(m[:, i, j]), label=lab)
            axes[1][c].semilogx(sc.freq_hz, np.degrees(np.angle(m[:, i, j])), label=lab)
        axes[0][c].set_title(name.replace("_", " "), fontsize=9)
        axes[0][c].set_ylabel("magnitude (pu)")
        axes[1][c].set_ylabel("phase (deg)")
        axes[1][c].set_xlabel("f (Hz, dq frame)")
        axes[1][c].set_ylim(-185, 185)
        for ax in (axes[0][c], axes[1][c]):
            ax.grid(alpha=0.3, which="both")
        axes[0][c].legend(fontsize=7)
    fig.suptitle(title, fontsize=10)
    save(fig, path)
    return path


def nyquist(sc, title: str, path: Path) -> Path:
    lam = sc.loop_eigenvalues()
    fig, axes = subplots(1, 2, figsize=(10.5, 5.0))
    for ax, zoom in zip(axes, (False, True)):
        for k in range(lam.shape[1]):
            ax.plot(lam[:, k].real, lam[:, k].imag, ".-", ms=3, lw=0.8, label=f"eigenvalue {k + 1}")
            ax.plot(lam[:, k].real, -lam[:, k].imag, ":", lw=0.6, color="0.6")
        ax.plot([-1.0], [0.0], "rx", ms=9, label="−1")
        ax.set_xlabel("Re")
        ax.set_ylabel("Im")
        ax.grid(alpha=0.3)
        if zoom:
            ax.set_xlim(-3.0, 1.0)
            ax.set_ylim(-2.0, 2.0)
            ax.set_title("near −1", fontsize=9)
        else:
            ax.legend(fontsize=8)
            ax.set_title("return ratio Z_grid · Y_unit (dotted: negative frequencies)", fontsize=9)
    fig.suptitle(title, fontsize=10)
    save(fig, path)
    return path
