"""The verdict judges each island on its own (islanding = opening 5-7 and 6-9)."""

from __future__ import annotations

import numpy as np

from zigrid_cli.machines import layout as L
from zigrid_cli.solver.events import LineOpenEvent
from zigrid_cli.solver.study import run_study
from zigrid_cli.solver.verdict import coi, islands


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
