#!/usr/bin/env python3
"""ANDES 2.0.0 runs of the two classical-machine cases of ``cases.py``: the
uncorrected phasor reference (network at 60 Hz).

* ``kundur_trip_g4``: ANDES reads zigrid's ``kundur.raw`` (no DYR); every generator
  gets a GENCLS (M = 2H on 900 MVA, X'd = 0.3, D = 0, R_a = 0); GENCLS 4 toggled
  off at 1.0 s.
* ``ieee9_islanding``: the case records of ``tests/machines/reference/
  make_andes_ieee9.py`` with its GENROU, IEEET1 and TGOV1 replaced by GENCLS
  (X'd of the data, M = 2H, system base); Toggles open lines 5-7 and 6-9 at 1.0 s.

ANDES's GENCLS: psi_d = v_q, psi_q = -v_d (Flux0: no speed factor), E' = vf behind
X'd, te = psi_d I_q - psi_q I_d = P_e (R_a = 0), M d(omega)/dt = tm - te - D(omega - 1)
with tm = tm0 constant: T_e = P_e, the torque and power the same pu quantity.
Loads: PQ as constant impedance (p2z = q2z = 1); the network at 60 Hz.
Trapezoidal rule, fixed step 1/600 s, Newton tol 1e-6.

Outputs beside this script: ``andes_<case>.csv`` (time_s, G<k>_speed_pu, the COI
frequency of each island in Hz (the whole grid before the event), bus voltage
magnitudes (pu); 0.01-s samples, the 1.00-s row the pre-event value, later rows
linear interpolations between ANDES's solver points) and ``andes_classical_summary.json``
(power flow, the COI frequency at 0.5-s marks, the ANDES version, settings).

Run:  /work/andes-venv/bin/python tests/grid/reference/excursion/make_andes_classical.py
(about 1 minute on 2 shared cores).
"""

import json
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(HERE, '..', '..', '..', 'machines', 'reference'))

import andes  # noqa: E402

from cases import CASES, F_N, H_STEP, S_BASE, T_EVENT, h_sys  # noqa: E402

RAW = os.path.join(HERE, '..', '..', '..', '..', 'zigrid_cli', 'data', 'configs', 'grids', 'kundur.raw')
PQZ = dict(pq2z=0, p2p=0.0, p2i=0.0, p2z=1.0, q2q=0.0, q2i=0.0, q2z=1.0)


def tds_config(ss, t_end):
    for k, v in PQZ.items():
        setattr(ss.PQ.config, k, v)
    for k, v in dict(method='trapezoid', tf=t_end, tstep=H_STEP, fixt=1, shrinkt=0, tol=1e-6,
                     no_tqdm=1, criteria=0).items():
        setattr(ss.TDS.config, k, v)
    ss.PFlow.config.tol = 1e-10
    c = ss.PQ.config
    assert (c.p2p, c.p2i, c.p2z, c.q2q, c.q2i, c.q2z, c.pq2z) == (0, 0, 1, 0, 0, 1, 0)


def gencls(idx, bus, gen, vn, c, g):
    return dict(idx=idx, u=1, name=f'GENCLS{g}', bus=bus, gen=gen, Sn=c['sn'], Vn=vn, fn=F_N,
                M=2.0 * c['units'][g], D=0.0, ra=0.0, xd1=c['xd1'][g])


def build_kundur(c):
    ss = andes.load(RAW, default_config=True, no_output=True, setup=False)
    gens = {}
    for mdl in (ss.Slack, ss.PV):
        for i in range(mdl.n):
            gens[int(mdl.bus.v[i])] = mdl.idx.v[i]
    for g in c['units']:
        ss.add('GENCLS', gencls(g, g, gens[g], 20.0, c, g))
    ss.add('Toggle', dict(idx='TRIP', u=1, model='GENCLS', dev=c['trip'], t=T_EVENT))
    ss.setup()
    return ss


def build_ieee9(c):
    import make_andes_ieee9 as M
    rec = M.base_records()
    for k in ('GENROU', 'IEEET1', 'TGOV1'):
        rec.pop(k)
    kv = dict(M.BUSES)
    rec['GENCLS'] = [gencls(g, g, g, kv[g], c, g) for g in c['units']]
    rec['Toggle'] = [dict(idx=f'OPEN_L{a}-{b}', u=1, name=f'OPEN_L{a}-{b}', model='Line', dev=f'L{a}-{b}',
                          t=T_EVENT) for a, b in c['open_lines']]
    path = os.path.join(HERE, '_tmp_ieee9_classical.json')
    with open(path, 'w') as fh:
        json.dump(rec, fh, indent=1)
    try:
        ss = andes.load(path, default_config=True, no_output=True, setup=True)
    finally:
        os.remove(path)
    return ss


