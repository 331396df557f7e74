"""Figures of a modal analysis: the eigenvalue map and the participation bars.

- ``modes.png``: the modes (σ, f) with the lines of constant damping ratio
  (ζ = 0.05, 0.1, 0.2, 0.5), unstable modes as red crosses; a panel for the
  electromechanical and control window (f ≤ 5 Hz, σ ≥ −15 /s), one for every
  oscillatory mode up to ``fmax`` (logarithmic frequency there). The trapezoidal
  rule's alternation (analysis/modes.py) is not drawn.
- ``participation.png``: for the least damped modes, the units' and the states'
  participation factors (the largest few of each).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from zigrid_cli.analysis.modes import ModeSet
from zigrid_cli.report.plots import save, subplots

ZETA_LINES = (0.05, 0.1, 0.2, 0.5)
#: the window of the first panel: frequency (Hz) and decay rate (1/s) of the
#: electromechanical and control modes
SLOW_HZ = 5.0
SLOW_SIGMA = -15.0


def eigenvalue_map(ms: ModeSet, title: str, path: Path) -> Path:
    fig, (ax1, ax2) = subplots(1, 2, figsize=(11.0, 4.6))
    kinds = [ms.kind(k) for k in range(len(ms))]
    phys = np.array([k in ("oscillatory", "real", "zero") for k in kinds], bool)
    sig, f = ms.sigma, ms.freq_hz
    unstable = np.zeros(len(ms), bool)
    unstable[ms.unstable()] = True
    slow = phys & (f <= SLOW_HZ) & (sig >= SLOW_SIGMA)
    panels = ((ax1, slow, False), (ax2, phys & (f > 0), True))
    for ax, sel, logf in panels:
        ok = sel & ~unstable
        ax.scatter(sig[ok], f[ok], s=14, color="tab:blue", label="stable")
        if np.any(sel & unstable):
            ax.scatter(sig[sel & unstable], f[sel & unstable], s=26, color="tab:red", marker="x", label="unstable")
        top = float(f[sel].max()) * 1.15 if np.any(sel) else SLOW_HZ
        left = float(min(sig[sel].min(), -0.1)) * 1.1 if np.any(sel) else -1.0
        fl = np.geomspace(max(top * 1e-4, 1e-2), top, 200) if logf else np.linspace(0.0, top, 50)
        for z in ZETA_LINES:
            s_line = -z / math.sqrt(1 - z * z) * 2 * math.pi * fl
            keep = s_line >= left
            ax.plot(s_line[keep], fl[keep], color="0.6", lw=0.8, ls="--")
            if not logf and keep.any():
                i = int(np.flatnonzero(keep)[-1])
                ax.annotate(f"ζ {z:g}", (s_line[i], fl[i]), fontsize=7, color="0.4", ha="right", va="bottom")
        ax.axvline(0.0, color="k", lw=0.8)
        ax.set_xlabel("σ (1/s)")
        ax.set_ylabel("f (Hz, dq0 frame)")
        if logf:
            ax.set_yscale("log")
            ax.set_xscale("symlog", linthresh=1.0)
        ax.grid(alpha=0.3)
    n_out = int(np.count_nonzero(phys & (f <= SLOW_HZ) & ~slow))
    ax1.set_title(f"f ≤ {SLOW_HZ:g} Hz, σ ≥ {SLOW_SIGMA:g} /s" + (f" ({n_out} more left of it)" if n_out else ""),
                  fontsize=9)
    ax2.set_title("every oscillatory mode (dashed: ζ = " + ", ".join(f"{z:g}" for z in ZETA_LINES) + ")",
                  fontsize=9)
    ax1.legend(loc="upper left", fontsize=8)
    fig.suptitle(title, fontsize=10)
    save(fig, path)
    return path


def participation_bars(ms: ModeSet, title: str, path: Path, n_modes: int = 4, n_bars: int = 6) -> Path:
    picks = [k for k in range(len(ms)) if ms.kind(k) in ("oscillatory", "real")][:n_modes]
    fig, axes = subplots(2, max(1, len(picks)), figsize=(3.2 * max(1, len(picks)), 6.0), squeeze=False)
    for c, k in enumerate(picks):
        for r, by in enumerate(("unit", "state")):
            ax = axes[r][c]
            rows = ms.participation_by(k, by)[:n_bars]
            names = [n for n, _ in rows][::-1]
            ax.barh(names, [p for _, p in rows][::-1], color="tab:blue" if by == "unit" else "tab:green")
            ax.set_xlim(0, 1)
            ax.tick_params(axis="y", labelsize=7)
            if r == 0:
                ax.set_title(f"{ms.freq_hz[k]:.3g} Hz, ζ {ms.damping_ratio[k]:.3f}", fontsize=9)
            ax.set_xlabel(f"participation by {by}", fontsize=8)
    fig.suptitle(title, fontsize=10)
    save(fig, path)
    return path
