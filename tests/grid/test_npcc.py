"""The built-in NPCC 140-bus, 48-machine grid (``grid: npcc``): its power flow
matches ANDES's (tests/grid/reference/make_andes_npcc.py -> npcc_pf.json), the
shipped unit sets are the DYR's, and it starts flat in the EMT with every unit a
synchronous machine (its three P < 0 loads as injections, components/load.py)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pyarrow.parquet as pq
import pytest

from tests.scenario_helpers import write, zigrid
from zigrid_cli.configs import configs_dir
from zigrid_cli.grid import load_grid
from zigrid_cli.grid.psse import load_psse, load_psse_grid, psse_source
from zigrid_cli.grid.units import load_unit_params
from zigrid_cli.powerflow import solve_power_flow

REF = json.loads((Path(__file__).parent / "reference" / "npcc_pf.json").read_text())
YAML = configs_dir() / "grids" / "npcc.yaml"
# ANDES's own solution, evaluated in the identical network (admittance matrix and
# loads compared element by element), leaves up to 2.4e-5 pu of injection at the
# ends of its lowest-impedance branches (85-86, 81-125): the slack's P differs by
# 2.3e-3 MW. As for kundur (docs/grids.md), not in the data read.
VM_TOL, VA_TOL_DEG, S_TOL = 1e-6, 1e-4, 5e-3  # pu, deg, MW/Mvar


@pytest.fixture(scope="module")
def npcc():
    grid = load_grid("npcc")
    return grid, solve_power_flow(grid)


def test_size(npcc):
    grid, _ = npcc
    assert (len(grid.buses), len(grid.units)) == (140, 48)
    assert len(grid.lines) + len(grid.transformers) == 233
    assert sum(ld.p_mw < 0 for ld in grid.loads) == 3  # buses 46, 95, 96 (ID 2)


def test_power_flow_against_andes(npcc):
    grid, pf = npcc
    assert pf.max_mismatch < 1e-10
    assert {str(b.id) for b in grid.buses} == set(REF["buses"])
    for k, bus in enumerate(grid.buses):
        r = REF["buses"][str(bus.id)]
        assert abs(pf.vm()[k] - r["vm_pu"]) < VM_TOL, bus.id
        assert abs(pf.va_deg()[k] - r["va_degree"]) < VA_TOL_DEG, bus.id
    gens = load_psse_grid(psse_source(YAML)).gens
    assert len(gens) == len(REF["generators"]) == 48
    # P per generator; Q per bus: two generators share buses 23 and 54, and how a
    # bus's Q is split between them is a convention (zigrid: by rating; ANDES: its
    # Newton keeps the RAW's QG ratio), not a result
    q_z: dict[int, float] = {}
    q_a: dict[int, float] = {}
    for (b, gid), g in gens.items():
        s = pf.unit_s[g.unit] * grid.s_base_mva
        r = REF["generators"][f"{b}:{gid}"]
        assert abs(s.real - r["p_mw"]) < S_TOL, g.unit
        q_z[b] = q_z.get(b, 0.0) + s.imag
        q_a[b] = q_a.get(b, 0.0) + r["q_mvar"]
    for b in q_z:
        assert abs(q_z[b] - q_a[b]) < S_TOL, b


def test_shipped_unit_sets_are_the_dyr():
    _, from_dyr = load_psse(YAML)
    shipped = load_unit_params("npcc")
    assert set(shipped) == set(from_dyr)
    assert sum(p.sg.machine.model == "genrou" for p in shipped.values()) == 27  # the rest GENCLS

    def rounded(x):
        if isinstance(x, dict):
            return {k: rounded(v) for k, v in x.items()}
        return float(f"{x:.12g}") if isinstance(x, float) else x

    for u in shipped:
        assert rounded(shipped[u].model_dump()) == rounded(from_dyr[u].model_dump()), u


def test_flat_start(tmp_path, npcc):
    """Every unit a machine (IEEEX1 as ieeet1): frequencies within 1e-4 Hz of
    nominal and bus voltages within 1e-4 pu of the power flow over 1 s at 50 us."""
    grid, pf = npcc
    doc = {"name": "npcc-flat", "grid": "npcc", "units": {u.name: {"kind": "sg"} for u in grid.units},
           "simulation": {"t_end": 1.0, "dt": 50e-6, "output_rate_hz": 1000}}
    out = tmp_path / "out"
    r = zigrid("run", write(tmp_path, doc), "--out", out, "-q", "--no-plots")
    assert r.returncode == 0, r.stderr
    t = pq.read_table(out / "timeseries.parquet").to_pydict()
    assert t["time_s"][-1] == pytest.approx(1.0)
    freq = [c for c in t if c.endswith("_freq_hz")]
    assert len(freq) >= len(grid.units)
    for c in freq:
        dev = max(abs(f - 60.0) for f in t[c][1:] if not math.isnan(f))
        assert dev < 1e-4, (c, dev)
    for k, b in enumerate(grid.buses):
        vals = [v for v in t[f"bus{b.id}_v_pu"][1:] if not math.isnan(v)]
        assert max(abs(v - pf.vm()[k]) for v in vals) < 1e-4, b.id
