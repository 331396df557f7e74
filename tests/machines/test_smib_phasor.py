"""One machine against a stiff bus: the EMT machine models against a phasor-domain
solution of the same machine written here (scipy), for both model levels.

System: G1 (data of the 9-bus G2: salient transient reactances, H = 6.4 s) at a
16.5 kV bus, a step-up transformer (X 0.0625) and a line (0.01 + j0.085, B 0.176)
to bus 3, where a source behind X = 1e-3 pu holds the voltage. No exciter, no
governor (constant Efd and T_m): the rotor swings freely after a 30 MW
constant-impedance load is connected at bus 2 at t = 0.2 s.

Reference (phasor domain, Sauer & Pai): the same rotor equations as the model
docstrings; the stator and the network algebraic at rated frequency (no stator
transients, w = 1 in the stator, no line dynamics). The EMT has both, so the two
agree to within 1 % of the swing (0.1 % measured).
"""

from __future__ import annotations


import numpy as np
import pytest
from scipy.integrate import solve_ivp

from zigrid_cli.grid.model import Grid
from zigrid_cli.grid.units import SourceParams, UnitParams
from zigrid_cli.machines import layout as L
from zigrid_cli.machines.models.genrou import GenrouParams
from zigrid_cli.machines.models.two_axis import TwoAxisParams
from zigrid_cli.machines.unit import SgParams
from zigrid_cli.powerflow import solve_power_flow
from zigrid_cli.events import LoadStepEvent
from zigrid_cli.solver.study import run_study

GRID = Grid.model_validate({
    "name": "smib", "frequency_hz": 60.0, "s_base_mva": 100.0,
    "buses": [{"id": 1, "v_base_kv": 16.5}, {"id": 2, "v_base_kv": 230.0}, {"id": 3, "v_base_kv": 230.0}],
    "transformers": [{"from": 1, "to": 2, "x_pu": 0.0625}],
    "lines": [{"from": 2, "to": 3, "r_pu": 0.01, "x_pu": 0.085, "b_pu": 0.176}],
    "loads": [{"bus": 2, "p_mw": 20.0, "q_mvar": 5.0}],
    "units": [{"name": "G1", "bus": 1, "p_mw": 120.0, "v_set_pu": 1.02, "rating_mva": 192.0},
              {"name": "INF", "bus": 3, "slack": True, "v_set_pu": 1.0, "rating_mva": 1e4}],
})
XINF = 1e-3
STEP_T, STEP_P = 0.2, 0.30

MACHINES = {
    "two_axis": TwoAxisParams(h_s=6.4, xd_pu=0.8958, xq_pu=0.8645, xd1_pu=0.1198, xq1_pu=0.1969,
                              xl_pu=0.0521, td10_s=6.0, tq10_s=0.535),
    "genrou": GenrouParams(h_s=6.4, xd_pu=0.8958, xq_pu=0.8645, xd1_pu=0.1198, xq1_pu=0.1969, xd2_pu=0.09272,
                           xq2_pu=0.09272, xl_pu=0.0521, td10_s=6.0, tq10_s=0.535, td20_s=0.03, tq20_s=0.05),
}


def params(model):
    return {
        "G1": UnitParams(rating_mva=192.0, source=SourceParams(x_pu=0.1198), sg=SgParams(machine=MACHINES[model])),
        "INF": UnitParams(rating_mva=1e4, source=SourceParams(x_pu=XINF)),
    }


