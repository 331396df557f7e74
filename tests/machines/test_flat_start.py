"""A grid of synchronous units with no event stays on its power flow."""

from __future__ import annotations

import copy

import numpy as np
import pytest

from zigrid_cli.machines import layout as L
from zigrid_cli.machines.models.two_axis import TwoAxisParams
from zigrid_cli.solver.measure import positive_sequence
from zigrid_cli.solver.study import run_study


def two_axis(params):
    """The same units with the Sauer-Pai two-axis machine (no subtransient data)."""
    out = copy.deepcopy(params)
    for p in out.values():
        m = p.sg.machine
        p.sg.machine = TwoAxisParams(h_s=m.h_s, d_pu=m.d_pu, ra_pu=m.ra_pu, xd_pu=m.xd_pu, xq_pu=m.xq_pu,
                                     xd1_pu=m.xd1_pu, xq1_pu=m.xq1_pu, xl_pu=m.xl_pu, td10_s=m.td10_s, tq10_s=m.tq10_s)
    return out


@pytest.mark.parametrize("model", ["genrou", "two_axis"])
def test_three_sg_flat_start(ieee9, ieee9_params, model):
    params = ieee9_params if model == "genrou" else two_axis(ieee9_params)
    r = run_study(ieee9, params, {}, [], t_end=5.0, dt=50e-6, output_dt=5e-3)
    sim = r.sim
    t = sim.t()
    assert t[-1] == pytest.approx(5.0)
    for u in r.study.units:
        f = 60.0 * sim.unit_state(u.name, L.OMEGA)
        assert np.max(np.abs(f - 60.0)) < 1e-4, u.name
        p = sim.unit_alg(u.name, L.PE)
        assert np.max(np.abs(p - r.pf.unit_s[u.name].real)) < 1e-4, u.name
    for bus in ieee9.buses:
        vm = np.abs(positive_sequence(sim.bus_v(bus.id), t, sim.omega))
        assert np.max(np.abs(vm - abs(r.pf.bus_v(bus.id)))) < 1e-4, bus.id
    assert r.verdict.survived
