"""Why the voltage PI's proportional gain is c_P = 0.2 (docs/vsg-tuning.md item 6):
in the 9-bus system with three inverters, after +90 MW of load, c_P = 0.5 lets an
oscillation of about 1.4 kHz grow until the units' power swings by more than their
rating; with the default the units settle. Both at Δt = 50 µs (the growth does not
depend on the step: 20 µs grows as well, checked by hand)."""

from __future__ import annotations

import copy

import numpy as np
import pytest

from zigrid_cli.inverters import layout as L
from zigrid_cli.events import LoadStepEvent
from zigrid_cli.solver.study import run_study


@pytest.mark.parametrize("c_p,grows", [(None, False), (0.5, True)])
def test_proportional_gain(ieee9, ieee9_params, c_p, grows):
    params = copy.deepcopy(ieee9_params)
    if c_p is not None:
        for n in ("G1", "G2", "G3"):
            params[n].ibr.c_p = c_p
    ev = [LoadStepEvent(1.0, b, 0.3, 0.0001, f"ls{b}") for b in (5, 6, 8)]
    r = run_study(ieee9, params, {"G1": "ibr", "G2": "ibr", "G3": "ibr"}, ev, t_end=4.0, dt=50e-6, output_dt=50e-6)
    t = r.sim.t()
    # the swing above 100 Hz (the power less its 5 ms moving mean), pu of each rating:
    # the electromechanical settling after the step is not what is judged here
    k = np.ones(100) / 100

    w = (t > 3.0) & (t < 3.99)  # clear of the convolution's edge

    def hf(p):
        return p[w] - np.convolve(p, k, mode="same")[w]

    swing = max(np.ptp(hf(r.sim.inverter_alg(n, L.P))) for n in ("G1", "G2", "G3"))
    if grows:
        assert swing > 1.0
    else:
        assert swing < 0.01
