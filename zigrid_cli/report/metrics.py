"""``metrics.json``: what an engineer reads first (the user contract; README, `zigrid schema --outputs`).

Frequency metrics, for each island's centre-of-inertia (COI) frequency and for
each unit's own frequency, measured as grid operators measure them (NERC- and
ENTSO-E-style: a smoothed frequency, after the disturbance):

- ``freq_nadir_hz``, ``t_nadir_s``, ``freq_zenith_hz``, ``t_zenith_s``: the lowest and
  highest frequency after the first event, of the frequency smoothed by a trailing
  ``NADIR_WINDOW_S`` (100 ms) moving mean;
- ``rocof_max_hz_s``: the largest |f_s(t) − f_s(t − T)| / T with T = ``ROCOF_WINDOW_S``
  (500 ms) on that smoothed frequency, over windows ending after the first event;
- ``freq_min_instant_hz``, ``t_min_instant_s``, ``freq_max_instant_hz``,
  ``rocof_max_instant_hz_s`` (|Δf| over 100 ms): the same on the unsmoothed
  frequency over the whole run, where a controller's 10 ms dip at a fault stays visible;
- ``freq_final_hz``: mean of the last 0.5 s;
- ``settling_time_s``: from the first event until |f − f_final| stays below 0.05 Hz
  (null if it is still outside that band at the end).

``system`` holds the COI figures of the whole grid while it is one island. When
the grid has split (``islands``: each island's units and its own figures), a COI
across islands that run apart means nothing: ``system`` then holds the worst
island's figure of each metric (lowest nadir, highest zenith, largest RoCoF, the
final frequency farthest from nominal, the longest settling) and names it in
``system.island_of_<metric>``.

Per unit: ``p_peak_mw``, ``q_peak_mvar``, ``i_peak_pu`` (largest magnitude, signed
value; P and Q at the point of connection; the current's space-vector magnitude)
and ``i_rms_max_pu`` (the largest one-cycle RMS of its worst phase, the time
series' ``<U>_i_rms_max_pu``). ``rating_warnings``: a unit above its rating by more
than ``RATING_MARGIN`` for longer than ``RATING_TIME_S`` (continuously): apparent
power (SG: its MVA; inverter: P against ``p_max_mw``, Q against ``q_max_mvar``) and
current (1 pu of the unit's rated current), with the peak, how far and how long.
The current is judged on the worst phase's RMS over the last cycle
(``measure: phase_rms``), not on the space vector ``<U>_i_pu``: in an unbalanced
fault the negative sequence makes the space vector swing at twice the fundamental
(0.71-1.95 pu), so it never stays above the rating for 0.1 s while a phase
carries 1.7 pu RMS; the warning also gives the largest instantaneous phase current
(``i_inst_peak_pu``, pu of the rated amplitude). A run whose phase currents were
not recorded falls back on the space vector (``measure: space_vector``).

``frequency_bounds``: without a protection model no unit trips on frequency, so a
run can "survive" at 56.7 Hz. The bounds are where NERC PRC-024-3 (Attachment 1)
lets any unit trip instantaneously: its frequency no-trip zones end at 57.8 Hz
(Eastern Interconnection, Table 1), 57.0 Hz (Western, Table 2) and 57.5 Hz (ERCOT,
Table 4) below, and 61.8, 61.7 and 61.8 Hz above (Québec's, Table 3, are wider:
55.5 and 66.0 Hz). Below ``PRC024_LOW_HZ`` (57.0 Hz) and above ``PRC024_HIGH_HZ``
(61.8 Hz) every unit of the three mainland interconnections may have tripped. For
another nominal frequency the bounds scale with it (50 Hz: 47.5 and 51.5 Hz, which
are also the outer edges of the 50 Hz ranges a generator must ride through in
Continental Europe under the EU network codes, 2016/631 and 2016/1388 Annex I).
Each island's COI frequency (the system's while the grid is one island), smoothed
as the nadir is (``NADIR_WINDOW_S``), is checked: each passage gives the bound,
where, when the frequency first passed it (linear interpolation between the two
samples that straddle it), its extreme beyond and how long it stayed beyond.

Per bus ``v_min_pu``, ``v_max_pu``, ``v_final_pu`` (positive-sequence RMS; final: last 0.5 s).

Per inverter unit (:func:`converter_metrics`), over the last
``solver.study.HARMONIC_CYCLES`` cycles of the run at full rate: ``thd_i_pct`` (the
bridge current's total harmonic distortion, the largest of the three phases),
``p_fund_mw``, ``q_fund_mvar`` (fundamental power the unit delivers into its bus,
its filter capacitor included), ``i_fund_pu`` (fundamental bridge current, pu of
its rating); over the whole run ``overmodulation_steps`` (steps with a phase
beyond the modulator's linear range, clipped), ``v_dc_min_pu``, ``v_dc_max_pu``,
``i_dc_max_pu`` (DC link; 1, 1 and the bridge's DC current with an ideal source);
``current_limit`` (the mode, ``inverters/current_limit.py``), ``current_limited_s``
(how long the limit acted, hold time not counted) and ``i_phase_peak_pu`` (the largest
instantaneous phase current of the bridge, pu of the rating's amplitude: what a
current limit bounds).
"""

