#!/usr/bin/env python3
"""Independent phasor-domain (RMS) references for zigrid's exciters and stabiliser:
Kundur's two-area system in ANDES 2.0.0 with SEXS, EXST1, ESST3A, IEEEX1, ESST1A
exciters and an IEEEST stabiliser.

What
----
ANDES reads zigrid's kundur.raw and the DYR files ``kundur_<case>.dyr`` beside this
script (made by ``exciter_cases.py`` from zigrid's kundur.dyr: the EXDC2 records
replaced by the exciter data of ANDES's own xlsx cases andes/cases/kundur/
kundur_sexs.xlsx, kundur_exst1.xlsx, kundur_esst3a.xlsx; ``ieeex1`` kundur.dyr's
EXDC2 data as IEEEX1; ``ieeest`` EXDC2 everywhere plus kundur_ieeest.xlsx's IEEEST
on G1; ``ieeest_v`` the same with the IEEEST's input code 5, the bus voltage;
``esst1a`` IEEE 421.5 typical ST1A data with a field current limiter that is reached,
see exciter_cases.EXCITERS). zigrid reads the very same files with its PSS/E reader,
except that ANDES 2.0.0's DYR reader expects the ESST1A CONs in an order of its own
(andes/io/psse-dyr.yaml: TR VIMAX VIMIN TB TC TB1 TC1 VAMAX VAMIN KA TA ILR KLR VRMAX
VRMIN KF TF KC, not PSS/E's TR VIMAX VIMIN TC TB TC1 TB1 KA TA VAMAX VAMIN VRMAX VRMIN KC
KF TF KLR ILR): ANDES is given a re-ordered copy (in a temporary directory), and every
ESST1A parameter it holds is checked by name against exciter_cases.

GENROU unsaturated (S(1.0) = S(1.2) = 0 in kundur.dyr; asserted), TGOV1 unchanged.
Loads constant impedance (PQ p2z = q2z = 1). Event: +5 % of the bus-7 load
(0.5795 pu, -0.03675 pu at the power-flow voltage) as a constant-impedance Shunt
toggled on at t = 1 s (as tests/grid/reference/make_andes_kundur.py). Trapezoidal
rule, fixed h = 1/600 s, tol 1e-6, tf = 10 s, TDS.criteria = 0.

Outputs: ``andes_exciters.json`` (per case: COI nadir, time of nadir, f(10 s), the
initial Efd of G1, its extreme excursion and time) and ``andes_exciters_<case>.csv``
(time_s, coi_freq_hz, G1 Efd (exciter vout), G1 terminal voltage, G1 PSS output
(ieeest), every 0.01 s; post-event rows interpolated between solver points).

How to re-run (Python with ``pip install andes==2.0.0``)::

    /tmp/andesvenv/bin/python tests/machines/reference/make_andes_exciters.py          # every case
    /tmp/andesvenv/bin/python tests/machines/reference/make_andes_exciters.py esst1a   # only these,
                                   # the other cases' entries in andes_exciters.json kept as they are
"""

import argparse
import json
import os
import sys
import tempfile

import numpy as np
import yaml

import andes

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "grid", "reference"))
import andes_tds  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import exciter_cases as EC  # noqa: E402

HERE = EC.HERE
F_N, S_BASE, H_STEP = 60.0, 100.0, 1.0 / 600.0
T_EVENT, T_FINAL = 1.0, 10.0
UNITS = (1, 2, 3, 4)
H_SYS = {1: 6.5 * 9, 2: 6.5 * 9, 3: 6.175 * 9, 4: 6.175 * 9}
STEP_BUS, STEP_P, STEP_Q = 7, 0.05 * 11.59, 0.05 * -0.735
MODEL = {"sexs": "SEXS", "exst1": "EXST1", "esst3a": "ESST3A", "ieeex1": "IEEEX1", "ieeest": "EXDC2",
         "ieeest_v": "EXDC2", "esst1a": "ESST1A"}
