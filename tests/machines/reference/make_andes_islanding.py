#!/usr/bin/env python3
"""Independent phasor-domain (RMS) reference for zigrid: IEEE 9-bus islanding in ANDES.

What
----
The all-SG IEEE 9-bus system of ``make_andes_ieee9.py`` (the same data, models,
configuration and integration: this script imports its case construction and
ANDES helpers unchanged), with one event: lines 5-7 and 6-9 opened at 1.0 s
(ANDES ``Toggle`` devices on both Line devices at the same instant). That splits
the network into

* the island of G1: buses 1, 4, 5, 6 with the loads at buses 5 and 6
  (215 MW + 80 Mvar at the power-flow voltage against G1's 71.6 MW: a deficit,
  the frequency falls);
* the island of G2 and G3: buses 2, 3, 7, 8, 9 with the load at bus 8
  (100 MW + 35 Mvar against 248 MW: a surplus, the frequency rises).

Outputs, written beside this script:

* ``andes_ieee9_islanding.json``  -- the ANDES case file (base case + the two toggles)
* ``andes_islanding.csv``         -- time_s, G1/G2/G3 speeds (pu), the COI frequency
                                     of each island (Hz), bus 5 and bus 8 voltage
                                     (pu); 0.01-s samples, 0 to 15 s, sampled as in
                                     make_andes_ieee9.py (the 1.00-s row is the
                                     pre-event value; later rows are linear
                                     interpolations between solver points)
* ``andes_islanding_summary.json`` -- per island: the direction of the excursion,
                                     the extreme (nadir or peak) of its COI
                                     frequency and its time (from the full-resolution
                                     solution over 1-15 s), the frequency at 10 s
                                     and 15 s; the ANDES version; the integration;
                                     and the sensitivity run below.

Sensitivity run (``sensitivity_bus8_load``): the same case with 1.5 % more
constant-impedance load at bus 8 from the event on (an ANDES Shunt at bus 8,
g = 0.015 / |V_pf|^2, switched on at 1.0 s with the lines, so the pre-event
state is unchanged). In the island of G2 and G3 the governors sit on their lower
valve limit for several seconds, and its frequency trajectory is sensitive to
the island's load: this run says how sensitive (an EMT model whose network
reactances follow the frequency sees a slightly different bus 8 voltage, hence
load, at 66 Hz). Only the summary figures of this run are stored.

COI frequency of an island: f = 60 sum(H_i w_i) / sum(H_i) over its machines,
w in pu (before the event the whole-system COI of all three, for both columns).

How to re-run
-------------
    python3 -m venv /tmp/andesvenv && /tmp/andesvenv/bin/pip install andes==2.0.0
    /tmp/andesvenv/bin/python tests/machines/reference/make_andes_islanding.py

(about 6 minutes on 2 cores, two 15-s runs; the committed outputs were made with ANDES 2.0.0,
Python 3.11).
"""

import json
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

import andes  # noqa: E402

import make_andes_ieee9 as M  # noqa: E402

OPEN_LINES = ('L5-7', 'L6-9')
ISLANDS = {'G1': (1,), 'G2+G3': (2, 3)}  # summary key -> machines


SENS_EXTRA_P = 0.015  # pu (V/V_pf)^2 added at bus 8 in the sensitivity run


def case_records(vpf, extra_bus8=0.0):
    rec = M.base_records()
    rec['Toggle'] = [dict(idx=f'OPEN_{ln}', u=1, name=f'OPEN_{ln}', model='Line', dev=ln, t=M.T_EVENT)
                     for ln in OPEN_LINES]
    if extra_bus8:
        kv = dict(M.BUSES)
        rec['Shunt'] = [dict(idx='SH8', u=0, name='Extra8', bus=8, Sn=M.S_BASE, Vn=kv[8], fn=M.F_N,
                             g=extra_bus8 / vpf[8] ** 2, b=0.0)]
        rec['Toggle'].append(dict(idx='ON_SH8', u=1, name='ON_SH8', model='Shunt', dev='SH8', t=M.T_EVENT))
    return rec


def run_case(path):
    ss = M.load(path)
    M.run_pf(ss)
    pf = M.pf_results(ss)
    M.check_pf(pf)
    M.check_params(ss)
    ts = M.run_tds(ss)
    t, w, v = M.extract(ss, ts)
    M.check_steps(t)
    assert abs(t[-1] - M.T_FINAL) < 1e-9, t[-1]
    # both lines out of service after the event
    for ln in OPEN_LINES:
        assert ss.Line.u.v[ss.Line.idx.v.index(ln)] == 0, ln
    return ss, ts, pf, t, w, v


def extremes(t, f):
    """Per island: direction, extreme and its time (full resolution, 1-15 s), f(10 s), f(15 s)."""
    out = {}
    window = (t >= M.T_EVENT - 1e-9) & (t <= M.T_FINAL + 1e-9)
    for col, (key, ms) in enumerate(ISLANDS.items()):
        fi = f[:, col]
        direction = -1 if M.at_time(t, fi, 3.0) < M.F_N else 1
        k = int(np.argmax(np.where(window, direction * fi, -np.inf)))
        out[key] = dict(machines=[f'G{g}' for g in ms], direction=direction,
                        coi_extreme_hz=float(fi[k]), t_extreme_s=float(t[k]),
                        coi_freq_at_10s_hz=M.at_time(t, fi, 10.0),
                        coi_freq_at_15s_hz=float(fi[-1]),
                        csv_column=4 + col)
    return out