from __future__ import annotations

import math

import numpy as np

NADIR_WINDOW_S = 0.1
ROCOF_WINDOW_S = 0.5
INSTANT_ROCOF_WINDOW_S = 0.1
FINAL_WINDOW_S = 0.5
SETTLE_BAND_HZ = 0.05
RATING_MARGIN = 0.01
RATING_TIME_S = 0.1
#: PRC-024-3's instantaneous-trip frequencies at 60 Hz (module docstring): below and above them
#: a unit of any mainland interconnection may trip; scaled by f_nominal / 60 for other grids
PRC024_LOW_HZ = 57.0
PRC024_HIGH_HZ = 61.8
PRC024_NOMINAL_HZ = 60.0

FREQ_KEYS = ("freq_nadir_hz", "t_nadir_s", "freq_zenith_hz", "t_zenith_s", "rocof_max_hz_s", "freq_final_hz",
             "settling_time_s", "freq_min_instant_hz", "t_min_instant_s", "freq_max_instant_hz", "rocof_max_instant_hz_s")


def definitions() -> dict:
    """The windows and thresholds behind the metrics, written into metrics.json."""
    return {"nadir_zenith": f"trailing {NADIR_WINDOW_S * 1e3:g} ms moving mean of the frequency, after the first event",
            "rocof": f"largest mean slope over {ROCOF_WINDOW_S * 1e3:g} ms of that smoothed frequency, windows ending "
                     "after the first event",
            "instant": f"unsmoothed frequency over the whole run; its RoCoF over {INSTANT_ROCOF_WINDOW_S * 1e3:g} ms",
            "final": f"mean of the last {FINAL_WINDOW_S:g} s", "settling": f"band +-{SETTLE_BAND_HZ:g} Hz about the final value",
            "rating": f"above rating by more than {100 * RATING_MARGIN:g} % for more than {RATING_TIME_S:g} s continuously",
            "current_rating": "the current: RMS over the last fundamental cycle of the worst phase (trapezoidal, from "
                              "the recorded phase currents), pu of the rated current",
            "frequency_bounds": f"PRC-024-3 instantaneous-trip frequencies {PRC024_LOW_HZ:g} and {PRC024_HIGH_HZ:g} Hz "
                                f"at {PRC024_NOMINAL_HZ:g} Hz, scaled with the nominal frequency, on each island's COI "
                                f"frequency smoothed over {NADIR_WINDOW_S * 1e3:g} ms",
            "nadir_window_s": NADIR_WINDOW_S, "rocof_window_s": ROCOF_WINDOW_S}


def _num(x: float) -> float | None:
    return None if x is None or not math.isfinite(x) else float(x)


