"""The Bergeron (travelling-wave) line against closed forms.

(a) a lossless line energised by a step through R_s = Z_c into an open end: the
lattice diagram says the far end is 0 until tau, then 2 x the incident E/2 = E;
the sending end is E/2 until 2 tau (the reflection), then E, with no further
reflection (the source is matched). Linear interpolation between stored steps
spreads each wavefront over at most one step per transit: the tests allow one
step at the first arrival and two at the return, and want the plateaus exact.
(b) terminated in Z_c: no reflection; the far end is the sending end delayed by
tau (the ring buffer's linear interpolation, to round-off; against the analog
sinusoid within the interpolation error (w dt)^2/8).
(c) the IEEE 9-bus system with all six lines Bergeron against the pi lines.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from zigrid_cli.components import ConstantImpedanceLoad, LineBergeron, VoltageSource
from zigrid_cli.errors import InputError
from zigrid_cli.network import NetworkBuilder
from zigrid_cli.network.bergeron import constants, exact_two_port, two_port
from zigrid_cli.solver import Simulation
from zigrid_cli.solver.measure import fundamental

ZC = 0.7
E = 1.0


def _step_line(tau, dt, r_far=None, t_max=3e-3):
    """DC source E behind Z_c (phase a only used) -> lossless line -> open or R."""
    nb = NetworkBuilder(frequency_hz=0.0)
    nb.add_bus(1)
    nb.add_bus(2)
    for p in range(3):
        nb.series_rl(nb.bus_nodes[1][p], -1, ZC, 0.0, name=f"S.{p}", emf=E)
        nb.travelling_wave(nb.bus_nodes[1][p], nb.bus_nodes[2][p], ZC, 0.0, tau, name=f"L.{p}")
        if r_far is not None:
            nb.resistor(nb.bus_nodes[2][p], -1, r_far, name=f"R.{p}")
    sim = Simulation(nb.build(), dt, t_max=t_max, start="zero")
    sim.advance_to(t_max)
    return sim.t(), sim.bus_v(1)[:, 0], sim.bus_v(2)[:, 0]


@pytest.mark.parametrize("tau", [333e-6, 300e-6, 51e-6, 50e-6])
def test_open_end_doubles_after_tau(tau):
    dt = 50e-6
    t, v1, v2 = _step_line(tau, dt)
    eps = 1e-9 * dt
    assert np.max(np.abs(v2[t <= tau + eps])) < 1e-12  # nothing arrives before tau (t - tau rounds)
    late = t >= tau + dt - eps
    assert np.max(np.abs(v2[late] - E)) < 1e-12  # 2 x the incident E/2, from one step after tau on
    mid = (t > eps) & (t < 2 * tau - dt - eps)
    if np.any(mid):
        assert np.max(np.abs(v1[mid] - E / 2)) < 1e-12  # the incident wave E Z_c/(R_s + Z_c)
    back = t >= 2 * tau + 2 * dt - eps
    assert np.max(np.abs(v1[back] - E)) < 1e-12  # the reflection, absorbed by the matched source
    assert np.all((v2 >= -1e-12) & (v2 <= E + 1e-12)) and np.all((v1 >= -1e-12) & (v1 <= E + 1e-12))


def test_matched_end_no_reflection_step():
    dt, tau = 50e-6, 333e-6
    t, v1, v2 = _step_line(tau, dt, r_far=ZC)
    assert np.max(np.abs(v1[t > 1e-9] - E / 2)) < 1e-12  # never a reflection
    assert np.max(np.abs(v2[t <= tau])) < 1e-12
    assert np.max(np.abs(v2[t >= tau + dt - 1e-12] - E / 2)) < 1e-12


def test_matched_end_delays_a_sinusoid():
    """60 Hz source behind Z_c, line into Z_c: v_far(t) = v_send(t - tau)."""
    f, dt, tau = 60.0, 50e-6, 333e-6
    w = 2 * math.pi * f
    # the line from per-unit X, B at the rated frequency: tau = sqrt(X B)/w, Z_c = sqrt(X/B)
    x, b = ZC * w * tau, w * tau / ZC
    ln = LineBergeron("L", 1, 2, 0.0, x, b)
    assert ln.travel_time(f) == pytest.approx(tau, rel=1e-12)
    assert constants(0.0, x / w, b / w)[0] == pytest.approx(ZC, rel=1e-12)
    nb = NetworkBuilder(frequency_hz=f)
    nb.add_bus(1)
    nb.add_bus(2)
    VoltageSource("S", 1, 1.0 + 0j, ZC, 0.0).build(nb)
    ln.build(nb)
    for p, node in enumerate(nb.bus_nodes[2]):
        nb.resistor(node, -1, ZC, name=f"R.{p}")
    sim = Simulation(nb.build(), dt, t_max=0.02, start="zero")
    sim.advance_to(0.02)
    t, v1, v2 = sim.t(), sim.bus_v(1)[:, 0], sim.bus_v(2)[:, 0]
    m = t >= tau + dt
    # the delay as the model takes it: linear interpolation of the stored steps
    assert np.max(np.abs(v2[m] - np.interp(t[m] - tau, t, v1))) < 1e-12
    assert np.max(np.abs(v1[t > 0] - 0.5 * np.cos(w * t[t > 0]))) < 1e-12  # matched: E/2, no reflection
    # against the analog delayed sinusoid: the interpolation error (w dt)^2/8 of the amplitude
    err = np.max(np.abs(v2[m] - 0.5 * np.cos(w * (t[m] - tau))))
    assert err <= 0.5 * (w * dt) ** 2 / 8 * (1 + 1e-6)
    assert err > 0.5 * (w * dt) ** 2 / 8 * 0.1  # (that is what is left)


R, X, B = 0.0320, 0.1610, 0.306  # line 5-7 of the 9-bus data
RS = 0.05
P, Q = 0.8, 0.3


def _source_line_load(model, start, dt=50e-6, t_max=0.1):
    nb = NetworkBuilder(frequency_hz=60.0)
    nb.add_bus(1)
    nb.add_bus(2)
    VoltageSource("S", 1, 1.0 + 0j, RS, 0.0).build(nb)
    model.build(nb)
    ConstantImpedanceLoad("LD", 2, P, Q, 1.0).build(nb)
    sim = Simulation(nb.build(), dt, t_max=t_max, start=start)
    sim.advance_to(t_max)
    return sim


def test_lossy_steady_state_and_flat_start():
    """A lossy line in steady state: the run starts on the discrete two-port's
    solution and stays there (flat to round-off); that solution is within the
    lumped-loss approximation of the exact distributed line's."""
    dt = 50e-6
    w = 2 * math.pi * 60.0
    sim = _source_line_load(LineBergeron("L12", 1, 2, R, X, B), "steady", dt)
    t = sim.t()
    zc, tau, _ = constants(R, X / w, B / w)
    y_load = complex(P, -Q)

    def solve(yp):
        Y = np.array([[1 / RS + yp[0, 0], yp[0, 1]], [yp[1, 0], yp[1, 1] + y_load]])
        return np.linalg.solve(Y, np.array([1.0 / RS, 0.0]))

    disc = solve(two_port(zc, R, tau, dt, w))
    exact = solve(exact_two_port(R, X / w, B / w, w))
    first, last = t < 0.05, t >= 0.05
    for bus, ref, ex in zip((1, 2), disc, exact):
        v = sim.bus_v(bus)[:, 0]
        a, b = fundamental(v[first], t[first], w), fundamental(v[last], t[last], w)
        assert abs(a - b) < 1e-12  # flat from the first step
        # on the discrete two-port's solution (the load's own trapezoidal warping, (w dt)^2/12: ~1e-6)
        assert abs(a - ref) < 1e-5
        assert abs(ref - ex) < 1e-4  # lumped R/4-R/2-R/4 and interpolation against the distributed line
    # a zero start decays onto the same steady state
    sim0 = _source_line_load(LineBergeron("L12", 1, 2, R, X, B), "zero", dt, t_max=0.8)
    t0 = sim0.t()
    late = t0 >= 0.7
    got = fundamental(sim0.bus_v(2)[late, 0], t0[late], w)
    assert abs(got - disc[1]) < 1e-4


