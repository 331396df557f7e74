"""Q limits in the power flow (``grid.q_limits``, powerflow/newton.py): the solution
is defined by its conditions, checked here on a three-bus grid where a bus must be
held and then released: every PV unit within its limits, every held one at a limit
with its voltage on the side that limit forces (below the set-point at the upper
limit, above at the lower). Against ANDES on the PSS/E grids:
tests/grid/test_psse_builtin.py."""

from __future__ import annotations

import numpy as np
import pytest

from zigrid_cli.grid.model import Bus, Grid, Line, Load, UnitSetpoint
from zigrid_cli.powerflow import solve_power_flow


def grid(qa_min: float, qb_max: float, on: bool = True) -> Grid:
    """Slack 1, units A (bus 2, set low: it absorbs) and B (bus 3, set high: it
    produces), a triangle of lines."""
    ln = lambda f, t: Line(**{"from": f, "to": t, "r_pu": 0.01, "x_pu": 0.1, "b_pu": 0.0})  # noqa: E731
    return Grid(name="t", frequency_hz=60, s_base_mva=100, buses=[Bus(id=i, v_base_kv=230) for i in (1, 2, 3)],
                lines=[ln(1, 2), ln(2, 3), ln(1, 3)],
                loads=[Load(bus=2, p_mw=50, q_mvar=10), Load(bus=3, p_mw=50, q_mvar=10)],
                units=[UnitSetpoint(name="S", bus=1, v_set_pu=1.0, slack=True, rating_mva=500),
                       UnitSetpoint(name="A", bus=2, v_set_pu=0.97, p_mw=20, rating_mva=100, q_min_mvar=qa_min,
                                    q_max_mvar=100),
                       UnitSetpoint(name="B", bus=3, v_set_pu=1.04, p_mw=20, rating_mva=100, q_max_mvar=qb_max,
                                    q_min_mvar=-100)],
                q_limits=on)


def test_off_ignores_the_limits():
    pf = solve_power_flow(grid(-10, 120, on=False))
    q = {k: v.imag * 100 for k, v in pf.unit_s.items()}
    assert q["A"] < -80 and q["B"] > 125 and not pf.q_held  # both far outside their limits
    assert abs(pf.bus_v(2)) == pytest.approx(0.97) and abs(pf.bus_v(3)) == pytest.approx(1.04)


@pytest.mark.parametrize("qa_min,qb_max", [(-10, 120), (-50, 126), (-20, 60), (-5, 75)])
def test_solution_meets_its_conditions(qa_min, qb_max):
    """(-10, 120), (-50, 126): both units start outside their limits; held at them at
    once, B's voltage rises above its set-point (A absorbs less), so B is released and
    ends a PV unit inside its limit. (-20, 60), (-5, 75): both stay held."""
    g = grid(qa_min, qb_max)
    pf = solve_power_flow(g)
    assert pf.max_mismatch < 1e-10
    for u in g.units[1:]:
        q, v = pf.unit_s[u.name].imag * 100, abs(pf.bus_v(u.bus))
        held = pf.q_held.get(u.name)
        if held is None:
            assert u.q_min_mvar - 1e-9 <= q <= u.q_max_mvar + 1e-9 and v == pytest.approx(u.v_set_pu, abs=1e-12)
        elif held == "max":
            assert q == pytest.approx(u.q_max_mvar, abs=1e-9) and v < u.v_set_pu
        else:
            assert q == pytest.approx(u.q_min_mvar, abs=1e-9) and v > u.v_set_pu
    # the slack closes the balance: generation = load + losses (losses > 0)
    s = sum(pf.unit_s.values()) * 100
    assert s.real > 100.0 and np.isfinite(s.imag)
    if qb_max >= 120:
        assert pf.q_held == {"A": "min"}  # B was held, then released
    else:
        assert pf.q_held == {"A": "min", "B": "max"}


def test_outside_limits_is_judged_per_bus():
    """What a run reports with q_limits off (PowerFlowResult.q_outside_limits): per PV
    bus, its units' Q against their summed limits, as the power flow holds them; a
    limit given on one side only; the slack's bus never."""
    from zigrid_cli.report.metrics import q_limit_text

    g = grid(-10, 120, on=False)
    out = solve_power_flow(g).q_outside_limits()
    assert [(w["bus"], w["units"]) for w in out] == [(2, ["A"]), (3, ["B"])]
    one_side = g.model_copy(update={"units": g.units[:2] + [g.units[2].model_copy(update={"q_min_mvar": None})]})
    w = solve_power_flow(one_side).q_outside_limits()[1]
    assert w["q_min_mvar"] is None and w["q_max_mvar"] == 120 and w["q_mvar"] > 125
    assert "[-inf, 120] Mvar" in q_limit_text(w)
    # two units on bus 3 whose limits sum past their Q: inside, though one alone is not
    shared = g.model_copy(update={"units": g.units + [UnitSetpoint(name="B2", bus=3, v_set_pu=1.04, p_mw=0.0,
                                                                   rating_mva=100, q_max_mvar=10, q_min_mvar=-10)]})
    assert [w["bus"] for w in solve_power_flow(shared).q_outside_limits()] == [2]
    assert solve_power_flow(grid(-10, 120)).q_outside_limits() == []  # on: nothing left outside
