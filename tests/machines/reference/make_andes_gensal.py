#!/usr/bin/env python3
"""Independent phasor-domain (RMS) reference for zigrid's GENSAL (machines/models/gensal.py):
one machine against an infinite bus in ANDES 2.0.0, whose GENROU with X'q = Xq is
GENSAL without saturation (ANDES has no GENSAL; with X'q = Xq GENROU's T'q0 equation
only decays E'd, which starts at zero, and its transient q winding carries no flux, so
its remaining q-axis equation is GENSAL's: gensal.py's docstring).

What
----
The system of tests/machines/test_smib_phasor.py: G1 at bus 1 (16.5 kV), a step-up
transformer (X 0.0625) to bus 2 (230 kV), a line 2-3 (R 0.01, X 0.085, total B 0.176),
a 20 MW + 5 Mvar load at bus 2, and at bus 3 the infinite bus: the slack (1.0 pu,
0 deg) held by a GENCLS with X'd = 1e-3 pu and M = 2e7 s (zigrid: an ideal source
behind 1e-3 pu). All per unit on 100 MVA, 60 Hz. Power flow: G1 a PV generator, 120 MW
at 1.02 pu.

G1: ANDES GENROU, Sn = 100 MVA (its data are the system-base data zigrid gets):
H 6.4 s (M 12.8), D 0, R_a 0, Xd 0.8958, Xq = X'q 0.8645, X'd 0.1198, X''d = X''q
0.09272, Xl 0.0521, T'd0 6.0 s, T''d0 0.03 s, T''q0 0.05 s (T'q0 0.535 s, which does not
matter with X'q = Xq), S(1.0) = S(1.2) = 0; no exciter (constant Efd), no governor
(constant T_m). Loads constant impedance (PQ p2z = q2z = 1).

Cases (the event at t = 1 s, runs to 6 s):

* ``loadstep``: a 30 MW constant-impedance load switched on at bus 2 (a Shunt of
  g = 0.30 / V2^2 at the power-flow voltage V2, toggled on);
* ``fault``: a three-phase resistive fault at bus 2 (ANDES Fault, rf = 0.1 pu, xf = 0)
  cleared after 0.1 s (nothing tripped).

Integration: ANDES's implicit trapezoidal rule at the fixed step h = 1/600 s, tol 1e-6,
TDS.criteria = 0 (the settings of the other reference scripts here).

Outputs: ``andes_gensal.json`` (ANDES version, the data, the initial point: delta, Efd,
T_m, E'q, the event settings; per case the extremes of delta and omega) and
``andes_gensal_<case>.csv`` (time_s, G1 delta_rad, omega_pu, pe_pu (ANDES GENROU.Pe),
vf_pu, bus2 v_pu, at ANDES's own time points, repeated event points dropped).

How to re-run (Python with ``pip install andes==2.0.0``, here /work/andes-venv)::

    /work/andes-venv/bin/python tests/machines/reference/make_andes_gensal.py
"""

import json
import os
import sys
import tempfile

import numpy as np

import andes

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "grid", "reference"))
import andes_tds  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
F_N, S_BASE, H_STEP = 60.0, 100.0, 1.0 / 600.0
T_EVENT, T_FINAL = 1.0, 6.0
STEP_P = 0.30  # pu, at bus 2, at the power-flow voltage
FAULT_RF, FAULT_DURATION = 0.1, 0.1
X_INF, M_INF = 1e-3, 2e7
#: G1, system base (= its Sn): the GENSAL data, X'q = Xq for ANDES's GENROU
G1 = dict(H=6.4, D=0.0, ra=0.0, xd=0.8958, xq=0.8645, xd1=0.1198, xd2=0.09272, xl=0.0521,
          Td10=6.0, Td20=0.03, Tq20=0.05)
