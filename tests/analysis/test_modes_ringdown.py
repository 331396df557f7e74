"""Every electromechanical mode a ringdown shows is a mode of ``zigrid modes``.

For each mix of the paper's matrix (3 SG, 1 or 2 grid-forming inverters with
synchronous machines, 3 inverters, a grid-following unit) and Kundur's system: a
5 MW load pulse of 0.1 s, after which the grid returns to its power-flow operating
point, and the matrix pencil (analysis/ringdown.py, the time domain's own fit) of
each unit's speed from 1 s after the pulse to 15 s. Each ringdown mode with at
least 15 % of the largest amplitude in its signal (the smaller ones are the fit's
splitting of two close modes in one signal, Kundur's local pair) agrees with a
mode of the linearisation at the power-flow start within 2 % in frequency and
0.01 in damping ratio.
"""

from __future__ import annotations

import pytest

from tests.grid.test_psse_dynamics import LoadPulse
from zigrid_cli.analysis import ringdown
from zigrid_cli.analysis.modes import analyse
from zigrid_cli.grid import load_grid
from zigrid_cli.grid.units import load_unit_params
from zigrid_cli.inverters import layout as IL
from zigrid_cli.machines import layout as ML
from zigrid_cli.schema.load import load_scenario
from zigrid_cli.solver.study import prepare_study, run_study
from zigrid_cli.configs import scenario_path

MIXES = ["sg3-loadstep", "3ibr-loadstep", "2ibr1sg-loadstep", "1ibr2sg-loadstep", "1gfl2sg-loadstep", "kundur"]
SIGNIFICANT = 0.15


def case(name):
    if name == "kundur":
        g = load_grid("kundur")
        return g, load_unit_params(g), {}, 7
    rs = load_scenario(scenario_path(f"paper/{name}"))
    return rs.grid, rs.params, rs.kinds, 5


@pytest.mark.parametrize("name", MIXES)
def test_ringdown_modes_are_modes(name):
    grid, params, kinds, bus = case(name)
    r = run_study(grid, params, kinds, [LoadPulse(1.0, bus, 0.05, 0.0, "lp", until=1.1)], t_end=15.0, dt=50e-6,
                  output_dt=1e-3, capture_cycles=0)
    sim = r.sim
    assert sim.status == "running"
    _, _, s0 = prepare_study(grid, params, kinds, [], t_end=1.0, dt=50e-6, record_every=10**9)
    ms = analyse(s0, fmax=5.0)
    osc = [k for k in range(len(ms)) if ms.kind(k) == "oscillatory"]
    t = sim.t()
    after = t > 2.1
    checked = 0
    for u in sim.units + sim.inverters:
        w = sim.unit_state(u.name, ML.OMEGA) if u in sim.units else sim.inverter_state(u.name, IL.W)
        found = ringdown.modes(t[after], w[after])
        if not found:
            continue
        top = max(m.amplitude for m in found)
        for m in found:
            if m.amplitude < SIGNIFICANT * top:
                continue
            k = min(osc, key=lambda k: abs(ms.freq_hz[k] - m.freq_hz) / m.freq_hz + abs(ms.damping_ratio[k] - m.zeta))
            assert abs(ms.freq_hz[k] - m.freq_hz) < 0.02 * m.freq_hz, (u.name, m, ms.freq_hz[k])
            assert abs(ms.damping_ratio[k] - m.zeta) < 0.01, (u.name, m, ms.damping_ratio[k])
            checked += 1
    assert checked >= len(sim.units) + len(sim.inverters)
