"""zigrid_cli/interrupt.py: a stop whose KeyboardInterrupt was dropped (raised inside
a C callback of numba's compiler) still stops the run at its next block, as an
interrupted run with its partial result."""

from __future__ import annotations

from zigrid_cli import interrupt
from zigrid_cli.grid import load_grid
from zigrid_cli.grid.units import load_unit_params
from zigrid_cli.solver.study import run_study


def test_a_stop_asked_for_ends_the_run_at_a_block():
    grid = load_grid("ieee9")
    params = load_unit_params(grid)
    interrupt.request()
    try:
        r = run_study(grid, params, {}, [], t_end=2.0, dt=50e-6)
    finally:
        interrupt.clear()
    assert r.sim.status == "interrupted"
    assert r.sim.k_total == 0  # stopped before the first block: nothing computed past t = 0
    r = run_study(grid, params, {}, [], t_end=0.01, dt=50e-6)  # cleared: runs again
    assert r.sim.status == "running" and r.sim.k_total == 200