TQ10 = 0.535  # GENROU's T'q0: no effect with X'q = Xq
BUSES = ((1, 16.5), (2, 230.0), (3, 230.0))
CONFIG = {
    'PQ': dict(pq2z=0, p2p=0.0, p2i=0.0, p2z=1.0, q2q=0.0, q2i=0.0, q2z=1.0),
    'TDS': dict(method='trapezoid', tf=T_FINAL, tstep=H_STEP, fixt=1, shrinkt=0, tol=1e-6, no_tqdm=1, criteria=0),
    'PFlow': dict(tol=1e-10, max_iter=30),
}


def records(case=None, v2=None):
    """ANDES JSON records of the case (``case`` None: the power flow only)."""
    kv = dict(BUSES)
    rec = {'_config': [dict(section=s, key=k, value=v) for s, kvs in CONFIG.items() for k, v in kvs.items()]}
    rec['Bus'] = [dict(idx=b, u=1, name=f'Bus{b}', Vn=vn, v0=1.0, a0=0.0, vmax=1.5, vmin=0.5, area=1, zone=1,
                       owner=1) for b, vn in BUSES]
    line = dict(u=1, Sn=S_BASE, fn=F_N, g=0.0, b1=0.0, g1=0.0, b2=0.0, g2=0.0, tap=1.0, phi=0.0)
    rec['Line'] = [dict(idx='T1-2', name='T1-2', bus1=1, bus2=2, Vn1=kv[1], Vn2=kv[2], r=0.0, x=0.0625, b=0.0,
                        trans=1, **line),
                   dict(idx='L2-3', name='L2-3', bus1=2, bus2=3, Vn1=kv[2], Vn2=kv[3], r=0.01, x=0.085, b=0.176,
                        trans=0, **line)]
    rec['PQ'] = [dict(idx='PQ2', u=1, name='Load2', bus=2, Vn=kv[2], p0=0.2, q0=0.05, vmax=1.5, vmin=0.5,
                      owner=1)]
    lim = dict(pmax=999.0, pmin=-999.0, qmax=999.0, qmin=-999.0, vmax=1.5, vmin=0.5, ra=0.0, xs=0.3)
    rec['PV'] = [dict(idx=1, u=1, name='G1', bus=1, busr=1, Sn=S_BASE, Vn=kv[1], p0=1.2, q0=0.0, v0=1.02, **lim)]
    rec['Slack'] = [dict(idx=3, u=1, name='INF', bus=3, busr=3, Sn=S_BASE, Vn=kv[3], p0=0.0, q0=0.0, v0=1.0,
                         a0=0.0, **lim)]
    g = G1
    rec['GENROU'] = [dict(idx=1, u=1, name='G1', bus=1, gen=1, Sn=S_BASE, Vn=kv[1], fn=F_N, M=2.0 * g['H'],
                          D=g['D'], ra=g['ra'], xl=g['xl'], xd=g['xd'], xq=g['xq'], xd1=g['xd1'], xq1=g['xq'],
                          xd2=g['xd2'], xq2=g['xd2'], Td10=g['Td10'], Tq10=TQ10, Td20=g['Td20'],
                          Tq20=g['Tq20'], S10=0.0, S12=0.0, kp=0.0, kw=0.0, gammap=1.0, gammaq=1.0)]
    rec['GENCLS'] = [dict(idx=3, u=1, name='INF', bus=3, gen=3, Sn=S_BASE, Vn=kv[3], fn=F_N, M=M_INF, D=0.0,
                          ra=0.0, xd1=X_INF, kp=0.0, kw=0.0, gammap=1.0, gammaq=1.0)]
    if case == 'loadstep':
        rec['Shunt'] = [dict(idx='SH2', u=0, name='Step2', bus=2, Sn=S_BASE, Vn=kv[2], fn=F_N,
                             g=STEP_P / v2 ** 2, b=0.0)]
        rec['Toggle'] = [dict(idx='ON_SH2', u=1, name='ON_SH2', model='Shunt', dev='SH2', t=T_EVENT)]
    elif case == 'fault':
        rec['Fault'] = [dict(idx='F2', u=1, name='F2', bus=2, tf=T_EVENT, tc=T_EVENT + FAULT_DURATION,
                             rf=FAULT_RF, xf=0.0)]
    elif case is not None:
        raise ValueError(case)
    return rec


