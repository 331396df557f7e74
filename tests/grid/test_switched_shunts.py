"""Switched-shunt voltage control in the power flow (``psse: switched_shunts: control``,
zigrid_cli/grid/switched_shunts.py) against the closed form of a two-bus case.

A swing bus at V1 feeds bus 2 through a reactance X (no resistance, no charging, no
load); bus 2 has only the switched shunt B (pu). Then no active power flows, and
V2 = V1 / (1 - X B) exactly. For a discrete shunt of n equal steps the control must
end at the first step count whose voltage is inside the band [VSWLO, VSWHI] when
counted from BINIT towards it; a continuous one at the B that puts V2 on the violated
limit, B = (1 - V1 / V_lim) / X.
"""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from zigrid_cli.errors import InputError
from zigrid_cli.grid.psse import psse_source, load_psse_grid
from zigrid_cli.powerflow import solve_power_flow

X = 0.1  # pu on 100 MVA


def _case(tmp: Path, v1: float, shunt: str, control: str = "control") -> Path:
    """The two-bus case with the switched-shunt record ``shunt`` (its fields after I)."""
    end = ["0 / END OF " + s for s in ("LOAD", "FIXED SHUNT")]
    text = "\n".join([
        "0, 100.00, 33, 0, 1, 60.00 / two buses, a switched shunt",
        "switched-shunt control check", "closed form V2 = V1 / (1 - X B)",
        f"1,'SWING', 230.0, 3, 1, 1, 1, {v1}, 0.0",
        "2,'SHUNT', 230.0, 1, 1, 1, 1, 1.0, 0.0",
        "0 / END OF BUS DATA", *end,
        f"1,'1', 0.0, 0.0, 9999.0, -9999.0, {v1}, 0, 100.0, 0.0, 0.2, 0.0, 0.0, 1.0, 1, 100.0, 9999.0, -9999.0",
        "0 / END OF GENERATOR DATA",
        f"1, 2, '1', 0.0, {X}, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1",
        "0 / END OF BRANCH DATA",
        *["0 / END OF " + s for s in ("TRANSFORMER", "AREA", "TWO-TERMINAL DC", "VSC DC", "IMPEDANCE CORRECTION",
                                      "MULTI-TERMINAL DC", "MULTI-SECTION LINE", "ZONE", "INTER-AREA TRANSFER",
                                      "OWNER", "FACTS")],
        f"2, {shunt}",
        "0 / END OF SWITCHED SHUNT DATA", "0 / END OF GNE DATA", "0 / END OF INDUCTION MACHINE DATA", "Q", ""])
    (tmp / "two.raw").write_text(text)
    (tmp / "two.yaml").write_text(f"psse:\n  raw: two.raw\n  switched_shunts: {control}\n")
    return tmp / "two.yaml"


def _solve(path: Path):
    pg = load_psse_grid(psse_source(path))
    pf = solve_power_flow(pg.grid)
    return abs(pf.bus_v(2)), pg.shunts.get(2, 0j).imag * 100.0, pg.grid.notes


def _first_inside(v1: float, step: float, n_max: int, lo: float, hi: float) -> int:
    """Steps from 0 until V2 = V1 / (1 - X n step) is inside [lo, hi] (or n_max)."""
    for n in range(n_max + 1):
        v2 = v1 / (1 - X * n * step / 100.0)
        if lo <= v2 <= hi:
            return n
    return n_max


def test_discrete_capacitor_steps_raise_the_voltage_into_the_band(tmp_path):
    # VSWHI VSWLO SWREM RMPCT RMIDNT BINIT N1 B1: six 10 Mvar capacitor steps, band 0.99-1.01
    v2, b, notes = _solve(_case(tmp_path, 0.95, "1, 0, 1, 1.01, 0.99, 0, 100.0, '', 0.0, 6, 10.0"))
    n = _first_inside(0.95, 10.0, 6, 0.99, 1.01)
    assert n == 5  # 0.95 / 0.95: 4 steps give 0.9896
    assert b == pytest.approx(10.0 * n, abs=1e-9)
    assert v2 == pytest.approx(0.95 / (1 - X * b / 100.0), abs=1e-10)
    assert any("0 -> 50 Mvar" in s and "inside its band" in s for s in notes), notes


def test_discrete_reactor_steps_lower_the_voltage_in_record_order(tmp_path):
    # a 4 x -10 Mvar reactor block and a capacitor block; V1 = 1.0, band 0.96-0.965
    v2, b, _ = _solve(_case(tmp_path, 1.0, "1, 0, 1, 0.965, 0.96, 0, 100.0, '', 0.0, 4, -10.0, 2, 15.0"))
    n = _first_inside(1.0, -10.0, 4, 0.96, 0.965)
    assert n == 4 and b == pytest.approx(-40.0, abs=1e-9)
    assert v2 == pytest.approx(1.0 / (1 + X * 0.4), abs=1e-10)


def test_a_shunt_out_of_steps_stops_at_its_last_and_says_so(tmp_path):
    v2, b, notes = _solve(_case(tmp_path, 0.95, "1, 0, 1, 1.01, 0.99, 0, 100.0, '', 0.0, 3, 10.0"))
    assert b == pytest.approx(30.0) and v2 == pytest.approx(0.95 / 0.97, abs=1e-10)
    assert any("outside its band, at its last step" in s for s in notes), notes


def test_a_continuous_shunt_holds_the_violated_limit(tmp_path):
    v2, b, _ = _solve(_case(tmp_path, 0.95, "2, 0, 1, 1.01, 0.99, 0, 100.0, '', 0.0, 6, 10.0"))
    b_exact = (1 - 0.95 / 0.99) / X * 100.0  # 40.40 Mvar
    assert v2 == pytest.approx(0.99, abs=2e-6)
    assert b == pytest.approx(b_exact, abs=0.01)


def test_a_band_narrower_than_a_step_stops_with_a_note(tmp_path):
    # 1.0 -> 1.0101 with one 10 Mvar step: the band 1.003-1.005 holds no position
    v2, b, notes = _solve(_case(tmp_path, 1.0, "1, 0, 1, 1.005, 1.003, 0, 100.0, '', 0.0, 3, 10.0"))
    assert any("came back to an earlier set" in s for s in notes), notes
    assert b in (pytest.approx(0.0), pytest.approx(10.0))
    assert math.isclose(v2, 1.0 / (1 - X * b / 100.0), abs_tol=1e-10)


def test_without_control_the_shunt_stays_at_binit(tmp_path):
    v2, b, notes = _solve(_case(tmp_path, 0.95, "1, 0, 1, 1.01, 0.99, 0, 100.0, '', 20.0, 6, 10.0", control="binit"))
    assert b == pytest.approx(20.0) and v2 == pytest.approx(0.95 / 0.98, abs=1e-10) and not notes


def test_a_bad_option_or_band_is_an_input_error(tmp_path):
    with pytest.raises(InputError) as e:
        psse_source(_case(tmp_path, 0.95, "1, 0, 1, 1.01, 0.99, 0, 100.0, '', 0.0, 6, 10.0", control="on"))
    assert e.value.field == "psse.switched_shunts" and e.value.line == 3
    with pytest.raises(InputError) as e:
        load_psse_grid(psse_source(_case(tmp_path, 0.95, "1, 0, 1, 0.98, 0.99, 0, 100.0, '', 0.0, 6, 10.0")))
    assert e.value.field == "VSWLO" and e.value.line == 24
