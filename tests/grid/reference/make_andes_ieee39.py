#!/usr/bin/env python3
"""Independent phasor-domain (RMS) reference for zigrid: the IEEE 39-bus system in ANDES.

What
----
ANDES 2.0.0 reads the SAME ieee39.raw zigrid ships (``zigrid_cli/data/configs/grids/``)
and gets its dynamic devices from zigrid's own unit data, ``configs/units/ieee39.yaml``
(generated from ANDES's ieee39_full.xlsx by make_ieee39_units.py): re-run this script
when that file changes. Every unit is added with ``ss.add`` as the ANDES model that runs
zigrid's equations, its parameters converted back from zigrid's 100 MVA system base to
the unit's ``rating_mva`` (ANDES converts them again; the governor is on the rating in
both tools):

* zigrid ``two_axis`` -> ANDES **GENROU with X''d = X''q = X'd (= X'q)**, saturation
  off (S10 = 0, S12 = 1). That choice is exact, not an approximation: ANDES's GENROU
  has gamma_d1 = (X''d - Xl)/(X'd - Xl) = 1 and gamma_d2 = (X'd - X''d)/(X'd - Xl)^2 = 0
  (the same in q), so psi''d = E'q, psi''q = E'd, X_ad I_fd = E'q + (Xd - X'd) I_d,
  X_aq I_1q = E'd - (Xq - X'q) I_q and the stator sits behind X''d = X'd: the two-axis
  equations of zigrid's two_axis.py (Sauer & Pai). The subtransient states e''d, e''q
  still integrate (T''d0 = 0.03 s, T''q0 = 0.04 s, the sheet's) but feed nothing back.
  (X'' = X'(1 - eps) would not be exact; X'd = X'q holds in the data, so ANDES's
  X''d = X''q requirement is met.) Xl is kept (it only enters the saturation, off).
* zigrid placeholder machines (G2, G10, G20, G25: ``two_axis`` with Xd = X'd,
  Xq = X'q, no exciter or governor, i.e. a constant EMF behind X'd) -> ANDES
  **GENCLS**, X'd = 0.8 pu and H = 3 s on 900 MVA (ieee39_full.xlsx has only PV
  records at those buses, no dynamics).
* zigrid ``ieeet1`` -> ANDES **IEEET1** (TR = 0, KA, TA, KE, TE, KF, TF, VRMAX,
  VRMIN, limits not scaled by V: Switch = 0), with the exciter saturation **off on
  both sides** (E1 = 0 here; the test sets zigrid's ``saturation`` to none): zigrid's
  saturation is S_E = A exp(B Efd) through the sheet's (E1, SE1), (E2, SE2), ANDES's
  IEEET1 and IEEEX1 have only the quadratic ExcQuadSat, another curve between the same
  two points. (ANDES's IEEEX1, the sheet's model, also scales the V_R limits by the
  terminal voltage, which zigrid's ieeet1 does not: IEEET1 is the match.) If
  ieee39.yaml ever names ``ieeex1``, use ANDES IEEEX1 here instead.
* zigrid ``tgov1`` -> ANDES **TGOV1N** (the sheet's model; its equations are TGOV1's,
  only the reference is summed after the droop), Tn = rating_mva, R, T1, T2, T3, Dt,
  VMAX, VMIN. G39's VMIN = 0: the override every ieee39 study needs in zigrid
  (docs/grids.md; the RAW's 41-MW slack is below 0.1 pu of 1199 MVA), applied here too.
* IEEEST stabilisers: none (zigrid drops them).

Loads constant impedance in the time domain (PQ p2z = q2z = 1, the rest 0), as
zigrid's EMT loads (R, L, C at the power-flow voltage); the RAW's fixed shunts are
ANDES Shunt devices (constant admittance).

Events (t = 1.0 s): ``loadstep`` 500 MW at bus 16 (8.5 % of the 5857 MW of load) as a
constant impedance (ANDES Shunt g = 5.0/|V16|^2, toggled on; zigrid LoadStepEvent(1.0,
16, 5.0, 0.0)); ``trip_g38`` unit G38 (bus 38, 830 MW in the RAW, the largest unit) with its
exciter and governor. Trapezoidal rule, fixed h = 1/600 s, tol 1e-6, tf = 15 s,
TDS.criteria = 0. COI frequency over the machines in service (the placeholders
included), H on 100 MVA. CSV columns: time_s, coi_freq_hz, bus16_v_pu, every 0.01 s.
Nadir and its time from the full-resolution solution over [1, 15] s.

How to re-run (about 5 minutes on the shared 2 cores)::

    /tmp/andesvenv/bin/python tests/grid/reference/make_andes_ieee39.py
"""

