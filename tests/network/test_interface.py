"""The substep interface link (network/interface.py, solver/substep.py) in closed form.

A step E behind R1 at the main side, the link (an inductance L as a lossless line of
travel time one main step h, Z_c = L/h), a resistor R2 at the substep side, started
de-energised (frequency 0: the EMF is a DC step at t = 0):

- against the lattice diagram of the line the link is: the wave E Z_c/(R1 + Z_c) leaves
  the main end at 0 and is reflected with (R2 - Z_c)/(R2 + Z_c) and (R1 - Z_c)/(R1 + Z_c)
  at the ends, so v2(t) = V+ (1 + G2) sum_n (G1 G2)^n u(t - (2n+1) h). The main end
  runs at h, the substep end at h/k and reads the main end's values one travel time
  back interpolated between its steps: at the main steps the two agree exactly;
- against the inductance it replaces, i(t) = E/(R1+R2) (1 - exp(-t/T)), T = L/(R1+R2):
  the link adds its travel time, so the error is first order in h/T (halves with h);
- energy: what the source delivers less what the resistors take is what the line
  holds, 1/2 L I^2 + 1/2 C V^2 with C = h^2/L (the capacitance it implies).
"""

from __future__ import annotations

import numpy as np
import pytest

from zigrid_cli.network.builder import GROUND, NetworkBuilder
from zigrid_cli.network.interface import InterfaceLink
from zigrid_cli.solver.simulation import Simulation

L, R1, R2, E = 1e-3, 0.5, 0.5, 1.0
T = L / (R1 + R2)


def _run(h: float, k: int, t_end: float = 20e-3) -> Simulation:
    nb = NetworkBuilder(frequency_hz=0.0)
    m = nb.add_node("m")
    s = nb.add_node("k")
    nb.series_rl(m, GROUND, R1, 0.0, name="src", emf=complex(E, 0.0))
    nb.interface_link(InterfaceLink("link", s, m, 1.0, 1.0, L / h, 0.0, h))
    nb.resistor(s, GROUND, R2, name="load")
    sim = Simulation(nb.build(), h, t_max=t_end, start="zero", record_branches=["src", "load"],
                     substep_nodes=(k, [s]))
    sim.advance_to(t_end)
    assert sim.status == "running"
    return sim


def _lattice(t: np.ndarray, h: float) -> np.ndarray:
    zc = L / h
    vp = E * zc / (R1 + zc)
    g1, g2 = (R1 - zc) / (R1 + zc), (R2 - zc) / (R2 + zc)
    n_max = int(t[-1] / (2 * h)) + 2
    v2 = np.zeros_like(t)
    for n in range(n_max):
        # the source is on from the first step's end, h (a de-energised start: its EMF is 0 at
        # t = 0), so the wave leaves at h and arrives at (2n+2) h
        v2 += vp * (1 + g2) * (g1 * g2) ** n * (t >= (2 * n + 2) * h - 1e-3 * h)
    return v2 / R2


@pytest.mark.parametrize("k", [1, 5, 25])
def test_link_is_the_lattice_diagram_at_the_main_steps(k):
    h = 50e-6
    sim = _run(h, k)
    t, i2 = sim.t(), sim.branch_i("load")
    assert np.max(np.abs(i2 - _lattice(t, h))) < 1e-12


def test_link_against_the_inductance_it_replaces():
    errs = []
    for h in (50e-6, 25e-6):
        sim = _run(h, 5)
        t, i2 = sim.t(), sim.branch_i("load")
        exact = E / (R1 + R2) * (1 - np.exp(-t / T))
        errs.append(np.max(np.abs(i2 - exact)))
        assert errs[-1] < h / T * E / (R1 + R2)  # one travel time's delay on a curve of slope 1/T at most
        assert abs(i2[-1] - E / (R1 + R2)) < 1e-8  # the same final current
    assert errs[1] / errs[0] == pytest.approx(0.5, abs=0.02)  # first order in h


@pytest.mark.parametrize("k", [1, 25])
def test_energy_across_the_link(k):
    h = 50e-6
    sim = _run(h, k)
    t = sim.t()
    i1 = -sim.branch_i("src")  # delivered by the source branch (its current runs from m to ground)
    i2 = sim.branch_i("load")
    v1 = E - R1 * i1
    p_in = E * i1
    p_r = R1 * i1**2 + R2 * i2**2
    w = np.concatenate([[0.0], np.cumsum(0.5 * np.diff(t) * (p_in - p_r)[1:] + 0.5 * np.diff(t) * (p_in - p_r)[:-1])])
    c = h**2 / L
    held = 0.5 * L * i2[-1] ** 2 + 0.5 * c * (0.5 * (v1[-1] + R2 * i2[-1])) ** 2
    assert w[-1] == pytest.approx(held, rel=2e-3)
