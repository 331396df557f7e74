"""The built-in PSS/E grids against ANDES 2.0.0, the same data and models: Kundur's
two-area system (``grid: kundur``) in the time domain and in small signal, and
ieee14 in the time domain (its section at the end of this file).

Reference: ``reference/make_andes_kundur.py``: ANDES reads the same kundur.raw and
kundur.dyr, unchanged, so both tools run GENROU + EXDC2 + TGOV1 with identical
parameters (zigrid's native EXDC2; until it came, both sides ran the EXDC2 data as
IEEET1, zigrid's substitution then); constant-impedance loads; implicit
trapezoidal rule at 1/600 s; outputs beside it. Method and conventions as
tests/machines/test_against_andes.py (the 9-bus comparison).

Cases (t = 1 s): ``loadstep`` +5 % of the bus-7 load (P and Q, constant impedance);
``trip_g4`` unit G4 (700 MW of 2734 MW load) out; ``trip_g2`` unit G2
(700 MW, the other area; a diagnostic); ``pulse`` the same load on for
0.1 s, the small disturbance of the ringdown. Criteria: COI nadir within 0.05 Hz,
time of nadir within 5 %, frequency at 15 s within 0.05 Hz; the inter-area mode
(ANDES's EIG: 0.646 Hz, zeta 0.034; area 1 against area 2) from a matrix-pencil fit
of zigrid's area speed difference: frequency within 2 %, damping ratio within 0.01.

Two runs of ours per case, every unit ``kind: sg``, 50 us:

- ``phasor_stator``: ``stator_speed_voltage: false``, ANDES GENROU's stator
  convention (T_e = P_e).
- ``emt`` (default): the speed voltage with the rotor speed, T_e = P_e / w. In the
  load step the frequency stays low longer and the governors (T3 = 7 s) take the
  nadir 0.95 s later (5.04 s against 4.09 s): the time of the nadir is xfail
  (strict) with that reason, as in the 9-bus test; the nadir itself is 0.007 Hz off.

``trip_g4`` nadir: xfail (strict) for both runs. The trip is a large-signal event
(the bus-7 voltage swings down to 0.65 pu in both tools, the COI frequency swings
back up to 60.3 Hz at 2 s); over the first 3.5 s the COI frequencies agree within
0.023 Hz, then zigrid's bus voltages run up to 1 % above ANDES's (4-5 s), its
constant-impedance loads draw 0.3-0.5 pu more (27 pu of load: 1 % of voltage is
0.55 pu) and its nadir comes 0.062 Hz (phasor_stator) / 0.099 Hz (emt) lower, at
the same time (5.61 / 5.62 s against 5.64 s). The small-signal cases show the
equations are the same (load-step nadir 0.0016 Hz, inter-area mode 0.05 % and
0.001 in damping), halving the step moves the nadir by 3e-5 Hz in zigrid and
2e-7 Hz in ANDES (1/1200 s), and no limiter is reached (V_R peaks at 4.97 of 5.2
in both tools). ``trip_g2`` (the same 700 MW lost in the exporting area 1: the tie
flow falls, the bus-7 voltage only down to 0.80 pu) is the diagnostic: there the
phasor-stator nadir is 0.037 Hz low (within the criterion). Relative to the
frequency drop the nadir difference grows with the event: 1.9 % (load step),
3.5 % (G2 trip), 5.4 % (G4 trip); zigrid is the lower one every time. Checked by
hand, not in this test: with every H x 10 on both sides the G4 trip swings the
bus-7 voltage about as deep (0.73 pu) but the frequency falls only 0.48 Hz in 15 s,
and the tools stay within 0.008 Hz (1.6 %): the difference follows the frequency
excursion more than the voltage swing.
(The figures above are with the native EXDC2 on both sides; the voltage, load, V_R
and trip_g2 ones were measured with the earlier IEEET1 substitution, whose
nadirs were within 0.004 Hz of today's.)
What is left between the two tools is the EMT network itself: its reactances and
susceptances at the actual 58.7-60.3 Hz (ANDES's network stays at 60 Hz) and its
transients. Isolated in tests/grid/test_frequency_excursion.py (docs/validation.md,
section 7): an independent phasor reference with the network's transients gives
zigrid's trip-G4 nadir within 0.5 mHz (58.7594 against zigrid's 58.7594 Hz with
every pole opened at once), and at 60 Hz it gives ANDES's (58.8206 Hz). So the
criterion against ANDES at 60 Hz cannot hold for this event: the xfail stays, the
frequency-following reference is the criterion there.
The EMT runs add the speed voltage on top (0.037-0.054 Hz lower than our own
phasor-stator runs): their trip nadirs are xfail (strict) for both reasons.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from tests.machines.test_against_andes import phasor_stator  # the same convention switch
from zigrid_cli.analysis.ringdown import modes
from zigrid_cli.grid import load_grid
from zigrid_cli.grid.units import load_unit_params
from zigrid_cli.machines import layout as ML
from zigrid_cli.powerflow import solve_power_flow
from zigrid_cli.events import LoadStepEvent, UnitTripEvent
from zigrid_cli.solver.study import run_study
from zigrid_cli.solver.verdict import coi, unit_series

REF = Path(__file__).parent / "reference"
SUMMARY = json.loads((REF / "andes_kundur_summary.json").read_text())
EV = SUMMARY["events"]
T_END = 15.0  # the ANDES runs' end; a 15-s run here takes about 1.5 s of wall time
AREA1, AREA2 = ("G1", "G2"), ("G3", "G4")
RINGDOWN_FROM = EV["pulse"]["t_off_s"] + 1.0  # the window of the fit: 2.1-15 s


@dataclass(frozen=True)
class LoadPulse(LoadStepEvent):
    """A LoadStepEvent switched off again at ``until``."""

    until: float = 0.0

    def actions(self, grid):
        off = (self.until, f"load {self.name} off", lambda sim: sim.open(f"LOAD {self.name}"))
        return super().actions(grid) + [off]


LS = EV["loadstep"]
CASES = {
    "loadstep": [LoadStepEvent(EV["t_s"], LS["bus"], LS["p_pu"], LS["q_pu"], "ls7")],
    "trip_g4": [UnitTripEvent(EV["t_s"], EV["trip"])],
    "trip_g2": [UnitTripEvent(EV["t_s"], EV["trip_diagnostic"])],
    "pulse": [LoadPulse(EV["t_s"], LS["bus"], LS["p_pu"], LS["q_pu"], "lp7", until=EV["pulse"]["t_off_s"])],
}
SPEED_VOLTAGE = (
    "EMT stator has the speed voltage (T_e = P_e / w); ANDES GENROU does not: the "
    "governor-driven recovery lags and the nadir comes later (module docstring)"
)
LARGE_SIGNAL = (
    "trip of G4: large-signal swing (0.65 pu at bus 7); the nadir is 0.062 Hz below ANDES's, "
    "all of it zigrid's EMT network at the actual frequency: a phasor reference with the "
    "network's transients gives zigrid's nadir within 0.5 mHz (test_frequency_excursion.py)"
)
EMT_TRIP = (
    "EMT stator speed voltage (0.037-0.054 Hz below our phasor-stator run) on top of "
    "the large-signal difference of the phasor-stator run (module docstring)"
)


@pytest.fixture(scope="module")
def kundur():
    return load_grid("kundur")


@pytest.fixture(scope="module")
def results(kundur):
    base = load_unit_params(kundur)
    assert all(p.sg.exciter.model == "exdc2" and p.sg.governor.model == "tgov1" for p in base.values())
    out = {}
    for conv, params in (("emt", base), ("phasor_stator", phasor_stator(base))):
        for name, events in CASES.items():
            r = run_study(kundur, params, {}, events, t_end=T_END, dt=50e-6, output_dt=1e-3)
            assert r.sim.status not in ("diverged", "interrupted")
            f, _ = coi(r.sim, kundur)
            t = r.sim.t()
            post = t >= EV["t_s"]
            k = int(np.flatnonzero(post)[np.argmin(f[post])])
            names, fu, _, _, w = unit_series(r.sim, kundur)
            i1 = [names.index(n) for n in AREA1]
            i2 = [names.index(n) for n in AREA2]
            d = fu[:, i1] @ w[i1] / w[i1].sum() - fu[:, i2] @ w[i2] / w[i2].sum()
            out[conv, name] = {"nadir": f[k], "t_nadir": t[k], "f_end": f[-1], "t": t, "f": f, "df_areas": d}
    return out


def ref(name):
    return SUMMARY["cases"][name]


def params_for(names, xfail=None):
    """(conv, case) parameters; ``xfail`` maps (conv, case) to a reason."""
    xfail = xfail or {}
    out = []
    for name in names:
        for conv in ("phasor_stator", "emt"):
            marks = [pytest.mark.xfail(strict=True, reason=xfail[conv, name])] if (conv, name) in xfail else []
            out.append(pytest.param(conv, name, id=f"{conv}-{name}", marks=marks))
    return out


EVENTS = ("loadstep", "trip_g4", "trip_g2")


def test_reference_power_flow_is_ours(kundur):
    """The ANDES case (its own reading of kundur.raw) solves to zigrid's operating point."""
    pf = solve_power_flow(kundur)
    for bus, v in SUMMARY["powerflow"]["bus"].items():
        assert abs(abs(pf.bus_v(int(bus))) - v["v_pu"]) < 1e-6, bus
        assert abs(np.degrees(np.angle(pf.bus_v(int(bus)))) - v["angle_deg"]) < 1e-4, bus