import json
import os
import sys

import numpy as np
import yaml

import andes

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import andes_tds  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.join(HERE, '..', '..', '..')
RAW = os.path.join(ROOT, 'zigrid_cli', 'data', 'configs', 'grids', 'ieee39.raw')
UNITS_YAML = os.path.join(ROOT, 'configs', 'units', 'ieee39.yaml')
F_N, S_BASE, H_STEP = 60.0, 100.0, 1.0 / 600.0
T_EVENT, T_FINAL = 1.0, 15.0
STEP_BUS, STEP_P, STEP_Q = 16, 5.0, 0.0
TRIP = 'G38'
OVERRIDES = {'G39': {'governor': {'v_min_pu': 0.0}}}  # zigrid's ieee39 study override
CONFIG = {
    'PQ': dict(pq2z=0, p2p=0.0, p2i=0.0, p2z=1.0, q2q=0.0, q2i=0.0, q2z=1.0),
    'TDS': dict(method='trapezoid', tf=T_FINAL, tstep=H_STEP, fixt=1,
                shrinkt=0, tol=1e-6, no_tqdm=1, criteria=0),
    'PFlow': dict(tol=1e-10, max_iter=30),
}


def units():
    """zigrid's unit data with the study override applied."""
    u = yaml.safe_load(open(UNITS_YAML))
    for name, o in OVERRIDES.items():
        for part, kv in o.items():
            u[name]['sg'][part].update(kv)
    return u


def add_units(ss, u):
    """GENROU (two-axis) / GENCLS, IEEET1, TGOV1N from zigrid's data; returns the
    mapping written into the summary."""
    gen_of = {}
    for mdl in (ss.PV, ss.Slack):
        for idx, b in zip(mdl.idx.v, mdl.bus.v):
            gen_of[int(b)] = idx
    vn = dict(zip([int(b) for b in ss.Bus.idx.v], ss.Bus.Vn.v))
    mapping = {}
    for name, d in u.items():
        bus, sn = int(name[1:]), float(d['rating_mva'])
        k = S_BASE / sn                      # zigrid's factor: x_sys = x_mach * k
        m = d['sg']['machine']
        assert m['model'] == 'two_axis', (name, m['model'])
        common = dict(idx=name, name=name, bus=bus, gen=gen_of[bus], Sn=sn, Vn=vn[bus], fn=F_N,
                      D=m.get('d_pu', 0.0) * k, M=2.0 * m['h_s'] * k, ra=m.get('ra_pu', 0.0) / k,
                      xd1=m['xd1_pu'] / k)
        if d['sg'].get('exciter') is None:
            assert d['sg'].get('governor') is None
            assert m['xd_pu'] == m['xd1_pu'] == m['xq_pu'] == m['xq1_pu'], name  # a constant EMF behind X'd
            ss.add('GENCLS', common)
            mapping[name] = dict(model='GENCLS', **{k2: v for k2, v in common.items() if k2 in ('Sn', 'M', 'D', 'ra', 'xd1')})
            continue
        assert m['xd1_pu'] == m['xq1_pu'], name  # GENROU needs X''d = X''q
        gp = dict(common, xd=m['xd_pu'] / k, xq=m['xq_pu'] / k, xq1=m['xq1_pu'] / k,
                  xd2=m['xd1_pu'] / k, xq2=m['xq1_pu'] / k, xl=m.get('xl_pu', 0.0) / k,
                  Td10=m['td10_s'], Tq10=m['tq10_s'], Td20=0.03, Tq20=0.04, S10=0.0, S12=1.0)
        ss.add('GENROU', gp)
        e = d['sg']['exciter']
        assert e['model'] == 'ieeet1', (name, e['model'])
        ep = dict(idx=f'AVR_{name}', syn=name, TR=e.get('tr_s', 0.0), KA=e['ka'], TA=e['ta_s'],
                  VRMAX=e['vr_max_pu'], VRMIN=e['vr_min_pu'], KE=e['ke'], TE=e['te_s'], KF=e['kf'],
                  TF=e['tf_s'], Switch=0, E1=0.0, SE1=0.0, E2=1.0, SE2=1.0)
        ss.add('IEEET1', ep)
        g = d['sg']['governor']
        assert g['model'] == 'tgov1', (name, g['model'])
        tp = dict(idx=f'TG_{name}', syn=name, Tn=sn, R=g['r_pu'], T1=g['t1_s'], T2=g['t2_s'], T3=g['t3_s'],
                  Dt=g.get('dt_pu', 0.0), VMAX=g['v_max_pu'], VMIN=g['v_min_pu'])
        ss.add('TGOV1N', tp)
        mapping[name] = dict(model='GENROU (X\'\' = X\', two-axis)',
                             genrou={k2: v for k2, v in gp.items() if k2 not in ('idx', 'name', 'bus', 'gen', 'Vn', 'fn')},
                             ieeet1={k2: v for k2, v in ep.items() if k2 not in ('idx', 'syn')},
                             tgov1n={k2: v for k2, v in tp.items() if k2 not in ('idx', 'syn')})
    return mapping