def load(rec, tmp):
    path = os.path.join(tmp, 'case.json')
    with open(path, 'w') as fh:
        json.dump(rec, fh, indent=1)
    ss = andes.load(path, default_config=True, no_output=True, setup=True)
    for sec, kvs in CONFIG.items():
        cfg = getattr(ss, sec).config
        for k, v in kvs.items():
            setattr(cfg, k, v)
    c = ss.PQ.config
    assert (c.p2p, c.p2i, c.p2z, c.q2q, c.q2i, c.q2z, c.pq2z) == (0, 0, 1, 0, 0, 1, 0)
    assert ss.GENROU.n == 1 and ss.GENCLS.n == 1
    assert ss.GENROU.xq1.v[0] == ss.GENROU.xq.v[0] and ss.GENROU.SAT_B.v[0] == 0.0
    if not ss.PFlow.run() or not ss.PFlow.converged:
        raise RuntimeError('power flow did not converge')
    return ss


def main():
    andes.config_logger(stream_level=40)
    out = dict(description="ANDES 2.0.0 GENROU with X'q = Xq (= GENSAL unsaturated) against an infinite bus; "
                           "see make_andes_gensal.py",
               andes_version=andes.__version__, python=sys.version.split()[0],
               integration=dict(method='trapezoid', h_s=H_STEP, tf_s=T_FINAL),
               machine=dict(G1, Tq10=TQ10, xq1=G1['xq'], xq2=G1['xd2'], s_base_mva=S_BASE),
               infinite_bus=dict(x_pu=X_INF, M_s=M_INF),
               events=dict(t_s=T_EVENT, loadstep=dict(bus=2, p_pu=STEP_P),
                           fault=dict(bus=2, rf_pu=FAULT_RF, xf_pu=0.0, duration_s=FAULT_DURATION)),
               cases={})
    with tempfile.TemporaryDirectory(prefix='andes_gensal_') as tmp:
        base = load(records(), tmp)
        v2 = float(base.Bus.v.v[base.Bus.idx.v.index(2)])
        out['powerflow'] = dict(v2_pu=v2, v1_pu=float(base.Bus.v.v[0]), a1_rad=float(base.Bus.a.v[0]))
        for case in ('loadstep', 'fault'):
            ss = load(records(case, v2), tmp)
            t, x, y = andes_tds.run_tds(ss)
            g = ss.GENROU
            cols = np.column_stack([x[:, int(g.delta.a[0])], x[:, int(g.omega.a[0])], y[:, int(g.Pe.a[0])],
                                    y[:, int(g.vf.a[0])], y[:, int(ss.Bus.v.a[ss.Bus.idx.v.index(2)])]])
            csv = f'andes_gensal_{case}.csv'
            with open(os.path.join(HERE, csv), 'w') as fh:
                fh.write('time_s,G1_delta_rad,G1_omega_pu,G1_pe_pu,G1_vf_pu,bus2_v_pu\n')
                for tk, r in zip(t, cols):
                    fh.write(f'{tk:.6f},' + ','.join(f'{v:.9f}' for v in r) + '\n')
            init = dict(delta_rad=float(cols[0, 0]), efd_pu=float(cols[0, 3]), pe_pu=float(cols[0, 2]),
                        tm_pu=float(y[0, int(g.tm.a[0])]), eq1_pu=float(x[0, int(g.e1q.a[0])]))
            out['initial'] = init
            out['cases'][case] = dict(csv=csv, delta_max_rad=float(cols[:, 0].max()),
                                      delta_min_rad=float(cols[:, 0].min()),
                                      omega_max_pu=float(cols[:, 1].max()), omega_min_pu=float(cols[:, 1].min()))
            print(case, init, out['cases'][case])
    with open(os.path.join(HERE, 'andes_gensal.json'), 'w') as fh:
        json.dump(out, fh, indent=2)


if __name__ == '__main__':
    main()