def test_lossy_line_close_to_pi_for_a_short_line():
    """For this 590 us line the pi section's long-line error is below 1 % of Z."""
    w = 2 * math.pi * 60.0
    yp = exact_two_port(R, X / w, B / w, w)
    z_eq = -1 / yp[0, 1]
    assert abs(z_eq / complex(R, X) - 1) < 0.01


def test_travel_time_below_one_step_is_input_error():
    nb = NetworkBuilder(frequency_hz=60.0)
    nb.add_bus(1)
    nb.add_bus(2)
    VoltageSource("S", 1, 1.0 + 0j, RS, 0.0).build(nb)
    LineBergeron("L12", 1, 2, R, X, B, where="lines[0].model").build(nb)  # tau = 589 us
    ConstantImpedanceLoad("LD", 2, P, Q, 1.0).build(nb)
    net = nb.build()
    Simulation(net, 500e-6, t_max=0.01)
    with pytest.raises(InputError) as exc:
        Simulation(net, 600e-6, t_max=0.01)
    assert exc.value.field == "lines[0].model" and "L12" in exc.value.message and exc.value.exit_code == 2


def _cycle_mean(x, t, omega):
    """One-cycle moving average (the fundamental quantity a meter shows)."""
    n = int(round(2 * np.pi / omega / (t[1] - t[0])))
    c = np.cumsum(np.r_[0.0, x])
    y = x.copy()
    y[n:] = (c[n + 1:] - c[1:-n]) / n
    return y


