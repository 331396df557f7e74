"""Did the grid survive? Loss of synchronism, frequency, voltage.

- System frequency: the inertia-weighted mean of the in-service units' rotor
  speeds (centre of inertia, COI), ``f_coi = f_n sum(H_i w_i) / sum(H_i)``; the COI
  angle likewise.
- Loss of synchronism: an in-service machine's rotor angle more than 180 degrees
  from the COI angle of its island. Islands are the parts of the network at the
  end of the run (after islanding, machines in different islands run at their
  own frequencies and their angles part without that being a loss of
  synchronism).
- Frequency: the mean of the last 0.5 s of any island's COI frequency outside 57-63 Hz.
- Voltage collapse: a bus whose positive-sequence RMS voltage averaged over the
  last 0.5 s is below 0.5 pu (the paper counts an island at 0.52 pu as surviving).
- Sustained power oscillation: a unit in service at the end whose active power,
  with its linear trend removed, still swings by more than 10 % of its rating over
  the last 2 s and by at least 80 % of what it swung in the 2 s before (for a
  1 Hz mode: a damping ratio below about 2 %). Runs shorter than 4 s are not
  judged on this. Isochronous inverters never trip the angle criterion; this one
  catches a unit hunting around its limit.
- Divergence (a node voltage beyond 10 pu or not finite) is a failure of its own.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from zigrid_cli.grid.model import Grid
from zigrid_cli.inverters import layout as IL
from zigrid_cli.machines import layout as L
from zigrid_cli.solver.measure import positive_sequence

F_MIN_HZ, F_MAX_HZ = 57.0, 63.0
V_COLLAPSE_PU = 0.5
WINDOW_S = 0.5
OSC_WINDOW_S = 2.0
OSC_SWING_PU = 0.10
OSC_RATIO = 0.8


def _detrended_swing(t: np.ndarray, x: np.ndarray) -> float:
    if t.size < 3:
        return 0.0
    a, b = np.polyfit(t - t[0], x, 1)
    return float(np.ptp(x - (a * (t - t[0]) + b)))


def sustained_oscillation(t: np.ndarray, p_pu: np.ndarray) -> tuple[bool, float]:
    """(sustained?, swing over the last window): the criterion above on one unit's
    active power in pu of its rating."""
    if t.size == 0 or t[-1] - t[0] < 2 * OSC_WINDOW_S:
        return False, 0.0
    w2 = t >= t[-1] - OSC_WINDOW_S
    w1 = (t >= t[-1] - 2 * OSC_WINDOW_S) & ~w2
    s2, s1 = _detrended_swing(t[w2], p_pu[w2]), _detrended_swing(t[w1], p_pu[w1])
    return (s2 > OSC_SWING_PU and s2 >= OSC_RATIO * s1), s2


def unit_power_pu(sim, grid: Grid) -> list[tuple[str, np.ndarray, np.ndarray]]:
    """(name, active power in pu of the unit's rating, in-service flag) per unit."""
    n = sim.n_rows
    out = []
    for m, u in enumerate(sim.units):
        a = sim.rec.ua[:n, m]
        out.append((u.name, a[:, L.PE] * grid.s_base_mva / u.rating_mva, a[:, L.IN_SERVICE] > 0))
    for m, u in enumerate(sim.inverters):
        a = sim.rec.ia[:n, m]
        out.append((u.name, a[:, IL.P], a[:, IL.ON] > 0))
    return out


@dataclass
class Verdict:
    survived: bool
    reasons: list[str] = field(default_factory=list)
    max_angle_from_coi_deg: float = 0.0
    freq_final_hz: float = float("nan")
    islands: list[list[str]] = field(default_factory=list)

    @property
    def reason(self) -> str:
        return "; ".join(self.reasons) if self.reasons else "stable"


def unit_series(sim, grid: Grid) -> tuple[list[str], np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Names, frequency (Hz), angle (rad), in-service flag (rows x units) and weight
    (MWs) of every unit, synchronous units first, then inverters.

    Weights: a synchronous unit its stored energy H S_base; a VSM inverter its
    virtual H S_r; an inverter whose control has no fixed inertia (dynamic VSG,
    droop) its rating times 1 s (DESIGN.md: "weighted by rating where a control
    has no inertia")."""
    n = sim.n_rows
    names, f, ang, on, w = [], [], [], [], []
    ua, ux = sim.rec.ua[:n], sim.rec.ux[:n]
    for m, u in enumerate(sim.units):
        names.append(u.name)
        f.append(grid.frequency_hz * ux[:, m, L.OMEGA])
        ang.append(ux[:, m, L.DELTA])
        on.append(ua[:, m, L.IN_SERVICE] > 0)
        w.append(u.params.machine.h_s * grid.s_base_mva)
    ia = sim.rec.ia[:n]
    for m, u in enumerate(sim.inverters):
        names.append(u.name)
        f.append(grid.frequency_hz * ia[:, m, IL.FREQ_PU])
        ang.append(ia[:, m, IL.THSET])
        on.append(ia[:, m, IL.ON] > 0)
        c = u.params.control
        h = c.h_s if getattr(c, "control", "") == "vsm" else 1.0
        w.append(h * u.params.p_max_mw)
    if not names:
        return [], np.zeros((n, 0)), np.zeros((n, 0)), np.zeros((n, 0), bool), np.zeros(0)
    return names, np.column_stack(f), np.column_stack(ang), np.column_stack(on), np.array(w)


def islands(sim) -> list[list[int]]:
    """Indices (into unit_series) of the units in each connected part of the network now."""
    net = sim.net
    n = net.n_nodes
    parent = list(range(n))

    def find(x: int) -> int:
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    g = sim._coef(sim.dt)[:, 0]
    for k in np.flatnonzero(g):
        if net.f[k] >= 0 and net.t[k] >= 0:
            parent[find(int(net.f[k]))] = find(int(net.t[k]))
    groups: dict[int, list[int]] = {}
    for m, u in enumerate(list(sim.units) + list(sim.inverters)):
        groups.setdefault(find(u.nodes[0]), []).append(m)
    return list(groups.values())


def coi(sim, grid: Grid, members: list[int] | None = None) -> tuple[np.ndarray, np.ndarray]:
    """COI frequency (Hz) and angle (rad) at each recorded row over the in-service
    units (of ``members``, indices into unit_series; default all)."""
    names, f, ang, on, w = unit_series(sim, grid)
    n = sim.n_rows
    if not names:
        return np.full(n, grid.frequency_hz), np.zeros(n)
    if members is not None:
        w = np.where(np.isin(np.arange(w.size), members), w, 0.0)
    ww = np.where(on, w[None, :], 0.0)
    wsum = np.maximum(ww.sum(axis=1), 1e-300)
    return (ww * np.nan_to_num(f)).sum(axis=1) / wsum, (ww * ang).sum(axis=1) / wsum


def judge(sim, grid: Grid) -> Verdict:
    v = Verdict(survived=True)
    if sim.status == "interrupted":
        v.survived = False
        v.reasons.append(f"interrupted at t = {sim.time:.4f} s")
        return v
    if sim.status == "diverged":
        v.survived = False
        v.reasons.append(f"diverged at t = {sim.time:.4f} s")
        return v
    t = sim.t()
    f, _ = coi(sim, grid)
    last = t >= t[-1] - WINDOW_S
    v.freq_final_hz = float(np.mean(f[last]))
    names, _, angles, online, _ = unit_series(sim, grid)
    parts = islands(sim) if names else []
    for members in parts:
        on_now = [m for m in members if online[-1, m]]
        if not on_now:
            continue
        fi, ang = coi(sim, grid, members)
        on = online[:, members]
        dev = np.where(on, np.abs(angles[:, members] - ang[:, None]), 0.0)
        v.max_angle_from_coi_deg = max(v.max_angle_from_coi_deg, float(np.degrees(dev.max())))
        if np.degrees(dev.max()) > 180.0:
            k, j = np.unravel_index(np.argmax(dev), dev.shape)
            v.survived = False
            v.reasons.append(f"loss of synchronism: {names[members[j]]} {np.degrees(dev[k, j]):.0f} deg from the COI of its island at t = {t[k]:.3f} s")
        ff = float(np.mean(fi[last]))
        if not F_MIN_HZ <= ff <= F_MAX_HZ:
            v.survived = False
            who = ", ".join(names[m] for m in on_now)
            v.reasons.append(f"final frequency {ff:.2f} Hz outside {F_MIN_HZ:g}-{F_MAX_HZ:g} Hz (island of {who})")
    if len(parts) > 1:
        v.islands = [[names[m] for m in members] for members in parts]
    for name, p, on in unit_power_pu(sim, grid):
        if not on[-1]:
            continue
        osc, swing = sustained_oscillation(t, p)
        if osc:
            v.survived = False
            v.reasons.append(f"sustained power oscillation: {name} swings {100 * swing:.0f} % of its rating "
                             f"over the last {OSC_WINDOW_S:g} s, not decaying")
    for bus in grid.buses:
        vm = np.abs(positive_sequence(sim.bus_v(bus.id), t, sim.omega))
        if np.mean(vm[last]) < V_COLLAPSE_PU:
            v.survived = False
            v.reasons.append(f"voltage collapse at bus {bus.id} ({np.mean(vm[last]):.2f} pu)")
    return v
