#!/usr/bin/env python3
"""Independent phasor-domain (RMS) reference for zigrid's IEEEVC voltage compensator:
ANDES 2.0.0's own ``ieee14/ieee14_ieeevc.raw`` + ``.dyr`` (copied unchanged into
``andes_cases/``): GENROU, ESST3A, EXST1, IEEEST, ST2CUT, TGOV1, IEEEG1 and an IEEEVC
(R_C = 0, X_C = 0.06 pu) ahead of G8's ESST3A.

Two ANDES runs of the same event, the trip of G6 (30 MW) at t = 1 s:

* ``ieeevc``: the case as it is;
* ``plain``:  the IEEEVC record left out (what zigrid would run without the
  compensator), so the test can tell that the compensator is what it matches.

The DYR's ANDES ``Toggle`` records (``Line 'Toggle' Line_1 ...``: a line switched at
1.0 s and 1.1 s, ANDES's own demonstration event) are left out of both runs: the
event is the unit trip above. Loads constant impedance (PQ p2z = q2z = 1, the rest
0); trapezoidal rule, fixed h = 1/600 s, tf = 10 s. COI frequency over the machines
in service, H on the system base (every MBASE is 100 MVA).
ANDES 2.0.0's initialisation of this case is not an equilibrium (its own ``andes run``
says "Initialization FAILED": ``v ESST3A 5`` mismatch): the exciter's input ``v``
and its V_ref are initialised from the bus voltage, before the compensator's
``vcomp`` is added, so from t = 0 the exciter sees an error of -vcomp (-0.0045 pu)
and drifts. ``fix_ieeevc_init`` moves G8's ESST3A to the equilibrium of ANDES's own
equations with the compensator: ``v`` and the transducer state LG_y to V_c0 =
vct, V_ref (and vref0) up by vcomp0; the exciter's error, and every other state, is
unchanged. The script asserts that the run is then flat until the event (G8's
field voltage within 1e-6 pu, the COI frequency within 1e-7 Hz) and that ANDES's
solved ``v`` equals IEEEVC's ``vct`` through the run.
CSV columns (every 0.01 s): time_s, coi_freq_hz, G8_vt_pu (bus 8 voltage), G8_vc_pu
(the compensated voltage: V_t + ANDES's vcomp; the V_t itself in ``plain``),
G8_efd_pu (ESST3A output), G8_q_pu (reactive power, system base).

How to re-run::

    /work/andes-venv/bin/python tests/grid/reference/make_andes_ieee14_ieeevc.py
"""

import json
import os
import sys
import tempfile

import numpy as np

import andes

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import andes_tds  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
RAW = os.path.join(HERE, 'andes_cases', 'ieee14_ieeevc.raw')
DYR = os.path.join(HERE, 'andes_cases', 'ieee14_ieeevc.dyr')
F_N, H_STEP, T_EVENT, T_FINAL = 60.0, 1.0 / 600.0, 1.0, 10.0
UNITS = (1, 2, 3, 6, 8)
TRIP, COMP = 6, 8
CONFIG = {
    'PQ': dict(pq2z=0, p2p=0.0, p2i=0.0, p2z=1.0, q2q=0.0, q2i=0.0, q2z=1.0),
    'TDS': dict(method='trapezoid', tf=T_FINAL, tstep=H_STEP, fixt=1, shrinkt=0, tol=1e-6, no_tqdm=1, criteria=0),
    'PFlow': dict(tol=1e-10, max_iter=30),
}


def dyr_text(with_vc: bool) -> str:
    """The DYR without its ANDES Toggle records (and without the IEEEVC when asked)."""
    recs = [r.strip() for r in open(DYR).read().split('/') if r.strip()]
    keep = [r for r in recs if r.split()[0].isdigit() and (with_vc or "'IEEEVC'" not in r)]
    assert len(recs) - len(keep) == 2 + (0 if with_vc else 1)
    return '\n'.join(r + ' /' for r in keep) + '\n'


def load(with_vc: bool):
    fd, path = tempfile.mkstemp(suffix='.dyr')
    with os.fdopen(fd, 'w') as fh:
        fh.write(dyr_text(with_vc))
    ss = andes.load(RAW, addfile=path, default_config=True, no_output=True, setup=False)
    gi = ss.GENROU.idx.v[[int(b) for b in ss.GENROU.bus.v].index(TRIP)]
    ss.add('Toggle', dict(idx='TRIP_G6', u=1, model='GENROU', dev=gi, t=T_EVENT))
    ss.setup()
    os.unlink(path)
    for sec, kvs in CONFIG.items():
        cfg = getattr(ss, sec).config
        for k, val in kvs.items():
            setattr(cfg, k, val)
    assert ss.IEEEVC.n == (1 if with_vc else 0) and ss.Toggle.n == 1
    assert ss.GENROU.n == 5 and ss.ESST3A.n == 4 and ss.EXST1.n == 1 and ss.ST2CUT.n == 2 and ss.IEEEST.n == 1
    assert ss.PQ.config.p2z == 1 and ss.PQ.config.q2z == 1 and ss.PQ.config.pq2z == 0
    return ss