def phasor_reference(model, t_end):
    """Rotor equations + algebraic stator and network, integrated with scipy."""
    pf = solve_power_flow(GRID)
    m = MACHINES[model]
    sb = GRID.s_base_mva
    # Network admittance seen by the machine terminal (bus 1): buses 1..3 plus the
    # stiff source at bus 3; loads as admittances at their power-flow voltage.
    def ybus(step):
        Y = np.zeros((3, 3), complex)
        y = 1 / 0.0625j
        Y[0, 0] += y; Y[1, 1] += y; Y[0, 1] -= y; Y[1, 0] -= y
        yl = 1 / complex(0.01, 0.085)
        Y[1, 1] += yl + 0.088j; Y[2, 2] += yl + 0.088j; Y[1, 2] -= yl; Y[2, 1] -= yl
        v2 = abs(pf.bus_v(2))
        Y[1, 1] += complex(20.0, -5.0) / sb / v2**2
        if step:
            Y[1, 1] += STEP_P / v2**2
        Y[2, 2] += 1 / (1j * XINF)
        return Y
    v3, s3 = pf.bus_v(3), pf.unit_s["INF"]
    e_inf = v3 + 1j * XINF * np.conj(s3 / v3)
    # Thevenin at bus 1: V1 = E_th + Z_th I_gen (I_gen injected into bus 1)
    def thevenin(step):
        Y = ybus(step)
        Z = np.linalg.inv(Y)
        j_src = np.zeros(3, complex)
        j_src[2] = e_inf / (1j * XINF)
        v_open = Z @ j_src
        return v_open[0], Z[0, 0]
    th = {False: thevenin(False), True: thevenin(True)}
    two = model == "two_axis"
    xdi = m.xd1_pu if two else m.xd2_pu
    xqi = m.xq1_pu if two else m.xq2_pu

    def psi2(x):
        eq1, psi1d, ed1, psi2q = x[0], x[1], x[2], x[3]
        if two:
            return eq1, -ed1
        kd1 = (m.xd2_pu - m.xl_pu) / (m.xd1_pu - m.xl_pu)
        kq1 = (m.xq2_pu - m.xl_pu) / (m.xq1_pu - m.xl_pu)
        return kd1 * eq1 + (1 - kd1) * psi1d, -kq1 * ed1 + (1 - kq1) * psi2q

    def currents(x, t):
        eth, zth = th[t >= STEP_T]
        delta = x[4]
        rot = np.exp(1j * (delta - np.pi / 2))
        pd, pq = psi2(x)
        # stator (w = 1): v_d = -psi_q = X''q i_q - psi''_q ; v_q = psi_d = -X''d i_d + psi''_d
        # network: v = E_th + Z_th i  (in dq: multiply by rot^-1)
        e = eth / rot
        z = zth
        # unknowns i_d, i_q, from v_d + j v_q = e + z (i_d + j i_q):
        #   v_d: xqi i_q - pq = Re(e) + z.r i_d - z.i i_q ;  v_q: -xdi i_d + pd = Im(e) + z.i i_d + z.r i_q
        A = np.array([[-z.real, xqi + z.imag], [-xdi - z.imag, -z.real]])
        b = np.array([e.real + pq, e.imag - pd])
        i_d, i_q = np.linalg.solve(A, b)
        return i_d, i_q, pd - xdi * i_d, pq - xqi * i_q

    def f(t, x):
        i_d, i_q, psid, psiq = currents(x, t)
        eq1, psi1d, ed1, psi2q, delta, w = x
        d = np.zeros(6)
        if two:
            d[0] = (-eq1 - (m.xd_pu - m.xd1_pu) * i_d + efd) / m.td10_s
            d[2] = (-ed1 + (m.xq_pu - m.xq1_pu) * i_q) / m.tq10_s
        else:
            xd1l, xq1l = m.xd1_pu - m.xl_pu, m.xq1_pu - m.xl_pu
            d[0] = (-eq1 - (m.xd_pu - m.xd1_pu) * (i_d - (m.xd1_pu - m.xd2_pu) / xd1l**2 * (psi1d + xd1l * i_d - eq1)) + efd) / m.td10_s
            d[1] = (-psi1d + eq1 - xd1l * i_d) / m.td20_s
            d[2] = (-ed1 + (m.xq_pu - m.xq1_pu) * (i_q - (m.xq1_pu - m.xq2_pu) / xq1l**2 * (psi2q + xq1l * i_q + ed1))) / m.tq10_s
            d[3] = (-psi2q - ed1 - xq1l * i_q) / m.tq20_s
        te = psid * i_q - psiq * i_d
        d[4] = 2 * np.pi * 60 * (w - 1)
        d[5] = (tm - te) / (2 * m.h_s)
        return d

    # equilibrium at the power flow (analog network), as the EMT initialises
    v1, s1 = pf.bus_v(1), pf.unit_s["G1"]
    i1 = np.conj(s1 / v1)
    delta0 = np.angle(v1 + 1j * m.xq_pu * i1)
    rot = np.exp(-1j * (delta0 - np.pi / 2))
    idq, vdq = i1 * rot, v1 * rot
    i_d, i_q = idq.real, idq.imag
    ed1 = (m.xq_pu - m.xq1_pu) * i_q
    if two:
        eq1 = vdq.imag + m.xd1_pu * i_d
        x0 = [eq1, 0.0, ed1, 0.0, delta0, 1.0]
    else:
        psid = vdq.imag
        eq1 = psid + m.xd1_pu * i_d
        x0 = [eq1, eq1 - (m.xd1_pu - m.xl_pu) * i_d, ed1, -ed1 - (m.xq1_pu - m.xl_pu) * i_q, delta0, 1.0]
    efd = eq1 + (m.xd_pu - m.xd1_pu) * i_d
    tm = (s1 * 1.0).real
    sol = solve_ivp(f, (0, t_end), x0, max_step=1e-3, rtol=1e-9, atol=1e-11, dense_output=True)
    return sol


@pytest.mark.parametrize("model", ["two_axis", "genrou"])
def test_swing_against_phasor_model(model):
    t_end = 3.0
    p = params(model)
    p["G1"].sg.exciter = None
    p["G1"].sg.governor = None
    r = run_study(GRID, p, {"G1": "sg", "INF": "source"}, [LoadStepEvent(STEP_T, 2, STEP_P, 0.0, "ls")],
                  t_end=t_end, dt=20e-6, output_dt=1e-3)
    t = r.sim.t()
    d_emt = r.sim.unit_state("G1", L.DELTA)
    w_emt = r.sim.unit_state("G1", L.OMEGA)
    ref = phasor_reference(model, t_end)
    d_ref, w_ref = ref.sol(t)[4], ref.sol(t)[5]
    # same starting point (the EMT on its discrete steady state: within 1e-4 rad)
    assert abs(d_emt[0] - d_ref[0]) < 1e-3
    swing = np.max(np.abs(d_ref - d_ref[0]))
    assert swing > np.radians(2.0)  # a real swing
    after = t > STEP_T
    assert np.max(np.abs((d_emt - d_emt[0]) - (d_ref - d_ref[0]))[after]) < 0.01 * swing
    assert np.max(np.abs(w_emt - w_ref)) < 0.01 * np.max(np.abs(w_ref - 1))
