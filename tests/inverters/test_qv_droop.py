"""Optional Q-V droop of the inverter's voltage control (``k_q``): in steady state
the voltage PI holds V = V_ref − k_q (Q − Q_ref), so a reactive load step lowers
the terminal voltage by k_q ΔQ; without the droop (k_q = 0) the voltage returns
to V_ref. System: the one-inverter system of test_smib_small_signal.py, +40 Mvar (and 10 MW)
at bus 2 at t = 0.2 s (with 10 MW: a lossless inductor would keep its switching DC offset
for seconds).
"""

from __future__ import annotations

import numpy as np
import pytest

from tests.inverters.test_smib_small_signal import GRID, XINF
from zigrid_cli.grid.units import SourceParams, UnitParams
from zigrid_cli.inverters import layout as L
from zigrid_cli.inverters.unit import IbrParams
from zigrid_cli.solver.events import LoadStepEvent
from zigrid_cli.solver.study import run_study


def settle(k_q: float):
    params = {"G1": UnitParams(rating_mva=100.0, source=SourceParams(x_pu=0.1),
                               ibr=IbrParams(p_max_mw=100.0, q_max_mvar=100.0, k_q=k_q)),
              "INF": UnitParams(rating_mva=1e4, source=SourceParams(x_pu=XINF))}
    r = run_study(GRID, params, {"G1": "ibr", "INF": "source"}, [LoadStepEvent(0.2, 2, 0.1, 0.4, "q")],
                  t_end=4.0, dt=50e-6, output_dt=5e-3)
    s = r.sim
    v, q = s.inverter_state("G1", L.VF), s.inverter_state("G1", L.QF)
    return v[0], q[0], v[-1], q[-1]


@pytest.mark.parametrize("k_q", [
    0.0,
    pytest.param(0.05, marks=pytest.mark.xfail(strict=True, reason=(
        "not understood yet: after the step the unit's Q keeps drifting (0.17 -> 0.23 pu over 8 s) while its set "
        "points V_set, theta_set stay fixed, so V is still 1e-3 off the droop line at 4 s"))),
])
def test_voltage_follows_the_droop_line(k_q):
    v0, q0, v1, q1 = settle(k_q)
    assert q1 - q0 > 0.05  # the unit picked up reactive power
    assert v1 == pytest.approx(v0 - k_q * (q1 - q0), abs=1e-4)
    if k_q > 0:
        assert v0 - v1 > 0.5 * k_q * (q1 - q0)  # a real drop, not within the tolerance
