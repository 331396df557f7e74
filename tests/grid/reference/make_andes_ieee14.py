#!/usr/bin/env python3
"""Independent phasor-domain (RMS) reference for zigrid: the IEEE 14-bus system in ANDES.

What
----
ANDES 2.0.0 reads the SAME ieee14.raw zigrid ships (``zigrid_cli/data/configs/grids/``)
and a DYR written by this script beside it (``andes_ieee14_zigrid_models.dyr``) that
holds exactly the models zigrid simulates for ``grid: ieee14`` (kundur's method,
make_andes_kundur.py), from ``ieee14.dyr`` with the substitutions of
``ieee14.yaml`` / docs/grids.md applied here, record by record:

* GENROU unchanged, its saturation S(1.0) = 0.09, S(1.2) = 0.38 included (zigrid's
  genrou models it as ANDES's GENROU does; SAT_B > 0 asserted). Until zigrid had
  it, this script wrote S(1.0) = 0, S(1.2) = 1 (ANDES's "saturation off").
* ESST3A, EXST1 and IEEEST (on G3; input 3, electrical power) unchanged: zigrid's
  native models since they came (before, the exciters were substituted by IEEET1
  and the IEEEST dropped on both sides).
* IEEEG1 -> TGOV1: R = 1/K, T1 = T3, T2 = 0, T3 = T4, VMAX = PMAX, VMIN = PMIN, Dt = 0.
* TGOV1 unchanged. ST2CUT (a stabiliser) dropped.

The governor mapping and the exciter records are written into the summary
(``models``) and the test checks them against zigrid's unit parameters. All
MBASE are 100 MVA = the system base.

Loads constant impedance in the time domain (PQ p2z = q2z = 1, the rest 0; ANDES
Shunt devices, the switched shunts fixed at BINIT, are constant admittance anyway).

Events (t = 1.0 s): ``loadstep`` +50 % of the bus-9 load (29.5 MW, 16.6 Mvar) as a
constant impedance (ANDES Shunt g = 0.1475/|V9|^2, b = -0.083/|V9|^2, toggled on);
``trip_g6`` the smallest unit (G6, 30 MW) with its exciter and governor.
Trapezoidal rule, fixed h = 1/600 s, tol 1e-6, tf = 10 s, TDS.criteria = 0.
COI frequency over the machines in service, H on 100 MVA (4, 6.5, 5, 5, 5 s).
The summary also holds GENROU's initial field voltage and saturation factor
(``initial``: vf0, Se0 of each unit, from ANDES's initialisation).
CSV columns: time_s, G1, G2, G3, G6, G8 speed (pu), coi_freq_hz, then the field
voltage (exciter output) of G1 (ESST3A), G2 (EXST1), G3 (ESST3A with the IEEEST)
and G3's stabiliser output, every 0.01 s.

How to re-run::

    /tmp/andesvenv/bin/python tests/grid/reference/make_andes_ieee14.py
"""

import json
import os
import re
import sys

import numpy as np

import andes

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import andes_tds  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
GRIDS = os.path.join(HERE, '..', '..', '..', 'zigrid_cli', 'data', 'configs', 'grids')
RAW = os.path.join(GRIDS, 'ieee14.raw')
DYR_IN = os.path.join(GRIDS, 'ieee14.dyr')
DYR_OUT = os.path.join(HERE, 'andes_ieee14_zigrid_models.dyr')
F_N, S_BASE, H_STEP = 60.0, 100.0, 1.0 / 600.0
T_EVENT, T_FINAL = 1.0, 10.0
UNITS = (1, 2, 3, 6, 8)
EFD_UNITS = (1, 2, 3)
STEP_BUS, STEP_P, STEP_Q = 9, 0.5 * 0.295, 0.5 * 0.166
TRIP = 6
CONFIG = {
    'PQ': dict(pq2z=0, p2p=0.0, p2i=0.0, p2z=1.0, q2q=0.0, q2i=0.0, q2z=1.0),
    'TDS': dict(method='trapezoid', tf=T_FINAL, tstep=H_STEP, fixt=1,
                shrinkt=0, tol=1e-6, no_tqdm=1, criteria=0),
    'PFlow': dict(tol=1e-10, max_iter=30),
}


