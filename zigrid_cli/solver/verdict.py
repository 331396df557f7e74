"""Did the grid survive? Loss of synchronism, frequency, voltage, damping.

The verdict is ``survived``, ``lost`` or ``undetermined`` (the run is too short to
judge a swing still going on); every reason names the island (its units), the
unit or bus and the time.

- Islands are the parts of the network at the end of the run; each is judged on
  its own (after islanding, machines in different islands run at their own
  frequencies and their angles part without that being a loss of synchronism).
- Centre of inertia (COI) of an island: the inertia-weighted mean of its
  in-service units' speeds, ``f_coi = f_n Σ H_i ω_i / Σ H_i``; the COI angle likewise.
- Loss of synchronism: the first time an in-service unit's angle is more than 180
  degrees from the COI angle of its island (the time and the unit reported).
- Frequency: the mean of the last 0.5 s of an island's COI frequency outside ±5 % of nominal
  (57-63 Hz on a 60 Hz grid, 47.5-52.5 Hz on a 50 Hz one).
- Voltage collapse: a bus whose positive-sequence RMS voltage averaged over the
  last 0.5 s is below 0.5 pu (the paper counts an island at 0.52 pu as surviving).
- Damping (not judged in an island that lost synchronism: its pole slips are not
  a mode): the modes of each in-service unit's active power (pu of its rating)
  from ``OSC_SETTLE_S`` after the last event to the end, by the matrix pencil
  (``analysis/ringdown.py``). A mode in 0.2-4 Hz (the electromechanical band) whose amplitude at the start of
  that window is at least ``OSC_AMP_PU`` and whose damping ratio is below
  ``ZETA_MIN`` (3 %, growing modes included) is a sustained oscillation: lost.
  A mode that is lightly damped or still swings by ``OSC_AMP_PU`` at the end of
  the run needs ``OSC_CYCLES`` periods (one if its damping ratio is above
  ``ZETA_WELL``; at least ``OSC_MIN_S``) in the window to be judged; a run shorter than that is ``undetermined: run too short``,
  whatever the amplitude looks like at the end, so the verdict does not depend on
  where the run stops. Below ``OSC_MIN_S`` no fit is made: a unit whose power
  still moves by more than 2 ``OSC_AMP_PU`` (peak to peak) makes it undetermined.
- Divergence (a node voltage beyond 10 pu or not finite) is a failure of its own.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from zigrid_cli.analysis import ringdown
from zigrid_cli.grid.model import Grid
from zigrid_cli.inverters import layout as IL
from zigrid_cli.machines import layout as L
from zigrid_cli.solver.measure import positive_sequence

#: the band of the final frequency, per unit of nominal: 57-63 Hz at 60 Hz
F_BAND_PU = 0.05
V_COLLAPSE_PU = 0.5
WINDOW_S = 0.5
OSC_SETTLE_S = 0.5
OSC_AMP_PU = 0.02
ZETA_MIN = 0.03
OSC_CYCLES = 3.0
ZETA_WELL = 0.10  # a mode damped this well is judged from one period
OSC_MIN_S = 5.0  # shorter windows split close modes (found on the 3-SG fault: 1.35 Hz read as 1 % damped from 4 s, 4.8 % from 5 s on)


@dataclass(frozen=True)
class Damping:
    """What the damping criterion found on one signal."""

    judged: bool                   # False: the window is too short for the swing in it
    mode: ringdown.Mode | None     # the least damped significant mode (None: none)
    window_s: float
    needed_s: float                # the window the swing needs to be judged

    @property
    def sustained(self) -> bool:
        return self.judged and self.mode is not None and self.mode.zeta < ZETA_MIN


def damping(t: np.ndarray, p_pu: np.ndarray, t_from: float) -> Damping:
    """The damping criterion above on one unit's active power (pu of its rating),
    from ``t_from`` (the last event plus ``OSC_SETTLE_S``) to the end."""
    w = t >= t_from
    tw, pw = t[w], p_pu[w]
    span = float(tw[-1] - tw[0]) if tw.size > 1 else 0.0
    if span < OSC_MIN_S:
        # too short for a fit: undetermined if anything still swings visibly
        swing = float(np.ptp(pw)) if pw.size else 0.0
        moving = swing > 2 * OSC_AMP_PU
        return Damping(not moving, None, span, OSC_MIN_S)
    sig = [m for m in ringdown.modes(tw, pw) if m.amplitude >= OSC_AMP_PU]
    # a mode matters if it is lightly damped or still swings by OSC_AMP_PU at the end;
    # one that does needs OSC_CYCLES periods in the window to be judged
    live = [m for m in sig if m.zeta < ZETA_MIN or m.amplitude * np.exp(m.sigma * span) >= OSC_AMP_PU]
    if not live:
        return Damping(True, min(sig, key=lambda m: m.zeta) if sig else None, span, OSC_MIN_S)
    need = max(OSC_MIN_S, max((OSC_CYCLES if m.zeta < ZETA_WELL else 1.0) / m.freq_hz for m in live))
    return Damping(span >= need, min(live, key=lambda m: m.zeta), span, need)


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
    """``survived`` is False once a criterion finds the case lost; ``outcome`` is the
    three-way verdict (a case nothing found lost may still be undetermined)."""

    survived: bool
    reasons: list[str] = field(default_factory=list)
    max_angle_from_coi_deg: float = 0.0
    freq_final_hz: float = float("nan")
    islands: list[list[str]] = field(default_factory=list)
    undetermined: list[str] = field(default_factory=list)
    #: per unit: (frequency Hz, damping ratio, amplitude pu) of its least damped
    #: significant mode after the last event, None when it has none
    modes: dict[str, tuple[float, float, float] | None] = field(default_factory=dict)
    #: (unit, time s) of the first 180-degree crossing, if any
    first_slip: tuple[str, float] | None = None

    @property
    def outcome(self) -> str:
        """``survived``, ``lost`` or ``undetermined``."""
        if not self.survived:
            return "lost"
        return "undetermined" if self.undetermined else "survived"

    @property
    def reason(self) -> str:
        if self.reasons:
            return "; ".join(self.reasons)
        if self.undetermined:
            return "undetermined: run too short (" + "; ".join(self.undetermined) + ")"
        return "stable"


def unit_series(sim, grid: Grid) -> tuple[list[str], np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Names, frequency (Hz), angle (rad), in-service flag (rows x units) and weight
    (MWs) of every unit, synchronous units first, then inverters.

    Weights: a synchronous unit its stored energy H S_base; a VSM inverter its
    virtual H S_r; an inverter whose control has no fixed inertia (dynamic VSG,
    droop) its rating times 1 s ("weighted by rating where a control
    has no inertia"); a grid-following inverter 0 (it follows the frequency the
    others make; coi() takes the plain mean where only such units are left)."""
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
        w.append(u.params.control.inertia_s() * u.params.p_max_mw)  # the law's (controls/base.py)
    if not names:
        return [], np.zeros((n, 0)), np.zeros((n, 0)), np.zeros((n, 0), bool), np.zeros(0)
    return names, np.column_stack(f), np.column_stack(ang), np.column_stack(on), np.array(w)


