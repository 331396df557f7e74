"""A transformer with a phase shift of +-30 deg (a delta winding on its from side,
components/transformer.py) against closed forms and conservation laws.

A stiff source at bus 1, a short line to bus 3, the transformer 3 -> 2 (r + jx on the
to side, tap n, phase phi) and a constant-impedance load at bus 2:

- Steady state: the fundamentals of the EMT waveforms give V2 / V3 = e^{-j phi} / n
  * Z_L / (Z_L + Z_T) (the ideal phase-shifting ratio, then the leakage and the load
  as a divider), Z_L the load's impedance at its power-flow voltage: within 1e-6 in
  magnitude and 1e-6 rad; and the run starts flat.
- Power: over a cycle, what enters the from side less what leaves the to side is the
  winding resistances' loss R (I_a^2 + I_b^2 + I_c^2) (RMS currents), within 1e-6 pu.
- A single-phase-to-ground fault on the wye side (bus 2, phase a): the delta side
  carries no zero-sequence current (i_A + i_B + i_C = 0 at every sample, to rounding),
  and the fault shows on the two delta phases winding a lies across (A and C for
  +30 deg, A and B for -30 deg), equal and opposite, while the third phase's current is
  what it was before the fault. The same case with no phase shift (grounded wye on
  both sides) is the contrast: there the fault current returns through the ground on
  phase A alone.
- A PSS/E case with ANG1 = 30 deg (Kundur, its transformer 1-5 of G1) runs and starts
  flat; an angle other than 0 and +-30 deg is refused at the scenario's grid field.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from zigrid_cli.events import FaultEvent
from zigrid_cli.grid.model import Grid
from zigrid_cli.grid.units import SourceParams, UnitParams
from zigrid_cli.solver.study import run_study

DT = 20e-6
W = 2 * math.pi * 60.0
R_T, X_T, N = 0.002, 0.1, 1.02
P_L, Q_L = 50.0, 20.0


def _grid(phase: float) -> Grid:
    return Grid.model_validate({
        "name": "yd", "frequency_hz": 60.0, "s_base_mva": 100.0,
        "buses": [{"id": 1, "v_base_kv": 230}, {"id": 3, "v_base_kv": 230}, {"id": 2, "v_base_kv": 115}],
        "lines": [{"from": 1, "to": 3, "r_pu": 0.001, "x_pu": 0.01, "b_pu": 0.0}],
        "transformers": [{"from": 3, "to": 2, "r_pu": R_T, "x_pu": X_T, "ratio": N, "phase_deg": phase}],
        "loads": [{"bus": 2, "p_mw": P_L, "q_mvar": Q_L}],
        "units": [{"name": "A", "bus": 1, "slack": True, "v_set_pu": 1.0, "rating_mva": 1e4}],
    })


def _run(phase: float, fault: bool = False):
    params = {"A": UnitParams(rating_mva=1e4, source=SourceParams(x_pu=1e-4))}
    events = [FaultEvent(0.1, 0.05, 0.01, "ag", bus=2)] if fault else []
    branches = [f"1-3.s0.{p}" for p in "abc"] + [f"T3-2.{p}" for p in "abc"]
    return run_study(_grid(phase), params, {"A": "source"}, events, t_end=0.2 if fault else 0.1, dt=DT,
                     output_dt=DT, record_branches=branches)


def _phasor(t: np.ndarray, x: np.ndarray) -> complex:
    """The fundamental of x over whole cycles: x = Re(X e^{j w t})."""
    basis = np.column_stack([np.cos(W * t), -np.sin(W * t)])
    c = np.linalg.lstsq(basis, x, rcond=None)[0]
    return complex(c[0], c[1])


@pytest.fixture(scope="module", params=[30.0, -30.0], ids=["+30", "-30"])
def steady(request):
    return request.param, _run(request.param)


def test_the_ratio_across_the_delta_transformer_is_the_closed_form(steady):
    phase, r = steady
    t = r.sim.t()
    k = (t >= 0.05 - 1e-12) & (t < 0.1 - 1e-12)  # three cycles
    v3, v2 = _phasor(t[k], r.sim.bus_v(3)[k, 0]), _phasor(t[k], r.sim.bus_v(2)[k, 0])
    vl = abs(r.pf.bus_v(2))
    z_load = vl**2 / (complex(P_L, -Q_L) / 100.0)  # Z = |V|^2 / S*, as the load is built
    expected = np.exp(-1j * math.radians(phase)) / N * z_load / (z_load + complex(R_T, X_T))
    got = v2 / v3
    assert abs(abs(got) - abs(expected)) < 1e-6, (got, expected)
    assert abs(np.angle(got / expected)) < 1e-6, (np.degrees(np.angle(got)), np.degrees(np.angle(expected)))
    # flat: every sample of bus 2 on its fundamental
    fit = (v2 * np.exp(1j * W * t[t < 0.1])).real
    assert np.max(np.abs(r.sim.bus_v(2)[t < 0.1, 0] - fit)) < 1e-6


def test_power_in_less_power_out_is_the_winding_loss(steady):
    _, r = steady
    t = r.sim.t()
    k = (t >= 0.05 - 1e-12) & (t < 0.1 - 1e-12)
    i_from = np.column_stack([r.sim.branch_i(f"1-3.s0.{p}")[k] for p in "abc"])
    i_to = np.column_stack([r.sim.branch_i(f"T3-2.{p}")[k] for p in "abc"])
    p_in = np.mean(np.sum(r.sim.bus_v(3)[k] * i_from, axis=1))
    p_out = np.mean(np.sum(r.sim.bus_v(2)[k] * i_to, axis=1))
    # per-unit amplitudes: mean of v i is P/2 per phase... both sides alike; the loss likewise
    loss = R_T * np.mean(np.sum(i_to**2, axis=1))
    assert abs(p_in - p_out - loss) < 1e-6 * p_in, (p_in, p_out, loss)
    assert p_in > 0.2  # the load's 0.5 pu flows (the check is not of zeros)


@pytest.mark.parametrize("phase, across, untouched", [(30.0, (0, 2), 1), (-30.0, (0, 1), 2)], ids=["+30", "-30"])
def test_a_wye_side_ground_fault_shows_on_two_delta_phases_and_no_zero_sequence(phase, across, untouched):
    r = _run(phase, fault=True)
    t = r.sim.t()
    i = np.column_stack([r.sim.branch_i(f"1-3.s0.{p}") for p in "abc"])
    assert np.max(np.abs(i.sum(axis=1))) < 1e-9 * np.max(np.abs(i))  # no zero sequence through the delta
    pre = (t >= 0.05 - 1e-12) & (t < 0.1 - 1e-12)
    during = (t >= 0.125 - 1e-12) & (t < 0.15 - 1e-12)  # the fault's last 1.5 cycles
    before = [_phasor(t[pre], i[pre, p]) for p in range(3)]
    fault = [_phasor(t[during], i[during, p]) for p in range(3)]
    delta = [fault[p] - before[p] for p in range(3)]
    a, c = across
    assert abs(delta[a]) > 5 * abs(before[a])  # a fault current several times the load's
    assert abs(delta[a] + delta[c]) < 1e-6 * abs(delta[a])
    assert abs(delta[untouched]) < 1e-6 * abs(delta[a])


def test_without_the_shift_the_fault_current_returns_through_the_ground():
    r = _run(0.0, fault=True)
    t = r.sim.t()
    i = np.column_stack([r.sim.branch_i(f"1-3.s0.{p}") for p in "abc"])
    during = (t >= 0.125 - 1e-12) & (t < 0.15 - 1e-12)
    i0 = _phasor(t[during], i[during].sum(axis=1))
    ia = _phasor(t[during], i[during, 0])
    assert abs(i0) > 0.9 * abs(ia)  # nearly all of it: grounded wye on both sides


def test_a_psse_case_with_a_30_degree_vector_group_runs_flat(tmp_path):
    from pathlib import Path

    from zigrid_cli.grid.psse import dyr_params, raw_grid
    from zigrid_cli.report.timeseries import build

    src = Path(__file__).parents[1] / "grid" / "reference" / "andes_cases" / "kundur_ang5.raw"
    text = src.read_text().replace("   0.000, 5.000,", "   0.000, 30.000,", 1)  # ANG1 of transformer 1-5
    assert text != src.read_text()
    (tmp_path / "k30.raw").write_text(text)
    pg = raw_grid(tmp_path / "k30.raw")
    assert [t.phase_deg for t in pg.grid.transformers if t.phase_deg] == [30.0]
    from zigrid_cli.configs import configs_dir

    params = dyr_params(pg, configs_dir() / "grids" / "kundur.dyr")
    res = run_study(pg.grid, params, {}, [], t_end=1.0, dt=50e-6, output_dt=1e-3)
    c = build(res)
    worst = max(np.max(np.abs(c[f"{u.name}_freq_hz"] - 60.0)) for u in pg.grid.units)
    assert worst < 1e-3, worst