#: ANDES's ESST1A parameter of each PSS/E name (ICONs UEL, VOS -> UELc, VOSc)
ANDES_ESST1A = {"UEL": "UELc", "VOS": "VOSc"}
#: where the re-ordered copies for ANDES go (removed at exit)
TMP = tempfile.TemporaryDirectory(prefix='andes_exciters_')
CONFIG = {
    'PQ': dict(pq2z=0, p2p=0.0, p2i=0.0, p2z=1.0, q2q=0.0, q2i=0.0, q2z=1.0),
    'TDS': dict(method='trapezoid', tf=T_FINAL, tstep=H_STEP, fixt=1, shrinkt=0, tol=1e-6, no_tqdm=1, criteria=0),
    'PFlow': dict(tol=1e-10, max_iter=30),
}


def andes_esst1a_order():
    """ANDES 2.0.0's ESST1A DYR columns after BUS, ID (andes/io/psse-dyr.yaml)."""
    with open(os.path.join(os.path.dirname(andes.__file__), 'io', 'psse-dyr.yaml')) as fh:
        cols = yaml.safe_load(fh)['ESST1A']['inputs']
    assert cols[:2] == ['BUS', 'ID'] and sorted(cols[2:]) == sorted(EC.ESST1A_NAMES), cols
    return cols[2:]


def andes_dyr_path(case):
    """The DYR file ANDES reads: ``kundur_<case>.dyr`` itself, except that ESST1A records
    (PSS/E order, EC.ESST1A_NAMES) are re-ordered into the order ANDES's reader expects."""
    src = EC.dyr_path(case)
    if MODEL[case] != 'ESST1A':
        return src
    order = andes_esst1a_order()
    lines = []
    for bus, model, ident, v in EC.records(open(src).read()):
        if model == 'ESST1A':
            named = dict(zip(EC.ESST1A_NAMES, v, strict=True))
            v = [named[k] for k in order]
        lines.append(f"{bus} '{model}' {ident} " + " ".join(f"{x:.10g}" for x in v) + " /")
    path = os.path.join(TMP.name, f'kundur_{case}_andes_order.dyr')
    with open(path, 'w') as fh:
        fh.write("\n".join(lines) + "\n")
    return path


def check_params(ss, case):
    """Every ESST1A parameter ANDES holds is the intended one, by name."""
    if MODEL[case] != 'ESST1A':
        return
    want = dict(zip(EC.ESST1A_NAMES, EC.EXCITERS[case][1], strict=True))
    for name, val in want.items():
        got = getattr(ss.ESST1A, ANDES_ESST1A.get(name, name)).v
        assert np.allclose(got, val, rtol=0, atol=1e-12), (name, got, val)


def load(case, vpf7=None):
    ss = andes.load(EC.RAW, addfile=andes_dyr_path(case), default_config=True, no_output=True, setup=False)
    if vpf7 is not None:
        ss.add('Shunt', dict(idx='SH7', u=0, name='Step7', bus=STEP_BUS, Sn=S_BASE, Vn=230.0, fn=F_N,
                             g=STEP_P / vpf7 ** 2, b=-STEP_Q / vpf7 ** 2))
        ss.add('Toggle', dict(idx='ON_SH7', u=1, model='Shunt', dev='SH7', t=T_EVENT))
    ss.setup()
    for sec, kvs in CONFIG.items():
        cfg = getattr(ss, sec).config
        for k, val in kvs.items():
            setattr(cfg, k, val)
    assert all(b == 0.0 for b in ss.GENROU.SAT_B.v)
    assert getattr(ss, MODEL[case]).n == 4, case
    check_params(ss, case)
    assert ss.IEEEST.n == (1 if case in EC.IEEEST_INPUT else 0)
    if case in EC.IEEEST_INPUT:
        assert ss.IEEEST.MODE.v[0] == EC.IEEEST_INPUT[case]
    return ss


def run_pf(ss):
    if not ss.PFlow.run() or not ss.PFlow.converged:
        raise RuntimeError('power flow did not converge')


