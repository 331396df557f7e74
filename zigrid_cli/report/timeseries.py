"""The columns of ``timeseries.parquet`` (the user contract; README), from a finished run.

Units in the names; per unit on the system base unless the name says otherwise;
bus voltages are positive-sequence RMS over a one-cycle window (``measure.positive_sequence_rms``)
of the phase voltages averaged over each output interval (``Simulation.bus_v_mean``: what
sampling at the output rate would alias, a switching bridge's ripple, is averaged out first;
they lag by half an output interval), and the bus PLL frequencies run on the same means;
a unit's current ``<U>_i_pu`` is on its own rating. A tripped unit has P, Q and I
zero and frequency NaN (its rotor is no longer simulated) from the trip on.

``<U>_p_mw`` and ``<U>_q_mvar`` are what the unit injects into its bus (the power
flow's quantities). An inverter's control measures at its bridge current, inside
its LC filter: those are ``<U>_p_ctrl_mw`` and ``<U>_q_ctrl_mvar``; the injection
adds the filter capacitor's reactive power, ``Q = Q_ctrl + B_f |v|²`` (``|v|`` the
amplitude of the bus voltage's space vector; the capacitor's active power
``C |v| d|v|/dt`` is left out, below 0.1 % of rating outside the first
milliseconds of a fault).

When the grid has split, ``island<k>_freq_hz`` is the COI frequency of each island
(numbered as in ``metrics.json``), ``system_freq_hz`` stays the COI over all.

Inverter units also have ``<U>_p_cycle_mw`` and ``<U>_q_cycle_mvar`` (P and Q averaged
over the last fundamental cycle, from their running integrals at full rate: free
of the PWM ripple a switching bridge puts on the instantaneous values), and their
DC side: ``<U>_vdc_pu`` (pu of the nominal DC voltage) and ``<U>_idc_pu`` (the
bridge's DC current, pu of S_r / V_dc).

Each induction motor (a ``model: motor`` load's, ``<load>_motor``; a started one's,
``motor<k>``) has ``_slip`` (pu of synchronous speed: 1 at standstill), ``_p_mw``,
``_q_mvar`` and ``_i_pu`` (the stator current's magnitude, pu of the motor's rating):
from its recorded EMF and the bus voltage's space vector through its stator
branch (components/motor_load.py), the fundamental the model sees (the network
branch's current adds the DC offset of a switching-on).

Every unit whose phase currents the run recorded (``zigrid run`` records them all,
at the output rate) also has ``<U>_i_rms_max_pu``: the RMS over the last
fundamental cycle of its worst phase, pu of its rated current (what heats it: an
unbalanced fault puts a 2 f ripple on the space vector ``<U>_i_pu``, whose swings
say nothing of a phase's RMS), and ``<U>_i_inst_max_pu``: its largest
instantaneous phase current, pu of the rated current's amplitude. Both are zero
while the unit is out of service; see :func:`phase_current_columns`.
"""

from __future__ import annotations

import fnmatch
from collections.abc import Sequence

import numpy as np

from zigrid_cli.inverters import layout as IL
from zigrid_cli.machines import layout as L
from zigrid_cli.network.follower import M_RS, M_XP
from zigrid_cli.report.pll import pll_frequency_hz
from zigrid_cli.solver.measure import positive_sequence_rms
from zigrid_cli.solver.verdict import coi, islands

UNITS = {"_i_rms_max_pu": "pu of the unit's rated current (RMS over the last cycle, worst phase)",
         "_i_inst_max_pu": "pu of the amplitude of the unit's rated current (largest |phase current|)",
         "_freq_hz": "Hz", "_p_mw": "MW", "_q_mvar": "Mvar", "_i_pu": "pu of the unit's rating",
         "_p_ctrl_mw": "MW (the control's measurement, inside the filter)",
         "_q_ctrl_mvar": "Mvar (the control's measurement, inside the filter)",
         "_p_cycle_mw": "MW (mean over the last cycle)", "_q_cycle_mvar": "Mvar (mean over the last cycle)",
         "_vdc_pu": "pu of the nominal DC voltage", "_limited": "1 while the unit's current limit acts", "_idc_pu": "pu of the unit's rating / nominal DC voltage",
         "_slip": "pu of synchronous speed", "_v_pu": "pu of the bus nominal voltage", "_v_kv": "kV (line-to-line RMS)", "time_s": "s"}