def fix_ieeevc_init(ss):
    """G8's ESST3A at the equilibrium with the compensator (module doc)."""
    e, vc = ss.ESST3A, ss.IEEEVC
    k = e.idx.v.index(vc.avr.v[0])
    vct, vcomp = float(vc.vct.v[0]), float(vc.vct.v[0] - e.vbus.v[k])
    assert abs(ss.dae.y[int(e.v.a[k])] - e.vbus.v[k]) < 1e-12 and vcomp > 1e-3  # the bug is there
    ss.dae.y[int(e.v.a[k])] = vct
    ss.dae.x[int(e.LG_y.a[k])] = vct
    e.vref0.v[k] += vcomp
    ss.dae.y[int(e.vref.a[k])] += vcomp
    ss.dae.y[int(vc.vcomp.a[0])] = vcomp
    assert ss.exit_code == 1  # ANDES's "Initialization FAILED", cleared: the point is now its equilibrium
    ss.exit_code = 0
    return vcomp


def main():
    andes.config_logger(stream_level=30)
    grid = np.round(np.arange(0, int(round(T_FINAL / 0.01)) + 1) * 0.01, 10)
    summary = dict(description='ANDES phasor-domain reference for IEEEVC: ieee14_ieeevc.raw/.dyr (Toggle records '
                               'left out), G6 tripped at 1 s, with and without the IEEEVC; see '
                               'make_andes_ieee14_ieeevc.py',
                   andes_version=andes.__version__, python=sys.version.split()[0],
                   integration=dict(method='trapezoid', h_s=H_STEP, tf_s=T_FINAL),
                   event=dict(t_s=T_EVENT, trip=f'G{TRIP}'), compensated=f'G{COMP}', cases={})
    for case, with_vc in (('ieeevc', True), ('plain', False)):
        ss = load(with_vc)
        if not ss.PFlow.run() or not ss.PFlow.converged:
            raise RuntimeError('power flow did not converge')
        if case == 'ieeevc':
            summary['ieeevc'] = dict(rc=float(ss.IEEEVC.rc.v[0]), xc=float(ss.IEEEVC.xc.v[0]),
                                     avr=str(ss.IEEEVC.avr.v[0]))
            summary['powerflow'] = {str(b): dict(v_pu=float(v), angle_deg=float(np.degrees(a)))
                                    for b, v, a in zip(ss.Bus.idx.v, ss.Bus.v.v, ss.Bus.a.v)}
        fixed = {}
        t, x, y = andes_tds.run_tds(ss, check=(lambda s_: fixed.setdefault('vcomp0', fix_ieeevc_init(s_)))
                                    if with_vc else None)
        gb = [int(b) for b in ss.GENROU.bus.v]
        pos = [gb.index(g) for g in UNITS]
        w = x[:, [int(ss.GENROU.omega.a[p]) for p in pos]]
        H = np.array([ss.GENROU.M.v[p] / 2.0 for p in pos])
        hw = np.tile(H, (len(t), 1))
        hw[t > T_EVENT + 1e-9, UNITS.index(TRIP)] = 0.0
        f = F_N * (hw * w).sum(axis=1) / hw.sum(axis=1)
        syn8 = ss.GENROU.idx.v[gb.index(COMP)]
        k8 = ss.ESST3A.syn.v.index(syn8)
        vt8 = y[:, int(ss.Bus.v.a[ss.Bus.idx.v.index(COMP)])]
        vc8 = y[:, int(ss.ESST3A.v.a[k8])]  # the exciter's input voltage: V_t (+ vcomp)
        efd8 = y[:, int(ss.ESST3A.vout.a[k8])]
        q8 = y[:, int(ss.GENROU.Qe.a[gb.index(COMP)])]
        pre = t < T_EVENT - 1e-9
        assert np.max(np.abs(efd8[pre] - efd8[0])) < 1e-6 and np.max(np.abs(f[pre] - f[0])) < 1e-7, 'not flat'
        if with_vc:
            vct = y[:, int(ss.IEEEVC.vcomp.a[0])] + vt8
            assert np.max(np.abs(vct[1:] - vc8[1:])) < 1e-8
            summary['ieeevc']['vcomp0_pu'] = fixed['vcomp0']
        cols = np.column_stack([f, vt8, vc8, efd8, q8])
        post = t > T_EVENT + 1e-9
        s = np.array([cols[int(np.argmin(np.abs(t - tg)))] if tg <= T_EVENT + 1e-9 else
                      [np.interp(tg, t[post], cols[post, c]) for c in range(cols.shape[1])] for tg in grid])
        csv = f'andes_ieee14_ieeevc_{case}.csv'
        with open(os.path.join(HERE, csv), 'w') as fh:
            fh.write('time_s,coi_freq_hz,G8_vt_pu,G8_vc_pu,G8_efd_pu,G8_q_pu\n')
            for tg, r in zip(grid, s):
                fh.write(f'{tg:.2f},{r[0]:.8f},' + ','.join(f'{v:.8f}' for v in r[1:]) + '\n')
        m = t >= T_EVENT
        k = int(np.argmin(np.where(m, f, np.inf)))
        res = dict(coi_nadir_hz=float(f[k]), t_nadir_s=float(t[k]), coi_freq_final_hz=float(f[-1]), csv=csv,
                   G8_vt0_pu=float(vt8[0]), G8_vc0_pu=float(vc8[0]), G8_efd0_pu=float(efd8[0]), G8_q0_pu=float(q8[0]),
                   G8_efd_peak_dev_pu=float(np.max(np.abs(efd8[m] - efd8[0]))))
        summary['cases'][case] = res
        print(case, res)
    with open(os.path.join(HERE, 'andes_ieee14_ieeevc_summary.json'), 'w') as fh:
        json.dump(summary, fh, indent=2)


if __name__ == '__main__':
    main()