def test_reference_runs_zigrids_data(kundur):
    """The EXDC2 records ANDES ran carry zigrid's exdc2 parameters."""
    p = load_unit_params(kundur)
    for unit, m in SUMMARY["exdc2"].items():
        e = p[unit].sg.exciter
        got = (e.tr_s, e.ka, e.ta_s, e.tb_s, e.tc_s, e.vr_max_pu, e.vr_min_pu, e.ke, e.te_s, e.kf, e.tf_s)
        want = tuple(m[k] for k in ("TR", "KA", "TA", "TB", "TC", "VRMAX", "VRMIN", "KE", "TE", "KF1", "TF1"))
        assert got == pytest.approx(want, rel=1e-12), unit
        assert m["E1"] == 0.0 and e.saturation is None  # no saturation on either side


@pytest.mark.parametrize("conv,name", params_for(EVENTS, {
    ("phasor_stator", "trip_g4"): LARGE_SIGNAL, ("emt", "trip_g4"): EMT_TRIP, ("emt", "trip_g2"): EMT_TRIP}))
def test_nadir(results, conv, name):
    assert abs(results[conv, name]["nadir"] - ref(name)["coi_nadir_hz"]) < 0.05


@pytest.mark.parametrize("conv,name", params_for(EVENTS, {("emt", "loadstep"): SPEED_VOLTAGE}))
def test_time_of_nadir(results, conv, name):
    got, want = results[conv, name]["t_nadir"], ref(name)["t_nadir_s"]
    assert abs(got - want) < 0.05 * want


