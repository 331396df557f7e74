"""Breakers: interruption at current zero, and no trapezoidal chatter after a chop."""

from __future__ import annotations

import math

import numpy as np

from zigrid_cli.components import Breaker, ConstantImpedanceLoad, VoltageSource
from zigrid_cli.network import NetworkBuilder
from zigrid_cli.solver import Simulation

F = 60.0
W = 2 * math.pi * F


def three_phase_feeder():
    """1 pu source behind X = 0.1 pu -> breaker -> load 0.5 + j0.5 pu (lagging)."""
    nb = NetworkBuilder(frequency_hz=F)
    b1, b2 = nb.add_bus(1), nb.add_bus(2)
    VoltageSource("S", 1, 1.0 + 0j, 0.0, 0.1).build(nb)
    Breaker("BRK", b1, b2).build(nb)
    ConstantImpedanceLoad("LD", 2, 0.5, 0.5, 1.0).build(nb)
    return nb.build()


def test_poles_open_at_their_current_zero():
    net = three_phase_feeder()
    dt = 20e-6
    sim = Simulation(net, dt, t_max=0.1, record_branches=["BRK.a", "BRK.b", "BRK.c"])
    t_order = 0.05
    sim.advance_to(t_order)
    sim.open("BRK")
    sim.advance_to(0.1)
    t = sim.t()
    peak = np.max(np.abs(sim.branch_i("BRK.a")))
    opened = []
    for ph in "abc":
        i = sim.branch_i(f"BRK.{ph}")
        after = np.flatnonzero((t > t_order) & (i == 0.0))
        assert after.size, ph
        k = after[0]
        t_open = t[k]
        opened.append(t_open)
        # Opens within half a cycle (plus one step) of the order...
        assert t_open <= t_order + 0.5 / F + dt + 1e-12, ph
        # ... at the first zero crossing: one sign until the step that crossed,
        seg = i[(t >= t_order) & (t < t_open)]
        assert np.all(np.sign(seg[:-1]) == np.sign(seg[0])), ph
        assert np.sign(seg[-1]) != np.sign(seg[0]), ph
        # ... chopping at most one step's worth of current (w I dt),
        assert abs(i[k - 1]) <= W * peak * dt * 1.01, ph
        # ... and stays open.
        assert np.all(i[k:] == 0.0), ph
    # The three poles open at different instants (staggered by about 1/6 cycle).
    gaps = np.diff(sorted(opened))
    assert np.all(gaps > 0.1 / F), opened
    assert len([e for e in sim.events if "pole open at current zero" in e[1]]) == 3


def chopped_inductor(damp: bool, immediate: bool = True):
    """Source - R - L - breaker to ground; the breaker chops the inductor current:
    all of it (immediate, at the peak) or what is left at the step after its zero."""
    nb = NetworkBuilder(frequency_hz=F)
    n1, n2 = nb.add_node("n1"), nb.add_node("n2")
    nb.series_rl(n1, -1, 0.01, 0.0, name="src", emf=1.0 + 0j)
    kl = nb.inductor(n1, n2, 0.1 / W, name="L")
    nb.switch(n2, -1, 1e-6, True, "BRK", name="BRK.a")
    dt = 50e-6
    sim = Simulation(nb.build(), dt, t_max=0.1, record_branches=["L"], damp_switching=damp)
    # Open at the current peak, immediately (an ideal chop).
    sim.advance_to(1.0 / F + 0.25 / F)
    i0, _ = sim.branch_state(kl)
    sim.open("BRK", immediate=immediate)
    sim.advance_to(0.1)
    t_open = next(t for t, what in sim.events if "open" in what and "order" not in what)
    if not immediate:
        i0 = sim.branch_i("L")[np.flatnonzero(sim.t() < t_open)[-1] + 1]
    t = sim.t()
    v_l = sim.node_v("n1") - sim.node_v("n2")
    return v_l[t > t_open + 1.5 * dt], i0, dt


def test_chatter_after_chop_without_damping():
    """Trapezoidal rule alone: the inductor voltage flips sign every step, undamped.

    After the chop the current is zero for good, so the true inductor voltage is
    zero; the trapezoidal rule instead keeps +-(2L/dt) i0 forever.
    """
    v, i0, dt = chopped_inductor(damp=False)
    kick = 2 * (0.1 / W) / dt * abs(i0)
    assert np.all(np.abs(v) > 0.9 * kick)
    assert np.all(np.sign(v[1:]) == -np.sign(v[:-1]))


def test_no_chatter_with_critical_damping_adjustment():
    v, i0, dt = chopped_inductor(damp=True)
    kick = 2 * (0.1 / W) / dt * abs(i0)
    assert kick > 10
    assert np.max(np.abs(v)) < 1e-9 * kick


def test_chatter_after_current_zero_opening():
    """The default opening chops only what is left one step past the zero; without
    the damping that small chop still rings undamped, with it the voltage is 0."""
    v, i_chop, dt = chopped_inductor(damp=False, immediate=False)
    kick = 2 * (0.1 / W) / dt * abs(i_chop)
    assert 0 < abs(i_chop) < W * 10.0 * dt * 1.01  # at most w I dt of a 10 pu current
    assert np.all(np.abs(v) > 0.9 * kick) and np.all(np.sign(v[1:]) == -np.sign(v[:-1]))
    v, i_chop, dt = chopped_inductor(damp=True, immediate=False)
    assert np.max(np.abs(v)) < 1e-9 * 2 * (0.1 / W) / dt * abs(i_chop)


def test_reclose_restores_steady_state():
    """Open, then close again: the feeder returns to the same periodic steady state."""
    net = three_phase_feeder()
    dt = 20e-6
    sim = Simulation(net, dt, t_max=1.0, record_branches=["BRK.a"])
    sim.advance_to(0.1)
    ref = sim.branch_i("BRK.a")[-int(round(1 / F / dt)):].copy()
    sim.open("BRK")
    sim.advance_to(0.2)
    sim.close("BRK")
    sim.advance_to(1.0)
    late = sim.branch_i("BRK.a")[-ref.size:]
    # Whole cycles later, the same samples (to the decay of the reclosing transient).
    assert np.max(np.abs(late - ref)) < 1e-3 * np.max(np.abs(ref))