def column_unit(name: str) -> str:
    for suffix, unit in UNITS.items():
        if name.endswith(suffix):
            return unit
    return ""


def _cycle_mean(t: np.ndarray, integral: np.ndarray, period: float) -> np.ndarray:
    """Mean over the last ``period`` (over [0, t] in the first one) of a quantity whose
    running integral is sampled at ``t``."""
    t0 = np.maximum(t - period, t[0])
    span = t - t0
    e0 = np.interp(t0, t, integral)
    out = np.empty_like(integral)
    ok = span > 0
    out[ok] = (integral[ok] - e0[ok]) / span[ok]
    out[~ok] = np.nan
    if out.size and not ok[0] and out.size > 1:
        out[0] = out[1]
    return out


def build(result, every: int = 1) -> dict[str, np.ndarray]:
    """Columns from a :class:`~zigrid_cli.solver.study.StudyResult`; ``every``
    decimates the recorded rows (when the run recorded at full rate)."""
    sim, grid = result.sim, result.grid
    rows = slice(0, sim.n_rows, every)
    t = sim.t()[rows]
    sb = grid.s_base_mva
    cols: dict[str, np.ndarray] = {"time_s": t}
    ux, ua = sim.rec.ux[rows], sim.rec.ua[rows]
    for m, u in enumerate(sim.units):
        on = ua[:, m, L.IN_SERVICE] > 0
        cols[f"{u.name}_freq_hz"] = np.where(on, grid.frequency_hz * ux[:, m, L.OMEGA], np.nan)
        cols[f"{u.name}_p_mw"] = np.where(on, ua[:, m, L.PE] * sb, 0.0)
        cols[f"{u.name}_q_mvar"] = np.where(on, ua[:, m, L.QE] * sb, 0.0)
        i = np.hypot(ua[:, m, L.ID], ua[:, m, L.IQ]) * sb / u.rating_mva
        cols[f"{u.name}_i_pu"] = np.where(on, i, 0.0)
        _phase_columns(cols, sim, u.name, rows, t, on, sb / u.rating_mva, grid.frequency_hz)
    ix, ia = sim.rec.ix[rows], sim.rec.ia[rows]
    for m, u in enumerate(sim.inverters):
        on = ia[:, m, IL.ON] > 0
        sr = u.sr * sb
        cols[f"{u.name}_freq_hz"] = np.where(on, grid.frequency_hz * ia[:, m, IL.FREQ_PU], np.nan)
        # the filter capacitor's reactive power at the bus, pu of the rating
        v2 = _space_vector_sq(sim.rec.v[rows][:, list(u.nodes)])
        qc = u.params.filter.b_pu * v2
        cols[f"{u.name}_p_mw"] = np.where(on, ia[:, m, IL.P] * sr, 0.0)
        cols[f"{u.name}_q_mvar"] = np.where(on, (ia[:, m, IL.Q] + qc) * sr, 0.0)
        cols[f"{u.name}_p_ctrl_mw"] = np.where(on, ia[:, m, IL.P] * sr, 0.0)
        cols[f"{u.name}_q_ctrl_mvar"] = np.where(on, ia[:, m, IL.Q] * sr, 0.0)
        cols[f"{u.name}_i_pu"] = np.where(on, ia[:, m, IL.I_PU], 0.0)
        _phase_columns(cols, sim, u.name, rows, t, on, 1.0 / u.sr, grid.frequency_hz)
        period = 1.0 / grid.frequency_hz
        qc_int = np.concatenate(([0.0], np.cumsum(0.5 * (qc[1:] + qc[:-1]) * np.diff(t))))
        cols[f"{u.name}_p_cycle_mw"] = np.where(on, _cycle_mean(t, ia[:, m, IL.E_P], period) * sr, 0.0)
        cols[f"{u.name}_q_cycle_mvar"] = np.where(
            on, (_cycle_mean(t, ia[:, m, IL.E_Q], period) + _cycle_mean(t, qc_int, period)) * sr, 0.0)
        cols[f"{u.name}_vdc_pu"] = ia[:, m, IL.VDC]
        cols[f"{u.name}_idc_pu"] = ia[:, m, IL.IDC]
        cols.update(u.params.control.columns(u.name, ix[:, m], ia[:, m], sr))  # the law's own (controls/base.py)
        if u.params.needs_inner_stage:
            cols[f"{u.name}_limited"] = np.where(on, ia[:, m, IL.LIMITED], 0.0)
    ts = float(np.median(np.diff(t))) if t.size > 1 else sim.dt
    for bus in grid.buses:
        abc = sim.bus_v_mean(bus.id, rows)  # means over each row's interval: nothing aliased
        vm = positive_sequence_rms(abc, t, sim.omega)
        cols[f"bus{bus.id}_v_pu"] = vm
        cols[f"bus{bus.id}_v_kv"] = vm * bus.v_base_kv
        cols[f"bus{bus.id}_freq_hz"] = pll_frequency_hz(abc, ts, grid.frequency_hz)
    cols.update(motor_columns(sim, rows, t, sb))
    f_sys, _ = coi(sim, grid)
    cols["system_freq_hz"] = f_sys[rows]
    parts = islands(sim) if len(sim.units) + len(sim.inverters) else []
    if len(parts) > 1:
        for k, members in enumerate(parts, start=1):
            cols[f"island{k}_freq_hz"] = coi(sim, grid, members)[0][rows]
    return cols