@pytest.mark.parametrize("conv,name", params_for(EVENTS))
def test_final_frequency(results, conv, name):
    """The COI frequency at 15 s (still recovering: T3 = 7 s)."""
    assert abs(results[conv, name]["f_end"] - ref(name)["coi_freq_final_hz"]) < 0.05


@pytest.mark.parametrize("conv,name", params_for(EVENTS))
def test_initial_response(results, conv, name):
    """Before the governors act both tools follow the same swing equations: the COI
    frequency 0.2 s after the event within 0.01 Hz."""
    data = np.loadtxt(REF / ref(name)["csv"], delimiter=",", skiprows=1)
    r = results[conv, name]
    assert abs(np.interp(1.2, r["t"], r["f"]) - np.interp(1.2, data[:, 0], data[:, 5])) < 0.01


@pytest.mark.parametrize("conv", ["phasor_stator", "emt"])
def test_load_step_trajectory(results, conv):
    """The whole load-step COI trajectory (0.01-s samples, 15 s): within 0.005 Hz of
    ANDES for the phasor-stator run (0.0018 Hz measured), 0.02 Hz for the EMT run
    (0.0105 Hz at 6.2 s: the lag of the recovery, module docstring)."""
    data = np.loadtxt(REF / ref("loadstep")["csv"], delimiter=",", skiprows=1)
    r = results[conv, "loadstep"]
    err = np.max(np.abs(np.interp(data[:, 0], r["t"], r["f"]) - data[:, 5]))
    assert err < (0.005 if conv == "phasor_stator" else 0.02), err


