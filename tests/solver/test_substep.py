"""Units in a substep (solver/substep.py) against the same run at the substep everywhere.

The 9-bus with three switching grid-forming units (the paper's dynamic VSG, 5 kHz
carrier), a load step and a 15 ms fault on line 5-7: the units in a 2 µs substep of a
50 µs main step against every branch at 2 µs (the issue's tolerances: one-cycle P and
Q within 1 % of the unit's rating, unit frequencies within 0.01 Hz, peak fault
currents within 2 %, the bridge current's THD within 0.5 points); one switching unit
with two machines likewise. The difference that stays is the interface's own: the
capacitance its travel time implies, (w h)^2 / X (docs/substep.md), which the units'
reactive power carries from the start (0.3-0.85 % of their ratings here).
"""

from __future__ import annotations

import copy

import numpy as np
import pytest

from zigrid_cli.api import compute_run
from zigrid_cli.errors import InputError
from zigrid_cli.schema.load import load_scenario
from zigrid_cli.configs import scenario_path

SUB = {"dt": 2e-6, "units": ["G1", "G2", "G3"]}


def _doc(name: str, events: list, t_end: float, sim: dict) -> dict:
    import yaml

    d = yaml.safe_load(scenario_path(f"paper/{name}").read_text())
    d = copy.deepcopy(d)
    d["name"] = f"{name}-x"
    d["events"] = events
    d["simulation"] = dict(d["simulation"], t_end=t_end, **sim)
    return d


def _run(doc: dict):
    return compute_run(load_scenario("scenario.yaml", data=doc))


def _pair(name: str, events: list, t_end: float, sub: dict):
    single = _run(_doc(name, events, t_end, {"dt": 2e-6}))
    multi = _run(_doc(name, events, t_end, {"dt": 50e-6, "substep": sub}))
    return single, multi


def _ratings(rr) -> dict[str, float]:
    return {n: p.ibr.p_max_mw for n, p in rr.rs.params.items() if rr.rs.kinds.get(n) == "ibr"}


def _compare(single, multi, units, fault: bool = False):
    a, b = single.cols, multi.cols
    assert np.allclose(a["time_s"], b["time_s"], rtol=0, atol=1e-12)  # k h and k 25 h_s round apart
    rating = _ratings(single)
    for u in units:
        for q in ("p_cycle_mw", "q_cycle_mvar"):
            err = np.max(np.abs(a[f"{u}_{q}"][20:] - b[f"{u}_{q}"][20:])) / rating[u]
            assert err < 0.01, (u, q, err)
        assert np.nanmax(np.abs(a[f"{u}_freq_hz"] - b[f"{u}_freq_hz"])) < 0.01
        ta = single.metrics["units"][u]["thd_i_pct"]
        tb = multi.metrics["units"][u]["thd_i_pct"]
        assert abs(ta - tb) < 0.5, (u, ta, tb)
        if fault:
            pa = np.max(a[f"{u}_i_inst_max_pu"]) if f"{u}_i_inst_max_pu" in a else None
            pk_a = np.max(np.abs(a[f"{u}_i_pu"]))
            pk_b = np.max(np.abs(b[f"{u}_i_pu"]))
            assert pk_b == pytest.approx(pk_a, rel=0.02), (u, pk_a, pk_b, pa)


LOAD_STEP = [{"type": "load_step", "bus": b, "at": 0.3, "p_mw": 30, "q_mvar": 0.01} for b in (5, 6, 8)]
FAULT = [{"type": "fault", "line": "5-7", "at": 0.3, "duration": 0.015, "phases": "abcg", "resistance_ohm": 0.01,
          "location": 0.5}]


def test_3ibr_load_step_substep_against_single_rate():
    single, multi = _pair("3ibr-switching-loadstep", LOAD_STEP, 0.8, SUB)
    _compare(single, multi, ["G1", "G2", "G3"])
    # the system: its frequency likewise
    assert np.max(np.abs(single.cols["system_freq_hz"] - multi.cols["system_freq_hz"])) < 0.01


def test_3ibr_fault_substep_against_single_rate():
    single, multi = _pair("3ibr-switching-fault15ms", FAULT, 0.6, SUB)
    _compare(single, multi, ["G1", "G2", "G3"], fault=True)


def test_switching_unit_with_machines_in_substep():
    single, multi = _pair("1ibr2sg-switching-loadstep", LOAD_STEP, 0.8, {"dt": 2e-6, "units": ["G1"]})
    _compare(single, multi, ["G1"])
    for u in ("G2", "G3"):
        assert np.max(np.abs(single.cols[f"{u}_freq_hz"] - multi.cols[f"{u}_freq_hz"])) < 0.01
        assert np.max(np.abs(single.cols[f"{u}_p_mw"] - multi.cols[f"{u}_p_mw"])) < 0.01 * 247.5


