"""A bolted three-phase fault at bus 7 against a phasor short-circuit calculation.

The reference is an independent positive-sequence phasor solve written here with
numpy from the grid data: loads as constant admittances at their power-flow
voltage, units as their EMF behind X'd (Norton), and the fault resistance at bus 7.
"""

from __future__ import annotations

import numpy as np

from zigrid_cli.solver import Simulation
from zigrid_cli.solver.grid_network import FaultSpec, build_grid_network
from zigrid_cli.solver.measure import fundamental

R_FAULT = 1e-4  # pu: bolted for all practical purposes, and not zero so I_f = V_7 / R_f


def phasor_fault_current(grid, pf, sources, bus, r_fault):
    idx = grid.bus_index()
    n = len(grid.buses)
    Y = np.zeros((n, n), complex)
    J = np.zeros(n, complex)
    for ln in grid.lines:
        f, t = idx[ln.from_bus], idx[ln.to_bus]
        y = 1 / complex(ln.r_pu, ln.x_pu)
        Y[[f, t], [f, t]] += y + 0.5j * ln.b_pu
        Y[f, t] -= y
        Y[t, f] -= y
    for tr in grid.transformers:
        f, t = idx[tr.from_bus], idx[tr.to_bus]
        y = 1 / complex(tr.r_pu, tr.x_pu)
        Y[[f, t], [f, t]] += y
        Y[f, t] -= y
        Y[t, f] -= y
    for ld in grid.loads:
        v = pf.bus_v(ld.bus)
        Y[idx[ld.bus], idx[ld.bus]] += complex(ld.p_mw, -ld.q_mvar) / grid.s_base_mva / abs(v) ** 2
    for u in grid.units:
        z = complex(sources[u.name].r_pu, sources[u.name].x_pu)
        v = pf.bus_v(u.bus)
        e = v + z * np.conj(pf.unit_s[u.name] / v)
        Y[idx[u.bus], idx[u.bus]] += 1 / z
        J[idx[u.bus]] += e / z
    Y[idx[bus], idx[bus]] += 1 / r_fault
    v = np.linalg.solve(Y, J)
    return v[idx[bus]] / r_fault


def bolted_fault_run(grid, pf, sources, dt: float = 20e-6):
    """The EMT run of the bolted fault at bus 7 (on at 0.1 s, to 0.5 s), its
    fault-branch currents recorded."""
    net = build_grid_network(grid, pf, sources, faults=(FaultSpec("F7", "abcg", R_FAULT, bus=7),))
    sim = Simulation(net, dt, t_max=0.5, record_branches=["F7.a", "F7.b", "F7.c"])
    sim.advance_to(0.1)
    sim.close("F7")
    sim.advance_to(0.5)
    return sim


def test_bolted_fault_bus7(ieee9, ieee9_pf, ieee9_sources):
    sim = bolted_fault_run(ieee9, ieee9_pf, ieee9_sources)
    t = sim.t()
    late = t >= 0.3
    ref = abs(phasor_fault_current(ieee9, ieee9_pf, ieee9_sources, 7, R_FAULT))
    assert ref > 10  # the calculation is a real fault (about 13 pu here), not the load current
    for ph in "abc":
        i = sim.branch_i(f"F7.{ph}")[late]
        got = abs(fundamental(i, t[late], sim.omega))
        assert abs(got - ref) / ref < 0.01, (ph, got, ref)
    # Before the fault the fault branch carries nothing.
    assert np.all(sim.branch_i("F7.a")[t < 0.1] == 0.0)