def motor_columns(sim, rows: slice, t: np.ndarray, sb: float) -> dict[str, np.ndarray]:
    """The induction motors' columns (module docstring)."""
    fl = sim.fl
    cols: dict[str, np.ndarray] = {}
    if fl is None:
        return cols
    for j, x in enumerate(sim.net.followers):
        if not x.motor:
            continue
        rs, xb = fl.Z[j, M_RS], fl.Z[j, M_XP]
        z = sim.rec.fz[rows, j]
        abc = sim.rec.v[rows][:, list(x.nodes)]
        va = (2.0 * abc[:, 0] - abc[:, 1] - abc[:, 2]) / 3.0
        vb = (abc[:, 1] - abc[:, 2]) / np.sqrt(3.0)
        v = (va + 1j * vb) * np.exp(-1j * sim.omega * t)  # the rated-frequency frame's phasor
        i = (v - (z[:, 0] + 1j * z[:, 1])) / complex(rs, xb)
        s = v * np.conj(i)
        cols[f"{x.name}_slip"] = z[:, 2].copy()
        cols[f"{x.name}_p_mw"] = s.real * sb
        cols[f"{x.name}_q_mvar"] = s.imag * sb
        cols[f"{x.name}_i_pu"] = np.abs(i) / x.motor_rating
    return cols


def cycle_rms(t: np.ndarray, x: np.ndarray, period: float | np.ndarray) -> np.ndarray:
    """RMS of the samples ``x`` (at the times ``t``) over the last ``period`` seconds
    (a number, or one per sample: the period of the wave at that time): the square
    root of the trapezoidal running integral of x² differenced over the window, the
    integral interpolated linearly at the window's start. Within the first period
    no whole cycle is there yet: those rows hold the first whole cycle's value (a
    partial cycle's mean square says nothing of the RMS; runs start in steady state).

    Sampling error, for a pure sinusoid of that period: none when a cycle holds a
    whole number of samples (50 Hz at 1 kHz: the trapezoidal rule integrates x², a
    constant and a 2 f cosine, exactly over whole periods); else the window's start
    falls between two samples and the linear interpolation of the integral there
    errs by at most 0.24 % of the RMS at 60 Hz and 1 kHz (16.7 samples a cycle),
    0.77 % at 500 Hz, the lowest output rate (the worst over the phase of the wave:
    tests/report/test_rating_phases.py). A window of the wrong length leaves a 2 f
    ripple of about half the relative error of the period on the RMS (1.7 % for a
    60 Hz window on 57.9 Hz): hence the period per sample. Content far above the
    fundamental (PWM ripple) is undersampled at the output rate: this is the RMS of
    the fundamental, its DC offset and low harmonics."""
    x2 = x * x
    integral = np.concatenate(([0.0], np.cumsum(0.5 * (x2[1:] + x2[:-1]) * np.diff(t))))
    period = np.broadcast_to(np.asarray(period, dtype=float), t.shape)
    t0 = t - period
    whole = t0 >= t[0]
    out = np.empty_like(integral)
    e0 = np.interp(t0[whole], t, integral)
    out[whole] = (integral[whole] - e0) / period[whole]
    if whole.any():
        out[~whole] = out[np.argmax(whole)]
    else:  # shorter than a cycle: the mean over what there is
        span = t[-1] - t[0]
        out[:] = integral[-1] / span if span > 0 else x2[0] if x2.size else np.nan
    return np.sqrt(np.maximum(out, 0.0))


