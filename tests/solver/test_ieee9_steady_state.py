"""The 9-bus network with ideal sources at the power-flow EMFs stays on the power flow."""

from __future__ import annotations

import numpy as np
import pytest

from zigrid_cli.solver import Simulation
from zigrid_cli.solver.grid_network import build_grid_network
from zigrid_cli.solver.measure import positive_sequence


@pytest.mark.parametrize("dt", [50e-6, 10e-6])
def test_flat_and_on_the_power_flow(ieee9, ieee9_pf, ieee9_sources, dt):
    net = build_grid_network(ieee9, ieee9_pf, ieee9_sources)
    sim = Simulation(net, dt, t_max=1.0, record_every=int(round(1e-3 / dt)))
    sim.advance_to(1.0)
    assert sim.status == "running" and sim.t()[-1] == pytest.approx(1.0)
    t = sim.t()
    for bus in ieee9.buses:
        ph = positive_sequence(sim.bus_v(bus.id), t, sim.omega)
        ref = ieee9_pf.bus_v(bus.id)
        # Voltage and angle (as the in-phase and quadrature parts) within 1e-3 pu.
        assert np.max(np.abs(ph - ref)) < 1e-3, bus.id
        # Flat: a straight-line fit of the RMS over the second gives the drift.
        slope = np.polyfit(t, np.abs(ph), 1)[0]
        assert abs(slope) < 1e-5, (bus.id, slope)


def test_unit_power_matches_power_flow(ieee9, ieee9_pf, ieee9_sources):
    """p = (2/3) sum v i per unit (amplitude-invariant scaling) equals the power-flow P."""
    net = build_grid_network(ieee9, ieee9_pf, ieee9_sources)
    names = [f"{u.name}.{p}" for u in ieee9.units for p in "abc"]
    sim = Simulation(net, 20e-6, t_max=0.1, record_every=5, record_branches=names)
    sim.advance_to(0.1)
    for u in ieee9.units:
        v = sim.bus_v(u.bus)
        # Source branch current flows from the bus into the source: injection is minus it.
        i = -np.column_stack([sim.branch_i(f"{u.name}.{p}") for p in "abc"])
        p = (2.0 / 3.0) * np.sum(v * i, axis=1)
        assert np.max(np.abs(p - ieee9_pf.unit_s[u.name].real)) < 1e-3, u.name


def test_network_splits_into_phase_blocks(ieee9, ieee9_pf, ieee9_sources):
    net = build_grid_network(ieee9, ieee9_pf, ieee9_sources)
    sim = Simulation(net, 50e-6, t_max=0.0)
    fac = sim.factor
    # Three per-phase 9x9 blocks, and (balanced network) one inverse serves all three.
    assert fac.n_blocks == 3 and fac.block_sizes() == [9, 9, 9]
    assert fac.n_inverses == 1


def test_off_nominal_tap(tmp_path, ieee9_sources):
    """A 1.07 tap on T2-7 with some resistance: the EMT transformer (weights 1/n, -1)
    and the power flow's Y-bus (y/n^2, -y/n) are two separate codes that must agree."""
    from zigrid_cli.configs import configs_dir
    from zigrid_cli.grid import load_grid
    from zigrid_cli.powerflow import solve_power_flow

    text = (configs_dir() / "grids" / "ieee9.yaml").read_text()
    text = text.replace("{from: 2, to: 7, r_pu: 0.0, x_pu: 0.0625}", "{from: 2, to: 7, r_pu: 0.002, x_pu: 0.0625, ratio: 1.07}")
    p = tmp_path / "ieee9.yaml"
    p.write_text(text)
    grid = load_grid(p)
    pf = solve_power_flow(grid)
    assert abs(pf.bus_v(7) - solve_power_flow(load_grid("ieee9")).bus_v(7)) > 1e-2  # the tap matters
    net = build_grid_network(grid, pf, ieee9_sources)
    dt = 10e-6
    sim = Simulation(net, dt, t_max=0.05, record_every=10)
    sim.advance_to(0.05)
    for bus in grid.buses:
        ph = positive_sequence(sim.bus_v(bus.id), sim.t(), sim.omega)
        assert np.max(np.abs(ph - pf.bus_v(bus.id))) < 1e-4, bus.id
