#!/usr/bin/env python3
"""Independent phasor-domain (RMS) reference for zigrid: Kundur's two-area system in ANDES.

What
----
ANDES 2.0.0 reads the SAME files zigrid ships for ``grid: kundur``
(``zigrid_cli/data/configs/grids/kundur.raw`` and ``kundur.dyr``, copies of ANDES's
``andes/cases/kundur/kundur.raw`` and ``kundur_full.dyr``) with its own PSS/E parser,
unchanged: both tools run GENROU + EXDC2 + TGOV1 (zigrid's native EXDC2 since the
exciter models came; before, this reference rewrote the EXDC2 records as IEEET1,
zigrid's substitution then).

* EXDC2: E1 = SE1 = 0, so no saturation on either side (ANDES ExcQuadSat B = 0;
  asserted); TB = TC = 1 (the lead-lag is the identity).
* GENROU (S(1.0) = S(1.2) = 0: no saturation on either side; asserted) and TGOV1
  (Tn = the generator's 900 MVA, ANDES's default; asserted) are read unchanged.

Loads: ANDES PQ as constant impedance in the time domain (PQ.config p2z = q2z = 1,
p2p = p2i = q2q = q2i = 0, pq2z = 0), zigrid's EMT loads are constant impedance
(R, L, C at the power-flow voltage). As in tests/machines/reference/make_andes_ieee9.py.

Events (t = 1.0 s), each its own case:

* ``loadstep``: +5 % of the bus-7 load (L7: 1159 MW, -73.5 Mvar) as a constant
  impedance switched on at bus 7: an ANDES Shunt with g = 0.5795 / |V7_pf|^2 and
  b = +0.03675 / |V7_pf|^2 (ANDES's b > 0 is capacitive; L7 is capacitive), in the
  case from t = 0 with u = 0, switched on by a Toggle. zigrid: LoadStepEvent(1.0, 7,
  0.5795, -0.03675) (P, Q at the power-flow voltage).
* ``trip_g4``: GENROU of G4 (bus 4, 700 MW) toggled off; its EXDC2 and TGOV1
  go with it (ue == 0 asserted).
* ``trip_g2``: the same for G2 (bus 2, 700 MW, area 1, the exporting area): the same
  power lost, but the tie flow falls instead of rising (a diagnostic of the
  trip_g4 difference, see tests/grid/test_psse_dynamics.py).
* ``pulse``: the same shunt as ``loadstep`` on at 1.0 s and off again at 1.1 s:
  the small disturbance of the ringdown (a check that the ringdown fit recovers the
  eigenvalue from ANDES's own time series).

Small-signal analysis: ANDES's EIG routine on the base case (no events) after the
power flow and the TDS initialisation (same constant-impedance loads): every
eigenvalue with 0.2-2 Hz, its damping ratio, the speed part of its right
eigenvector; the inter-area mode is the one whose speed mode shape has area 1
(G1, G2) against area 2 (G3, G4), i.e. the two area means in antiphase.

Integration: implicit trapezoidal rule, fixed step h = 1/600 s (fixt = 1,
shrinkt = 0), Newton tol 1e-6, tf = 15 s, TDS.criteria = 0 (a tripped unit keeps its
frozen angle; the rotor-angle criterion would stop the trip run). Halving h to
1/1200 s (checked by hand, trip_g4 to 7 s) moves the nadir by 2e-7 Hz and its time
by < 1 ms.

COI frequency: f_coi = 60 sum(H_i w_i) / sum(H_i) over the machines in service
(H on the system base: 58.5, 58.5, 55.575, 55.575 s); in the trip case G4 is out
for t > 1.0 s. Nadir and its time from the full-resolution solution over
[1, 15] s. CSV columns: time_s, G1..G4_speed_pu, coi_freq_hz, bus7_v_pu,
bus9_v_pu, every 0.01 s (post-event rows interpolated linearly between ANDES's
solver points, which are offset by 1e-4 s from the grid; the 1.00-s row is the
pre-event value), as in the 9-bus reference.

How to re-run
-------------
    python3 -m venv /tmp/andesvenv && /tmp/andesvenv/bin/pip install andes==2.0.0
    /tmp/andesvenv/bin/python tests/grid/reference/make_andes_kundur.py

Runtime: about 1-2 minutes on 2 cores. Paths are relative to this file; ANDES starts
with default_config=True (no ~/.andes/andes.rc).
"""

