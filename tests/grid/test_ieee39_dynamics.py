"""The built-in ieee39 grid (``grid: ieee39``) against ANDES 2.0.0 in the time domain,
the same data and the same models (the method of test_psse_dynamics.py).

Reference: ``reference/make_andes_ieee39.py``. ANDES reads the same ieee39.raw and
builds its devices from zigrid's own ``configs/units/ieee39.yaml``: zigrid's
``two_axis`` machines as ANDES GENROU with X''d = X''q = X'd (which reduces GENROU
to the two-axis model exactly: gamma_d1 = 1, gamma_d2 = 0, the subtransient states
feed nothing back), the four classical placeholders as GENCLS (H = 3 s, X'd = 0.8 pu
on 900 MVA), ieeet1 as IEEET1, tgov1 as TGOV1N, G39's V_min = 0 (the ieee39 study
override, docs/grids.md) on both sides. One change to zigrid's built-in data, made
here and in ANDES alike: the exciter saturation is off (zigrid's S_E = A exp(B Efd)
and ANDES's quadratic ExcQuadSat are different curves through the sheet's two points;
ANDES has no exponential one). Constant-impedance loads; ANDES trapezoidal at
1/600 s; zigrid at 50 us with the phasor-like stator (``stator_speed_voltage:
false``, ANDES GENROU's convention), every unit ``kind: sg``.

Events at 1 s: ``loadstep`` 500 MW at bus 16 (constant impedance at the power-flow
voltage, 8.5 % of the 5857 MW load); ``trip_g38`` unit G38 (830 MW, the largest unit).
Criteria: COI nadir within 0.05 Hz, its time within 5 %. The runs end a little after
ANDES's nadir (6 s and 9.5 s) to keep the file short; the initial response (0.5 s
after the event) and the trajectory up to the end of our run are checked too.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from tests.machines.test_against_andes import phasor_stator
from zigrid_cli.grid import load_grid
from zigrid_cli.grid.units import load_unit_params
from zigrid_cli.powerflow import solve_power_flow
from zigrid_cli.events import LoadStepEvent, UnitTripEvent
from zigrid_cli.solver.study import run_study
from zigrid_cli.solver.verdict import coi

REF = Path(__file__).parent / "reference"
SUMMARY = json.loads((REF / "andes_ieee39_summary.json").read_text())
EV = SUMMARY["events"]
LS = EV["loadstep"]
CASES = {
    "loadstep": ([LoadStepEvent(EV["t_s"], LS["bus"], LS["p_pu"], LS["q_pu"], "ls16")], 6.0),
    "trip_g38": ([UnitTripEvent(EV["t_s"], EV["trip"])], 9.5),
}
DT = 50e-6


@pytest.fixture(scope="module")
def ieee39():
    return load_grid("ieee39")


def study_params(grid):
    """zigrid's ieee39 units with the study override, exciter saturation off, the
    phasor-like stator."""
    p = load_unit_params(grid)
    for name, over in SUMMARY["andes_models"]["overrides"].items():
        for part, kv in over.items():
            for k, v in kv.items():
                setattr(getattr(p[name].sg, part), k, v)
    for u in p.values():
        if u.sg.exciter is not None:
            u.sg.exciter.saturation = None
    return phasor_stator(p)


@pytest.fixture(scope="module")
def results(ieee39):
    params = study_params(ieee39)
    out = {}
    for name, (events, t_end) in CASES.items():
        r = run_study(ieee39, params, {}, events, t_end=t_end, dt=DT, output_dt=1e-3)
        assert r.sim.status not in ("diverged", "interrupted")
        f, _ = coi(r.sim, ieee39)
        t = r.sim.t()
        k = int(np.argmin(f))
        out[name] = {"nadir": f[k], "t_nadir": t[k], "t": t, "f": f}
    return out


def ref(name):
    return SUMMARY["cases"][name]


def test_reference_is_ours(ieee39):
    """Same operating point; the ANDES devices carry zigrid's parameters."""
    pf = solve_power_flow(ieee39)
    for bus, v in SUMMARY["powerflow"]["bus"].items():
        assert abs(abs(pf.bus_v(int(bus))) - v["v_pu"]) < 1e-6, bus
    p = load_unit_params(ieee39)
    for unit, m in SUMMARY["mapping"].items():
        u, sn = p[unit], m["genrou"]["Sn"] if "genrou" in m else m["Sn"]
        k = 100.0 / sn  # zigrid's x_sys = x_mach * k
        assert u.rating_mva == sn
        mc = u.sg.machine
        if m["model"] == "GENCLS":
            assert u.sg.exciter is None and u.sg.governor is None
            assert (mc.h_s, mc.xd1_pu, mc.xd_pu, mc.ra_pu) == pytest.approx(
                (m["M"] / 2 / k, m["xd1"] * k, m["xd1"] * k, m["ra"] * k), rel=1e-12)
            continue
        g, e, t = m["genrou"], m["ieeet1"], m["tgov1n"]
        assert (mc.h_s, mc.xd_pu, mc.xq_pu, mc.xd1_pu, mc.xq1_pu, mc.ra_pu, mc.td10_s, mc.tq10_s) == pytest.approx(
            (g["M"] / 2 / k, g["xd"] * k, g["xq"] * k, g["xd1"] * k, g["xq1"] * k, g["ra"] * k, g["Td10"], g["Tq10"]),
            rel=1e-12), unit
        assert g["xd2"] == g["xd1"] == g["xq2"] == g["xq1"]
        x = u.sg.exciter
        assert (x.tr_s, x.ka, x.ta_s, x.ke, x.te_s, x.kf, x.tf_s, x.vr_max_pu, x.vr_min_pu) == pytest.approx(
            tuple(e[k2] for k2 in ("TR", "KA", "TA", "KE", "TE", "KF", "TF", "VRMAX", "VRMIN")), rel=1e-12), unit
        assert e["E1"] == 0.0
        gv = u.sg.governor
        v_min = SUMMARY["andes_models"]["overrides"].get(unit, {}).get("governor", {}).get("v_min_pu", gv.v_min_pu)
        assert (gv.r_pu, gv.t1_s, gv.t2_s, gv.t3_s, gv.dt_pu, gv.v_max_pu, v_min) == pytest.approx(
            tuple(t[k2] for k2 in ("R", "T1", "T2", "T3", "Dt", "VMAX", "VMIN")), rel=1e-12), unit
        assert t["Tn"] == sn


@pytest.mark.parametrize("name", list(CASES))
def test_nadir(results, name):
    assert abs(results[name]["nadir"] - ref(name)["coi_nadir_hz"]) < 0.05


@pytest.mark.parametrize("name", list(CASES))
def test_time_of_nadir(results, name):
    got, want = results[name]["t_nadir"], ref(name)["t_nadir_s"]
    assert abs(got - want) < 0.05 * want


@pytest.mark.parametrize("name", list(CASES))
def test_trajectory(results, name):
    """The COI frequency 0.5 s after the event within 0.005 Hz (the swing equations,
    before the governors act) and the whole run within 0.01 Hz of ANDES."""
    data = np.loadtxt(REF / ref(name)["csv"], delimiter=",", skiprows=1)
    r = results[name]
    t1 = EV["t_s"] + 0.5
    assert abs(np.interp(t1, r["t"], r["f"]) - np.interp(t1, data[:, 0], data[:, 1])) < 0.005
    m = data[:, 0] <= r["t"][-1]
    assert np.max(np.abs(np.interp(data[m, 0], r["t"], r["f"]) - data[m, 1])) < 0.01