def moving_mean(t: np.ndarray, x: np.ndarray, window: float) -> np.ndarray:
    """Trailing mean of ``x`` over ``window`` seconds (over what there is at the start)."""
    c = np.concatenate(([0.0], np.cumsum(x)))
    dt = float(np.median(np.diff(t))) if t.size > 1 else 1.0
    n = max(1, int(round(window / dt)))
    k = np.arange(1, x.size + 1)
    lo = np.maximum(0, k - n)
    return (c[k] - c[lo]) / (k - lo)


def _slope_max(t: np.ndarray, f: np.ndarray, window: float, after: np.ndarray) -> float:
    dt = float(np.median(np.diff(t))) if t.size > 1 else 1.0
    lag = max(1, int(round(window / dt)))
    if f.size <= lag:
        return 0.0
    d = np.abs(f[lag:] - f[:-lag]) / (lag * dt)
    d = d[after[lag:]]
    return float(np.max(d)) if d.size else 0.0


def frequency_metrics(t: np.ndarray, f: np.ndarray, t_first_event: float) -> dict:
    ok = np.isfinite(f)
    t, f = t[ok], f[ok]
    if f.size == 0:
        return {k: None for k in FREQ_KEYS}
    after = t >= t_first_event
    if not after.any():
        after = np.ones_like(after)
    fs = moving_mean(t, f, NADIR_WINDOW_S)
    ia = np.flatnonzero(after)
    kn, kz = ia[int(np.argmin(fs[ia]))], ia[int(np.argmax(fs[ia]))]
    final = float(np.mean(f[t >= t[-1] - FINAL_WINDOW_S]))
    out = np.flatnonzero((np.abs(f - final) >= SETTLE_BAND_HZ) & (t >= t_first_event))
    if out.size and out[-1] == t.size - 1:
        settling = None  # still outside the band at the end: it never settled
    else:
        settling = float(t[out[-1]] - t_first_event) if out.size else 0.0
    ki = int(np.argmin(f))
    return {
        "freq_nadir_hz": _num(fs[kn]),
        "t_nadir_s": _num(t[kn]),
        "freq_zenith_hz": _num(fs[kz]),
        "t_zenith_s": _num(t[kz]),
        "rocof_max_hz_s": _num(_slope_max(t, fs, ROCOF_WINDOW_S, after)),
        "freq_final_hz": _num(final),
        "settling_time_s": _num(settling),
        "freq_min_instant_hz": _num(f[ki]),
        "t_min_instant_s": _num(t[ki]),
        "freq_max_instant_hz": _num(np.max(f)),
        "rocof_max_instant_hz_s": _num(_slope_max(t, f, INSTANT_ROCOF_WINDOW_S, np.ones(t.size, bool))),
    }


def worst_island(islands: list[dict], f_n: float) -> dict:
    """The system figures of a split grid: each metric from its worst island."""
    rule = {"freq_nadir_hz": ("min", "t_nadir_s"), "freq_zenith_hz": ("max", "t_zenith_s"),
            "rocof_max_hz_s": ("max", None), "freq_final_hz": ("dev", None), "settling_time_s": ("max", None),
            "freq_min_instant_hz": ("min", "t_min_instant_s"), "freq_max_instant_hz": ("max", None),
            "rocof_max_instant_hz_s": ("max", None)}
    out: dict = {}
    for key, (how, tkey) in rule.items():
        vals = [(isl[key], i) for i, isl in enumerate(islands) if isl.get(key) is not None]
        if key == "settling_time_s" and any(isl.get(key) is None for isl in islands):
            out[key] = None  # an island that never settled: the system has not
            continue
        if not vals:
            out[key] = None
            continue
        if how == "min":
            v, i = min(vals)
        elif how == "max":
            v, i = max(vals)
        else:
            v, i = max(vals, key=lambda p: abs(p[0] - f_n))
        out[key] = v
        if tkey:
            out[tkey] = islands[i][tkey]
        out[f"island_of_{key}"] = ", ".join(islands[i]["units"])
    return {k: out.get(k) for k in FREQ_KEYS} | {k: v for k, v in out.items() if k.startswith("island_of_")}


