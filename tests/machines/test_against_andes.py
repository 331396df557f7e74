"""The all-SG 9-bus system against ANDES (phasor domain), same data and models.

Reference: ``reference/make_andes_ieee9.py`` (ANDES 2.0.0, GENROU + IEEET1 + TGOV1,
constant-impedance loads, implicit trapezoidal rule at 1/600 s; outputs stored
beside it). Criteria (issue 3): centre-of-inertia nadir within 0.05 Hz, time of the
nadir within 10 %, frequency at 10 s within 0.05 Hz.

Two runs of ours per case:

- ``phasor_stator``: our EMT model with the stator speed voltage at 1 pu
  (``stator_speed_voltage: false``), the convention of ANDES's GENROU (its
  ``Flux0``: v_q = psi_d, v_d = -psi_q, so T_e = P_e). Everything else is EMT.
  This must meet every criterion: it shows the two tools solve the same model.
- ``emt`` (our default): the speed voltage with the rotor speed, so
  T_e = P_e / w. At 58.7 Hz the same electrical load costs the rotors 2.2 % more
  torque, the frequency sinks longer and the governor-driven recovery
  (T3 = 7 s) lags by 0.4-0.6 s. That is physics the phasor model leaves out, not
  an error: the criteria it moves past their limit are xfail (strict) with that
  reason, not loosened. How large the lag is also depends on a convention both
  runs share with ANDES: the governor's output taken as torque. Taken as power
  (T_m = P_m / w, ``output: power`` in tgov1.py), the nadir times come within
  10 % but the trip nadir misses by 0.07 Hz the other way.
"""

from __future__ import annotations

import copy
import json
from pathlib import Path

import numpy as np
import pytest

from zigrid_cli.events import LoadStepEvent, UnitTripEvent
from zigrid_cli.solver.study import run_study
from zigrid_cli.solver.verdict import coi

REF = Path(__file__).parent / "reference"
SUMMARY = json.loads((REF / "andes_summary.json").read_text())

CASES = {
    "loadstep": [LoadStepEvent(1.0, b, 0.30, 0.0001, f"ls{b}") for b in (5, 6, 8)],
    "trip_g3": [UnitTripEvent(1.0, "G3")],
}

SPEED_VOLTAGE = (
    "EMT stator has the speed voltage (T_e = P_e / w); ANDES GENROU (Flux0) does not: "
    "the governor-driven recovery lags (see module docstring)"
)
xfail_emt = pytest.mark.xfail(strict=True, reason=SPEED_VOLTAGE)


def phasor_stator(params):
    out = copy.deepcopy(params)
    for p in out.values():
        p.sg.machine.stator_speed_voltage = False
    return out


@pytest.fixture(scope="module")
def results(ieee9, ieee9_params):
    out = {}
    for conv, params in (("emt", ieee9_params), ("phasor_stator", phasor_stator(ieee9_params))):
        for name, events in CASES.items():
            r = run_study(ieee9, params, {}, events, t_end=15.0, dt=50e-6, output_dt=1e-3)
            f, _ = coi(r.sim, ieee9)
            t = r.sim.t()
            k = int(np.argmin(f))
            out[conv, name] = {"nadir": f[k], "t_nadir": t[k], "f10": float(np.interp(10.0, t, f)), "t": t, "f": f}
    return out


def cases(xfail_emt_cases=()):
    out = []
    for name in CASES:
        out.append(pytest.param("phasor_stator", name, id=f"phasor_stator-{name}"))
        marks = [xfail_emt] if name in xfail_emt_cases else []
        out.append(pytest.param("emt", name, id=f"emt-{name}", marks=marks))
    return out


def ref(name):
    return SUMMARY["cases"][name]


def test_reference_power_flow_is_ours(ieee9_pf):
    """The ANDES case solves to the same operating point (so the data are the same)."""
    for bus, v in SUMMARY["powerflow"]["bus"].items():
        assert abs(abs(ieee9_pf.bus_v(int(bus))) - v["v_pu"]) < 1e-6, bus
        assert abs(np.degrees(np.angle(ieee9_pf.bus_v(int(bus)))) - v["angle_deg"]) < 1e-4, bus


@pytest.mark.parametrize("conv,name", cases(xfail_emt_cases=("trip_g3",)))
def test_nadir(results, conv, name):
    assert abs(results[conv, name]["nadir"] - ref(name)["coi_nadir_hz"]) < 0.05


@pytest.mark.parametrize("conv,name", cases())
def test_frequency_at_10s(results, conv, name):
    assert abs(results[conv, name]["f10"] - ref(name)["coi_freq_at_10s_hz"]) < 0.05


@pytest.mark.parametrize("conv,name", cases(xfail_emt_cases=("loadstep", "trip_g3")))
def test_time_of_nadir(results, conv, name):
    got, want = results[conv, name]["t_nadir"], ref(name)["t_nadir_s"]
    assert abs(got - want) < 0.10 * want


@pytest.mark.parametrize("conv,name", cases())
def test_whole_trajectory(results, conv, name):
    """The COI frequency over 15 s: within 0.05 Hz of ANDES at every 0.01 s sample
    for the phasor-stator run; the EMT run stays within 0.25 Hz (the lag above)."""
    data = np.loadtxt(REF / f"andes_{name}.csv", delimiter=",", skiprows=1)
    r = results[conv, name]
    err = np.max(np.abs(np.interp(data[:, 0], r["t"], r["f"]) - data[:, 4]))
    assert err < (0.05 if conv == "phasor_stator" else 0.25), err


@pytest.mark.parametrize("conv", ["emt", "phasor_stator"])
def test_initial_rocof_matches(results, conv):
    """Before the governors act, both tools follow the same swing equation:
    the COI frequency 0.2 s after the load step agrees to 0.01 Hz."""
    data = np.loadtxt(REF / "andes_loadstep.csv", delimiter=",", skiprows=1)
    r = results[conv, "loadstep"]
    assert abs(np.interp(1.2, r["t"], r["f"]) - np.interp(1.2, data[:, 0], data[:, 4])) < 0.01
