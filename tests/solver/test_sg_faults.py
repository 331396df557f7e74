"""Faults on line 5-7 of the all-SG 9-bus system (the paper's fault cases).

- 15 ms fault, line tripped at current zero, reclosed 0.5 s later: the system
  stays synchronous and returns to its pre-fault state.
- 300 ms fault: our verdict (loss of synchronism) against the extended equal-area
  criterion on the classical model (tests/solver/eeac.py), an independent
  calculation: its critical clearing time is 0.29 s, so 0.30 s is beyond it and
  0.015 s far inside; and against ANDES with the detailed models
  (reference/make_andes_cct.py), whose critical clearing time is 0.150-0.151 s:
  the first swing and the verdict on either side of it agree.
"""

from __future__ import annotations

import numpy as np
import pytest

from tests.solver.eeac import critical_clearing_time
from zigrid_cli.machines import layout as L
from zigrid_cli.powerflow import solve_power_flow
from zigrid_cli.events import FaultEvent
from zigrid_cli.solver.measure import positive_sequence
from zigrid_cli.solver.study import run_study
from zigrid_cli.solver.verdict import coi

R_FAULT_PU = 0.01 / 529.0  # 0.01 ohm at 230 kV


def fault(duration, reclose: float | None = 0.5):
    return FaultEvent(at=1.0, duration=duration, r_pu=R_FAULT_PU, line="5-7", location=0.5, reclose_after=reclose)


@pytest.fixture(scope="module")
def eeac_cct(ieee9, ieee9_params):
    pf = solve_power_flow(ieee9)
    h = {k: v.sg.machine.h_s for k, v in ieee9_params.items()}
    xd1 = {k: v.sg.machine.xd1_pu for k, v in ieee9_params.items()}
    return critical_clearing_time(ieee9, pf, h, xd1, "5-7", R_FAULT_PU)


def test_15ms_fault_survives_and_returns(ieee9, ieee9_params):
    r = run_study(ieee9, ieee9_params, {}, [fault(0.015)], t_end=15.0, dt=50e-6, output_dt=2e-3)
    assert r.verdict.survived, r.verdict.reason
    sim, t = r.sim, r.sim.t()
    labels = [a[1] for a in r.applied]
    assert labels == ["fault F1 on", "line 5-7 trip", "line 5-7 reclose"]
    # Every breaker pole opened (at a current zero, within a cycle of the order) and the fault went out.
    opened = [e for e in sim.events if "pole open at current zero" in e[1]]
    assert len(opened) == 6 and all(1.015 < e[0] < 1.015 + 1 / 60 + 1e-9 for e in opened)
    assert any(e[1] == "F1: all poles open" for e in sim.events)
    # Back to the pre-fault state: frequency, angles from the COI, bus voltages.
    f, ang = coi(sim, ieee9)
    end = t > 14.0
    assert np.max(np.abs(f[end] - 60.0)) < 0.01
    for u in r.study.units:
        d = sim.unit_state(u.name, L.DELTA) - ang
        assert abs(np.degrees(np.mean(d[end]) - d[0])) < 0.5, u.name
    for bus in ieee9.buses:
        vm = np.abs(positive_sequence(sim.bus_v(bus.id), t, sim.omega))
        assert abs(np.mean(vm[end]) - abs(r.pf.bus_v(bus.id))) < 2e-3, bus.id


def test_eeac_critical_time_is_between_the_two_faults(eeac_cct):
    cct, cluster = eeac_cct
    assert 0.015 < cct < 0.300
    assert set(cluster) == {"G2", "G3"}  # the units at buses 2 and 3 swing against G1


def test_300ms_fault_loses_synchronism(ieee9, ieee9_params, eeac_cct):
    r = run_study(ieee9, ieee9_params, {}, [fault(0.300)], t_end=4.0, dt=50e-6, output_dt=2e-3)
    assert not r.verdict.survived
    assert "loss of synchronism" in r.verdict.reason
    assert "oscillation" not in r.verdict.reason  # pole slips are not a mode to judge
    # The critical cluster the equal-area analysis names (G2, G3) pulls away from G1.
    sim = r.sim
    d1 = sim.unit_state("G1", L.DELTA)
    for name in eeac_cct[1]:
        assert np.max(sim.unit_state(name, L.DELTA) - d1) > np.pi, name
    # the loss is dated at the first 180-degree crossing from the COI, not at the
    # largest angle (which keeps growing as the unit slips poles)
    unit, t_slip = r.verdict.first_slip
    t = sim.t()
    _, coi_angle = coi(sim, ieee9)
    dev = np.degrees(np.abs(sim.unit_state(unit, L.DELTA) - coi_angle))
    assert t_slip == pytest.approx(t[np.argmax(dev > 180.0)], abs=1e-9)
    assert t_slip < t[np.argmax(dev)] - 0.5 and np.all(dev[t < t_slip] <= 180.0)


def test_step_convergence_of_the_load_step_nadir(ieee9, ieee9_params):
    """Halving the step (50 -> 25 us) moves the nadir by < 0.1% of its deviation."""
    from zigrid_cli.events import LoadStepEvent

    evs = [LoadStepEvent(1.0, b, 0.3, 0.0001, f"ls{b}") for b in (5, 6, 8)]
    nadir = []
    for dt in (50e-6, 25e-6):
        r = run_study(ieee9, ieee9_params, {}, evs, t_end=6.0, dt=dt, output_dt=1e-3)
        f, _ = coi(r.sim, ieee9)
        nadir.append(f.min())
    dev = 60.0 - nadir[0]
    assert dev > 0.5
    assert abs(nadir[0] - nadir[1]) < 1e-3 * dev


CCT_REF = __import__("json").loads(
    (__import__("pathlib").Path(__file__).parents[1] / "machines" / "reference" / "andes_cct.json").read_text()
)


@pytest.mark.parametrize("duration", [0.10, 0.12, 0.14, 0.15, 0.155, 0.16])
def test_first_swing_against_andes(ieee9, ieee9_params, duration):
    """The same fault in ANDES (mid-line bus, line tripped at clearing, no reclosing;
    reference/make_andes_cct.py): the largest rotor-angle difference between two
    machines within 3 degrees while stable, and the same verdict on each side of
    ANDES's critical clearing time (0.150-0.151 s). Our breakers open at their
    current zeros, up to half a cycle after ANDES's instantaneous clearing."""
    runs = {round(r["duration_s"], 4): r for r in CCT_REF["no_reclose"]["runs"]}
    ref = runs[round(duration, 4)]
    r = run_study(ieee9, ieee9_params, {}, [fault(duration, reclose=None)], t_end=5.0, dt=50e-6, output_dt=2e-3)
    d = np.column_stack([r.sim.unit_state(u.name, L.DELTA) for u in r.study.units])
    pair = max(np.max(np.abs(d[:, i] - d[:, j])) for i in range(3) for j in range(i + 1, 3))
    # ANDES's verdict is first-swing synchronism: compare that criterion (the damping
    # criterion may call a stable near-critical case lost for its 2-3 % damped swing)
    assert (r.verdict.first_slip is None) == (not ref["lost_synchronism"]), (duration, r.verdict.reason)
    if not ref["lost_synchronism"]:
        assert abs(np.degrees(pair) - ref["max_angle_diff_deg"]) < 3.0