run_tds = andes_tds.run_tds


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('cases', nargs='*', metavar='CASE',
                    help=f'cases to run (default: all of {", ".join(EC.CASES)}); the entries of the '
                         'other cases in andes_exciters.json are kept as they are')
    sel = ap.parse_args(argv).cases or list(EC.CASES)
    if set(sel) - set(EC.CASES):
        ap.error(f'unknown case(s) {", ".join(sorted(set(sel) - set(EC.CASES)))}; known: {", ".join(EC.CASES)}')
    andes.config_logger(stream_level=40)
    EC.write_all()
    out = dict(description="ANDES phasor-domain references, Kundur with the exciters of ANDES's xlsx cases; "
                           "see make_andes_exciters.py",
               andes_version=andes.__version__, python=sys.version.split()[0],
               integration=dict(method='trapezoid', h_s=H_STEP, tf_s=T_FINAL),
               event=dict(t_s=T_EVENT, bus=STEP_BUS, p_pu=STEP_P, q_pu=STEP_Q), cases={})
    grid = np.round(np.arange(0, int(round(T_FINAL / 0.01)) + 1) * 0.01, 10)
    json_path = os.path.join(HERE, 'andes_exciters.json')
    if set(sel) != set(EC.CASES):
        with open(json_path) as fh:
            old = json.load(fh)
        for k in ('andes_version', 'python', 'integration', 'event'):
            assert old[k] == out[k], (k, old[k], out[k])
        out['description'] = old['description']
        out['cases'] = old['cases']
    for case in [c for c in EC.CASES if c in sel]:
        base = load(case)
        run_pf(base)
        vpf7 = float(base.Bus.v.v[base.Bus.idx.v.index(STEP_BUS)])
        ss = load(case, vpf7)
        run_pf(ss)
        t, x, y = run_tds(ss)
        pos = [[int(b) for b in ss.GENROU.bus.v].index(g) for g in UNITS]
        w = x[:, [int(ss.GENROU.omega.a[p]) for p in pos]]
        f = F_N * (w * np.array([H_SYS[g] for g in UNITS])).sum(axis=1) / sum(H_SYS.values())
        exc = getattr(ss, MODEL[case])
        syn1 = ss.GENROU.idx.v[pos[0]]
        k1 = exc.syn.v.index(syn1)
        efd = y[:, int(exc.vout.a[k1])]
        vt = y[:, int(ss.Bus.v.a[ss.Bus.idx.v.index(1)])]
        vs = y[:, int(ss.IEEEST.vsout.a[0])] if case in EC.IEEEST_INPUT else np.zeros_like(t)
        cols = np.column_stack([f, efd, vt, vs])
        post = t > T_EVENT + 1e-9
        s = np.array([cols[int(np.argmin(np.abs(t - tg)))] if tg <= T_EVENT + 1e-9 else
                      [np.interp(tg, t[post], cols[post, c]) for c in range(cols.shape[1])] for tg in grid])
        csv = f'andes_exciters_{case}.csv'
        with open(os.path.join(HERE, csv), 'w') as fh:
            fh.write('time_s,coi_freq_hz,G1_efd_pu,G1_vt_pu,G1_vs_pu\n')
            for tg, r in zip(grid, s):
                fh.write(f'{tg:.2f},{r[0]:.8f},{r[1]:.8f},{r[2]:.8f},{r[3]:.8f}\n')
        m = t >= T_EVENT
        k = int(np.argmin(np.where(m, f, np.inf)))
        j = int(np.argmax(np.where(m, np.abs(efd - efd[0]), -1)))
        res = dict(coi_nadir_hz=float(f[k]), t_nadir_s=float(t[k]), coi_freq_final_hz=float(f[-1]),
                   efd0_pu=float(efd[0]), efd_peak_dev_pu=float(efd[j] - efd[0]), t_efd_peak_s=float(t[j]),
                   vs_peak_pu=float(vs[np.argmax(np.abs(vs))]), csv=csv)
        out['cases'][case] = res
        print(case, res)
    with open(json_path, 'w') as fh:
        json.dump(out, fh, indent=2)


if __name__ == '__main__':
    main()