def _peak(x: np.ndarray) -> float | None:
    if x.size == 0:
        return None
    return _num(x[int(np.argmax(np.abs(x)))])


def _longest_run(t: np.ndarray, over: np.ndarray) -> tuple[float, float]:
    """(duration, start) of the longest continuous stretch where ``over`` holds."""
    if not over.any():
        return 0.0, math.nan
    d = np.diff(np.concatenate(([0], over.astype(np.int8), [0])))
    starts, ends = np.flatnonzero(d == 1), np.flatnonzero(d == -1) - 1
    dt = float(np.median(np.diff(t))) if t.size > 1 else 0.0
    dur = t[ends] - t[starts] + dt
    k = int(np.argmax(dur))
    return float(dur[k]), float(t[starts[k]])


def rating_warnings(cols: dict[str, np.ndarray], ratings: dict[str, dict[str, float]]) -> list[dict]:
    """Units above a rating (see the module docstring). ``ratings[u]`` maps a
    quantity (``s_mva``, ``p_mw``, ``q_mvar``, ``i_pu``) to its rating. The current
    is the worst phase's one-cycle RMS ``<U>_i_rms_max_pu`` when the columns have it
    (``measure: phase_rms``, with the largest instantaneous phase current
    ``i_inst_peak_pu``), else the space vector ``<U>_i_pu`` (``measure:
    space_vector``)."""
    t = cols["time_s"]
    out = []
    for u, r in ratings.items():
        p, q = cols[f"{u}_p_mw"], cols[f"{u}_q_mvar"]
        rms = cols.get(f"{u}_i_rms_max_pu")
        series = {"s_mva": np.hypot(p, q), "p_mw": p, "q_mvar": np.abs(q),
                  "i_pu": np.abs(cols[f"{u}_i_pu"] if rms is None else rms)}
        for qty, rating in r.items():
            x = series[qty]
            over = x > rating * (1.0 + RATING_MARGIN)
            dur, start = _longest_run(t, over)
            if dur > RATING_TIME_S:
                peak = float(np.max(x))
                w = {"unit": u, "quantity": qty, "rating": rating, "peak": peak,
                     "over_pct": 100.0 * (peak / rating - 1.0), "duration_s": dur, "t_start_s": start}
                if qty == "i_pu":
                    inst = cols.get(f"{u}_i_inst_max_pu")
                    w["measure"] = "space_vector" if rms is None else "phase_rms"
                    w["i_inst_peak_pu"] = None if inst is None else float(np.max(inst))
                out.append(w)
    return out


def _first_crossing(t: np.ndarray, f: np.ndarray, level: float, below: bool) -> float | None:
    """The first time ``f`` passes ``level`` (downwards if ``below``, else upwards),
    by linear interpolation between the last sample on this side and the first
    beyond; None if it never does. A trace that starts beyond passes at its start."""
    beyond = f < level if below else f > level
    k = np.flatnonzero(beyond)
    if k.size == 0:
        return None
    k0 = int(k[0])
    if k0 == 0:
        return float(t[0])
    f0, f1 = f[k0 - 1], f[k0]
    return float(t[k0 - 1] + (level - f0) / (f1 - f0) * (t[k0] - t[k0 - 1]))


