#!/usr/bin/env python3
"""Independent phasor-domain (RMS) reference for zigrid: a load step on the NPCC
140-bus, 48-machine system (``grid: npcc``) in ANDES.

What
----
ANDES 2.0.0 reads the SAME files zigrid ships (``zigrid_cli/data/configs/grids/npcc.raw``
and ``npcc.dyr``, copies of ANDES's ``andes/cases/npcc/npcc.raw`` and
``npcc_full.dyr``) with its own PSS/E parser, unchanged (kundur's method,
make_andes_kundur.py): 27 GENROU, 21 GENCLS, IEEEX1 and TGOV1 on both sides.

* GENROU: the DYR's S(1.0) = S(1.2) = 0 already, so no saturation in ANDES
  (SAT_B == 0 asserted) and none in zigrid (its genrou has none; configs/units/npcc.yaml).
* IEEEX1: native on both sides, with its quadratic saturation through (E1, SE1),
  (E2, SE2) on both (ANDES ExcQuadSat, zigrid limits.QuadSaturation).
* TGOV1: read unchanged (on the machine's MVA in both tools).

Loads: ANDES PQ as constant impedance in the time domain (PQ.config p2z = q2z = 1,
the rest 0, pq2z = 0), zigrid's EMT loads are constant impedance. The three P < 0
load records (buses 46, 95, 96) are negative impedances here; zigrid injects them
through an EMF at the rated frequency (docs/grids.md): a difference of the two
tools, kept (see tests/grid/test_npcc_dynamics.py).

Event (t = 1.0 s) ``loadstep``: STEP_P at bus 78 (the largest load, 2000 MW) as a
constant impedance (ANDES Shunt g = STEP_P/|V78|^2, toggled on; zigrid
LoadStepEvent(1.0, 78, STEP_P, 0.0)). Trapezoidal rule, fixed h = 1/600 s, tol
1e-6, tf = 10 s, TDS.criteria = 0. COI frequency over all 48 machines, H on
100 MVA. CSV columns: time_s, coi_freq_hz, bus78_v_pu, every 0.01 s. Nadir and
its time from the full-resolution solution over [1, 10] s.

How to re-run::

    /tmp/andesvenv/bin/python tests/grid/reference/make_andes_npcc_dynamics.py
"""

import json
import os
import sys

import numpy as np

import andes

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import andes_tds  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
GRIDS = os.path.join(HERE, '..', '..', '..', 'zigrid_cli', 'data', 'configs', 'grids')
RAW = os.path.join(GRIDS, 'npcc.raw')
DYR = os.path.join(GRIDS, 'npcc.dyr')
F_N, S_BASE, H_STEP = 60.0, 100.0, 1.0 / 600.0
T_EVENT, T_FINAL = 1.0, 10.0
STEP_BUS, STEP_P, STEP_Q = 78, 20.0, 0.0
CONFIG = {
    'PQ': dict(pq2z=0, p2p=0.0, p2i=0.0, p2z=1.0, q2q=0.0, q2i=0.0, q2z=1.0),
    'TDS': dict(method='trapezoid', tf=T_FINAL, tstep=H_STEP, fixt=1,
                shrinkt=0, tol=1e-6, no_tqdm=1, criteria=0),
    'PFlow': dict(tol=1e-10, max_iter=30),
}


def bus_pos(ss, bus):
    return [int(b) for b in ss.Bus.idx.v].index(bus)


def load(case, vpf=None):
    ss = andes.load(RAW, addfile=DYR, default_config=True, no_output=True, setup=False)
    if case == 'loadstep':
        vn = ss.Bus.Vn.v[bus_pos(ss, STEP_BUS)]
        ss.add('Shunt', dict(idx='SHSTEP', u=0, name='Step', bus=STEP_BUS, Sn=S_BASE, Vn=vn, fn=F_N,
                             g=STEP_P / vpf ** 2, b=-STEP_Q / vpf ** 2))
        ss.add('Toggle', dict(idx='ON_SHSTEP', u=1, model='Shunt', dev='SHSTEP', t=T_EVENT))
    elif case != 'base':
        raise ValueError(case)
    ss.setup()
    for sec, kvs in CONFIG.items():
        cfg = getattr(ss, sec).config
        for k, val in kvs.items():
            setattr(cfg, k, val)
    c = ss.PQ.config
    assert (c.p2p, c.p2i, c.p2z, c.q2q, c.q2i, c.q2z, c.pq2z) == (0, 0, 1, 0, 0, 1, 0)
    assert ss.TDS.config.fixt == 1 and abs(ss.TDS.config.tstep - H_STEP) < 1e-15
    assert ss.GENROU.n == 27 and ss.GENCLS.n == 21 and ss.IEEEX1.n == 24 and ss.TGOV1.n == 29
    return ss


