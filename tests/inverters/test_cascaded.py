"""Cascaded inner control (``inverters/inner/cascaded.py``).

- Its loops against their discrete-time linear model
  (``zigrid_cli.analysis.inner_loops``, written separately from the kernel): for the
  default gains the model's poles are all stable and a small disturbance dies out
  in the EMT; for full output-current feed-forward with a weak voltage PI
  (k_ff = 1, k_pv = 0.1) the model has a growing mode and the EMT grows too, at a
  rate of the same order. System: test_smib_small_signal.py's one inverter against
  a stiff bus (the model lumps its transformer, line and source; it has no loads).
- Issue 5: during the 300 ms three-phase-to-ground fault on line 5-7 with three
  inverters no phase current of a unit's bridge exceeds I_max by more than 5 %
  (checked at every step), the grid survives, and the outer voltage PI does not
  wind up: after clearing ξ stays within 0.1 pu of its pre-fault value and the
  terminal voltage under 1.1 pu (without the hold after the limit releases, ξ
  reaches 1.32 and the voltage 1.14 pu).
- Every fault type (ag, bc, bcg, abcg; 300 ms on line 5-7): no phase current of a
  unit's bridge exceeds 1.05 I_max at any step, the limit is reached, and the grid
  survives. The limit on the instantaneous dq vector bounds each phase of the
  reference, negative sequence included; what took the phases to 1.09 I_max in the
  ag fault (1.07 in bcg) was the zero-sequence current that the bridge's one-step-
  late floating neutral leaked (0.09 I_max, with |i_αβ| at 1.005 I_max), which the
  cascaded units now feed back (inner/cascaded.py): measured 1.009, 0.996, 1.018,
  1.003 I_max in ag, bc, bcg, abcg, and |i_0| ≤ 0.017 I_max.
"""

from __future__ import annotations

import copy

import numpy as np
import pytest

from tests.inverters.test_smib_small_signal import GRID, XINF
from zigrid_cli.analysis.inner_loops import poles, worst_pole
from zigrid_cli.grid.units import SourceParams, UnitParams
from zigrid_cli.inverters import layout as L
from zigrid_cli.inverters.controls.dynamic_vsg import DynamicVsgParams
from zigrid_cli.inverters.inner.cascaded import CascadedParams
from zigrid_cli.inverters.unit import IbrParams
from zigrid_cli.events import FaultEvent, LoadStepEvent
from zigrid_cli.solver.study import run_study

UNSTABLE = dict(kp_v=0.1, ki_v=10.0, k_ff=1.0)


def gains(c: CascadedParams) -> dict:
    return dict(kp_v=c.kp_v, ki_v=c.ki_v, kp_i=c.kp_i, ki_i=c.ki_i, k_ff=c.k_ff)


def emt_envelope(c: CascadedParams, step_pu: float, from_end: bool) -> tuple[np.ndarray, np.ndarray]:
    """Peak |Δi_d| over successive 20 ms windows after a load step at 0.05 s, Δ from the
    value at the end (a settling run) or at the start (a growing one)."""
    # α_min = 0: the outer law holds its angle, so the loops are what moves (the
    # linear model they are checked against has no outer loop)
    ib = IbrParams(p_max_mw=100.0, q_max_mvar=100.0, inner="cascaded", cascaded=c,
                   control=DynamicVsgParams(alpha_min=0.0))
    params = {"G1": UnitParams(rating_mva=100.0, source=SourceParams(x_pu=0.1), ibr=ib),
              "INF": UnitParams(rating_mva=1e4, source=SourceParams(x_pu=XINF))}
    r = run_study(GRID, params, {"G1": "ibr", "INF": "source"}, [LoadStepEvent(0.05, 2, step_pu, 0.0, "s")],
                  t_end=0.6, dt=50e-6, output_dt=50e-6)
    t, idd = r.sim.t(), r.sim.inverter_alg("G1", L.ID)
    dev = np.abs(idd - (idd[-1] if from_end else idd[0]))
    mids = np.arange(0.06, 0.59, 0.02)
    return mids, np.array([dev[(t >= a - 0.01) & (t < a + 0.01)].max() for a in mids])