import json
import math
import os
import re
import sys

import numpy as np

import andes

HERE = os.path.dirname(os.path.abspath(__file__))
GRIDS = os.path.join(HERE, '..', '..', '..', 'zigrid_cli', 'data', 'configs', 'grids')
RAW = os.path.join(GRIDS, 'kundur.raw')
DYR_IN = os.path.join(GRIDS, 'kundur.dyr')
DYR_OUT = DYR_IN  # read unchanged

F_N = 60.0
S_BASE = 100.0
H_STEP = 1.0 / 600.0
T_EVENT = 1.0
T_PULSE_OFF = 1.1
T_FINAL = 15.0
UNITS = (1, 2, 3, 4)
H_SYS = {1: 6.5 * 9, 2: 6.5 * 9, 3: 6.175 * 9, 4: 6.175 * 9}  # s on 100 MVA
AREA1, AREA2 = (1, 2), (3, 4)
STEP_BUS = 7
STEP_P = 0.05 * 11.59      # pu on 100 MVA at the power-flow voltage
STEP_Q = 0.05 * -0.735     # pu, capacitive (as L7)
TRIPS = {'trip_g4': 4, 'trip_g2': 2}

CONFIG = {
    'PQ': dict(pq2z=0, p2p=0.0, p2i=0.0, p2z=1.0, q2q=0.0, q2i=0.0, q2z=1.0),
    'TDS': dict(method='trapezoid', tf=T_FINAL, tstep=H_STEP, fixt=1,
                shrinkt=0, tol=1e-6, no_tqdm=1, criteria=0),
    'PFlow': dict(tol=1e-10, max_iter=30),
}


# --------------------------------------------------------------------------
# DYR records
# --------------------------------------------------------------------------
def dyr_records(text):
    """(bus, model, id, [floats]) of each '/'-terminated DYR record."""
    out = []
    for rec in text.split('/'):
        m = re.match(r"\s*(\d+)\s*,?\s*'([^']*)'\s*,?\s*(\S+)(.*)", rec, re.S)
        if not m:
            assert not rec.strip(), rec
            continue
        out.append((int(m[1]), m[2].strip(), m[3].strip("'"),
                    [float(x) for x in m[4].replace(',', ' ').split()]))
    return out


def exdc2_data():
    """The EXDC2 CONs of each unit, as the DYR gives them (zigrid reads the same)."""
    out = {}
    for bus, model, ident, v in dyr_records(open(DYR_IN).read()):
        if model == 'EXDC2':
            out[f'G{bus}'] = dict(zip(['TR', 'KA', 'TA', 'TB', 'TC', 'VRMAX', 'VRMIN', 'KE', 'TE', 'KF1', 'TF1',
                                       'Switch', 'E1', 'SE1', 'E2', 'SE2'], v))
    return out


# --------------------------------------------------------------------------
# ANDES helpers
# --------------------------------------------------------------------------
def load(case, vpf7=None):
    ss = andes.load(RAW, addfile=DYR_OUT, default_config=True, no_output=True, setup=False)
    if case in ('loadstep', 'pulse'):
        ss.add('Shunt', dict(idx='SH7', u=0, name='Step7', bus=STEP_BUS, Sn=S_BASE,
                             Vn=230.0, fn=F_N, g=STEP_P / vpf7 ** 2, b=-STEP_Q / vpf7 ** 2))
        ss.add('Toggle', dict(idx='ON_SH7', u=1, model='Shunt', dev='SH7', t=T_EVENT))
        if case == 'pulse':
            ss.add('Toggle', dict(idx='OFF_SH7', u=1, model='Shunt', dev='SH7', t=T_PULSE_OFF))
    elif case in TRIPS:
        ss.add('Toggle', dict(idx=f'TRIP_G{TRIPS[case]}', u=1, model='GENROU',
                              dev=gen_idx_of(ss, TRIPS[case]), t=T_EVENT))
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
    return ss


def gen_idx_of(ss, bus):
    """GENROU idx of the machine at ``bus`` (ANDES's DYR reader numbers them itself)."""
    for i, b in enumerate(ss.GENROU.bus.v):
        if int(b) == bus:
            return ss.GENROU.idx.v[i]
    raise KeyError(bus)


def run_pf(ss):
    ok = ss.PFlow.run()
    if not ok or not ss.PFlow.converged:
        raise RuntimeError('power flow did not converge')


