"""Cascaded inner control (``inverters/inner/cascaded.py``): what it must do and
does not do yet. Both are strict xfails: the control starts in its steady state
but a slow mode (below 10 Hz, growing with the integral gains k_iv, k_ii)
takes the filter voltage off its reference within a second, in the one-inverter
system of test_smib_small_signal.py and in the 9-bus system. The scenario loader
refuses ``inner: cascaded`` until these pass.
"""

from __future__ import annotations

import copy

import numpy as np
import pytest

from tests.inverters.test_smib_small_signal import GRID, XINF
from zigrid_cli.grid.units import SourceParams, UnitParams
from zigrid_cli.inverters import layout as L
from zigrid_cli.inverters.unit import IbrParams
from zigrid_cli.solver.events import FaultEvent
from zigrid_cli.solver.study import run_study


@pytest.mark.xfail(strict=True, reason="cascaded inner control drifts off its steady state (slow mode, < 10 Hz)")
def test_flat_start_one_inverter():
    ib = IbrParams(p_max_mw=100.0, q_max_mvar=100.0, inner="cascaded")
    params = {"G1": UnitParams(rating_mva=100.0, source=SourceParams(x_pu=0.1), ibr=ib),
              "INF": UnitParams(rating_mva=1e4, source=SourceParams(x_pu=XINF))}
    r = run_study(GRID, params, {"G1": "ibr", "INF": "source"}, [], t_end=2.0, dt=50e-6, output_dt=1e-3)
    v = r.sim.inverter_state("G1", L.VF)
    p = r.sim.inverter_alg("G1", L.P)
    assert np.abs(v - v[0]).max() < 1e-4 and np.abs(p - p[0]).max() < 1e-4


@pytest.mark.xfail(strict=True, reason="cascaded inner control drifts off its steady state (slow mode, < 10 Hz)")
def test_current_within_limit_during_300ms_fault(ieee9, ieee9_params):
    params = copy.deepcopy(ieee9_params)
    for n in ("G1", "G2", "G3"):
        params[n].ibr.inner = "cascaded"
    ev = [FaultEvent(at=1.0, duration=0.3, r_pu=0.01 / 529.0, line="5-7", location=0.5)]  # 0.01 ohm at 230 kV
    r = run_study(ieee9, params, {"G1": "ibr", "G2": "ibr", "G3": "ibr"}, ev, t_end=3.0, dt=50e-6, output_dt=1e-4)
    t = r.sim.t()
    before = t < 1.0
    for n in ("G1", "G2", "G3"):
        i = r.sim.inverter_alg(n, L.I_PU)
        assert np.abs(i[before] - i[0]).max() < 1e-3  # steady before the fault
        assert i.max() <= 1.05 * params[n].ibr.cascaded.i_max_pu