def bound_passages(t: np.ndarray, f: np.ndarray, f_nominal: float, window: float = NADIR_WINDOW_S) -> list[dict]:
    """Where the frequency ``f`` (Hz, sampled at ``t``), smoothed by a trailing
    ``window`` (s; 0: as it is) moving mean, passes the PRC-024 bounds scaled to
    ``f_nominal``: per bound passed, ``bound`` (low, high), ``limit_hz``, ``t_s``
    (first passage, interpolated), ``extreme_hz`` and ``t_extreme_s`` (the lowest,
    or highest, smoothed value), ``duration_s`` (total time beyond: rows times the
    sample interval)."""
    ok = np.isfinite(f)
    t, f = t[ok], f[ok]
    if f.size == 0:
        return []
    fs = moving_mean(t, f, window) if window > 0 else f
    dt = float(np.median(np.diff(t))) if t.size > 1 else 0.0
    low, high = frequency_limits(f_nominal)
    out = []
    for bound, limit, below in (("low", low, True), ("high", high, False)):
        t_pass = _first_crossing(t, fs, limit, below)
        if t_pass is None:
            continue
        k = int(np.argmin(fs)) if below else int(np.argmax(fs))
        beyond = fs < limit if below else fs > limit
        out.append({"bound": bound, "limit_hz": limit, "t_s": t_pass, "extreme_hz": float(fs[k]),
                    "t_extreme_s": float(t[k]), "duration_s": float(np.count_nonzero(beyond)) * dt})
    return out


def frequency_limits(f_nominal: float) -> tuple[float, float]:
    """The PRC-024 bounds (low, high) in Hz for a grid of ``f_nominal`` Hz."""
    k = f_nominal / PRC024_NOMINAL_HZ
    return PRC024_LOW_HZ * k, PRC024_HIGH_HZ * k


def frequency_bounds(cols: dict[str, np.ndarray], f_nominal: float, islands: list[list[str]] | None = None) -> dict:
    """``metrics.json``'s ``frequency_bounds`` (the module docstring): the bounds and
    every passage of the system's COI frequency or, when the grid has split
    (``islands``: each island's units, numbered from 1 as the ``island<k>_freq_hz``
    columns), of each island's."""
    low, high = frequency_limits(f_nominal)
    t = cols["time_s"]
    if islands and len(islands) > 1:
        traces = [(f"island {k}", names, cols[f"island{k}_freq_hz"]) for k, names in enumerate(islands, start=1)]
    else:
        traces = [("system", None, cols["system_freq_hz"])]
    passed = []
    for where, names, f in traces:
        for p in bound_passages(t, f, f_nominal):
            passed.append({"where": where, **({"units": list(names)} if names is not None else {}), **p})
    return {"low_hz": low, "high_hz": high, "source": "NERC PRC-024-3 Attachment 1: instantaneous trip allowed "
            f"beyond (at {PRC024_NOMINAL_HZ:g} Hz, scaled to {f_nominal:g} Hz)",
            "protection_modelled": False, "passed": passed}


def frequency_bound_text(p: dict) -> str:
    """A passage of :func:`frequency_bounds` for the run line."""
    side = "below" if p["bound"] == "low" else "above"
    where = f"island of {', '.join(p['units'])}: " if p.get("units") else ""
    return (f"{where}frequency {side} {p['limit_hz']:g} Hz at t = {p['t_s']:.2f} s (units may trip on PRC-024 "
            "curves: no protection modelled)")


def q_limit_text(w: dict) -> str:
    """The warning for a bus of ``PowerFlowResult.q_outside_limits()``."""
    lim = lambda x, none: none if x is None else f"{x:g}"  # noqa: E731
    return (f"power flow: {', '.join(w['units'])} at bus {w['bus']}: {w['q_mvar']:.1f} Mvar, outside the Q limits "
            f"[{lim(w['q_min_mvar'], '-inf')}, {lim(w['q_max_mvar'], 'inf')}] Mvar (the grid's q_limits is off; "
            "docs/grids.md)")


def warning_text(w: dict) -> str:
    """A rating warning as one line (``metrics.json`` ``warnings``); a current
    warning says which measure it judged and the instantaneous peak."""
    name = {"s_mva": "apparent power", "p_mw": "active power", "q_mvar": "reactive power", "i_pu": "current"}[w["quantity"]]
    unit = {"s_mva": "MVA", "p_mw": "MW", "q_mvar": "Mvar", "i_pu": "pu"}[w["quantity"]]
    measure = ", worst phase's one-cycle RMS" if w.get("measure") == "phase_rms" else ""
    text = (f"{w['unit']} above its {name} rating ({w['rating']:.4g} {unit}{measure}) for {w['duration_s']:.2f} s "
            f"from t = {w['t_start_s']:.2f} s, peak {w['peak']:.4g} {unit} (+{w['over_pct']:.0f} %)")
    if w.get("i_inst_peak_pu") is not None:
        text += f"; instantaneous phase peak {w['i_inst_peak_pu']:.3g} pu of the rated amplitude"
    return text