def run_pf(ss):
    if not ss.PFlow.run() or not ss.PFlow.converged:
        raise RuntimeError('power flow did not converge')


def _check(ss):
    assert all(b == 0.0 for b in ss.GENROU.SAT_B.v), 'GENROU saturation not off'


def run_tds(ss):
    return andes_tds.run_tds(ss, _check)


def main():
    andes.config_logger(stream_level=30)
    base = load('base')
    run_pf(base)
    bus = {str(b): dict(v_pu=float(v), angle_deg=float(np.degrees(a)))
           for b, v, a in zip(base.Bus.idx.v, base.Bus.v.v, base.Bus.a.v)}
    vpf = float(base.Bus.v.v[bus_pos(base, STEP_BUS)])
    machines = {}
    for mdl in (base.GENROU, base.GENCLS):
        for i, n in enumerate(mdl.idx.v):
            machines[str(n)] = dict(model=mdl.class_name, bus=int(mdl.bus.v[i]),
                                    h_sys_s=float(mdl.M.v[i]) / 2.0 * float(mdl.Sn.v[i]) / S_BASE,
                                    Sn=float(mdl.Sn.v[i]))
    ex = {}
    for i, syn in enumerate(base.IEEEX1.syn.v):
        ex[str(syn)] = {k: float(getattr(base.IEEEX1, k).v[i]) for k in
                        ('TR', 'TA', 'KA', 'VRMAX', 'VRMIN', 'KE', 'TE', 'KF1', 'TF1', 'E1', 'SE1', 'E2', 'SE2')}
    summary = dict(description='ANDES phasor-domain reference, npcc.raw + npcc.dyr unchanged (GENROU without '
                               'saturation as in the data, GENCLS, IEEEX1, TGOV1), constant-impedance loads; '
                               'see make_andes_npcc_dynamics.py',
                   andes_version=andes.__version__, python=sys.version.split()[0],
                   integration=dict(method='trapezoid', h_s=H_STEP, tf_s=T_FINAL),
                   machines=machines, ieeex1=ex,
                   events=dict(t_s=T_EVENT, loadstep=dict(bus=STEP_BUS, p_pu=STEP_P, q_pu=STEP_Q, v_pf_pu=vpf)),
                   powerflow=dict(bus=bus), cases={})
    grid = np.round(np.arange(0, int(round(T_FINAL / 0.01)) + 1) * 0.01, 10)
    for case in ('loadstep',):
        ss = load(case, vpf)
        run_pf(ss)
        t, x, y = run_tds(ss)
        w_cols, hs = [], []
        for mdl in (ss.GENROU, ss.GENCLS):
            for i, n in enumerate(mdl.idx.v):
                w_cols.append(int(mdl.omega.a[i]))
                hs.append(machines[str(n)]['h_sys_s'])
        hs = np.array(hs)
        f = F_N * (x[:, w_cols] @ hs) / hs.sum()
        vb = y[:, int(ss.Bus.v.a[bus_pos(ss, STEP_BUS)])]
        post = t > T_EVENT + 1e-9
        cols = np.column_stack([f, vb])
        s = np.array([cols[int(np.argmin(np.abs(t - tg)))] if tg <= T_EVENT + 1e-9 else
                      [np.interp(tg, t[post], cols[post, c]) for c in range(cols.shape[1])] for tg in grid])
        csv = f'andes_npcc_{case}.csv'
        with open(os.path.join(HERE, csv), 'w') as fh:
            fh.write(f'time_s,coi_freq_hz,bus{STEP_BUS}_v_pu\n')
            for tg, r in zip(grid, s):
                fh.write(f'{tg:.2f},{r[0]:.8f},{r[1]:.8f}\n')
        m = t >= T_EVENT
        k = int(np.argmin(np.where(m, f, np.inf)))
        res = dict(coi_nadir_hz=float(f[k]), t_nadir_s=float(t[k]), coi_freq_final_hz=float(f[-1]),
                   t_final_s=float(t[-1]), csv=csv)
        summary['cases'][case] = res
        print(case, res, flush=True)
    with open(os.path.join(HERE, 'andes_npcc_summary.json'), 'w') as fh:
        json.dump(summary, fh, indent=2)


if __name__ == '__main__':
    main()