def run(case):
    c = CASES[case]
    ss = build_kundur(c) if c['grid'] == 'kundur' else build_ieee9(c)
    tds_config(ss, c['t_end'])
    assert ss.GENROU.n == 0 and ss.GENCLS.n == len(c['units'])
    ok = ss.PFlow.run()
    assert ok and ss.PFlow.converged
    pf = {str(b): dict(v_pu=float(v), angle_deg=float(np.degrees(a)))
          for b, v, a in zip(ss.Bus.idx.v, ss.Bus.v.v, ss.Bus.a.v)}
    ss.TDS.init()
    assert ss.TDS.initialized
    x0, y0 = ss.dae.x.copy(), ss.dae.y.copy()
    ok = ss.TDS.run()
    assert ok is not False and ss.exit_code == 0
    ss.dae.ts.unpack()
    t = np.asarray(ss.dae.ts.t, float)
    x, y = ss.dae.ts.x, ss.dae.ts.y
    if t[0] > 1e-12:
        t, x, y = np.concatenate([[0.0], t]), np.vstack([x0, x]), np.vstack([y0, y])
    keep = np.ones(len(t), bool)
    keep[:-1] = np.diff(t) > 1e-9
    t, x, y = t[keep], x[keep], y[keep]
    units = list(c['units'])
    pos = [ss.GENCLS.idx.v.index(g) for g in units]
    w = x[:, [int(ss.GENCLS.omega.a[p]) for p in pos]]
    vb = y[:, [int(ss.Bus.v.a[ss.Bus.idx.v.index(b)]) for b in c['csv_buses']]]
    H = h_sys(case)
    f = []
    for members in c['islands'].values():
        hw = np.tile([H[g] for g in units], (len(t), 1))
        post = t > T_EVENT + 1e-9
        for j, g in enumerate(units):
            if g not in members:
                hw[post, j] = 0.0
        f.append(F_N * (hw * w).sum(1) / hw.sum(1))
    f = np.column_stack(f)
    # sample: pre-event solver points, post-event interpolation within the post-event piece
    grid = np.round(np.arange(0, int(round(c['t_end'] / 0.01)) + 1) * 0.01, 10)
    cols = np.column_stack([w, f, vb])
    pre = t <= T_EVENT + 1e-9
    s = np.empty((len(grid), cols.shape[1]))
    for j, tg in enumerate(grid):
        if tg <= T_EVENT + 1e-9:
            k = int(np.argmin(np.abs(t - tg)))
            assert abs(t[k] - tg) < 1e-9 and pre[k]
            s[j] = cols[k]
        else:
            s[j] = [np.interp(tg, t[~pre], cols[~pre, i]) for i in range(cols.shape[1])]
    hdr = (['time_s'] + [f'G{g}_speed_pu' for g in units] + [f'coi_freq_{k}_hz' for k in c['islands']]
           + [f'bus{b}_v_pu' for b in c['csv_buses']])
    with open(os.path.join(HERE, f'andes_{case}.csv'), 'w') as fh:
        fh.write(','.join(hdr) + '\n')
        for j, tg in enumerate(grid):
            fh.write(f'{tg:.2f},' + ','.join(f'{v:.10f}' for v in s[j, 1 - 1:len(units)]) + ','
                     + ','.join(f'{v:.8f}' for v in s[j, len(units):]) + '\n')
    post = t > T_EVENT + 1e-9
    marks = {}
    for k, key in enumerate(c['islands']):
        marks[key] = {f'{tm:.1f}': float(np.interp(tm, t[post], f[post, k]))
                      for tm in np.arange(1.5, c['t_end'] + 1e-9, 0.5)}
    print(case, {k: {m: round(v, 4) for m, v in d.items()} for k, d in marks.items()})
    return dict(csv=f'andes_{case}.csv', t_end_s=c['t_end'], powerflow_bus=pf,
                tm0_pu={f'G{g}': float(ss.GENCLS.tm0.v[p]) for g, p in zip(units, pos)},
                e_pu={f'G{g}': float(ss.GENCLS.vf0.v[p]) for g, p in zip(units, pos)},
                coi_freq_hz_at=marks)


def main():
    andes.config_logger(stream_level=30)
    out = dict(description='ANDES 2.0.0, classical machines (GENCLS), constant-Z loads, network at 60 Hz; '
                           'see make_andes_classical.py', andes_version=andes.__version__,
               python=sys.version.split()[0],
               integration=dict(method='trapezoid', h_s=H_STEP, fixed_step=True, newton_tol=1e-6),
               cases={})
    for case in CASES:
        out['cases'][case] = run(case)
    with open(os.path.join(HERE, 'andes_classical_summary.json'), 'w') as fh:
        json.dump(out, fh, indent=1)
        fh.write('\n')


if __name__ == '__main__':
    main()
