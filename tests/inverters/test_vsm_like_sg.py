"""A fixed VSM with the inertia of the synchronous unit it replaces responds to a
load step like that unit (issue 5: nadir within 0.05 Hz).

9-bus system, +30 MW at each of buses 5, 6, 8: (a) three SG, G1 without its
governor; (b) G1 replaced by an inverter with the ``vsm`` control, H = 23.64 s on
100 MVA = 15.76 s on its 150 MW rating, D = 0 (the SG's D). G2 and G3 (SG with
governors) carry the primary response in both. The two are different models (a
sixth-order machine with exciter and damper windings, an inverter with a voltage
PI) sharing only the swing equation, which sets the nadir.
"""

from __future__ import annotations

import copy


from zigrid_cli.inverters.controls.vsm import VsmParams
from zigrid_cli.events import LoadStepEvent
from zigrid_cli.solver.study import run_study
from zigrid_cli.solver.verdict import coi


def test_vsm_nadir_like_the_sg(ieee9, ieee9_params):
    ev = [LoadStepEvent(1.0, b, 0.3, 0.0001, f"ls{b}") for b in (5, 6, 8)]
    sg = copy.deepcopy(ieee9_params)
    sg["G1"].sg.governor = None
    r_sg = run_study(ieee9, sg, {}, ev, t_end=8.0, dt=50e-6, output_dt=2e-3)
    vsm = copy.deepcopy(ieee9_params)
    vsm["G1"].ibr.control = VsmParams(h_s=23.64 * 100.0 / 150.0, d_pu=0.0)
    r_vsm = run_study(ieee9, vsm, {"G1": "ibr"}, ev, t_end=8.0, dt=50e-6, output_dt=2e-3)
    f_sg, _ = coi(r_sg.sim, ieee9)
    f_vsm, _ = coi(r_vsm.sim, ieee9)
    assert 60.0 - f_sg.min() > 1.0  # a deep dip: no governor on the big unit
    assert abs(f_sg.min() - f_vsm.min()) < 0.05
    # both keep synchronism (the VSM without a damper winding swings with less damping:
    # its verdict may call that mode poorly damped, which is not what is compared here)
    assert r_sg.verdict.first_slip is None and r_vsm.verdict.first_slip is None