def island_coi(t, w, machines):
    H = np.array([M.MACHINES[g][0] for g in (1, 2, 3)])
    hw = np.tile(H, (len(t), 1))
    post = t > M.T_EVENT + 1e-9
    for j, g in enumerate((1, 2, 3)):
        if g not in machines:
            hw[post, j] = 0.0
    return M.F_N * np.sum(hw * w, axis=1) / np.sum(hw, axis=1)


def write_csv(path, grid, w, f, v):
    hdr = ('time_s,G1_speed_pu,G2_speed_pu,G3_speed_pu,coi_freq_island_G1_hz,'
           'coi_freq_island_G2G3_hz,bus5_v_pu,bus8_v_pu')
    with open(path, 'w') as fh:
        fh.write(hdr + '\n')
        for j, tg in enumerate(grid):
            fh.write(f'{tg:.2f},{w[j, 0]:.10f},{w[j, 1]:.10f},{w[j, 2]:.10f},'
                     f'{f[j, 0]:.8f},{f[j, 1]:.8f},{v[j, 0]:.8f},{v[j, 1]:.8f}\n')


def main():
    andes.config_logger(stream_level=30)
    vpf = M.pf_bus_voltages()
    jpath = os.path.join(HERE, 'andes_ieee9_islanding.json')
    with open(jpath, 'w') as fh:
        json.dump(case_records(vpf), fh, indent=1)
    ss, ts, pf, t, w, v = run_case(jpath)
    f = np.column_stack([island_coi(t, w, ms) for ms in ISLANDS.values()])
    grid = np.round(np.arange(0, int(round(M.T_FINAL / 0.01)) + 1) * 0.01, 10)
    s = M.sample(t, np.column_stack([w, f, v]), grid)
    write_csv(os.path.join(HERE, 'andes_islanding.csv'), grid, s[:, 0:3], s[:, 3:5], s[:, 5:7])
    islands = extremes(t, f)
    for key, r in islands.items():
        word = 'nadir' if r['direction'] < 0 else 'peak'
        print(f'island {key}: {word} {r["coi_extreme_hz"]:.5f} Hz at {r["t_extreme_s"]:.4f} s, '
              f'f(10 s) {r["coi_freq_at_10s_hz"]:.5f} Hz')
    dl = ts.x[:, M.gen_rows(ss, 'GENROU', [2, 3], 'delta')]

    # sensitivity run: 1.5 % more load at bus 8 from the event on (not stored as a case file)
    spath = os.path.join(HERE, '_tmp_islanding_sensitivity.json')
    with open(spath, 'w') as fh:
        json.dump(case_records(vpf, SENS_EXTRA_P), fh, indent=1)
    try:
        _, _, _, t2, w2, _ = run_case(spath)
    finally:
        os.remove(spath)
    sens = extremes(t2, np.column_stack([island_coi(t2, w2, ms) for ms in ISLANDS.values()]))
    for r in sens.values():
        r.pop('csv_column')
    print(f'sensitivity (+{SENS_EXTRA_P} pu at bus 8): G2+G3 peak {sens["G2+G3"]["coi_extreme_hz"]:.5f} Hz, '
          f'f(10 s) {sens["G2+G3"]["coi_freq_at_10s_hz"]:.5f} Hz')

    summary = dict(
        description=('ANDES phasor-domain reference, IEEE 9-bus islanding: lines 5-7 and 6-9 opened '
                     'at 1.0 s; data, models and settings of make_andes_ieee9.py; see '
                     'make_andes_islanding.py docstring'),
        script='make_andes_islanding.py',
        andes_version=andes.__version__, python=sys.version.split()[0],
        integration=dict(method='trapezoid', h_s=M.H_STEP, fixed_step=True, tf_s=M.T_FINAL,
                         newton_tol=M.CONFIG['TDS']['tol']),
        event=dict(t_s=M.T_EVENT, lines_opened=list(OPEN_LINES)),
        csv='andes_islanding.csv',
        csv_note=('0.01-s samples; the 1.00-s row holds the pre-event value; csv_column is the '
                  '0-based column of each island\'s COI frequency'),
        case_file=os.path.basename(jpath),
        powerflow=pf,
        islands=islands,
        max_rotor_angle_spread_G2_G3_deg=float(np.degrees(np.max(np.abs(dl[:, 0] - dl[:, 1])))),
        sensitivity_bus8_load=dict(
            note=('the same case with a Shunt at bus 8 (g = extra_p_pu / |V_pf|^2) switched on at 1.0 s: '
                  'extra_p_pu (V/V_pf)^2 more constant-impedance load in the island of G2 and G3'),
            extra_p_pu=SENS_EXTRA_P, islands=sens),
    )
    with open(os.path.join(HERE, 'andes_islanding_summary.json'), 'w') as fh:
        json.dump(summary, fh, indent=2)
        fh.write('\n')


if __name__ == '__main__':
    main()