def _node_parts(sim):
    """A function from a node to the root of its connected part of the network now."""
    net = sim.net
    parent = list(range(net.n_nodes))

    def find(x: int) -> int:
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    g = sim._coef(sim.dt)[:, 0]
    for k in np.flatnonzero(g):
        if net.f[k] >= 0 and net.t[k] >= 0:
            parent[find(int(net.f[k]))] = find(int(net.t[k]))
        if net.x.size and net.x[k] >= 0 and net.f[k] >= 0:
            parent[find(int(net.x[k]))] = find(int(net.f[k]))
    # a Bergeron line, a substep interface: no matrix entry between their ends, but connected
    for tw in (*net.travelling, *net.interfaces):
        parent[find(int(tw.k))] = find(int(tw.m))
    return find


def islands(sim) -> list[list[int]]:
    """Indices (into unit_series) of the units in each connected part of the network now."""
    find = _node_parts(sim)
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
    mine = np.ones(w.size, bool) if members is None else np.isin(np.arange(w.size), members)
    w = np.where(mine, w, 0.0)
    ww = np.where(on, w[None, :], 0.0)
    # grid-following units weigh nothing (inertia_s 0): where only they are in service
    # (an island left to them), the plain mean of their PLLs
    alone = (ww.sum(axis=1) == 0.0)[:, None] & on & mine[None, :]
    ww = np.where(alone, 1.0, ww)
    wsum = np.maximum(ww.sum(axis=1), 1e-300)
    return (ww * np.nan_to_num(f)).sum(axis=1) / wsum, (ww * ang).sum(axis=1) / wsum