def dyr_records(text):
    out = []
    for rec in text.split('/'):
        m = re.match(r"\s*(\d+)\s*,?\s*'([^']*)'\s*,?\s*(\S+)(.*)", rec, re.S)
        if not m:
            assert not rec.strip(), rec
            continue
        out.append((int(m[1]), m[2].strip(), m[3].strip("'"),
                    [float(x) for x in m[4].replace(',', ' ').split()]))
    return out


def write_dyr():
    lines, models, H = [], {}, {}
    for bus, model, ident, v in dyr_records(open(DYR_IN).read()):
        g = f'G{bus}'
        if model == 'GENROU':
            v = list(v)
            assert len(v) == 14
            H[bus] = v[4]
            models.setdefault(g, {})['saturation'] = dict(S10=v[12], S12=v[13])
            rec = ('GENROU', v)
        elif model in ('ESST3A', 'EXST1', 'IEEEST'):
            rec = (model, v)
            models[g]['stabilizer' if model == 'IEEEST' else 'exciter'] = dict(model=model, values=v)
        elif model == 'IEEEG1':
            (JBUS, M, K, T1, T2, T3, UO, UC, PMAX, PMIN, T4, K1, K2, T5, K3, K4, T6, K5, K6,
             T7, K7, K8) = v
            p = dict(R=1.0 / K, T1=T3, VMAX=PMAX, VMIN=PMIN, T2=0.0, T3=T4, Dt=0.0)
            rec = ('TGOV1', list(p.values()))
            models[g]['governor'] = dict(p, from_='IEEEG1')
        elif model == 'TGOV1':
            p = dict(zip(('R', 'T1', 'VMAX', 'VMIN', 'T2', 'T3', 'Dt'), v))
            rec = ('TGOV1', v)
            models[g]['governor'] = dict(p, from_='TGOV1')
        elif model == 'ST2CUT':
            continue
        else:
            raise ValueError(model)
        lines.append(f"{bus} '{rec[0]}' {ident} " + ' '.join(f'{x:.10g}' for x in rec[1]) + ' /')
    with open(DYR_OUT, 'w') as fh:
        fh.write('\n'.join(lines) + '\n')
    return models, H


def load(case, vpf=None):
    ss = andes.load(RAW, addfile=DYR_OUT, default_config=True, no_output=True, setup=False)
    if case == 'loadstep':
        ss.add('Shunt', dict(idx='SH9', u=0, name='Step9', bus=STEP_BUS, Sn=S_BASE, Vn=ss.Bus.Vn.v[ss.Bus.idx.v.index(STEP_BUS)],
                             fn=F_N, g=STEP_P / vpf ** 2, b=-STEP_Q / vpf ** 2))
        ss.add('Toggle', dict(idx='ON_SH9', u=1, model='Shunt', dev='SH9', t=T_EVENT))
    elif case == 'trip_g6':
        gi = ss.GENROU.idx.v[[int(b) for b in ss.GENROU.bus.v].index(TRIP)]
        ss.add('Toggle', dict(idx='TRIP_G6', u=1, model='GENROU', dev=gi, t=T_EVENT))
    ss.setup()
    for sec, kvs in CONFIG.items():
        cfg = getattr(ss, sec).config
        for k, val in kvs.items():
            setattr(cfg, k, val)
    assert ss.TDS.config.fixt == 1 and ss.PQ.config.p2z == 1 and ss.PQ.config.q2z == 1
    assert ss.PQ.config.p2p == 0 and ss.PQ.config.q2q == 0
    assert ss.GENROU.n == 5 and ss.ESST3A.n == 4 and ss.EXST1.n == 1 and ss.IEEEST.n == 1 and ss.TGOV1.n == 5
    assert ss.IEEET1.n == 0 and ss.ST2CUT.n == 0
    assert all(s10 > 0.0 for s10 in ss.GENROU.S10.v)
    return ss


def run_pf(ss):
    if not ss.PFlow.run() or not ss.PFlow.converged:
        raise RuntimeError('power flow did not converge')


run_tds = andes_tds.run_tds


