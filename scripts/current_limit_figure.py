"""The figure of docs/models.md, "Current limiting": docs/figures/current-limits.png.

The 9-bus grid with G1 an inverter and G2, G3 machines, a 150 ms bolted fault at
G1's terminal (bus 1) at t = 0.5 s, as tests/inverters/test_current_limit.py:

(a) the current reference in the dq plane during a bcg fault, before (i*_u) and
    after the limit (i*), circular and per-axis, with the I_max circle;
(b) G1's bridge phase currents in that fault, inner control direct, circular limit;
(c) the frequency of a droop unit in an abcg fault, circular limit against the
    magnitude limit with feedback into the outer loop.

Run: ``python scripts/current_limit_figure.py [OUT.png]``.
"""

from __future__ import annotations

import copy
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from zigrid_cli.grid import load_grid  # noqa: E402
from zigrid_cli.grid.units import load_unit_params  # noqa: E402
from zigrid_cli.inverters import layout as L  # noqa: E402
from zigrid_cli.inverters.controls.droop import DroopParams  # noqa: E402
from zigrid_cli.inverters.current_limit import CurrentLimitParams  # noqa: E402
from zigrid_cli.events import FaultEvent  # noqa: E402
from zigrid_cli.solver.study import run_study  # noqa: E402

T_F, DUR = 0.5, 0.15


def run(grid, base, inner, mode, phases, droop=False, t_end=1.5):
    p = copy.deepcopy(base)
    p["G1"].ibr.inner = inner
    p["G1"].ibr.current_limit = CurrentLimitParams(mode=mode)
    if droop:
        p["G1"].ibr.control = DroopParams()
    ev = [FaultEvent(at=T_F, duration=DUR, r_pu=1e-4, bus=1, phases=phases)]
    r = run_study(grid, p, {"G1": "ibr", "G2": "sg", "G3": "sg"}, ev, t_end=t_end, dt=50e-6, output_dt=50e-6)
    return p["G1"].ibr.current_limit.i_max_pu, r


def main(out: Path) -> None:
    grid = load_grid("ieee9")
    base = load_unit_params(grid)
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.6))

    ax = axes[0]
    for mode, col in (("circular", "C0"), ("per_axis", "C3")):
        i_max, r = run(grid, base, "cascaded", mode, "bcg")
        t = r.sim.t()
        w = (t > T_F + 0.02) & (t < T_F + 0.06)
        iud, iuq = r.sim.inverter_alg("G1", L.IUD)[w], r.sim.inverter_alg("G1", L.IUQ)[w]
        ird, irq = r.sim.inverter_alg("G1", L.IRD)[w], r.sim.inverter_alg("G1", L.IRQ)[w]
        ax.plot(iud, iuq, color=col, lw=0.6, alpha=0.35, label=f"{mode}: i*_u (before the limit)")
        ax.plot(ird, irq, color=col, lw=1.6, label=f"{mode}: i* (after)")
    a = np.linspace(0, 2 * np.pi, 400)
    ax.plot(i_max * np.cos(a), i_max * np.sin(a), "k--", lw=0.8, label="|i| = I_max")
    ax.set_aspect("equal")
    ax.set_xlim(-2.2, 2.2)
    ax.set_ylim(-2.2, 2.2)
    ax.set_xlabel("i_d (pu of rating)")
    ax.set_ylabel("i_q (pu of rating)")
    ax.set_title("(a) cascaded, bcg fault: the reference (20-60 ms)")
    ax.legend(fontsize=7, loc="lower left")

    ax = axes[1]
    i_max, r = run(grid, base, "direct", "circular", "bcg")
    t = r.sim.t()
    iph = r.sim.inverter_alg("G1", L.I_PH)
    ax.plot((t - T_F) * 1e3, iph / i_max, color="C2", lw=0.8, label="largest phase current of G1's bridge")
    ax.axhline(1.05, color="k", ls="--", lw=0.8, label="1.05 I_max")
    ax.axvspan(0, 5, color="0.85", label="first 5 ms")
    ax.axvspan(DUR * 1e3, DUR * 1e3 + 5, color="0.92")
    ax.set_xlim(-20, 300)
    ax.set_xlabel("time from the fault (ms)")
    ax.set_ylabel("|i_phase| / I_max")
    ax.set_title("(b) direct (the paper's), circular limit, bcg fault")
    ax.legend(fontsize=7, loc="upper right")

    ax = axes[2]
    for mode, col in (("circular", "C0"), ("magnitude_feedback", "C1")):
        _, r = run(grid, base, "cascaded", mode, "abcg", droop=True)
        t = r.sim.t()
        f = (r.sim.inverter_alg("G1", L.FREQ_PU) - 1.0) * grid.frequency_hz
        ax.plot(t - T_F, f, color=col, lw=1.2, label=mode)
    ax.axvspan(0, DUR, color="0.9", label="fault")
    ax.set_xlim(-0.1, 1.0)
    ax.set_xlabel("time from the fault (s)")
    ax.set_ylabel("G1 frequency deviation (Hz)")
    ax.set_title("(c) droop unit, cascaded, abcg fault")
    ax.legend(fontsize=7)

    fig.suptitle("Current limiting: 150 ms bolted fault at the inverter's terminal (9-bus, G1 inverter, G2 and G3 machines)",
                 fontsize=10)
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    print(f"wrote {out}")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).resolve().parents[1] / "docs" / "figures" / "current-limits.png")
