"""The switching converter in the IEEE 9-bus system (issue 9).

- Flat start of every mix with switching units: unit frequencies within 1e-3 Hz
  and one-cycle-average power within 0.5 % of the power flow over 1 s (the PWM
  ripple is expected, a drift is not).
- Parity with the averaged converter under the same control sampling (half the
  carrier period): the 3-IBR load step and 15 ms fault, unit frequency, one-cycle
  P and Q within 1 % of the unit's rating over the run, COI nadir within 0.01 Hz.
  The averaged model is the reference: on the same held references its volt-
  seconds per half carrier period are the switching bridge's exactly, so what is
  left is the ripple's effect.
"""

from __future__ import annotations

import copy

import numpy as np
import pytest

from zigrid_cli.grid.units import load_unit_params
from zigrid_cli.inverters import layout as L
from zigrid_cli.machines import layout as ML
from zigrid_cli.events import FaultEvent, LoadStepEvent
from zigrid_cli.solver.study import run_study
from zigrid_cli.solver.verdict import coi

DT = 5e-6
MIXES = {"3ibr": ("G1", "G2", "G3"), "2ibr1sg": ("G1", "G2"), "1ibr2sg": ("G1",)}


def _params(ieee9, model, sampling="half_carrier"):
    p = copy.deepcopy(load_unit_params(ieee9))
    for u in p.values():
        u.ibr.converter.model = model
        u.ibr.converter.control_sampling = sampling
    return p


def _cycle(sim, name, col):
    t = sim.t()
    e = sim.inverter_alg(name, col)
    k = int(round(1 / 60 / (t[2] - t[1])))
    return t[k:], (e[k:] - e[:-k]) * 60.0


@pytest.mark.parametrize("mix", list(MIXES))
def test_switching_mix_starts_flat(ieee9, ieee9_pf, mix):
    kinds = {u: "ibr" for u in MIXES[mix]}
    res = run_study(ieee9, _params(ieee9, "switching"), kinds, [], t_end=1.0, dt=DT, output_dt=1e-4)
    sim = res.sim
    assert sim.status == "running"
    for u in MIXES[mix]:
        f = sim.inverter_alg(u, L.FREQ_PU)
        assert np.max(np.abs(f - 1.0)) * 60 < 1e-3, u
        _, p = _cycle(sim, u, L.E_P)
        p0 = sim.inverter_alg(u, L.P)[0]
        assert np.max(np.abs(p - p0)) < 0.005, (u, np.max(np.abs(p - p0)))
    for m, u in enumerate(sim.units):
        assert np.max(np.abs(sim.rec.ux[: sim.n_rows, m, ML.OMEGA] - 1.0)) * 60 < 1e-3


EVENTS = {
    "loadstep": [LoadStepEvent(0.5, b, 0.3, 1e-4, name=f"s{b}") for b in (5, 6, 8)],
    "fault15ms": [FaultEvent(0.5, 0.015, 1e-6, "abcg", line="5-7", location=0.5, reclose_after=0.5)],
}


@pytest.mark.parametrize("event", list(EVENTS))
def test_parity_with_the_averaged_converter(ieee9, event):
    kinds = {u: "ibr" for u in MIXES["3ibr"]}
    out = {}
    for model in ("averaged", "switching"):
        res = run_study(ieee9, _params(ieee9, model), kinds, EVENTS[event], t_end=2.5, dt=DT, output_dt=1e-4)
        assert res.sim.status == "running"
        out[model] = res
    a, s = out["averaged"].sim, out["switching"].sim
    for u in MIXES["3ibr"]:
        fa, fs = a.inverter_alg(u, L.FREQ_PU), s.inverter_alg(u, L.FREQ_PU)
        assert np.max(np.abs(fa - fs)) * 60 < 0.01, u
        for col in (L.E_P, L.E_Q):
            _, xa = _cycle(a, u, col)
            _, xs = _cycle(s, u, col)
            assert np.max(np.abs(xa - xs)) < 0.01, (u, col, np.max(np.abs(xa - xs)))
    fa, _ = coi(a, ieee9)
    fs, _ = coi(s, ieee9)
    assert abs(np.nanmin(fa) - np.nanmin(fs)) < 0.01
