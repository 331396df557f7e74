"""The unit integrator (machines/kernel.py, "Integration"): the choice between PEC
and PECE from the unit's fastest eigenvalue, the stability bounds it rests on, and
the rotor frame carried by rotation."""

from __future__ import annotations

import copy

import numpy as np
import pytest

from zigrid_cli.machines import layout as L
from zigrid_cli.machines.unit import PEC_LIMIT
from zigrid_cli.solver import Simulation
from zigrid_cli.solver.grid_network import build_study_network

DT = 50e-6


def _sim(grid, pf, params, t_max: float) -> Simulation:
    st = build_study_network(grid, pf, params, {})
    return Simulation(st.net, DT, t_max=t_max, record_every=20, units=st.units)


def _stability_radius(pec: bool, angle: float) -> float:
    """Largest |z| on the ray z = r exp(j angle) for which AB2 + trapezoidal, in PEC or
    PECE mode, is stable on y' = lambda y (the amplification matrix of one step on
    (x_n, h f_n, h f_{n-1}))."""
    def amp(z):
        M = np.zeros((3, 3), complex)
        for j, e in enumerate(np.eye(3)):
            x, gf, gfp = e
            xs = x + 1.5 * gf - 0.5 * gfp
            w = z * xs
            x1 = x + 0.5 * (gf + w)
            M[:, j] = [x1, w if pec else z * x1, gf]
        return np.max(np.abs(np.linalg.eigvals(M)))
    r = 0.0
    for rr in np.arange(1, 3001) * 1e-3:
        if amp(rr * np.exp(1j * angle)) > 1.0 + 1e-12:
            break
        r = rr
    return r


def test_the_stability_bounds_the_choice_rests_on():
    # the figures of the kernel's docstring: PEC 0.5 on the negative real axis and at
    # least 0.5 towards the imaginary axis; PECE 2 and 1.33
    assert _stability_radius(True, np.pi) == pytest.approx(0.5, abs=2e-3)
    assert _stability_radius(False, np.pi) == pytest.approx(2.0, abs=2e-3)
    assert min(_stability_radius(True, a) for a in np.radians([95, 120, 150])) >= 0.5
    assert min(_stability_radius(False, a) for a in np.radians([95, 120, 150])) >= 1.33
    assert PEC_LIMIT <= 0.25 * _stability_radius(True, np.pi)


def test_the_fastest_mode_of_the_9bus_units_is_their_transducer(ieee9, ieee9_pf, ieee9_params):
    # with the currents held, V_M' = (V_t - V_M)/T_R decouples: eigenvalue -1/T_R,
    # the fastest of these units (T_R = 20 ms, T''d0 = 30 ms and slower)
    sim = _sim(ieee9, ieee9_pf, ieee9_params, 0.01)
    for m, u in enumerate(sim.units):
        assert sim.unit_hlambda[m] == pytest.approx(DT / u.params.exciter.tr_s, rel=1e-5)
        assert sim.un.P[m, L.PECE] == 0.0


def _stiff(params, tr_s: float):
    out = copy.deepcopy(params)
    out["G1"].sg.exciter.tr_s = tr_s
    return out


def test_a_stiff_unit_gets_the_final_evaluation(ieee9, ieee9_pf, ieee9_params):
    # T_R = 35 us at 50 us: h lambda = -1.43, outside PEC's region (0.5), inside PECE's (2)
    params = _stiff(ieee9_params, 35e-6)
    sim = _sim(ieee9, ieee9_pf, params, 0.3)
    assert sim.unit_hlambda[0] == pytest.approx(DT / 35e-6, rel=1e-5)
    assert list(sim.un.P[:, L.PECE]) == [1.0, 0.0, 0.0]
    sim.advance_to(0.3)
    assert sim.status == "running"
    vm = sim.rec.ux[: sim.n_rows, 0, L.VM]
    assert np.max(np.abs(vm - vm[0])) < 1e-6

    # the same unit forced to PEC: the transducer's mode grows from rounding
    forced = _sim(ieee9, ieee9_pf, params, 0.3)
    forced.un.P[0, L.PECE] = 0.0
    forced.advance_to(0.3)
    assert forced.status == "diverged" and forced.time < 0.05


def test_the_rotor_frame_stays_on_the_exact_angle(ieee9, ieee9_pf, ieee9_params):
    # a load step moves the rotors; cos and sin are carried by turns between exact
    # evaluations (every 256 steps): after 2 s the frame matches cos(w t + delta - pi/2)
    from zigrid_cli.events import LoadStepEvent
    from zigrid_cli.solver.study import run_study

    r = run_study(ieee9, ieee9_params, {}, [LoadStepEvent(0.2, 5, 0.3, 0.0001, "ls5")], t_end=2.0, dt=DT)
    A = r.sim.un.A
    for m in range(A.shape[0]):
        th = r.sim.omega * A[m, L.THETA_T] + A[m, L.THETA_D] - 0.5 * np.pi
        assert A[m, L.THETA_N] < 255  # the last frame was turned, not taken exactly
        assert abs(A[m, L.THETA_C] - np.cos(th)) < 1e-12
        assert abs(A[m, L.THETA_S] - np.sin(th)) < 1e-12


@pytest.mark.parametrize("pece", [False, True])
def test_a_unit_out_of_service_keeps_its_states(ieee9, ieee9_pf, ieee9_params, pece):
    """The state loops run over every unit at once (machines/kernel.py): a unit that
    has left service must keep its states, bit for bit, from its last pole's opening
    on, while the others move (G2 tripped; with PECE, the stiff G1 of the test above
    takes the final evaluation, a path of its own in the correction)."""
    params = _stiff(ieee9_params, 35e-6) if pece else ieee9_params
    sim = _sim(ieee9, ieee9_pf, params, 0.5)
    assert (sim.un.P[0, L.PECE] == 1.0) == pece
    sim.advance_to(0.1)
    sim.open("UNIT G2")
    sim.advance_to(0.5)
    assert sim.status == "running"
    t_out = [t for t, what in sim.events if what == "UNIT G2: out of service"]
    assert len(t_out) == 1
    t = sim.rec.t[: sim.n_rows]
    after = t > t_out[0] + 1e-9
    m = [u.name for u in sim.units].index("G2")
    ux = sim.rec.ux[: sim.n_rows]
    frozen = ux[after, m, :]
    assert after.sum() > 300
    assert np.array_equal(frozen, np.broadcast_to(frozen[0], frozen.shape))
    # the others move: their speeds change after the trip
    for k in range(len(sim.units)):
        if k != m:
            assert np.ptp(ux[after, k, L.OMEGA]) > 1e-5
