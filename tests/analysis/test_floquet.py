"""The monodromy matrix of the step map against closed forms, and its bookkeeping.

A linear RLC circuit fed by a 60 Hz source: the trapezoidal rule is the bilinear
transform of the circuit's equations, so each natural frequency s of the circuit
(L s^2 + R s + 1/C = 0) becomes the one-step multiplier z = (1 + s h/2)/(1 - s h/2)
exactly, and the multipliers over M steps are z^M. The finite differences of the
compiled step map must give them to their own accuracy (1e-6 relative: the
rounding of the differences over the M steps, floquet.EPS).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from zigrid_cli.analysis import floquet as F
from zigrid_cli.analysis.modes import analyse
from zigrid_cli.errors import SimulationError
from zigrid_cli.events import LoadStepEvent
from zigrid_cli.network import NetworkBuilder
from zigrid_cli.solver import Simulation
from zigrid_cli.solver.study import prepare_study

R, L, C = 0.05, 1e-3, 20e-6  # ohm, H, F: a 1.1 kHz resonance decaying at R/2L = 25 /s


def rlc_sim(dt: float) -> Simulation:
    nb = NetworkBuilder(frequency_hz=60.0)
    n1, n2 = nb.add_node("n1"), nb.add_node("n2")
    nb.series_rl(n1, -1, R, 0.0, name="src", emf=100.0)
    nb.inductor(n1, n2, L, name="L")
    nb.capacitor(n2, -1, C, name="C")
    return Simulation(nb.build(), dt, t_max=1.0, vmax=1e9)


@pytest.mark.parametrize("dt", [50e-6, 20e-6])
def test_rlc_multipliers_are_the_bilinear_transform(dt):
    sim = rlc_sim(dt)
    mono = F.monodromy(sim)
    assert mono.cycles == 3 and mono.steps == round(0.05 / dt)
    # the source's R in series with L, then C to ground: L s^2 + R s + 1/C = 0
    s = np.roots([L, R, 1 / C])
    z = (1 + s * dt / 2) / (1 - s * dt / 2)
    want = np.sort_complex(z ** mono.steps)
    got = np.linalg.eigvals(mono.matrix)
    got = got[np.argsort(-np.abs(got))]
    # the rest are the zero multipliers of derived states, within the differences' noise
    assert np.all(np.abs(got[2:]) < 1e-6 * np.abs(want[0]))
    assert np.allclose(np.sort_complex(got[:2]), want, rtol=1e-6, atol=0), (got[:2], want)


def test_state_bookkeeping_is_exact(ieee9, ieee9_params):
    """Removing the overwritten, inert and held states changes no multiplier: the
    kept matrix's nonzero multipliers are those of the full one."""
    _, _, sim = prepare_study(ieee9, ieee9_params, {}, [], t_end=1.0, dt=50e-6, record_every=10**9)
    mono = F.monodromy(sim)
    sm = mono.step_map
    assert mono.removed > 0 and mono.matrix.shape[0] + mono.removed == sm.n
    # the full matrix again, by the same differences
    x1 = sm.run()
    full = np.empty((sm.n, sm.n))
    for j in range(sm.n):
        x = sm.x0.copy()
        x[j] += F.EPS * sm.scale[j]
        full[:, j] = (sm.run(x) - x1) / (F.EPS * sm.scale[j])
    sm.restore()
    big = lambda m: np.sort(np.abs(np.linalg.eigvals(m)))  # noqa: E731
    a, b = big(mono.matrix), big(full)
    b = b[b > 1e-6]
    a = a[a > 1e-6]
    # the removed states carry 0 and 1 only: the full matrix has the kept one's and ones
    extra = b.size - a.size
    assert extra >= 0
    ones = np.abs(b - 1.0) < 1e-6
    assert np.allclose(np.sort(np.concatenate([a, np.ones(extra)])), b, atol=1e-6)
    assert ones.sum() >= extra


def test_leaves_the_simulation_where_it_was(ieee9, ieee9_params):
    _, _, sim = prepare_study(ieee9, ieee9_params, {}, [], t_end=1.0, dt=50e-6, record_every=10**9)
    sim.advance_to(0.01)
    before = [a.copy() for a in F._all_arrays(sim)]
    t0 = sim.time
    analyse(sim, fmax=5.0)
    assert sim.time == t0
    assert all(np.array_equal(a, b) for a, b in zip(F._all_arrays(sim), before))


def test_refuses_a_state_that_is_not_steady(ieee9, ieee9_params):
    ev = [LoadStepEvent(0.01, 5, 0.2, 0.0, "ls5")]
    _, _, sim = prepare_study(ieee9, ieee9_params, {}, ev, t_end=1.0, dt=50e-6, record_every=10**9)
    sim.advance_to(0.01)
    sim.close("LOAD ls5")
    sim.advance_to(0.02)
    with pytest.raises(SimulationError, match="not in steady state at t = 0.02 s"):
        F.monodromy(sim)


def test_horizon_needs_whole_cycles_of_steps():
    assert F.horizon(rlc_sim(50e-6)) == (3, 1000)
    assert F.horizon(rlc_sim(1 / 60 / 400)) == (1, 400)
    with pytest.raises(SimulationError, match="no whole number of cycles"):
        F.horizon(rlc_sim(1 / 60 / 400 * math.pi))


def test_same_input_same_modes(ieee9, ieee9_params):
    out = []
    for _ in range(2):
        _, _, sim = prepare_study(ieee9, ieee9_params, {}, [], t_end=1.0, dt=50e-6, record_every=10**9)
        ms = analyse(sim, fmax=5.0)
        out.append((ms.multiplier.tobytes(), ms.exponent.tobytes(), ms.participation.tobytes()))
    assert out[0] == out[1]
