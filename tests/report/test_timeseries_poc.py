"""Unit P and Q in ``timeseries.parquet`` are what each unit injects at its bus: at
the flat start of every mix they equal the power flow's unit injections (an
independent Newton-Raphson solution), for synchronous and inverter units alike.
The inverter control's own measurement, inside its LC filter, differs from the
injection by the filter capacitor's B V² (checked too)."""

from __future__ import annotations

import numpy as np
import pytest

from zigrid_cli.report import timeseries as TS
from zigrid_cli.solver.study import run_study


@pytest.mark.parametrize("kinds", [{}, {"G2": "ibr"}, {"G1": "ibr", "G2": "ibr", "G3": "ibr"}])
def test_flat_start_injections_are_the_power_flow(ieee9, ieee9_params, kinds):
    r = run_study(ieee9, ieee9_params, kinds, [], t_end=0.05, dt=50e-6, output_dt=1e-3)
    cols = TS.build(r)
    sb = ieee9.s_base_mva
    for name, s in r.pf.unit_s.items():
        p, q = cols[f"{name}_p_mw"], cols[f"{name}_q_mvar"]
        # after the first cycle (the one-cycle measurements are warm)
        k = cols["time_s"] > 0.02
        assert np.allclose(p[k], s.real * sb, atol=0.1), name  # within 0.1 MW
        assert np.allclose(q[k], s.imag * sb, atol=0.1), name  # within 0.1 Mvar
    for u in r.sim.inverters:
        k = cols["time_s"] > 0.02
        vm = abs(r.pf.bus_v(u.bus))
        qc = u.params.filter.b_pu * u.params.p_max_mw * vm**2
        assert np.allclose(cols[f"{u.name}_q_mvar"][k] - cols[f"{u.name}_q_ctrl_mvar"][k], qc, rtol=1e-3)