def load(case, u, vpf=None):
    ss = andes.load(RAW, default_config=True, no_output=True, setup=False)
    mapping = add_units(ss, u)
    if case == 'loadstep':
        vn = ss.Bus.Vn.v[[int(b) for b in ss.Bus.idx.v].index(STEP_BUS)]
        ss.add('Shunt', dict(idx='SH16', u=0, name='Step16', bus=STEP_BUS, Sn=S_BASE, Vn=vn, fn=F_N,
                             g=STEP_P / vpf ** 2, b=-STEP_Q / vpf ** 2))
        ss.add('Toggle', dict(idx='ON_SH16', u=1, model='Shunt', dev='SH16', t=T_EVENT))
    elif case == 'trip_g38':
        ss.add('Toggle', dict(idx='TRIP_G38', u=1, model='GENROU', dev=TRIP, t=T_EVENT))
    elif case != 'base':
        raise ValueError(case)
    ss.setup()
    for sec, kvs in CONFIG.items():
        cfg = getattr(ss, sec).config
        for k, val in kvs.items():
            setattr(cfg, k, val)
    c = ss.PQ.config
    assert (c.p2p, c.p2i, c.p2z, c.q2q, c.q2i, c.q2z, c.pq2z) == (0, 0, 1, 0, 0, 1, 0)
    assert ss.TDS.config.fixt == 1
    assert ss.GENROU.n == 10 and ss.GENCLS.n == 4 and ss.IEEET1.n == 10 and ss.TGOV1N.n == 10
    return ss, mapping


def run_pf(ss):
    if not ss.PFlow.run() or not ss.PFlow.converged:
        raise RuntimeError('power flow did not converge')


def _check(ss):
    # the services are evaluated now: saturation off, GENROU reduced to two-axis exactly
    assert all(b == 0.0 for b in ss.GENROU.SAT_B.v) and all(b == 0.0 for b in ss.IEEET1.SAT_B.v)
    assert np.allclose(ss.GENROU.gd1.v, 1.0) and np.allclose(ss.GENROU.gd2.v, 0.0)
    assert np.allclose(ss.GENROU.gq1.v, 1.0) and np.allclose(ss.GENROU.gq2.v, 0.0)


def run_tds(ss):
    return andes_tds.run_tds(ss, _check)