def _island_label(names: list[str], members: list[int], split: bool) -> str:
    return f"island of {', '.join(names[m] for m in members)}" if split else "whole grid"


def judge(sim, grid: Grid, t_last_event: float = 0.0) -> Verdict:
    """The verdict of a finished (or stopped) run; ``t_last_event`` is when the last
    scheduled event was applied (the damping window starts ``OSC_SETTLE_S`` later)."""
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
    split = len(parts) > 1
    where = {}
    slipped = set()  # islands that lost synchronism: their pole slips are not judged as a mode
    for members in parts:
        label = _island_label(names, members, split)
        for m in members:
            where[names[m]] = label
        on_now = [m for m in members if online[-1, m]]
        if not on_now:
            continue
        fi, ang = coi(sim, grid, members)
        on = online[:, members]
        dev = np.degrees(np.where(on, np.abs(angles[:, members] - ang[:, None]), 0.0))
        v.max_angle_from_coi_deg = max(v.max_angle_from_coi_deg, float(dev.max()))
        over = np.flatnonzero((dev > 180.0).any(axis=1))
        if over.size:
            k = int(over[0])
            j = int(np.argmax(dev[k]))
            v.survived = False
            v.first_slip = (names[members[j]], float(t[k]))
            slipped.add(label)
            v.reasons.append(f"loss of synchronism: {names[members[j]]} passes 180 deg from the COI of its island "
                             f"at t = {t[k]:.3f} s ({label})")
        ff = float(np.mean(fi[last]))
        f_lo, f_hi = grid.frequency_hz * (1.0 - F_BAND_PU), grid.frequency_hz * (1.0 + F_BAND_PU)
        if not f_lo <= ff <= f_hi:
            v.survived = False
            v.reasons.append(f"final frequency {ff:.2f} Hz outside {f_lo:g}-{f_hi:g} Hz "
                             f"({label}, mean over t = {t[-1] - WINDOW_S:.2f}-{t[-1]:.2f} s)")
    if split:
        v.islands = [[names[m] for m in members] for members in parts]
    t_from = t_last_event + OSC_SETTLE_S
    osc, und = [], []
    for name, p, on in unit_power_pu(sim, grid):
        if not on[-1] or where.get(name, "whole grid") in slipped:
            continue
        d = damping(t, np.where(on, p, 0.0), t_from)
        v.modes[name] = None if d.mode is None else (d.mode.freq_hz, d.mode.zeta, d.mode.amplitude)
        if d.sustained:
            osc.append((name, d))
        elif not d.judged:
            und.append((name, d))
    for label in dict.fromkeys(where.get(n, "whole grid") for n, _ in osc):
        grp = [(n, d) for n, d in osc if where.get(n, "whole grid") == label]
        v.survived = False
        units = ", ".join(f"{n} {d.mode.freq_hz:.2f} Hz, damping ratio {100 * d.mode.zeta:.1f} %, amplitude "
                          f"{100 * d.mode.amplitude:.0f} % of rating" for n, d in grp)
        v.reasons.append(f"sustained power oscillation (damping ratio below {100 * ZETA_MIN:g} %) from t = {t_from:.2f} s: "
                         f"{units} ({label})")
    if und:
        need = max(d.needed_s for _, d in und)
        span = und[0][1].window_s
        what = ", ".join(f"{n} ({d.mode.freq_hz:.2f} Hz)" if d.mode else n for n, d in und)
        v.undetermined.append(f"{what} still swinging; judging needs {need:.1f} s after t = {t_from:.2f} s, "
                              f"the run has {span:.1f} s")
    find = _node_parts(sim) if split else None
    unit_root = {find(u.nodes[0]): names[i] for i, u in enumerate(list(sim.units) + list(sim.inverters))} if split else {}
    for bus in grid.buses:
        vm = np.abs(positive_sequence(sim.bus_v(bus.id), t, sim.omega))
        if np.mean(vm[last]) < V_COLLAPSE_PU:
            v.survived = False
            label = "whole grid"
            if split:
                root = find(int(sim.net.bus_nodes[bus.id][0]))
                label = where.get(unit_root.get(root, ""), "an island without units")
            v.reasons.append(f"voltage collapse at bus {bus.id} ({np.mean(vm[last]):.2f} pu over t = "
                             f"{t[-1] - WINDOW_S:.2f}-{t[-1]:.2f} s; {label})")
    return v