def test_default_gains_are_stable_in_the_model_and_the_emt():
    c = CascadedParams()
    assert worst_pole(**gains(c)).real < -2.0
    mids, env = emt_envelope(c, 0.02, True)  # 2 MW
    late = env[mids > 0.5]
    assert late.max() < 0.05 * env[:5].max()


def test_an_unstable_setting_grows_in_both():
    c = CascadedParams(**UNSTABLE)
    p = poles(**gains(c))
    rate = p.real.max()
    assert rate > 10.0
    mids, env = emt_envelope(c, 1e-6, False)  # 100 W: small, so that it stays linear for a while
    big = np.flatnonzero(env > 0.1)
    n = big[0] if big.size else env.size  # the linear part, before the limiter and the outer loops take over
    assert n >= 5, env
    slope = np.polyfit(mids[:n], np.log(env[:n]), 1)[0]  # measured 49 /s against the model's 41 /s
    assert 0.75 * rate < slope < 1.5 * rate, (slope, rate)


def fault_run(ieee9, ieee9_params, phases):
    params = copy.deepcopy(ieee9_params)
    for n in ("G1", "G2", "G3"):
        params[n].ibr.inner = "cascaded"
    ev = [FaultEvent(at=1.0, duration=0.3, r_pu=0.01 / 529.0, line="5-7", location=0.5, phases=phases, reclose_after=0.5)]
    r = run_study(ieee9, params, {"G1": "ibr", "G2": "ibr", "G3": "ibr"}, ev, t_end=4.0, dt=50e-6, output_dt=50e-6)
    return params, r


def test_current_within_limit_during_300ms_fault(ieee9, ieee9_params):
    params, r = fault_run(ieee9, ieee9_params, "abcg")
    t = r.sim.t()
    for n in ("G1", "G2", "G3"):
        i = r.sim.inverter_alg(n, L.I_PU)  # |i_αβ|
        iph = r.sim.inverter_alg(n, L.I_PH)  # the largest phase current, every step
        i_max = params[n].ibr.current_limit.i_max_pu
        assert np.abs(i[t < 1.0] - i[0]).max() < 1e-6  # steady before the fault
        assert i[(t > 1.0) & (t < 1.3)].max() > i_max  # the fault does push it to the limit ...
        assert iph.max() <= 1.05 * i_max, (n, iph.max())  # ... which holds (measured: 1.003 I_max at most)
        xi, vf = r.sim.inverter_state(n, L.XI), r.sim.inverter_state(n, L.VF)
        assert xi.max() - xi[0] < 0.1, (n, xi.max())  # no windup of the outer voltage PI (1.085 at most)
        assert vf[t > 1.3].max() < 1.1, (n, vf[t > 1.3].max())  # 1.07 at most
    assert r.verdict.survived, r.verdict.reason


@pytest.mark.parametrize("phases", ["ag", "bc", "bcg", "abcg"])
def test_phase_currents_within_limit_in_every_fault_type(ieee9, ieee9_params, phases):
    params, r = fault_run(ieee9, ieee9_params, phases)
    t = r.sim.t()
    fault = (t > 1.0) & (t < 1.3)
    for n in ("G1", "G2", "G3"):
        i_max = params[n].ibr.current_limit.i_max_pu
        assert r.sim.inverter_alg(n, L.LIMITED)[fault].max() == 1.0, n  # the fault pushes it to the limit ...
        iph = r.sim.inverter_alg(n, L.I_PH)  # the largest phase current, every step
        assert iph.max() <= 1.05 * i_max, (n, iph.max() / i_max)  # ... which holds (1.018 I_max at most, bcg)
        # the bridge's zero sequence, fed back: 0.09 I_max with the plain lagged neutral (ag)
        i0 = np.abs(r.sim.inverter_alg(n, L.I0))
        assert i0.max() <= 0.02 * i_max, (n, i0.max() / i_max)  # 0.017 I_max at most (ag)
    assert r.verdict.survived, r.verdict.reason