def test_ieee9_all_lines_bergeron_against_pi(ieee9, ieee9_params):
    """All six 9-bus lines Bergeron (tau 275-654 us, all > 50 us) against the pi
    lines, in steady state and through a 20 MW load step at bus 5: one-cycle RMS
    bus voltages and units' P within 0.5 %, Q within 0.5 % of the unit's |S|. The
    difference is the pi section's long-line error (series Z up to -1.0 %, shunt
    B up to +0.5 % on line 6-9); against the equivalent pi (exact at 60 Hz), with
    the same power flow, the agreement is ten times closer."""
    from zigrid_cli.machines import layout as ML
    from zigrid_cli.powerflow import solve_power_flow
    from zigrid_cli.solver.grid_network import LoadStepSpec, build_study_network
    from zigrid_cli.solver.measure import positive_sequence_rms

    def equivalent_pi(ln):
        z, y = complex(ln.r_pu, ln.x_pu), 1j * ln.b_pu
        gl = np.sqrt(z * y)
        zz, yy = z * np.sinh(gl) / gl, y * np.tanh(gl / 2) / (gl / 2)
        return ln.model_copy(update={"r_pu": zz.real, "x_pu": zz.imag, "b_pu": yy.imag})

    grids = {
        "pi": ieee9,
        "bergeron": ieee9.model_copy(update={"lines": [ln.model_copy(update={"model": "bergeron"}) for ln in ieee9.lines]}),
        "eqpi": ieee9.model_copy(update={"lines": [equivalent_pi(ln) for ln in ieee9.lines]}),
    }
    dt, t_end = 50e-6, 2.0
    out = {}
    for pf_of in ("pi", "eqpi"):
        pf = solve_power_flow(grids[pf_of])
        for name in ("pi", "bergeron") if pf_of == "pi" else ("eqpi", "bergeron"):
            st = build_study_network(grids[name], pf, ieee9_params, {}, load_steps=(LoadStepSpec("step", 5, 0.2, 0.05),))
            sim = Simulation(st.net, dt, t_max=t_end, record_every=4, units=st.units, s_base_mva=ieee9.s_base_mva)
            sim.advance_to(1.0)
            sim.close("LOAD step")
            sim.advance_to(t_end)
            assert sim.status == "running"
            t = sim.t()
            out[pf_of, name] = (
                t,
                {b.id: positive_sequence_rms(sim.bus_v(b.id), t, sim.omega) for b in ieee9.buses},
                {u.name: _cycle_mean(sim.unit_alg(u.name, ML.PE), t, sim.omega) for u in st.units},
                {u.name: _cycle_mean(sim.unit_alg(u.name, ML.QE), t, sim.omega) for u in st.units},
            )

    def worst(ref, other):
        t, va, pa, qa = ref
        _, vb, pb, qb = other
        m = t >= 0.1
        dv = max(np.max(np.abs(vb[k][m] / va[k][m] - 1)) for k in va)
        dp = max(np.max(np.abs(pb[u][m] / pa[u][m] - 1)) for u in pa)
        dq = max(np.max(np.abs(qb[u][m] - qa[u][m]) / np.hypot(pa[u][m], qa[u][m])) for u in pa)
        return dv, dp, dq

    dv, dp, dq = worst(out["pi", "pi"], out["pi", "bergeron"])
    assert dv < 0.005 and dp < 0.005 and dq < 0.005, (dv, dp, dq)
    dv2, dp2, dq2 = worst(out["eqpi", "eqpi"], out["eqpi", "bergeron"])
    assert dv2 < 0.001 and dp2 < 0.002 and dq2 < 0.001, (dv2, dp2, dq2)
    assert dv2 < dv / 1.5 and dq2 < dq / 3