def compute(cols: dict[str, np.ndarray], unit_names: list[str], buses: list[int], t_first_event: float,
            status: str, survived: bool | None, reason: str, outcome: str | None = None) -> dict:
    """The headline metrics of a run (the module docstring). ``outcome``: the
    three-way verdict; ``survived`` is True or False for a judged case and None
    (``null`` in the file) when the verdict is ``undetermined``, whatever is passed:
    an undetermined case has neither survived nor been lost, and a script that
    counts the cases with ``survived`` false must not count it as lost."""
    if outcome == "undetermined":
        survived = None
    t = cols["time_s"]
    last = t >= t[-1] - FINAL_WINDOW_S
    units = {}
    for u in unit_names:
        m = frequency_metrics(t, cols[f"{u}_freq_hz"], t_first_event)
        m.update(p_peak_mw=_peak(cols[f"{u}_p_mw"]), q_peak_mvar=_peak(cols[f"{u}_q_mvar"]), i_peak_pu=_peak(cols[f"{u}_i_pu"]))
        if f"{u}_i_rms_max_pu" in cols:
            m["i_rms_max_pu"] = _num(np.max(cols[f"{u}_i_rms_max_pu"]))
        units[u] = m
    bus = {}
    for b in buses:
        v = cols[f"bus{b}_v_pu"]
        bus[str(b)] = {"v_min_pu": _num(v.min()), "v_max_pu": _num(v.max()), "v_final_pu": _num(np.mean(v[last]))}
    return {
        "status": status,
        "survived": None if survived is None else bool(survived),
        "verdict": outcome or ("undetermined" if survived is None else "survived" if survived else "lost"),
        "reason": reason,
        "system": frequency_metrics(t, cols["system_freq_hz"], t_first_event),
        "units": units,
        "buses": bus,
        "definitions": definitions(),
    }


def _time_where(t: np.ndarray, on: np.ndarray) -> float:
    """Total time (s) of the recorded rows where ``on``, each row standing for the interval before it."""
    if t.size < 2:
        return 0.0
    return float(np.sum(np.diff(t)[on[1:]]))


def converter_metrics(sim, s_base_mva: float) -> dict[str, dict]:
    """The inverter units' converter metrics (see the module docstring)."""
    from zigrid_cli.inverters import layout as IL
    from zigrid_cli.report.harmonics import fundamental, fundamental_power, thd

    out: dict[str, dict] = {}
    for m, u in enumerate(sim.inverters):
        t, v, i_br, _ = sim.captured_inverter(m)
        ia = sim.rec.ia[: sim.n_rows, m]
        row = {
            "model": u.params.model,
            "overmodulation_steps": int(ia[-1, IL.OVERMOD]),
            "v_dc_min_pu": _num(np.min(ia[:, IL.VDC])), "v_dc_max_pu": _num(np.max(ia[:, IL.VDC])),
            "i_dc_max_pu": _num(np.max(np.abs(ia[:, IL.ISRC]))),
            "current_limit": u.params.current_limit.resolved_mode(u.params.inner),
            "current_limited_s": _num(_time_where(sim.t(), ia[:, IL.LIMITED] > 0.0)),
            "i_phase_peak_pu": _num(np.max(ia[:, IL.I_PH])),
            "thd_i_pct": None, "p_fund_mw": None, "q_fund_mvar": None, "i_fund_pu": None,
        }
        on = ia[-1, IL.ON] > 0
        if on and t.size > 3:
            i_out = -i_br  # out of the bridge, into the bus
            vp, _ = fundamental(t, v, sim.omega)
            ip, _ = fundamental(t, i_out, sim.omega)
            b_sys = u.params.filter.b_pu * u.sr  # the filter capacitor at the bus, system base
            s = fundamental_power(vp, ip - 1j * b_sys * vp)
            row.update(thd_i_pct=_num(100.0 * float(np.max(thd(t, i_out, sim.omega)))),
                       p_fund_mw=_num(s.real * s_base_mva), q_fund_mvar=_num(s.imag * s_base_mva),
                       i_fund_pu=_num(float(np.mean(np.abs(ip))) / u.sr))
        out[u.name] = row
    return out