@pytest.mark.parametrize("conv", ["phasor_stator", "emt"])
def test_inter_area_mode(results, conv):
    """Ringdown after the 0.1-s load pulse: the matrix pencil of the area-1 minus
    area-2 speed (H-weighted, Hz) over 2.1-15 s; its largest 0.2-4 Hz mode is the
    inter-area mode of ANDES's eigenvalues (frequency within 2 %, zeta within 0.01)."""
    want = SUMMARY["eig"]["inter_area"]
    r = results[conv, "pulse"]
    m = r["t"] >= RINGDOWN_FROM
    got = modes(r["t"][m], r["df_areas"][m])[0]
    assert abs(got.freq_hz - want["freq_hz"]) < 0.02 * want["freq_hz"], got
    assert abs(got.zeta - want["zeta"]) < 0.01, got


def test_andes_ringdown_is_its_eigenvalue():
    """The fit itself, on ANDES's own pulse run: it gives back ANDES's eigenvalue."""
    rd = SUMMARY["cases"]["pulse"]["ringdown_of_andes_series"]
    want = SUMMARY["eig"]["inter_area"]
    assert abs(rd["freq_hz"] - want["freq_hz"]) < 1e-3 * want["freq_hz"]
    assert abs(rd["zeta"] - want["zeta"]) < 1e-3


# --------------------------------------------------------------------------
# ieee14 (reference/make_andes_ieee14.py): its own GENROU saturation, ESST3A, EXST1 and
# IEEEST (G3), IEEEG1 -> TGOV1, ST2CUT dropped, on both sides. +50 % of the bus-9 load
# (14.75 MW, 8.3 Mvar, constant impedance) and the trip of G6 (30 MW, the smallest
# unit), 10 s. Every criterion holds for both stator conventions (the EMT one puts
# the nadirs 2.8-3 % later: T3 of the governors is 0.1-2.1 s here, not 7 s).
# --------------------------------------------------------------------------
SUMMARY14 = json.loads((REF / "andes_ieee14_summary.json").read_text())
EV14 = SUMMARY14["events"]
CASES14 = {
    "loadstep": [LoadStepEvent(EV14["t_s"], EV14["loadstep"]["bus"], EV14["loadstep"]["p_pu"],
                               EV14["loadstep"]["q_pu"], "ls9")],
    "trip_g6": [UnitTripEvent(EV14["t_s"], EV14["trip"])],
}


@pytest.fixture(scope="module")
def ieee14():
    return load_grid("ieee14")


@pytest.fixture(scope="module")
def results14(ieee14):
    base = load_unit_params(ieee14)
    out = {}
    for conv, params in (("emt", base), ("phasor_stator", phasor_stator(base))):
        for name, events in CASES14.items():
            r = run_study(ieee14, params, {}, events, t_end=SUMMARY14["integration"]["tf_s"], dt=50e-6, output_dt=1e-3)
            f, _ = coi(r.sim, ieee14)
            t = r.sim.t()
            k = int(np.argmin(f))
            efd = {u: r.sim.unit_alg(u, ML.VF).copy() for u in ("G1", "G2", "G3")}
            out[conv, name] = {"nadir": f[k], "t_nadir": t[k], "f_end": f[-1], "t": t, "f": f, "efd": efd,
                               "vs": r.sim.unit_alg("G3", ML.VS).copy()}
    return out


