"""The virtual inertia of the dynamic VSG really is dynamic (issue 5): in the 9-bus
system with three inverters, +90 MW of load (30 MW at each of buses 5, 6, 8) drives
unit 3 (85 of 100 MW) past its limit; its α, hence 2H = τ_ω/α and D = 1/α, leaves
α_min and stays within [α_min, α_max], while the units that stayed inside their
limits never leave α_min. In steady state:

- α_min = 0 (isochronous units, the grid returns to 60 Hz): unit 3 is back inside
  its limit and at α_min;
- α_min = 0.005 (droop-like sharing, the grid settles below 60 Hz: a lasting
  deficit): unit 3 stays on its limit (within 1 %) with α a little above α_min,
  γ > 0 the small excess that holds it there.

Checked against the control's own definition only where it is a bound (α_min,
α_max); the event's outcome — unit 3 pushed past P_max and back inside — is read
from the simulated power.
"""

from __future__ import annotations

import copy

import numpy as np
import pytest

from zigrid_cli.inverters import layout as L
from zigrid_cli.inverters.controls.dynamic_vsg import DynamicVsgParams
from zigrid_cli.events import LoadStepEvent
from zigrid_cli.solver.study import run_study


@pytest.mark.parametrize("alpha_min,ends_on_limit", [(0.0, False), (0.005, True)])
def test_alpha_moves_between_its_bounds(ieee9, ieee9_params, alpha_min, ends_on_limit):
    params = copy.deepcopy(ieee9_params)
    ctrl = DynamicVsgParams(alpha_min=alpha_min)
    for n in ("G1", "G2", "G3"):
        params[n].ibr.control = ctrl
    ev = [LoadStepEvent(1.0, b, 0.3, 0.0001, f"ls{b}") for b in (5, 6, 8)]
    r = run_study(ieee9, params, {"G1": "ibr", "G2": "ibr", "G3": "ibr"}, ev, t_end=10.0, dt=50e-6, output_dt=5e-3)
    t = r.sim.t()
    a3 = r.sim.inverter_alg("G3", L.ALPHA)
    p3 = r.sim.inverter_alg("G3", L.P)
    before, end = t < 1.0, t > 9.0
    g3 = r.sim.inverter_state("G3", L.GAMMA)
    assert p3.max() > 1.03  # the step drives unit 3 past its limit
    assert np.all(a3[before] == alpha_min)
    assert alpha_min + 0.1 * (ctrl.alpha_max - alpha_min) < a3.max() <= ctrl.alpha_max
    if ends_on_limit:
        assert np.all(np.abs(p3[end] - 1.0) < 0.01)
        assert np.all(a3[end] - alpha_min < 0.1 * (a3.max() - alpha_min))
        assert np.all(g3[end] > 0)  # held there by a small excess (the grid runs below 60 Hz)
    else:
        assert np.all(p3[end] <= 1.0 + 1e-3)
        assert np.all(np.abs(a3[end] - alpha_min) < 1e-6)
    for n in ("G1", "G2"):
        assert np.all(r.sim.inverter_alg(n, L.ALPHA) == alpha_min)


def test_default_alpha_min_holds_a_unit_on_its_limit(ieee9, ieee9_params):
    """The default α_min (0.005, the paper's finite inertia and damping): 120 MW of
    new load at buses 6 and 8 asks unit 3 (85 of 100 MW) for more than its P_max;
    it settles on P_max within 1 % and the other two share the rest. With α_min = 0
    nothing restores unit 3's angle once its share is pushed back inside the limit
    (it was found ending near 65 MW)."""
    params = copy.deepcopy(ieee9_params)
    for n in ("G1", "G2", "G3"):
        params[n].ibr.control = DynamicVsgParams()
    assert params["G3"].ibr.control.alpha_min > 0
    ev = [LoadStepEvent(1.0, b, 0.6, 0.0001, f"ls{b}") for b in (6, 8)]
    r = run_study(ieee9, params, {"G1": "ibr", "G2": "ibr", "G3": "ibr"}, ev, t_end=10.0, dt=50e-6, output_dt=5e-3)
    t = r.sim.t()
    end, before = t > 9.0, t < 1.0
    p = {n: r.sim.inverter_alg(n, L.P) for n in ("G1", "G2", "G3")}
    assert np.all(np.abs(p["G3"][end] - 1.0) < 0.01)
    for n in ("G1", "G2"):
        assert p[n][end].mean() > p[n][before].mean() + 0.05  # the others take the rest


def test_the_control_frame_stays_on_the_exact_angle(ieee9, ieee9_params):
    # a load step moves the units' angles; the control frame's cos and sin are turned
    # between exact evaluations (network/frames.py): after 2 s they match
    # cos(w_b t + θ_set) of the angle they were last turned to
    ev = [LoadStepEvent(0.2, 5, 0.3, 0.0001, "ls5")]
    r = run_study(ieee9, ieee9_params, {"G1": "ibr", "G2": "ibr", "G3": "ibr"}, ev, t_end=2.0, dt=20e-6)
    B = r.sim.iv.B
    for m in range(B.shape[0]):
        assert abs(B[m, L.TH_T] - r.sim.time) < 1e-9 and B[m, L.TH_A] == B[m, L.THSET]  # the last step's frame
        th = r.sim.omega * B[m, L.TH_T] + B[m, L.TH_A]
        assert B[m, L.TH_N] < 256  # the last frame was turned, not taken exactly
        assert abs(B[m, L.COS_T] - np.cos(th)) < 1e-12
        assert abs(B[m, L.SIN_T] - np.sin(th)) < 1e-12