def check_params(ss, mapping):
    for i, b in enumerate(ss.GENROU.bus.v):
        assert ss.GENROU.SAT_B.v[i] == 0.0, ('GENROU saturation not off', b)
        assert abs(ss.GENROU.M.v[i] - 2 * H_SYS[int(b)]) < 1e-9, (b, ss.GENROU.M.v[i])
        assert abs(ss.GENROU.Sn.v[i] - 900.0) < 1e-12
        assert abs(ss.GENROU.xd2.v[i] - ss.GENROU.xq2.v[i]) < 1e-15
    for i, syn in enumerate(ss.EXDC2.syn.v):
        b = int(ss.GENROU.bus.v[ss.GENROU.idx.v.index(syn)])
        m = mapping[f'G{b}']
        assert ss.EXDC2.SAT_B.v[i] == 0.0, ('EXDC2 saturation not off', b)
        for k in ('TR', 'KA', 'TA', 'TB', 'TC', 'KE', 'TE', 'KF1', 'TF1', 'VRMAX', 'VRMIN'):
            assert abs(getattr(ss.EXDC2, k).v[i] - m[k]) < 1e-12, (b, k)
    for i in range(ss.TGOV1.n):
        assert abs(ss.TGOV1.Sn.v[i] - 900.0) < 1e-12, 'TGOV1 not on the 900 MVA rating'
        assert abs(ss.TGOV1.R.v[i] - 0.05 * S_BASE / 900.0) < 1e-12
    assert ss.EXDC2.n == 4 and ss.IEEET1.n == 0


def pf_results(ss):
    bus = {str(b): dict(v_pu=float(v), angle_deg=float(np.degrees(a)))
           for b, v, a in zip(ss.Bus.idx.v, ss.Bus.v.v, ss.Bus.a.v)}
    units = {}
    for mdl in (ss.Slack, ss.PV):
        for i in range(mdl.n):
            units[f'G{int(mdl.bus.v[i])}'] = dict(P_MW=float(mdl.p.v[i]) * S_BASE,
                                                  Q_Mvar=float(mdl.q.v[i]) * S_BASE)
    return dict(bus=bus, units=dict(sorted(units.items())))


class Series:
    def __init__(self, t, x, y):
        self.t, self.x, self.y = t, x, y


def run_tds(ss, tf=T_FINAL):
    ss.TDS.init()
    if not ss.TDS.initialized:
        raise RuntimeError('TDS init failed')
    x0, y0 = ss.dae.x.copy(), ss.dae.y.copy()
    ss.TDS.config.tf = tf
    ok = ss.TDS.run()
    if ok is False or ss.exit_code != 0:
        raise RuntimeError(f'TDS failed (exit code {ss.exit_code})')
    ss.dae.ts.unpack()
    t = np.asarray(ss.dae.ts.t, dtype=float)
    x, y = ss.dae.ts.x, ss.dae.ts.y
    if t[0] > 1e-12:
        t = np.concatenate([[0.0], t])
        x = np.vstack([x0, x])
        y = np.vstack([y0, y])
    keep = np.ones(len(t), dtype=bool)
    keep[:-1] = np.diff(t) > 1e-9
    return Series(t[keep], x[keep], y[keep])


def speed_cols(ss):
    return [int(ss.GENROU.omega.a[[int(b) for b in ss.GENROU.bus.v].index(g)]) for g in UNITS]


def bus_cols(ss, buses):
    return [int(ss.Bus.v.a[ss.Bus.idx.v.index(b)]) for b in buses]


def coi(t, w, trip):
    """``trip``: the unit out after T_EVENT, or None."""
    hw = np.tile(np.array([H_SYS[g] for g in UNITS]), (len(t), 1))
    if trip:
        hw[t > T_EVENT + 1e-9, UNITS.index(trip)] = 0.0
    return F_N * np.sum(hw * w, axis=1) / np.sum(hw, axis=1)


def sample(t, cols, grid, t_events):
    """Pre-first-event grid points are solver points; later ones are interpolated
    within the piece between two events (no interpolation across a switching)."""
    out = np.empty((len(grid), cols.shape[1]))
    edges = [-np.inf] + [te + 1e-9 for te in t_events] + [np.inf]
    for j, tg in enumerate(grid):
        if tg <= t_events[0] + 1e-9:
            k = int(np.argmin(np.abs(t - tg)))
            if abs(t[k] - tg) > 1e-9:
                raise RuntimeError(f'grid time {tg} not a solver point')
            out[j] = cols[k]
            continue
        for lo, hi in zip(edges[:-1], edges[1:]):
            if lo < tg <= hi:
                m = (t > lo) & (t <= hi)
                break
        for c in range(cols.shape[1]):
            out[j, c] = np.interp(tg, t[m], cols[m, c])
    return out


