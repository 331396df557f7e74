"""Optional Q-V droop of the inverter's voltage control (``k_q``): in steady state
the voltage PI holds V = V_ref − k_q (Q − Q_ref), so a reactive load step lowers
the terminal voltage by k_q ΔQ; without the droop (k_q = 0) the voltage returns
to V_ref. System: the one-inverter system of test_smib_small_signal.py, +40 Mvar (and 10 MW)
at bus 2 at t = 0.2 s.

The switching leaves a DC offset current that decays slowly (τ ≈ 2 s: its path runs
through the parallel load inductances, with only the filter resistance in it); the
instantaneous P, Q, |v| carry it as a 60 Hz ripple that the 5 ms measurement filter
passes in part. The check therefore uses averages over the last two cycles.
"""

from __future__ import annotations

import pytest

from tests.inverters.test_smib_small_signal import GRID, XINF
from zigrid_cli.grid.units import SourceParams, UnitParams
from zigrid_cli.inverters import layout as L
from zigrid_cli.inverters.unit import IbrParams
from zigrid_cli.events import LoadStepEvent
from zigrid_cli.solver.study import run_study


def settle(k_q: float):
    params = {"G1": UnitParams(rating_mva=100.0, source=SourceParams(x_pu=0.1),
                               ibr=IbrParams(p_max_mw=100.0, q_max_mvar=100.0, k_q=k_q)),
              "INF": UnitParams(rating_mva=1e4, source=SourceParams(x_pu=XINF))}
    r = run_study(GRID, params, {"G1": "ibr", "INF": "source"}, [LoadStepEvent(0.2, 2, 0.1, 0.4, "q")],
                  t_end=4.0, dt=50e-6, output_dt=1e-4)
    s = r.sim
    v, q = s.inverter_state("G1", L.VF), s.inverter_state("G1", L.QF)
    last = s.t() > s.t()[-1] - 2 / 60.0
    return v[0], q[0], v[last].mean(), q[last].mean()


@pytest.mark.parametrize("k_q", [0.0, 0.05])
def test_voltage_follows_the_droop_line(k_q):
    v0, q0, v1, q1 = settle(k_q)
    assert q1 - q0 > 0.05  # the unit picked up reactive power
    assert v1 == pytest.approx(v0 - k_q * (q1 - q0), abs=1e-4)
    if k_q > 0:
        assert v0 - v1 > 0.5 * k_q * (q1 - q0)  # a real drop, not within the tolerance
