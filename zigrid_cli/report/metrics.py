"""``metrics.json``: what an engineer reads first (DESIGN.md section 1).

For the system (centre-of-inertia frequency) and each unit (its frequency):

- ``freq_nadir_hz``, ``t_nadir_s``, ``freq_zenith_hz``
- ``rocof_max_hz_s``: largest |f(t) - f(t - 0.1 s)| / 0.1 s (a sliding 100 ms window)
- ``freq_final_hz``: mean of the last 0.5 s
- ``settling_time_s``: from the first event until |f - f_final| stays below 0.05 Hz
  (null if it is still outside that band at the end)
- per unit ``p_peak_mw``, ``q_peak_mvar``, ``i_peak_pu`` (largest magnitude, signed value)
- per bus ``v_min_pu``, ``v_max_pu``, ``v_final_pu`` (positive-sequence RMS; final: last 0.5 s)
- when the grid has split, ``islands``: each island's units and its own frequency
  metrics (the ``system`` figures then average over islands that run apart)
- per inverter unit (:func:`converter_metrics`), over the last
  ``solver.study.HARMONIC_CYCLES`` cycles of the run at full rate: ``thd_i_pct`` (the
  bridge current's total harmonic distortion, the largest of the three phases),
  ``p_fund_mw``, ``q_fund_mvar`` (fundamental power the unit delivers into its bus,
  its filter capacitor included), ``i_fund_pu`` (fundamental bridge current, pu of
  its rating); over the whole run ``overmodulation_steps`` (steps with a phase
  beyond the modulator's linear range, clipped), ``v_dc_min_pu``, ``v_dc_max_pu``,
  ``i_dc_max_pu`` (DC link; 1, 1 and the bridge's DC current with an ideal source)
"""

from __future__ import annotations

import math

import numpy as np

ROCOF_WINDOW_S = 0.1
FINAL_WINDOW_S = 0.5
SETTLE_BAND_HZ = 0.05


def _num(x: float) -> float | None:
    return None if x is None or not math.isfinite(x) else float(x)


def frequency_metrics(t: np.ndarray, f: np.ndarray, t_first_event: float) -> dict:
    ok = np.isfinite(f)
    t, f = t[ok], f[ok]
    if f.size == 0:
        return {k: None for k in ("freq_nadir_hz", "t_nadir_s", "freq_zenith_hz", "rocof_max_hz_s", "freq_final_hz", "settling_time_s")}
    k = int(np.argmin(f))
    dt = float(np.median(np.diff(t))) if t.size > 1 else 1.0
    lag = max(1, int(round(ROCOF_WINDOW_S / dt)))
    rocof = float(np.max(np.abs(f[lag:] - f[:-lag])) / (lag * dt)) if f.size > lag else 0.0
    final = float(np.mean(f[t >= t[-1] - FINAL_WINDOW_S]))
    out = np.flatnonzero((np.abs(f - final) >= SETTLE_BAND_HZ) & (t >= t_first_event))
    if out.size and out[-1] == t.size - 1:
        settling = None  # still outside the band at the end: it never settled
    else:
        settling = float(t[out[-1]] - t_first_event) if out.size else 0.0
    return {
        "freq_nadir_hz": _num(f[k]),
        "t_nadir_s": _num(t[k]),
        "freq_zenith_hz": _num(np.max(f)),
        "rocof_max_hz_s": _num(rocof),
        "freq_final_hz": _num(final),
        "settling_time_s": _num(settling),
    }


def _peak(x: np.ndarray) -> float | None:
    if x.size == 0:
        return None
    return _num(x[int(np.argmax(np.abs(x)))])


def compute(cols: dict[str, np.ndarray], unit_names: list[str], buses: list[int], t_first_event: float,
            status: str, survived: bool, reason: str) -> dict:
    t = cols["time_s"]
    last = t >= t[-1] - FINAL_WINDOW_S
    units = {}
    for u in unit_names:
        m = frequency_metrics(t, cols[f"{u}_freq_hz"], t_first_event)
        m.update(p_peak_mw=_peak(cols[f"{u}_p_mw"]), q_peak_mvar=_peak(cols[f"{u}_q_mvar"]), i_peak_pu=_peak(cols[f"{u}_i_pu"]))
        units[u] = m
    bus = {}
    for b in buses:
        v = cols[f"bus{b}_v_pu"]
        bus[str(b)] = {"v_min_pu": _num(v.min()), "v_max_pu": _num(v.max()), "v_final_pu": _num(np.mean(v[last]))}
    return {
        "status": status,
        "survived": bool(survived),
        "reason": reason,
        "system": frequency_metrics(t, cols["system_freq_hz"], t_first_event),
        "units": units,
        "buses": bus,
    }


def converter_metrics(sim, s_base_mva: float) -> dict[str, dict]:
    """The inverter units' converter metrics (see the module docstring)."""
    from zigrid_cli.inverters import layout as IL
    from zigrid_cli.report.harmonics import fundamental, fundamental_power, thd

    out: dict[str, dict] = {}
    t, x = sim.captured()
    n = len(sim.inverters)
    for m, u in enumerate(sim.inverters):
        ia = sim.rec.ia[: sim.n_rows, m]
        row = {
            "model": u.params.model,
            "overmodulation_steps": int(ia[-1, IL.OVERMOD]),
            "v_dc_min_pu": _num(np.min(ia[:, IL.VDC])), "v_dc_max_pu": _num(np.max(ia[:, IL.VDC])),
            "i_dc_max_pu": _num(np.max(np.abs(ia[:, IL.ISRC]))),
            "thd_i_pct": None, "p_fund_mw": None, "q_fund_mvar": None, "i_fund_pu": None,
        }
        on = ia[-1, IL.ON] > 0
        if on and t.size > 3:
            v = x[:, 3 * m: 3 * m + 3]
            i_out = -x[:, 3 * n + 3 * m: 3 * n + 3 * m + 3]  # out of the bridge, into the bus
            vp, _ = fundamental(t, v, sim.omega)
            ip, _ = fundamental(t, i_out, sim.omega)
            b_sys = u.params.filter.b_pu * u.sr  # the filter capacitor at the bus, system base
            s = fundamental_power(vp, ip - 1j * b_sys * vp)
            row.update(thd_i_pct=_num(100.0 * float(np.max(thd(t, i_out, sim.omega)))),
                       p_fund_mw=_num(s.real * s_base_mva), q_fund_mvar=_num(s.imag * s_base_mva),
                       i_fund_pu=_num(float(np.mean(np.abs(ip))) / u.sr))
        out[u.name] = row
    return out