def test_all_bergeron_9bus_starts_at_its_power_flow(ieee9, ieee9_params):
    """The power flow takes a Bergeron line as the distributed line's exact two-port
    (powerflow/ybus.py); the EMT's discrete travelling-wave model (lumped losses,
    interpolated delay) then starts at it: one-cycle RMS bus voltages and the units'
    P, Q against the power flow, from independent code paths."""
    from zigrid_cli.machines import layout as ML
    from zigrid_cli.powerflow import solve_power_flow
    from zigrid_cli.solver.grid_network import build_study_network
    from zigrid_cli.solver.measure import positive_sequence_rms

    grid = ieee9.model_copy(update={"lines": [ln.model_copy(update={"model": "bergeron"}) for ln in ieee9.lines]})
    pf = solve_power_flow(grid)
    st = build_study_network(grid, pf, ieee9_params, {})
    sim = Simulation(st.net, 50e-6, t_max=0.2, record_every=4, units=st.units, s_base_mva=grid.s_base_mva)
    sim.advance_to(0.2)
    t = sim.t()
    m = t >= 1 / 60
    for k, b in enumerate(grid.buses):
        v = positive_sequence_rms(sim.bus_v(b.id), t, sim.omega)[m]
        assert np.max(np.abs(v - pf.vm()[k])) < 1e-4, b.id  # 3.3e-5 measured; 4.9e-4 with the pi power flow
    for u in st.units:
        s = pf.unit_s[u.name]
        p = _cycle_mean(sim.unit_alg(u.name, ML.PE), t, sim.omega)[m]
        q = _cycle_mean(sim.unit_alg(u.name, ML.QE), t, sim.omega)[m]
        # 3.5e-4 pu (0.035 MW) measured, the lumped losses against the distributed
        # ones; 3.0e-3 pu with the pi power flow
        assert np.max(np.abs(p - s.real)) < 5e-4 and np.max(np.abs(q - s.imag)) < 5e-4, u.name


def test_a_scenario_chooses_bergeron_per_line_and_stays_one_island(tmp_path):
    """``lines: {"5-7": {model: bergeron}}`` in a scenario: the run is one grid (the verdict's
    islands follow the line's two ends, which share no matrix entry), and a line shorter than
    one step is refused at its scenario line (exit 2, nothing written)."""
    import json

    from tests.scenario_helpers import LOADSTEP, write, zigrid

    doc = dict(LOADSTEP, name="berg", lines={"5-7": {"model": "bergeron"}, "7-8": {"model": "bergeron"}})
    doc["simulation"] = dict(doc["simulation"], t_end=0.8)
    r = zigrid("run", write(tmp_path, doc), "--out", tmp_path / "ok", "--quiet", "--no-plots")
    assert r.returncode == 0, r.stderr
    m = json.loads((tmp_path / "ok" / "metrics.json").read_text())
    assert "islands" not in m and m["verdict"] != "lost", m.get("reason")
    doc["simulation"]["dt"] = 500e-6
    r = zigrid("run", write(tmp_path, doc, "coarse.yaml"), "--out", tmp_path / "bad", "--quiet")
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 2 and len(lines) == 1, r.stderr
    assert "coarse.yaml:" in lines[0] and "lines.7-8.model: line 7-8: the Bergeron model needs" in lines[0], r.stderr
    assert not (tmp_path / "bad").exists()
    doc["simulation"]["dt"] = 50e-6
    doc["lines"] = {"5-9": {"model": "bergeron"}}
    r = zigrid("run", write(tmp_path, doc, "unknown.yaml"), "--out", tmp_path / "bad2", "--quiet")
    assert r.returncode == 2 and "lines.5-9: unknown line 5-9" in r.stderr, r.stderr


def test_history_overflow_stops_the_run():
    """Three stored steps per step for longer than one travel time outgrow the ring
    buffer (2 tau/dt + 64 slots): the run stops with an error instead of reading
    overwritten history."""
    from zigrid_cli.errors import SimulationError

    nb = NetworkBuilder(frequency_hz=60.0)
    nb.add_bus(1)
    nb.add_bus(2)
    VoltageSource("S", 1, 1.0 + 0j, RS, 0.0).build(nb)
    LineBergeron("L12", 1, 2, R, X, B).build(nb)  # tau = 589 us: 118 steps of 5 us
    ConstantImpedanceLoad("LD", 2, P, Q, 1.0).build(nb)
    dt = 5e-6
    sim = Simulation(nb.build(), dt, t_max=0.01, start="steady")
    with pytest.raises(SimulationError, match="history buffer overflowed"):
        for k in range(400):
            for f in (0.3, 0.6, 1.0):  # two shortened steps, then back on the grid
                sim.advance_to((k + f) * dt)
    # two stored steps per step fit
    sim = Simulation(nb.build(), dt, t_max=0.01, start="steady")
    for k in range(400):
        for f in (0.5, 1.0):
            sim.advance_to((k + f) * dt)
    assert sim.status == "running"