_FREQ_DESC = {
    "freq_nadir_hz": "lowest frequency after the first event, of a trailing 100 ms moving mean (Hz)",
    "t_nadir_s": "time of that nadir (s)",
    "freq_zenith_hz": "highest frequency after the first event, of the same 100 ms moving mean (Hz)",
    "t_zenith_s": "time of that zenith (s)",
    "rocof_max_hz_s": "largest |change| of the 100 ms mean over 500 ms, divided by 500 ms, windows ending after the first event (Hz/s)",
    "freq_final_hz": "mean over the last 0.5 s (Hz)",
    "settling_time_s": "from the first event until |f - final| stays below 0.05 Hz; null if never (s)",
    "freq_min_instant_hz": "lowest unsmoothed frequency over the whole run (Hz)",
    "t_min_instant_s": "time of that minimum (s)",
    "freq_max_instant_hz": "highest unsmoothed frequency over the whole run (Hz)",
    "rocof_max_instant_hz_s": "largest |change| of the unsmoothed frequency over 100 ms, divided by 100 ms (Hz/s)",
}


#: the converter metrics of an inverter unit's entry (converter_metrics)
_CONVERTER_DESC = {
    "model": ("string", "the converter model (averaged, switching)"),
    "overmodulation_steps": ("integer", "steps the modulator clipped (the bridge could not give the voltage asked)"),
    "v_dc_min_pu": (["number", "null"], "lowest DC-link voltage (pu of nominal; 1 with an ideal DC source)"),
    "v_dc_max_pu": (["number", "null"], "highest DC-link voltage (pu of nominal)"),
    "i_dc_max_pu": (["number", "null"], "largest |DC source current| (pu of S_r / V_dc)"),
    "current_limit": ("string", "the current-limit mode the unit ran with"),
    "current_limited_s": (["number", "null"], "time the current limit acted (s)"),
    "i_phase_peak_pu": (["number", "null"], "largest phase current, pu of the rating"),
    "thd_i_pct": (["number", "null"], "total harmonic distortion of the output current over the last 6 cycles, the "
                                      "worst phase (%)"),
    "p_fund_mw": (["number", "null"], "fundamental active power into the bus over the last 6 cycles (MW)"),
    "q_fund_mvar": (["number", "null"], "fundamental reactive power into the bus over the last 6 cycles (Mvar)"),
    "i_fund_pu": (["number", "null"], "fundamental output current over the last 6 cycles, pu of the rating"),
}