def main():
    andes.config_logger(stream_level=30)
    u = units()
    base, mapping = load('base', u)
    run_pf(base)
    bus = {str(b): dict(v_pu=float(v), angle_deg=float(np.degrees(a)))
           for b, v, a in zip(base.Bus.idx.v, base.Bus.v.v, base.Bus.a.v)}
    vpf = float(base.Bus.v.v[[int(b) for b in base.Bus.idx.v].index(STEP_BUS)])
    # every machine's H on 100 MVA (ANDES's M is on Sn), for the COI
    h_sys = {n: float(m) / 2.0 * float(sn) / S_BASE for mdl in (base.GENROU, base.GENCLS)
             for n, m, sn in zip(mdl.idx.v, mdl.M.v, mdl.Sn.v)}
    summary = dict(description='ANDES phasor-domain reference, ieee39 with zigrid\'s models: two_axis as '
                               'GENROU with X\'\'=X\' (exact), placeholders GENCLS, IEEET1 (saturation off on '
                               'both sides), TGOV1N; see make_andes_ieee39.py',
                   andes_version=andes.__version__, python=sys.version.split()[0],
                   integration=dict(method='trapezoid', h_s=H_STEP, tf_s=T_FINAL),
                   andes_models=dict(two_axis='GENROU (xd2 = xq2 = xd1)', placeholder='GENCLS',
                                     ieeet1='IEEET1 (E1 = 0: no saturation)', tgov1='TGOV1N',
                                     overrides=OVERRIDES),
                   mapping=mapping, h_sys_s=h_sys,
                   events=dict(t_s=T_EVENT, loadstep=dict(bus=STEP_BUS, p_pu=STEP_P, q_pu=STEP_Q,
                                                          v_pf_pu=vpf),
                               trip=TRIP),
                   powerflow=dict(bus=bus), cases={})
    grid = np.round(np.arange(0, int(round(T_FINAL / 0.01)) + 1) * 0.01, 10)
    for case in ('loadstep', 'trip_g38'):
        ss, _ = load(case, u, vpf)
        run_pf(ss)
        t, x, y = run_tds(ss)
        names, w_cols, hs = [], [], []
        for mdl in (ss.GENROU, ss.GENCLS):
            for i, n in enumerate(mdl.idx.v):
                names.append(n)
                w_cols.append(int(mdl.omega.a[i]))
                hs.append(h_sys[n])
        w = x[:, w_cols]
        hw = np.tile(np.array(hs), (len(t), 1))
        if case == 'trip_g38':
            hw[t > T_EVENT + 1e-9, names.index(TRIP)] = 0.0
            assert ss.TGOV1N.ue.v[ss.TGOV1N.syn.v.index(TRIP)] == 0
            assert ss.IEEET1.ue.v[ss.IEEET1.syn.v.index(TRIP)] == 0
        f = F_N * (hw * w).sum(axis=1) / hw.sum(axis=1)
        v16 = y[:, int(ss.Bus.v.a[[int(b) for b in ss.Bus.idx.v].index(STEP_BUS)])]
        post = t > T_EVENT + 1e-9
        cols = np.column_stack([f, v16])
        s = np.array([cols[int(np.argmin(np.abs(t - tg)))] if tg <= T_EVENT + 1e-9 else
                      [np.interp(tg, t[post], cols[post, c]) for c in range(cols.shape[1])] for tg in grid])
        csv = f'andes_ieee39_{case}.csv'
        with open(os.path.join(HERE, csv), 'w') as fh:
            fh.write('time_s,coi_freq_hz,bus16_v_pu\n')
            for tg, r in zip(grid, s):
                fh.write(f'{tg:.2f},{r[0]:.8f},{r[1]:.8f}\n')
        m = t >= T_EVENT
        k = int(np.argmin(np.where(m, f, np.inf)))
        res = dict(coi_nadir_hz=float(f[k]), t_nadir_s=float(t[k]), coi_freq_final_hz=float(f[-1]),
                   t_final_s=float(t[-1]), csv=csv)
        summary['cases'][case] = res
        print(case, res, flush=True)
    with open(os.path.join(HERE, 'andes_ieee39_summary.json'), 'w') as fh:
        json.dump(summary, fh, indent=2)


if __name__ == '__main__':
    main()