def test_substep_run_is_bit_for_bit_repeatable():
    doc = _doc("3ibr-switching-loadstep", LOAD_STEP, 0.35, {"dt": 50e-6, "substep": SUB})
    a, b = _run(doc), _run(doc)
    for c in a.cols:
        assert np.array_equal(a.cols[c], b.cols[c], equal_nan=True), c


def test_bus_measurements_read_the_fundamental_under_switching_ripple():
    # G1 switching at 5 us, the others averaged: the bus-1 RMS and PLL from 1 kHz rows of a
    # waveform with 5 kHz ripple read the fundamental (the averaged run's), not its alias
    sw = _doc("3ibr-loadstep", [], 0.5, {"dt": 5e-6})
    sw["units"]["G1"]["params"]["converter"] = {"model": "switching"}
    av = _doc("3ibr-loadstep", [], 0.5, {"dt": 5e-6})
    a, b = _run(av).cols, _run(sw).cols
    steady = slice(100, None)
    assert np.max(np.abs(b["bus1_v_pu"][steady] - a["bus1_v_pu"][steady])) < 5e-4
    assert np.max(np.abs(b["bus1_freq_hz"][steady] - 60.0)) < 0.02


@pytest.mark.parametrize("sim, field, words", [
    ({"dt": 50e-6, "substep": {"dt": 3e-6, "units": ["G1"]}}, "simulation.substep.dt", "does not divide"),
    ({"dt": 50e-6, "substep": {"dt": 25e-6, "units": ["G1"]}}, "simulation.substep.dt", "too coarse"),
    ({"dt": 50e-6, "substep": {"dt": 2e-6, "units": ["G9"]}}, "simulation.substep.units[0]", "unknown unit"),
    ({"dt": 50e-6, "substep": {"dt": 2e-6, "units": ["G2"]}}, "simulation.substep.units[0]", "only inverter units"),
])
def test_bad_substep_input(sim, field, words):
    doc = _doc("1ibr2sg-switching-loadstep", [], 0.1, sim)
    with pytest.raises(InputError) as exc:
        load_scenario("scenario.yaml", data=doc)
    assert exc.value.field == field and words in exc.value.message


def test_unit_without_a_transformer_to_interface_through():
    # IEEE 39's G31 shares its bus with a load: nothing to interface through alone
    doc = {"name": "x", "grid": "ieee39", "units": {"G31": {"kind": "ibr"}},
           "simulation": {"t_end": 0.01, "dt": 50e-6, "substep": {"dt": 5e-6, "units": ["G31"]}}}
    with pytest.raises(InputError) as exc:
        load_scenario("scenario.yaml", data=doc)
    assert exc.value.field == "simulation.substep.units[0]" and "carries more than the unit" in exc.value.message


def test_substep_waveforms_on_request():
    # simulation.substep.waveforms: the unit's bus voltages and bridge currents at every substep,
    # whose fundamental is the power flow's bus voltage (1.040 pu at bus 1)
    doc = _doc("1ibr2sg-switching-loadstep", [], 0.05, {"dt": 50e-6, "substep": {"dt": 2e-6, "units": ["G1"],
                                                                                   "waveforms": True}})
    rr = _run(doc)
    w = rr.substep_waveforms
    assert list(w) == ["time_s", "G1_va_kv", "G1_vb_kv", "G1_vc_kv", "G1_ia_ka", "G1_ib_ka", "G1_ic_ka"]
    assert np.allclose(np.diff(w["time_s"]), 2e-6, rtol=1e-6) and w["time_s"][-1] == pytest.approx(0.05)
    t = w["time_s"][w["time_s"] > 0.02]
    va = w["G1_va_kv"][w["time_s"] > 0.02]
    a = np.column_stack([np.cos(2 * np.pi * 60 * t), np.sin(2 * np.pi * 60 * t), np.ones_like(t)])
    c = np.linalg.lstsq(a, va, rcond=None)[0]
    assert np.hypot(c[0], c[1]) / (np.sqrt(2 / 3) * 16.5) == pytest.approx(1.040, abs=1e-3)
    assert _run(_doc("1ibr2sg-switching-loadstep", [], 0.05, {"dt": 50e-6, "substep": {
        "dt": 2e-6, "units": ["G1"]}})).substep_waveforms is None


def test_a_substep_run_without_events_starts_flat_to_the_interpolation():
    # the steady start is the links' exact delay; the substep end reads the main end linearly
    # interpolated between main steps, an amplitude error up to (w h)^2/8 = 4.4e-5 at 50 us:
    # the averaged units (no PWM ripple) stay within 1e-5 of their rating and 1e-5 Hz over 1 s
    doc = _doc("3ibr-loadstep", [], 1.0, {"dt": 50e-6, "substep": {"dt": 10e-6, "units": ["G1", "G2", "G3"]}})
    rr = _run(doc)
    for u, rating in _ratings(rr).items():
        p = rr.cols[f"{u}_p_cycle_mw"][20:]
        assert np.ptp(p) < 1e-5 * rating, (u, np.ptp(p))
        assert np.nanmax(np.abs(rr.cols[f"{u}_freq_hz"] - 60.0)) < 1e-5
