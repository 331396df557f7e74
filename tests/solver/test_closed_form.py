"""The time loop against closed-form solutions of small circuits.

Steps are 1/100 of the shortest time scale of each circuit (its time constant, and
for a 60 Hz source also 1/w); errors are relative to the peak of the response.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from zigrid_cli.network import NetworkBuilder
from zigrid_cli.solver import Simulation


def rl_energisation(dt: float, freq: float, phi: float, R=2.0, L=0.05, E=100.0):
    """EMF E cos(w t + phi) switched at t = 0 onto series R-L (SI units)."""
    nb = NetworkBuilder(frequency_hz=freq)
    n = nb.add_node("n")
    nb.series_rl(n, -1, R, 0.0, name="src", emf=E * np.exp(1j * phi))
    nb.inductor(n, -1, L, name="L")
    tau = L / R
    t_end = 5 * tau
    sim = Simulation(nb.build(), dt, t_max=t_end, start="zero", record_branches=["L"], vmax=1e9)
    sim.advance_to(t_end)
    t = sim.t()
    w = 2 * math.pi * freq
    Z, psi = math.hypot(R, w * L), math.atan2(w * L, R)
    exact = E / Z * (np.cos(w * t + phi - psi) - math.cos(phi - psi) * np.exp(-t / tau))
    return np.max(np.abs(sim.branch_i("L") - exact)) / np.max(np.abs(exact))


def test_rl_dc_energisation():
    tau = 0.05 / 2.0
    assert rl_energisation(tau / 100, 0.0, 0.0) < 1e-3


@pytest.mark.parametrize("phi", [0.0, -math.pi / 2, 0.3, 2.0])
def test_rl_ac_energisation(phi):
    # Switching at voltage zero (phi = -pi/2) gives the full DC offset.
    tau, w = 0.05 / 2.0, 2 * math.pi * 60
    assert rl_energisation(min(tau, 1 / w) / 100, 60.0, phi) < 1e-3


def rlc_ringing(dt: float, R=1.0, L=1e-3, C=10e-6, V0=1.0):
    """Capacitor charged to V0 discharging through series R-L: underdamped ringing."""
    nb = NetworkBuilder(frequency_hz=0.0)
    n1, n2 = nb.add_node("n1"), nb.add_node("n2")
    kc = nb.capacitor(n1, -1, C, name="C")
    nb.resistor(n1, n2, R, name="R")
    kl = nb.inductor(n2, -1, L, name="L")
    alpha = R / (2 * L)
    wd = math.sqrt(1 / (L * C) - alpha**2)
    t_end = 5 / alpha
    sim = Simulation(nb.build(), dt, t_max=t_end, start="zero", record_branches=["L"], vmax=1e9, damp_switching=False)
    # Consistent initial state: capacitor at V0, no current, so no drop on R and the
    # whole V0 across the inductor (the trapezoidal history needs both).
    sim.set_branch_state(kc, 0.0, V0)
    sim.set_branch_state(kl, 0.0, V0)
    sim.v[n1] = sim.v[n2] = V0
    sim.advance_to(t_end)
    t = sim.t()[1:]
    exact = V0 / (wd * L) * np.exp(-alpha * t) * np.sin(wd * t)
    return np.max(np.abs(sim.branch_i("L")[1:] - exact)) / np.max(np.abs(exact)), alpha, wd


def test_rlc_ringing():
    _, alpha, wd = rlc_ringing(1e-6)
    dt = min(1 / alpha, 1 / wd) / 100
    err, _, _ = rlc_ringing(dt)
    assert err < 1e-3


@pytest.mark.parametrize("case", ["rl_ac", "rlc"])
def test_second_order_convergence(case):
    """Halving the step divides the error by 4 (trapezoidal rule, damped start included)."""
    if case == "rl_ac":
        base = min(0.025, 1 / (2 * math.pi * 60)) / 25
        errs = [rl_energisation(base / 2**k, 60.0, -math.pi / 2) for k in range(4)]
    else:
        _, alpha, wd = rlc_ringing(1e-6)
        base = min(1 / alpha, 1 / wd) / 25
        errs = [rlc_ringing(base / 2**k)[0] for k in range(4)]
    orders = [math.log2(a / b) for a, b in zip(errs, errs[1:])]
    assert all(1.8 < p < 2.2 for p in orders), orders