def phase_current_columns(t: np.ndarray, i_abc: np.ndarray,
                          period: float | np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(i_rms_max, i_inst_max)`` of phase currents ``i_abc`` (rows x 3, pu of the
    rated current's amplitude, sampled at ``t``): the worst phase's RMS over the last
    ``period`` (:func:`cycle_rms`), pu of the rated RMS current (sqrt(2) times the
    RMS of the amplitude-pu samples: a balanced set of amplitude A gives A, as
    ``<U>_i_pu`` does), and the largest |phase current| of each row."""
    rms = np.max(np.stack([cycle_rms(t, i_abc[:, k], period) for k in range(3)], axis=1), axis=1)
    return np.sqrt(2.0) * rms, np.max(np.abs(i_abc), axis=1)


def _phase_columns(cols: dict[str, np.ndarray], sim, name: str, rows: slice, t: np.ndarray, on: np.ndarray,
                   scale: float, f_n: float) -> None:
    """``<name>_i_rms_max_pu`` and ``<name>_i_inst_max_pu`` from the unit's recorded
    branch currents (``<name>.a/b/c``, system pu; ``scale`` turns them into pu of
    the unit's rated amplitude), zero where the unit is out of service; nothing
    when the run did not record them (a study run without ``record_branches``).
    The RMS window is one period of the unit's own frequency (``<name>_freq_hz``,
    at which its EMF turns), held within 20 % of nominal (``f_n``) and nominal where
    the unit is out of service."""
    try:
        i_abc = np.stack([sim.branch_i(f"{name}.{p}")[rows] for p in "abc"], axis=1) * scale
    except ValueError:
        return
    i_abc = np.where(on[:, None], i_abc, 0.0)
    f = cols[f"{name}_freq_hz"]
    f = np.clip(np.where(np.isfinite(f), f, f_n), 0.8 * f_n, 1.2 * f_n)
    rms, inst = phase_current_columns(t, i_abc, 1.0 / f)
    cols[f"{name}_i_rms_max_pu"] = np.where(on, rms, 0.0)
    cols[f"{name}_i_inst_max_pu"] = inst


def _space_vector_sq(abc: np.ndarray) -> np.ndarray:
    """|v|² of the amplitude-invariant space vector of phase values (rows x 3)."""
    a, b, c = abc[:, 0], abc[:, 1], abc[:, 2]
    alpha = (2.0 * a - b - c) / 3.0
    beta = (b - c) / np.sqrt(3.0)
    return alpha * alpha + beta * beta


# -- waveforms.parquet: instantaneous phase quantities at a chosen rate

#: units of the waveform columns (zigrid.units in the file's metadata)
WAVEFORM_UNITS = {"time_s": "s", "_kv": "kV (instantaneous, phase to ground)",
                  "_ka": "kA (instantaneous, injected into the unit's bus)"}


def waveform_channels(grid) -> dict[str, list[str]]:
    """Every channel ``waveforms.parquet`` can hold, by group, in file order:
    ``bus_voltages`` (``bus<k>_v<a|b|c>_kv``: each bus's phase-to-ground voltages,
    kV) and ``unit_currents`` (``<U>_i<a|b|c>_ka``: each in-service unit's phase
    currents into its bus, kA)."""
    return {"bus_voltages": [f"bus{b.id}_v{ph}_kv" for b in grid.buses for ph in "abc"],
            "unit_currents": [f"{u.name}_i{ph}_ka" for u in grid.units for ph in "abc"]}


def select_waveform_channels(groups: dict[str, list[str]], patterns: Sequence[str]) -> tuple[list[str], list[int]]:
    """The channels that ``patterns`` name, in file order, and the indices of the
    patterns that name none. A pattern is a group's name (``bus_voltages``,
    ``unit_currents``) or a glob over the channel names (``fnmatch``, case
    sensitive: ``bus7_v*``, ``G2_i?_ka``, ``*_ia_ka``)."""
    names = [n for g in groups.values() for n in g]
    chosen: set[str] = set()
    unmatched: list[int] = []
    for i, pat in enumerate(patterns):
        hit = set(groups[pat]) if pat in groups else {n for n in names if fnmatch.fnmatchcase(n, pat)}
        if not hit:
            unmatched.append(i)
        chosen |= hit
    return [n for n in names if n in chosen], unmatched


def waveform_size_bytes(n_samples: int, n_channels: int, dtype: str) -> int:
    """Size (bytes) of the waveform data before compression: ``n_samples`` rows of
    ``n_channels`` values of ``dtype`` plus the float64 time."""
    return int(n_samples) * (int(n_channels) * np.dtype(dtype).itemsize + 8)


def waveform_columns(wave, sim, grid, channels: Sequence[str], branches: Sequence[str],
                     dtype: str = "float64") -> dict[str, np.ndarray]:
    """The columns of ``waveforms.parquet`` from a run's :class:`~zigrid_cli.solver.study.Waveforms`:
    ``time_s`` (s, float64) and the chosen ``channels`` (file order), computed in
    float64 and then stored as ``dtype``. ``branches``: the names of the branches
    whose currents ``wave.i`` holds, in its column order. Bus voltages in kV phase
    to ground (a 1 pu balanced set has the amplitude sqrt(2/3) V_base), unit
    currents in kA into the bus."""
    want = set(channels)
    cols: dict[str, np.ndarray] = {"time_s": np.asarray(wave.t, dtype=np.float64)}
    kv = {b.id: b.v_base_kv for b in grid.buses}
    for b in grid.buses:
        for p, ph in enumerate("abc"):
            name = f"bus{b.id}_v{ph}_kv"
            if name in want:
                node = sim.net.bus_nodes[b.id][p]
                cols[name] = wave.v[:, node] * (np.sqrt(2.0 / 3.0) * kv[b.id])
    for u in grid.units:
        ib = grid.s_base_mva / (np.sqrt(3) * kv[u.bus]) * np.sqrt(2)  # kA per unit, peak
        for ph in "abc":
            name = f"{u.name}_i{ph}_ka"
            if name in want:
                cols[name] = -wave.i[:, list(branches).index(f"{u.name}.{ph}")] * ib
    if dtype != "float64":
        cols = {k: (v if k == "time_s" else v.astype(dtype)) for k, v in cols.items()}
    return cols


def substep_waveform_columns(sim, grid, dtype: str = "float64") -> dict[str, np.ndarray]:
    """The columns of ``waveforms_substep.parquet``: ``time_s`` and, per unit in the
    substep, its bus voltages ``<U>_v<a|b|c>_kv`` (kV phase to ground) and its bridge
    currents ``<U>_i<a|b|c>_ka`` (kA into the bus) at every substep (as in
    ``waveforms.parquet``)."""
    t, units = sim.substep_waveforms()
    cols: dict[str, np.ndarray] = {"time_s": np.asarray(t, dtype=np.float64)}
    bus_of = {u.name: u.bus for u in grid.units}
    kv = {b.id: b.v_base_kv for b in grid.buses}
    for name, (v, i) in units.items():
        k = kv[bus_of[name]]
        ib = grid.s_base_mva / (np.sqrt(3) * k) * np.sqrt(2)  # kA per unit, peak
        for p, ph in enumerate("abc"):
            cols[f"{name}_v{ph}_kv"] = v[:, p] * (np.sqrt(2.0 / 3.0) * k)
        for p, ph in enumerate("abc"):
            cols[f"{name}_i{ph}_ka"] = i[:, p] * ib
    if dtype != "float64":
        cols = {c: (x if c == "time_s" else x.astype(dtype)) for c, x in cols.items()}
    return cols


def waveform_column_unit(name: str) -> str:
    for suffix, unit in WAVEFORM_UNITS.items():
        if name.endswith(suffix):
            return unit
    return ""
