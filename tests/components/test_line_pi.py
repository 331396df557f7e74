"""A pi line in steady state against its analog phasor solution.

Source (1 pu behind a small R) -> 230 kV line 5-7 of the 9-bus data -> a load. The
reference is the pi circuit solved as phasors by hand (series Z, B/2 at each end),
independent of the EMT code; the run starts de-energised and the transient decays.
"""

from __future__ import annotations

import numpy as np

from zigrid_cli.components import ConstantImpedanceLoad, LinePi, VoltageSource
from zigrid_cli.network import NetworkBuilder
from zigrid_cli.solver import Simulation
from zigrid_cli.solver.measure import fundamental

R, X, B = 0.0320, 0.1610, 0.306
RS = 0.05
P, Q = 0.8, 0.3


def test_pi_line_steady_state():
    nb = NetworkBuilder(frequency_hz=60.0)
    nb.add_bus(1)
    nb.add_bus(2)
    VoltageSource("S", 1, 1.0 + 0j, RS, 0.0).build(nb)
    LinePi("L12", 1, 2, R, X, B).build(nb)
    ConstantImpedanceLoad("LD", 2, P, Q, 1.0).build(nb)
    dt = 10e-6
    sim = Simulation(nb.build(), dt, t_max=0.6, start="zero")
    sim.advance_to(0.6)
    t = sim.t()
    late = t >= 0.5

    # Phasor solution: nodal equations of the two buses.
    z = complex(R, X)
    y_load = complex(P, -Q)  # at 1 pu: S = V^2 conj(Y)
    Y = np.array(
        [[1 / RS + 1 / z + 0.5j * B, -1 / z], [-1 / z, 1 / z + 0.5j * B + y_load]]
    )
    v1, v2 = np.linalg.solve(Y, np.array([1.0 / RS, 0.0]))
    for bus, ref in ((1, v1), (2, v2)):
        for p, ph in enumerate("abc"):
            got = fundamental(sim.bus_v(bus)[late, p], t[late], sim.omega)
            want = ref * np.exp(-2j * np.pi / 3 * p)
            assert abs(got - want) < 1e-4, (bus, ph, got, want)


def test_split_line_matches_whole_line():
    """Cutting a line into sections at 0.3 changes nothing at its ends (pi sections
    in cascade differ from one pi by O((beta l)^2); 1e-3 pu for this short line)."""
    res = []
    for split in ((), (0.3,)):
        nb = NetworkBuilder(frequency_hz=60.0)
        nb.add_bus(1)
        nb.add_bus(2)
        VoltageSource("S", 1, 1.0 + 0j, RS, 0.0).build(nb)
        LinePi("L12", 1, 2, R, X, B, split_at=split).build(nb)
        ConstantImpedanceLoad("LD", 2, P, Q, 1.0).build(nb)
        sim = Simulation(nb.build(), 20e-6, t_max=0.02)
        sim.advance_to(0.02)
        res.append(sim.bus_v(2))
    assert np.max(np.abs(res[0] - res[1])) < 1e-3