def write_csv(path, grid, s):
    hdr = 'time_s,G1_speed_pu,G2_speed_pu,G3_speed_pu,G4_speed_pu,coi_freq_hz,bus7_v_pu,bus9_v_pu'
    with open(path, 'w') as fh:
        fh.write(hdr + '\n')
        for j, tg in enumerate(grid):
            r = s[j]
            fh.write(f'{tg:.2f},' + ','.join(f'{x:.10f}' for x in r[:4]) +
                     f',{r[4]:.8f},{r[5]:.8f},{r[6]:.8f}\n')


def nadir(t, f):
    m = (t >= T_EVENT - 1e-9) & (t <= T_FINAL + 1e-9)
    k = int(np.argmin(np.where(m, f, np.inf)))
    post = t > T_EVENT + 1e-9
    return dict(coi_nadir_hz=float(f[k]), t_nadir_s=float(t[k]),
                coi_freq_at_10s_hz=float(np.interp(10.0, t[post], f[post])),
                coi_freq_final_hz=float(f[-1]), t_final_s=float(t[-1]))


# --------------------------------------------------------------------------
# Eigenvalues
# --------------------------------------------------------------------------
def eig_modes(mapping):
    ss = load('base')
    check_params(ss, mapping)
    run_pf(ss)
    ss.TDS.init()
    ss.EIG.run()
    mu = np.asarray(ss.EIG.mu)
    N = np.asarray(ss.EIG.N)
    # the state order of EIG's As is dae.x; the speed states of the four machines
    wcols = speed_cols(ss)
    H = np.array([H_SYS[g] for g in UNITS])
    modes = []
    for k, lam in enumerate(mu):
        f = lam.imag / (2 * math.pi)
        if not 0.2 <= f <= 2.0:
            continue
        v = N[wcols, k]
        v = v / v[np.argmax(np.abs(v))]
        a1 = np.dot(H[:2], v[:2]) / H[:2].sum()
        a2 = np.dot(H[2:], v[2:]) / H[2:].sum()
        modes.append(dict(
            real=float(lam.real), imag=float(lam.imag), freq_hz=float(f),
            zeta=float(-lam.real / abs(lam)),
            speed_shape={f'G{g}': [float(abs(v[i])), float(np.degrees(np.angle(v[i])))]
                         for i, g in enumerate(UNITS)},
            area_means_abs=[float(abs(a1)), float(abs(a2))],
            area_phase_diff_deg=float(np.degrees(np.angle(a1 / a2))) if abs(a2) > 0 else None))
    modes.sort(key=lambda m: m['freq_hz'])
    inter = [m for m in modes if m['area_phase_diff_deg'] is not None
             and abs(abs(m['area_phase_diff_deg']) - 180) < 45
             and min(m['area_means_abs']) > 0.2 * max(m['area_means_abs'])]
    assert len(inter) == 1, inter
    return dict(n_states=int(ss.dae.n), all_modes_0p2_2hz=modes, inter_area=inter[0])


def ringdown_check(t, w):
    """Matrix pencil of the area speed difference of ANDES's pulse run (the same
    fit zigrid's test applies, zigrid_cli/analysis/ringdown.py re-implemented here
    in a few lines so this script needs no zigrid): frequency and damping of the
    largest 0.2-4 Hz mode."""
    H = np.array([H_SYS[g] for g in UNITS])
    d = (w[:, :2] @ H[:2]) / H[:2].sum() - (w[:, 2:] @ H[2:]) / H[2:].sum()
    m = t >= T_PULSE_OFF + 1.0
    tu = np.arange(t[m][0], t[-1], 0.05)
    y = np.interp(tu, t[m], d[m])
    y = y - y.mean()
    n = y.size
    lp = n // 3
    hank = np.lib.stride_tricks.sliding_window_view(y, lp + 1)
    _, sv, vh = np.linalg.svd(hank, full_matrices=False)
    order = int(min(16, np.sum(sv > 1e-4 * sv[0])))
    v = vh[:order].conj().T
    z = np.linalg.eigvals(np.linalg.pinv(v[:-1]) @ v[1:]).astype(complex)
    vand = z[None, :] ** np.arange(n)[:, None]
    r, *_ = np.linalg.lstsq(vand, y.astype(complex), rcond=None)
    best = None
    for zi, ri in zip(z, r):
        s = np.log(zi) / 0.05
        f = s.imag / (2 * math.pi)
        if 0.2 <= f <= 4.0 and (best is None or abs(ri) > best[2]):
            best = (f, -s.real / abs(s), abs(ri))
    return dict(window_s=[float(tu[0]), float(tu[-1])], freq_hz=float(best[0]), zeta=float(best[1]),
                note='point sampling at 20 Hz (zigrid block-averages; immaterial at 0.6 Hz)')