def output_schema() -> dict:
    """A JSON Schema of ``metrics.json`` with a description of every field (``zigrid schema --outputs``)."""
    freq = {"type": "object", "properties": {k: {"type": ["number", "null"], "description": v} for k, v in _FREQ_DESC.items()}}
    unit = {"type": "object", "description": "a unit's own frequency metrics, its peaks and (inverters) its converter's",
            "properties": {**freq["properties"],
                           "p_peak_mw": {"type": ["number", "null"], "description": "largest |P| injected at the unit's bus, signed (MW)"},
                           "q_peak_mvar": {"type": ["number", "null"], "description": "largest |Q| injected at the unit's bus, signed (Mvar)"},
                           "i_peak_pu": {"type": ["number", "null"], "description": "largest current (space-vector "
                                                                                   "magnitude), pu of the unit's rating"},
                           "i_rms_max_pu": {"type": ["number", "null"],
                                            "description": "largest RMS over one fundamental cycle of the worst phase "
                                                           "current, pu of the unit's rated current"},
                           **{k: {"type": t, "description": f"inverters only: {d}"} for k, (t, d) in _CONVERTER_DESC.items()}}}
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema", "title": "zigrid metrics.json", "type": "object",
        "properties": {
            "status": {"enum": ["completed", "diverged", "interrupted"], "description": "how the run ended"},
            "verdict": {"enum": ["survived", "lost", "undetermined"],
                        "description": "lost: loss of synchronism (a unit 180 deg from its island's COI), final frequency "
                                       "outside ±5 % of nominal (57-63 Hz at 60 Hz), a bus below 0.5 pu, or a mode of a unit's power in 0.2-4 Hz "
                                       "damped below 3 %; undetermined: the run is too short to judge a swing still going on"},
            "survived": {"type": ["boolean", "null"],
                         "description": "true: verdict == 'survived'; false: 'lost'; null: 'undetermined' (not judged)"},
            "reason": {"type": "string", "description": "why, with the island, the unit or bus, and the time"},
            "system": {**freq, "description": "COI frequency of the grid; when split, each metric from the worst island "
                                              "(named in island_of_<metric>)"},
            "islands": {"type": "array", "items": freq, "description": "when the grid has split: each island's units and COI metrics"},
            "units": {"type": "object", "additionalProperties": unit},
            "buses": {"type": "object", "description": "per bus: v_min_pu, v_max_pu, v_final_pu (positive-sequence RMS)"},
            "modes": {"type": "object", "description": "per unit: the least damped significant mode of its power after the "
                                                       "last event (freq_hz, damping_ratio, amplitude_pu), or null"},
            "loss_of_synchronism": {"type": "object", "description": "the first unit to pass 180 deg and when (t_s)"},
            "rating_warnings": {"type": "array", "description": "a unit above a rating by more than 1 % for more than "
                                                                "0.1 s: unit, quantity, rating, peak, over_pct, duration_s, "
                                                                "t_start_s; a current (quantity i_pu) also measure "
                                                                "(phase_rms: the worst phase's RMS over the last cycle; "
                                                                "space_vector: |i| when the phase currents were not "
                                                                "recorded) and i_inst_peak_pu (the largest instantaneous "
                                                                "phase current, pu of the rated amplitude)"},
            "frequency_bounds": {"type": "object",
                                 "description": "no protection is modelled, so no unit trips on frequency: low_hz, "
                                                "high_hz (NERC PRC-024-3's instantaneous-trip frequencies, 57.0 and "
                                                "61.8 Hz at 60 Hz, scaled to the grid's nominal: 47.5 and 51.5 Hz at "
                                                "50 Hz), source, protection_modelled (true with a protection block), passed: each passage "
                                                "of the COI frequency (smoothed over 100 ms) beyond a bound: where "
                                                "(system, or island <k> with its units), bound (low | high), limit_hz, "
                                                "t_s (first passage), extreme_hz, t_extreme_s, duration_s (time beyond)"},
            "protection": {"type": "object",
                           "description": "with a protection block only: operations (each relay that operated: t_s, "
                                          "relay, quantity, value, action shed | trip, target, and for a shed its bus "
                                          "and mw), load_shed_mw (MW shed per island, at the start's voltage; "
                                          "'whole grid' when the grid did not split), load_shed_mw_total, "
                                          "units_tripped (unit, t_s, relay, value), note (what the run line says)"},
            "power_flow": {"type": "object", "description": "the initial power flow: iterations; q_limits (the grid's "
                                                            "switch); q_held: units held at a Q limit (max | min); "
                                                            "q_outside_limits: PV buses whose units are outside their "
                                                            "summed Q limits (q_limits off): bus, units, q_mvar, "
                                                            "q_min_mvar, q_max_mvar (null: unlimited)"},
            "definitions": {"type": "object", "description": "the windows and thresholds behind these metrics"},
        },
    }
