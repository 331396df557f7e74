"""The verdict judges each island on its own (islanding = opening 5-7 and 6-9), and
its sustained-oscillation criterion on synthetic signals of known damping."""

from __future__ import annotations

import numpy as np

from zigrid_cli.machines import layout as L
from zigrid_cli.solver.events import LineOpenEvent
from zigrid_cli.solver.study import run_study
from zigrid_cli.solver.verdict import coi, islands, sustained_oscillation


def test_islanding_is_not_a_loss_of_synchronism(ieee9, ieee9_params):
    r = run_study(ieee9, ieee9_params, {}, [LineOpenEvent(1.0, "5-7"), LineOpenEvent(1.0, "6-9")],
                  t_end=4.0, dt=50e-6, output_dt=2e-3)
    sim = r.sim
    parts = sorted(sorted(sim.units[m].name for m in p) for p in islands(sim))
    assert parts == [["G1"], ["G2", "G3"]]
    assert r.verdict.islands and "loss of synchronism" not in r.verdict.reason
    assert r.verdict.max_angle_from_coi_deg < 90
    # G1 alone carries buses 5 and 6 (215 MW against its 72): its island sinks; the
    # other island, with only bus 8's load, rises.
    f1, _ = coi(sim, ieee9, [0])
    assert np.allclose(f1, 60 * sim.unit_state("G1", L.OMEGA))
    f23, _ = coi(sim, ieee9, [1, 2])
    assert f1[-1] < 59.0 and f23[-1] > 61.0
    # The two islands' angles part for good: one COI over both would have called it a slip.
    d = np.degrees(sim.unit_state("G2", L.DELTA) - sim.unit_state("G1", L.DELTA))
    assert d[-1] - d[0] > 360


# --- sustained power oscillation (synthetic signals: the criterion alone) ---------


def _t():
    return np.arange(0.0, 10.0, 1e-3)


def test_undamped_swing_is_sustained():
    t = _t()
    osc, swing = sustained_oscillation(t, 0.8 + 0.1 * np.sin(2 * np.pi * 1.0 * t))
    assert osc and 0.19 < swing < 0.25  # 0.2 peak to peak; removing the fitted line adds a little


def test_well_damped_swing_is_not():
    t = _t()
    zeta, wn = 0.05, 2 * np.pi * 1.0  # 5 % damping: 0.47 of the swing left after 2 s
    p = 0.8 + 0.5 * np.exp(-zeta * wn * t) * np.sin(wn * np.sqrt(1 - zeta**2) * t)
    assert not sustained_oscillation(t, p)[0]


def test_lightly_damped_swing_is():
    t = _t()
    zeta, wn = 0.01, 2 * np.pi * 1.0  # 1 %: 0.88 of the swing left after 2 s
    p = 0.8 + 0.5 * np.exp(-zeta * wn * t) * np.sin(wn * np.sqrt(1 - zeta**2) * t)
    assert sustained_oscillation(t, p)[0]


def test_a_ramp_or_a_small_ripple_is_not():
    t = _t()
    assert not sustained_oscillation(t, 0.2 + 0.08 * t)[0]  # a governor's recovery, 0.16 pu over 2 s
    assert not sustained_oscillation(t, 0.8 + 0.04 * np.sin(2 * np.pi * 1.0 * t))[0]  # 8 % swing, below 10 %
    assert not sustained_oscillation(t[t < 3.0], 0.8 + 0.2 * np.sin(2 * np.pi * t[t < 3.0]))[0]  # too short to judge