# --------------------------------------------------------------------------
def main():
    andes.config_logger(stream_level=30)
    mapping = exdc2_data()
    summary = dict(
        description='ANDES phasor-domain reference, kundur (zigrid_cli/data/configs/grids/kundur.*) '
                    'as distributed (GENROU, EXDC2, TGOV1); see make_andes_kundur.py',
        andes_version=andes.__version__, python=sys.version.split()[0],
        integration=dict(method='trapezoid', h_s=H_STEP, fixed_step=True, tf_s=T_FINAL,
                         newton_tol=CONFIG['TDS']['tol']),
        exdc2=mapping,
        events=dict(t_s=T_EVENT, loadstep=dict(bus=STEP_BUS, p_pu=STEP_P, q_pu=STEP_Q),
                    pulse=dict(bus=STEP_BUS, p_pu=STEP_P, q_pu=STEP_Q, t_off_s=T_PULSE_OFF),
                    trip='G4', trip_diagnostic='G2'),
        cases={})
    base = load('base')
    run_pf(base)
    summary['powerflow'] = pf_results(base)
    vpf7 = float(base.Bus.v.v[base.Bus.idx.v.index(STEP_BUS)])
    grid = np.round(np.arange(0, int(round(T_FINAL / 0.01)) + 1) * 0.01, 10)

    for case in ('loadstep', 'trip_g4', 'trip_g2', 'pulse'):
        ss = load(case, vpf7)
        check_params(ss, mapping)
        run_pf(ss)
        ts = run_tds(ss)
        t = ts.t
        assert abs(t[-1] - T_FINAL) < 1e-9
        w = ts.x[:, speed_cols(ss)]
        v = ts.y[:, bus_cols(ss, (7, 9))]
        f = coi(t, w, trip=TRIPS.get(case))
        tev = [T_EVENT, T_PULSE_OFF] if case == 'pulse' else [T_EVENT]
        s = sample(t, np.column_stack([w, f, v]), grid, tev)
        csv = f'andes_kundur_{case}.csv'
        write_csv(os.path.join(HERE, csv), grid, s)
        res = nadir(t, f)
        res['csv'] = csv
        if case in TRIPS:
            g = TRIPS[case]
            ig = [int(b) for b in ss.GENROU.bus.v].index(g)
            syn = ss.GENROU.idx.v[ig]
            assert ss.GENROU.u.v[ig] == 0
            assert ss.EXDC2.ue.v[ss.EXDC2.syn.v.index(syn)] == 0
            assert ss.TGOV1.ue.v[ss.TGOV1.syn.v.index(syn)] == 0
            res['tripped_P_MW'] = summary['powerflow']['units'][f'G{g}']['P_MW']
            res['coi_note'] = ('f_coi over ' + ', '.join(f'G{u}' for u in UNITS if u != g)
                               + ' after t = 1.0 s')
        res['min_bus7_v_pu'] = float(v[:, 0].min())
        if case == 'pulse':
            res['ringdown_of_andes_series'] = ringdown_check(t, w)
        summary['cases'][case] = res
        print(case, {k: res[k] for k in ('coi_nadir_hz', 't_nadir_s', 'coi_freq_final_hz')},
              res.get('ringdown_of_andes_series', ''))

    summary['eig'] = eig_modes(mapping)
    ia = summary['eig']['inter_area']
    print('inter-area', ia['freq_hz'], ia['zeta'], ia['area_phase_diff_deg'])
    with open(os.path.join(HERE, 'andes_kundur_summary.json'), 'w') as fh:
        json.dump(summary, fh, indent=2)


if __name__ == '__main__':
    main()
