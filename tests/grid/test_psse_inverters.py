"""Inverters on the generator buses of the PSS/E grids: a generator whose parameter
set has no inverter data gets one sized to its machine (grid/units.py
``default_ibr``), and the run starts flat at the power flow with the inverter in
the machine's place."""

from __future__ import annotations

import math

import pyarrow.parquet as pq
import pytest
import yaml

from tests.scenario_helpers import write, zigrid
from zigrid_cli.grid import load_grid
from zigrid_cli.powerflow import solve_power_flow


@pytest.mark.parametrize("grid_name, unit", [("kundur", "G2"), ("ieee14", "G2")])
def test_inverter_replaces_a_machine_flat(tmp_path, grid_name, unit):
    grid = load_grid(grid_name)
    pf = solve_power_flow(grid)
    doc = {"name": f"{grid_name}-ibr", "grid": grid_name,
           "units": {unit: {"kind": "ibr", "control": "dynamic_vsg"}},
           "simulation": {"t_end": 0.6, "dt": 50e-6, "output_rate_hz": 1000}}
    out = tmp_path / "out"
    r = zigrid("run", write(tmp_path, doc), "--out", out, "-q", "--no-plots")
    assert r.returncode == 0, r.stderr
    sp = next(u for u in grid.units if u.name == unit)
    resolved = yaml.safe_load((out / "scenario.resolved.yaml").read_text())
    ibr = resolved["unit_parameters"][unit]["ibr"]  # the documented sizing rule
    assert ibr["p_max_mw"] == ibr["q_max_mvar"] == pytest.approx(max(sp.rating_mva, 1.25 * sp.p_mw))
    t = pq.read_table(out / "timeseries.parquet").to_pydict()
    # the inverter delivers the machine's dispatch of the power flow (independent of the EMT)
    s = pf.unit_s[unit] * grid.s_base_mva
    p = [x for x in t[f"{unit}_p_mw"][100:] if not math.isnan(x)]
    q = [x for x in t[f"{unit}_q_mvar"][100:] if not math.isnan(x)]
    assert max(abs(x - s.real) for x in p) < 0.005 * abs(s) + 0.1, (min(p), max(p), s)
    assert max(abs(x - s.imag) for x in q) < 0.005 * abs(s) + 0.1, (min(q), max(q), s)
    for c in (c for c in t if c.endswith("_freq_hz")):
        dev = max(abs(f - grid.frequency_hz) for f in t[c][1:] if not math.isnan(f))
        assert dev < 1e-3, (c, dev)
    for k, b in enumerate(grid.buses):
        vals = [v for v in t[f"bus{b.id}_v_pu"][100:] if not math.isnan(v)]
        assert max(abs(v - pf.vm()[k]) for v in vals) < 1e-3, b.id


def test_unknown_generator_is_named(tmp_path):
    doc = {"name": "x", "grid": "kundur", "units": {"G5": {"kind": "ibr"}},
           "simulation": {"t_end": 0.1, "dt": 50e-6}}
    r = zigrid("run", write(tmp_path, doc), "--out", tmp_path / "o", "-q")
    assert r.returncode == 2
    assert "s.yaml:4: units.G5" in r.stderr and "G5" in r.stderr and "G1" in r.stderr
