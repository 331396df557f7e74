"""The Nordic 44-bus system as ANDES 2.0.0 ships it (reference/andes_cases/N44_BC.raw, .dyr:
a PSS/E 33 export; 80 units, 50 GENSAL and 30 GENROU with SCRX, IEEET2, SEXS,
STAB2A, HYGOV, IEESGO), every record native, no substitution.

ANDES cannot be the reference here: its own power flow of the case does not converge,
and it has no GENSAL (it maps it onto GENROU), SCRX (onto SEXS, with SEXS's defaults),
IEEET2 or STAB2A. So:

- Flat start: every unit's frequency within 1e-3 Hz of 50 Hz over 2 s.
- The largest unit (the swing unit G3300_1, 1027 MW) tripped at 1 s: the centre-of-
  inertia frequency's slope over the first 50 ms after the trip against the swing
  equation of the remaining inertia, df/dt = -dP f_n / (2 sum(H_i S_i)), with H and
  MBASE taken from the files themselves (DYR CON 4 of GENSAL, 5 of GENROU; RAW MBASE).
  Before the governors act and while the voltages are still near their initial
  values, every other unit takes up the lost power at once, so the closed form holds
  to the load's voltage dependence (measured: 0.4 %).
The power flow's reading is checked in test_psse_cases.py against the file's stored
solution.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from zigrid_cli.events import UnitTripEvent
from zigrid_cli.grid.psse import dyr_params, raw_grid
from zigrid_cli.io.psse import read_dyr
from zigrid_cli.powerflow import solve_power_flow
from zigrid_cli.report.timeseries import build
from zigrid_cli.solver.study import run_study
from zigrid_cli.solver.verdict import coi

CASES = Path(__file__).parent / "reference" / "andes_cases"


@pytest.fixture(scope="module")
def nordic44():
    pg = raw_grid(CASES / "N44_BC.raw")
    return pg, dyr_params(pg, CASES / "N44_BC.dyr")


def test_nordic44_starts_flat(nordic44):
    pg, params = nordic44
    assert sum(p.sg.machine.model == "gensal" for p in params.values()) == 50
    r = run_study(pg.grid, params, {}, [], t_end=2.0, dt=50e-6, output_dt=1e-3)
    c = build(r)
    worst = max(np.max(np.abs(c[f"{u.name}_freq_hz"] - 50.0)) for u in pg.grid.units)
    assert worst < 1e-3, worst


def _inertia_mws(pg, skip: str) -> float:
    """sum(H_i MBASE_i) of the units other than ``skip``, from the RAW and DYR files."""
    mbase = {(r.values["I"], r.values["ID"].strip() or "1"): r.values["MBASE"] for r in pg.raw.records["generator"]
             if r.values["STAT"] != 0}
    h_con = {"GENSAL": 3, "GENROU": 4}  # the position of H among each record's CONs
    total = 0.0
    for rec in read_dyr(CASES / "N44_BC.dyr"):
        if rec.model in h_con:
            gen = pg.gens[(rec.bus, rec.id or "1")]
            if gen.unit != skip:
                total += rec.values[h_con[rec.model]] * mbase[(rec.bus, rec.id or "1")]
    return total


def test_nordic44_trip_of_its_largest_unit_follows_the_swing_equation(nordic44):
    pg, params = nordic44
    sb, fn = pg.grid.s_base_mva, pg.grid.frequency_hz
    pf = solve_power_flow(pg.grid)
    unit = max(pg.grid.units, key=lambda u: pf.unit_s[u.name].real)
    p_lost = pf.unit_s[unit.name].real * sb
    assert unit.name == "G3300_1" and p_lost > 1000.0
    r = run_study(pg.grid, params, {}, [UnitTripEvent(1.0, unit.name)], t_end=1.2, dt=50e-6, output_dt=1e-3)
    f, _ = coi(r.sim, pg.grid)
    t = r.sim.t()
    k0, k1 = np.searchsorted(t, 1.01), np.searchsorted(t, 1.06)
    rocof = (f[k1] - f[k0]) / (t[k1] - t[k0])
    expected = -p_lost * fn / (2 * _inertia_mws(pg, unit.name))
    assert rocof == pytest.approx(expected, rel=0.02), (rocof, expected)
