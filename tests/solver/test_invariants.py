"""Invariants of the solution: Kirchhoff's current law, energy balance, determinism,
and parity between the compiled kernel and the same code run as plain Python."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np

from zigrid_cli.solver import Simulation
from zigrid_cli.solver.grid_network import FaultSpec, build_grid_network


def all_branches(net):
    return [n for n in net.branch_names]


def kcl_residual(grid, pf, sources) -> tuple[float, float]:
    """(largest KCL residual over nodes and steps, largest branch current) of the
    9-bus network through a b-c-ground fault at bus 5, on at 20 ms, off at 50 ms."""
    net = build_grid_network(grid, pf, sources, faults=(FaultSpec("F", "bcg", 0.01, bus=5),))
    sim = Simulation(net, 50e-6, t_max=0.1, record_branches=all_branches(net))
    sim.advance_to(0.02)
    sim.close("F")
    sim.advance_to(0.05)
    sim.open("F", immediate=True)
    sim.advance_to(0.1)
    i = sim.rec.i[: sim.n_rows]
    resid = np.zeros((sim.n_rows, net.n_nodes))
    for k in range(net.n_branches):
        if net.f[k] >= 0:
            resid[:, net.f[k]] += net.wf[k] * i[:, k]
        if net.t[k] >= 0:
            resid[:, net.t[k]] += net.wt[k] * i[:, k]
    return float(np.max(np.abs(resid))), float(np.max(np.abs(i)))


def test_kcl_at_every_node_through_a_fault(ieee9, ieee9_pf, ieee9_sources):
    """Sum of branch currents leaving each node is zero at every step, also while a
    fault is on and after it is removed (weights included: w_f i leaves f)."""
    resid, scale = kcl_residual(ieee9, ieee9_pf, ieee9_sources)
    assert scale > 5  # the fault current is there
    assert resid < 1e-9 * scale


def test_energy_balance_over_a_cycle(ieee9, ieee9_pf, ieee9_sources):
    """Over whole cycles in steady state the energy the EMFs deliver (-e i, i flowing
    from the bus into the source) equals the energy dissipated in the resistances:
    the energy stored in the inductors and capacitors returns to its value."""
    net = build_grid_network(ieee9, ieee9_pf, ieee9_sources)
    dt = 20e-6
    sim = Simulation(net, dt, t_max=0.1, record_branches=all_branches(net))
    sim.advance_to(0.1)
    t = sim.t()
    i = sim.rec.i[: sim.n_rows]
    v = np.column_stack([sim.rec.v[: sim.n_rows], np.zeros(sim.n_rows)])  # ground last
    p_src = np.zeros(sim.n_rows)
    p_loss = np.zeros(sim.n_rows)
    for k in range(net.n_branches):
        if net.src[k] >= 0:
            e = (net.emf[net.src[k]] * np.exp(1j * sim.omega * t)).real
            p_src -= e * i[:, k]
            p_loss += net.r[k] * i[:, k] ** 2
        elif net.kind[k] == 0:  # resistor: u i with u from the node voltages
            u = net.wf[k] * v[:, net.f[k]] + net.wt[k] * v[:, net.t[k]]
            p_loss += u * i[:, k]
        elif net.r[k] > 0:  # series R-L
            p_loss += net.r[k] * i[:, k] ** 2
    n = int(round(3 / 60 / dt))  # three cycles, trapezoidal weights
    w = np.ones(n + 1)
    w[[0, -1]] = 0.5
    e_src = np.sum(w * p_src[-n - 1 :]) * dt
    e_loss = np.sum(w * p_loss[-n - 1 :]) * dt
    # Three cycles of the 319.6 MW the units deliver; with amplitude-invariant
    # scaling the three-phase power is (2/3) sum(v i), so sum(e i) is 3/2 of it.
    assert abs(e_src - 1.5 * 3 / 60 * 3.1964) < 1e-3 * e_src
    assert abs(e_src - e_loss) < 1e-4 * e_src


def run_small(jit_off: bool) -> np.ndarray:
    code = (
        "import numpy as np, sys\n"
        "from zigrid_cli.grid import load_grid\n"
        "from zigrid_cli.grid.units import load_unit_params\n"
        "from zigrid_cli.powerflow import solve_power_flow\n"
        "from zigrid_cli.solver import Simulation\n"
        "from zigrid_cli.solver.grid_network import FaultSpec, build_grid_network\n"
        "g = load_grid('ieee9'); pf = solve_power_flow(g)\n"
        "src = {k: v.source for k, v in load_unit_params('ieee9').items()}\n"
        "net = build_grid_network(g, pf, src, line_breakers=('5-7',), faults=(FaultSpec('F', 'abcg', 0.001, line='5-7'),))\n"
        "sim = Simulation(net, 50e-6, t_max=0.1)\n"
        "sim.advance_to(0.01); sim.close('F'); sim.advance_to(0.03)\n"
        "sim.open('BRK 5-7 @5'); sim.open('BRK 5-7 @7'); sim.advance_to(0.06); sim.open('F', immediate=True)\n"
        "sim.close('BRK 5-7 @5'); sim.close('BRK 5-7 @7'); sim.advance_to(0.1)\n"
        "sys.stdout.buffer.write(sim.rec.v[: sim.n_rows].tobytes())\n"
    )
    env = dict(os.environ, ZIGRID_NO_JIT="1" if jit_off else "0")
    out = subprocess.run([sys.executable, "-c", code], env=env, check=True, capture_output=True).stdout
    return np.frombuffer(out, dtype=float)


def test_same_input_same_output_bit_for_bit():
    a, b = run_small(False), run_small(False)
    assert a.size > 1000 and np.array_equal(a, b)


def test_compiled_kernel_matches_plain_python():
    compiled, python = run_small(False), run_small(True)
    assert compiled.shape == python.shape
    assert np.max(np.abs(compiled - python)) < 1e-9 * np.max(np.abs(python))