def test_ieee14_reference_is_ours(ieee14):
    """Same operating point, and the ANDES models carry zigrid's mapped parameters."""
    pf = solve_power_flow(ieee14)
    for bus, v in SUMMARY14["powerflow"]["bus"].items():
        assert abs(abs(pf.bus_v(int(bus))) - v["v_pu"]) < 1e-6, bus
    p = load_unit_params(ieee14)
    for unit, m in SUMMARY14["models"].items():
        e, g = p[unit].sg.exciter, p[unit].sg.governor
        x = m["exciter"]
        assert e.model == x["model"].lower()
        assert list(e.model_dump(exclude={"model"}).values()) == pytest.approx(x["values"], rel=1e-12), unit
        if "stabilizer" in m:
            s = p[unit].sg.stabilizer
            assert [s.input_code, 0] + list(s.model_dump(exclude={"model", "input_code"}).values()) == pytest.approx(
                m["stabilizer"]["values"], rel=1e-12)
        else:
            assert p[unit].sg.stabilizer is None
        y = m["governor"]
        assert (g.r_pu, g.t1_s, g.t2_s, g.t3_s, g.dt_pu, g.v_max_pu, g.v_min_pu) == pytest.approx(
            tuple(y[k] for k in ("R", "T1", "T2", "T3", "Dt", "VMAX", "VMIN")), rel=1e-12), unit
        assert p[unit].sg.machine.h_s == SUMMARY14["h_s"][unit[1:]]
        sat = p[unit].sg.machine.saturation
        assert (sat.s10, sat.s12) == (m["saturation"]["S10"], m["saturation"]["S12"]), unit


def test_ieee14_initial_field_voltage(ieee14):
    """GENROU's equilibrium with saturation (S_e(|psi''|) 0.09-0.24 here, 0.05-0.27 pu
    of field voltage): each unit's initial Efd equals ANDES's vf0 within 5e-5 pu
    (measured 0.7-1.7e-5, as without saturation: the EMT network's steady state
    against ANDES's phasors)."""
    r = run_study(ieee14, load_unit_params(ieee14), {}, [], t_end=0.01, dt=50e-6, output_dt=1e-3)
    for unit, a in SUMMARY14["initial"].items():
        assert abs(r.sim.unit_alg(unit, ML.VF)[0] - a["vf0_pu"]) < 5e-5, unit


@pytest.mark.parametrize("conv,name", params_for(CASES14))
def test_ieee14_nadir_time_final(results14, conv, name):
    """Nadir within 0.05 Hz, its time within 5 %, f(10 s) within 0.05 Hz, and the
    whole trajectory within 0.01 Hz."""
    r, a = results14[conv, name], SUMMARY14["cases"][name]
    assert abs(r["nadir"] - a["coi_nadir_hz"]) < 0.05
    assert abs(r["t_nadir"] - a["t_nadir_s"]) < 0.05 * a["t_nadir_s"]
    assert abs(r["f_end"] - a["coi_freq_final_hz"]) < 0.05
    data = np.loadtxt(REF / a["csv"], delimiter=",", skiprows=1)
    assert np.max(np.abs(np.interp(data[:, 0], r["t"], r["f"]) - data[:, 6])) < 0.01


@pytest.mark.parametrize("conv,name", params_for(CASES14))
def test_ieee14_field_voltage(results14, conv, name):
    """The field voltage of G1 (ESST3A), G2 (EXST1), G3 (ESST3A with the IEEEST)
    over the whole run within 15 % of its largest excursion + 0.002 pu (measured
    3-10 % with the saturation, 24-400 % without it: docs/grids.md), the IEEEST output within 15 % of its peak."""
    r, a = results14[conv, name], SUMMARY14["cases"][name]
    data = np.loadtxt(REF / a["csv"], delimiter=",", skiprows=1)
    for j, u in enumerate(("G1", "G2", "G3")):
        err = np.max(np.abs(np.interp(data[:, 0], r["t"], r["efd"][u]) - data[:, 7 + j]))
        assert err < 0.15 * a["efd_peak_dev_pu"][u] + 0.002, (u, err, a["efd_peak_dev_pu"][u])
    err = np.max(np.abs(np.interp(data[:, 0], r["t"], r["vs"]) - data[:, 10]))
    assert err < 0.15 * a["vs_peak_pu"], (err, a["vs_peak_pu"])
