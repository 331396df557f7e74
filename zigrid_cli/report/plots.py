"""Figures in the style of the paper's: frequencies; per unit V, P, Q; bus voltages."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def _save(fig, path: Path) -> None:
    tmp = path.with_name(path.stem + ".tmp.png")
    fig.savefig(tmp, dpi=110)
    plt.close(fig)
    tmp.replace(path)


def draw(cols: dict[str, np.ndarray], unit_names: list[str], unit_buses: dict[str, int], buses: list[int],
         title: str, out: Path) -> list[Path]:
    out.mkdir(parents=True, exist_ok=True)
    t = cols["time_s"]
    paths = []
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for u in unit_names:
        ax.plot(t, cols[f"{u}_freq_hz"], label=u)
    isl = sorted((c for c in cols if c.startswith("island") and c.endswith("_freq_hz")), key=lambda c: int(c[6:-8]))
    if isl:
        # a split grid: each island's COI, not one figure across islands that run apart
        for k, c in enumerate(isl):
            ax.plot(t, cols[c], ls="--", lw=1.2, color=f"0.{2 + 3 * (k % 3)}", label=f"island {c[6:-8]} (COI)")
    else:
        ax.plot(t, cols["system_freq_hz"], "k--", lw=1, label="system (COI)")
    ax.set(xlabel="time (s)", ylabel="frequency (Hz)", title=f"{title}: unit frequencies")
    ax.grid(alpha=0.3)
    ax.legend()
    paths.append(out / "frequencies.png")
    _save(fig, paths[-1])
    for u in unit_names:
        fig, axs = plt.subplots(3, 1, figsize=(8, 7), sharex=True)
        b = unit_buses[u]
        axs[0].plot(t, cols[f"bus{b}_v_kv"])
        axs[0].set_ylabel(f"bus {b} V (kV, LL RMS)")
        axs[1].plot(t, cols[f"{u}_p_mw"], color="C1")
        axs[1].set_ylabel("P (MW)")
        axs[2].plot(t, cols[f"{u}_q_mvar"], color="C2")
        axs[2].set_ylabel("Q (Mvar)")
        axs[2].set_xlabel("time (s)")
        axs[0].set_title(f"{title}: unit {u}")
        for a in axs:
            a.grid(alpha=0.3)
        paths.append(out / f"unit_{u}.png")
        _save(fig, paths[-1])
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for b in buses:
        ax.plot(t, cols[f"bus{b}_v_pu"], label=f"bus {b}")
    ax.set(xlabel="time (s)", ylabel="voltage (pu, positive sequence RMS)", title=f"{title}: bus voltages")
    ax.grid(alpha=0.3)
    ax.legend(ncol=3, fontsize=8)
    paths.append(out / "bus_voltages.png")
    _save(fig, paths[-1])
    return paths