def main():
    andes.config_logger(stream_level=30)
    models, H = write_dyr()
    base = load('base')
    run_pf(base)
    bus = {str(b): dict(v_pu=float(v), angle_deg=float(np.degrees(a)))
           for b, v, a in zip(base.Bus.idx.v, base.Bus.v.v, base.Bus.a.v)}
    vpf = float(base.Bus.v.v[base.Bus.idx.v.index(STEP_BUS)])
    summary = dict(description='ANDES phasor-domain reference, ieee14 with its GENROU saturation, ESST3A, EXST1, '
                               'IEEEST and zigrid\'s substitutions (IEEEG1 as TGOV1, ST2CUT dropped); see '
                               'make_andes_ieee14.py',
                   andes_version=andes.__version__, python=sys.version.split()[0],
                   integration=dict(method='trapezoid', h_s=H_STEP, tf_s=T_FINAL),
                   models=models, h_s=H,
                   events=dict(t_s=T_EVENT, loadstep=dict(bus=STEP_BUS, p_pu=STEP_P, q_pu=STEP_Q),
                               trip=f'G{TRIP}'),
                   powerflow=dict(bus=bus), cases={})
    grid = np.round(np.arange(0, int(round(T_FINAL / 0.01)) + 1) * 0.01, 10)
    for case in ('loadstep', 'trip_g6'):
        ss = load(case, vpf)
        run_pf(ss)
        t, x, y = run_tds(ss)
        assert all(b > 0.0 for b in ss.GENROU.SAT_B.v)  # computed at the initialisation
        if case == 'loadstep':  # GENROU's initial field voltage and saturation factor
            summary['initial'] = {f'G{int(b)}': dict(vf0_pu=float(v), se0=float(se)) for b, v, se in
                                  zip(ss.GENROU.bus.v, ss.GENROU.vf0.v, ss.GENROU.Se0.v)}
        pos = [[int(b) for b in ss.GENROU.bus.v].index(g) for g in UNITS]
        w = x[:, [int(ss.GENROU.omega.a[p]) for p in pos]]
        hw = np.tile(np.array([H[g] for g in UNITS]), (len(t), 1))
        if case == 'trip_g6':
            hw[t > T_EVENT + 1e-9, UNITS.index(TRIP)] = 0.0
            assert ss.TGOV1.ue.v[ss.TGOV1.syn.v.index(ss.GENROU.idx.v[pos[UNITS.index(TRIP)]])] == 0
        f = F_N * (hw * w).sum(axis=1) / hw.sum(axis=1)
        post = t > T_EVENT + 1e-9
        efd = []
        for g in EFD_UNITS:
            syn = ss.GENROU.idx.v[pos[UNITS.index(g)]]
            exc = ss.EXST1 if syn in ss.EXST1.syn.v else ss.ESST3A
            efd.append(y[:, int(exc.vout.a[exc.syn.v.index(syn)])])
        vs = y[:, int(ss.IEEEST.vsout.a[0])]
        cols = np.column_stack([w, f] + efd + [vs])
        s = np.array([cols[int(np.argmin(np.abs(t - tg)))] if tg <= T_EVENT + 1e-9 else
                      [np.interp(tg, t[post], cols[post, c]) for c in range(cols.shape[1])] for tg in grid])
        csv = f'andes_ieee14_{case}.csv'
        with open(os.path.join(HERE, csv), 'w') as fh:
            fh.write('time_s,' + ','.join(f'G{g}_speed_pu' for g in UNITS) + ',coi_freq_hz,'
                     + ','.join(f'G{g}_efd_pu' for g in EFD_UNITS) + ',G3_vs_pu\n')
            for tg, r in zip(grid, s):
                n = len(UNITS)
                fh.write(f'{tg:.2f},' + ','.join(f'{v:.10f}' for v in r[:n]) + f',{r[n]:.8f},'
                         + ','.join(f'{v:.8f}' for v in r[n + 1:]) + '\n')
        m = t >= T_EVENT
        k = int(np.argmin(np.where(m, f, np.inf)))
        res = dict(coi_nadir_hz=float(f[k]), t_nadir_s=float(t[k]), coi_freq_final_hz=float(f[-1]),
                   t_final_s=float(t[-1]), csv=csv,
                   efd_peak_dev_pu={f'G{g}': float(np.max(np.abs(e[m] - e[0]))) for g, e in zip(EFD_UNITS, efd)},
                   vs_peak_pu=float(np.max(np.abs(vs))))
        summary['cases'][case] = res
        print(case, res)
    with open(os.path.join(HERE, 'andes_ieee14_summary.json'), 'w') as fh:
        json.dump(summary, fh, indent=2)


if __name__ == '__main__':
    main()
