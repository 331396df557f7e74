"""The built-in npcc grid (``grid: npcc``, 140 buses, 48 machines) against ANDES 2.0.0
in the time domain, the same data and models (the method of test_psse_dynamics.py).

Reference: ``reference/make_andes_npcc_dynamics.py``: ANDES reads npcc.raw and
npcc.dyr unchanged (GENROU without saturation, as in the data; GENCLS; IEEEX1 with its
quadratic saturation and TGOV1 native on both sides); constant-impedance loads;
trapezoidal at 1/600 s. zigrid at 50 us with the phasor-like stator
(``stator_speed_voltage: false``), every unit ``kind: sg``.

Event at 1 s: 2000 MW at bus 78 (constant impedance at the power-flow voltage; 7.2 %
of the 27.7 GW load). The COI frequency has two dips (the governors, T1 = 0.5 s,
R = 0.03, and 21 ungoverned GENCLS): ANDES 59.9380 Hz at 5.12 s, then its nadir
59.9370 Hz at 8.18 s. zigrid: the first dip 59.9435 Hz at 4.95 s (within the
criteria), but after ~7 s it keeps falling (59.927 Hz at 10 s against ANDES's
59.940 Hz), so its minimum over ANDES's [1, 10] s is at the end of the window:
the nadir value passes (0.010 Hz), its time does not (xfail, strict). Suspected
cause: the three P < 0 loads (-339 MW, buses 46, 95, 96) are injections through an
EMF at the rated frequency in zigrid (docs/grids.md), whose power drifts as the grid
angle slips (0.36 deg/s per mHz); ANDES holds them as negative impedances. Not isolated.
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
from zigrid_cli.solver.events import LoadStepEvent
from zigrid_cli.solver.study import run_study
from zigrid_cli.solver.verdict import coi

REF = Path(__file__).parent / "reference"
SUMMARY = json.loads((REF / "andes_npcc_summary.json").read_text())
EV = SUMMARY["events"]
LS = EV["loadstep"]
CASE = SUMMARY["cases"]["loadstep"]
DATA = np.loadtxt(REF / CASE["csv"], delimiter=",", skiprows=1)
T_END = 10.0  # ANDES's window (its nadir at 8.18 s); about 12 s of wall time
DT = 50e-6
FIRST_DIP = (1.0, 6.5)  # window of the first dip in both tools


@pytest.fixture(scope="module")
def npcc():
    return load_grid("npcc")


@pytest.fixture(scope="module")
def result(npcc):
    params = phasor_stator(load_unit_params(npcc))
    ev = [LoadStepEvent(EV["t_s"], LS["bus"], LS["p_pu"], LS["q_pu"], "ls78")]
    r = run_study(npcc, params, {}, ev, t_end=T_END, dt=DT, output_dt=1e-3)
    assert r.sim.status not in ("diverged", "interrupted")
    f, _ = coi(r.sim, npcc)
    return r.sim.t(), f


def first_dip(t, f):
    m = (t >= FIRST_DIP[0]) & (t <= FIRST_DIP[1])
    k = int(np.argmin(f[m]))
    return f[m][k], t[m][k]


def test_reference_is_ours(npcc):
    """Same operating point; ANDES's inertias are zigrid's."""
    pf = solve_power_flow(npcc)
    for bus, v in SUMMARY["powerflow"]["bus"].items():
        assert abs(abs(pf.bus_v(int(bus))) - v["v_pu"]) < 1e-6, bus
    p = load_unit_params(npcc)
    h_z = sorted(u.sg.machine.h_s * u.rating_mva / 100.0 for u in p.values())
    h_a = sorted(m["h_sys_s"] for m in SUMMARY["machines"].values())
    assert h_z == pytest.approx(h_a, rel=1e-9)
    assert sum(u.sg.exciter is not None and u.sg.exciter.model == "ieeex1" for u in p.values()) == len(SUMMARY["ieeex1"])


def test_first_dip(result):
    """The first dip (governors' first swing): value within 0.05 Hz, time within 5 %."""
    fz, tz = first_dip(*result)
    fa, ta = first_dip(DATA[:, 0], DATA[:, 1])
    assert abs(fz - fa) < 0.05
    assert abs(tz - ta) < 0.05 * ta


def test_nadir(result):
    t, f = result
    assert abs(f[t >= EV["t_s"]].min() - CASE["coi_nadir_hz"]) < 0.05


@pytest.mark.xfail(strict=True, reason=(
    "zigrid keeps falling after ~7 s (59.927 Hz at 10 s, ANDES 59.940 Hz): its minimum "
    "is at the window's end, 10.0 s against ANDES's 8.18 s (+22 %); suspected: the P < 0 "
    "loads as rated-frequency EMF injections whose power drifts with the grid angle "
    "(module docstring)"))
def test_time_of_nadir(result):
    t, f = result
    m = t >= EV["t_s"]
    got = t[m][int(np.argmin(f[m]))]
    assert abs(got - CASE["t_nadir_s"]) < 0.05 * CASE["t_nadir_s"]


def test_trajectory(result):
    """0.5 s after the event within 0.005 Hz; up to 7 s within 0.01 Hz of ANDES."""
    t, f = result
    t1 = EV["t_s"] + 0.5
    assert abs(np.interp(t1, t, f) - np.interp(t1, DATA[:, 0], DATA[:, 1])) < 0.005
    m = DATA[:, 0] <= 7.0
    assert np.max(np.abs(np.interp(DATA[m, 0], t, f) - DATA[m, 1])) < 0.01
