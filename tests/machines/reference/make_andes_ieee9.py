#!/usr/bin/env python3
"""Independent phasor-domain (RMS) reference for zigrid: IEEE 9-bus in ANDES.

What
----
Builds the IEEE 9-bus system of configs/grids/ieee9.yaml and configs/units/ieee9.yaml (Sauer-Pai
numbering, 60 Hz, 100 MVA base) programmatically, writes it as two ANDES JSON
case files beside this script (``andes_ieee9_loadstep.json``,
``andes_ieee9_trip_g3.json``; they differ only in the event devices), loads
those files back with ANDES, runs the power flow and two time-domain
simulations, and writes

* ``andes_loadstep.csv``  -- case (a), +3 x 30 MW constant-Z load step at 1.0 s
* ``andes_trip_g3.csv``   -- case (b), trip of unit 3 at 1.0 s
* ``andes_summary.json``  -- power flow, per-case COI nadir / t_nadir /
                             f(10 s), the droop and load-step checks,
                             the ANDES version and the modelling choices.

CSV columns: time_s, G1_speed_pu, G2_speed_pu, G3_speed_pu, coi_freq_hz,
bus5_v_pu, bus8_v_pu, sampled every 0.01 s from 0 to 15 s (1501 rows).
The integration step is 1/600 s. Up to 1.00 s the samples are solver points;
the 1.00-s row is the PRE-event value (left limit); the first post-event row
is 1.01 s. After the event ANDES's solver points are offset by 1e-4 s from
the 0.01-s grid, so those rows are linear interpolations between the two
neighbouring solver points (see ``sample``). Nadir and t_nadir in the summary
come from the full-resolution solution, not from the CSV.

ANDES version: written and run with ANDES 2.0.0 (the version actually used is
recorded in andes_summary.json).

How to re-run
-------------
    python3 -m venv /tmp/andesvenv && /tmp/andesvenv/bin/pip install andes
    /tmp/andesvenv/bin/python tests/machines/reference/make_andes_ieee9.py

All paths are relative to this file. ANDES is started with
``default_config=True`` (no ~/.andes/andes.rc is read); every configuration
value that matters is written into the JSON ``_config`` block and is also set
and asserted in code below. Runtime: about 4 minutes on 2 cores (the two
120-s droop-check runs take most of it).

Modelling choices and conversions
---------------------------------
Network
  * Buses 1, 2, 3 at 16.5, 18, 13.8 kV; 4..9 at 230 kV. All R, X, B are pu on
    100 MVA (ANDES Line with Sn = 100 MVA and Vn1/Vn2 equal to the bus kV, so
    ANDES's per-unit conversion factors are exactly 1).
  * Transformers T1-4, T2-7, T3-9 are ANDES Line devices with r = 0, b = 0,
    x = 0.0576 / 0.0625 / 0.0586, tap = 1, phi = 0, trans = 1 (Vn1 = generator
    kV, Vn2 = 230 kV): pure series reactances.
  * Lines: Line with r, x and total charging b (ANDES splits b/2 per end).
Power flow
  * Bus 1 Slack, 1.04 pu, 0 deg. Bus 2 PV 1.63 pu at 1.025 pu, bus 3 PV 0.85
    pu at 1.025 pu. Reactive limits +-999 pu (never binding). PQ loads are
    constant power in the power flow; PQ.pq2z = 0 (no automatic conversion to
    Z when |V| leaves [vmin, vmax]; not triggered here anyway).
Loads in the time domain
  * PQ.config p2p = p2i = 0, p2z = 1 and q2q = q2i = 0, q2z = 1 (set
    explicitly): each load becomes a constant impedance at its power-flow
    voltage, P = P0 (V/V_pf)^2, Q = Q0 (V/V_pf)^2. No frequency dependence.
Machines: GENROU (ANDES's round-rotor sixth-order model)
  * Sn = 100 MVA (the data are on the system base), fn = 60 Hz, Vn = bus kV,
    M = 2H, D = 0, ra = 0.
  * xd, xd1 (X'd), xq, xq1 (X'q), xl, Td10, Tq10 from the design table.
    G1 has X'q = Xq = 0.0969; ANDES 2.0.0 GENROU accepts this (it only uses
    (xq - xq1) as a multiplier, never as a divisor), so it is used unchanged.
  * Subtransient data are typical values, not published ones:
    xd2 = xq2 = Xl + 0.6 (X'd - Xl) (G1 0.04992, G2 0.09272, G3 0.13846),
    Td20 = 0.03 s, Tq20 = 0.05 s. (ANDES GENROU requires xd2 == xq2.)
  * No magnetic saturation: S10 = 0, S12 = 0 (ANDES corrects S12 = 0 to 1
    internally, which with S10 = 0 gives SAT_B = 0, i.e. saturation off; the
    script asserts SAT_B == 0).
Exciters: IEEET1 on every unit
  * TR 0.02, KA 20, TA 0.2, KE 1.0, TE 0.314, KF 0.063, TF 0.35, VRMAX 5,
    VRMIN -5, Switch 0.
  * Saturation: the design's S_E(Efd) = 0.0039 exp(1.555 Efd) (a factor, the
    exciter feedback being (KE + S_E) Efd). ANDES takes two points and fits a
    QUADRATIC curve Efd*S_E(Efd) = B (Efd - A)^2 for Efd > A, zero below A.
    We use E1 = 2.0, SE1 = 0.0039 exp(3.11) = 0.087443, E2 = 3.0,
    SE2 = 0.0039 exp(4.665) = 0.414064 (computed in code). The fitted curve
    matches the exponential only at E1 and E2; it differs between and below
    them, and in particular is identically zero below A = 1.40 pu (e.g. at the
    initial G1 field voltage ~1.08 pu the exponential gives S_E = 0.0209 but
    ANDES gives 0). The fitted A, B and the initial Efd of each unit are
    recorded in the summary.
Governors: TGOV1 on every unit
  * R 0.05, T1 0.49 s, T2 2.1 s, T3 7 s, Dt 0, VMAX 1.2, VMIN 0, all per unit
    on the MACHINE RATING. This is done with ANDES's TGOV1 ``Tn`` parameter
    (turbine rating): Tn = 247.5, 192, 128 MVA. ANDES then converts R
    (inverse-power quantity) to R*100/Tn and VMAX, VMIN, Dt (power quantities)
    to x*Tn/100 on the system base; the script asserts the converted values
    R_100 = 0.05*100/rating and VMAX_100 = 1.2*rating/100.
  * wref0 = 1.0 pu.
Events (t = 1.0 s) and integration
  * (a) load step: three ANDES Shunt devices at buses 5, 6, 8 with
    g = 0.30/|V_pf|^2 and b = -0.0001/|V_pf|^2 (pu on 100 MVA; ANDES Shunt b
    is positive capacitive: Q consumed = -b V^2, so b < 0 draws +0.0001 pu
    (V/V_pf)^2 = +0.01 Mvar), |V_pf| from the power flow of the same case.
    They are in the case from t = 0 with u = 0 (so they do not enter the power
    flow) and a Toggle at 1.0 s switches each on. The added P at t = 1+ is
    checked against 0.30 (V/V_pf)^2.
  * (b) trip of unit 3: Toggle of GENROU 3 at 1.0 s. ANDES takes the unit's
    IEEET1 and TGOV1 out with it through their ``syn`` status parent
    (effective status ue = u * u_gen); the script asserts ue == 0 for both
    after the run.
  * TDS: implicit trapezoidal rule, fixed step (fixt = 1) h = 1/600 s,
    tf = 15 s, Newton tolerance 1e-6, shrinkt = 0 (no step shrinking: a
    non-converged step is an error). The stored time vector is checked to be
    uniform 1/600 s apart from ANDES's own event sub-steps (points at
    t_e - 1e-4, t_e, t_e + 1e-4; after the event the points are
    t_e + 1e-4 + k h, so the 0.01-s CSV samples after 1.0 s are linear
    interpolations between neighbouring solver points; see ``sample``).
    Halving h to 1/1200 s (checked by hand) moves the nadirs by < 1e-6 Hz
    and t_nadir by < 1 ms.
  * TDS.criteria = 0: ANDES's built-in stop on a rotor-angle separation
    > 180 deg is switched off because in the trip case the offline G3 keeps
    its frozen rotor angle while G1/G2 drift with the falling frequency, which
    trips that criterion at ~1.9 s although the system is stable. Instead the
    script records the maximum angle spread among IN-SERVICE machines.
COI frequency
  * f_coi = 60 * sum(H_i w_i) / sum(H_i) over the machines in service, w in
    pu; in the trip case G1 and G2 only for t > 1.0 s (at t = 1.00 s, the
    pre-event sample, all three units). Nadir and its time are taken from the
    full-resolution (1/600 s) solution over t in [1, 15] s; f(10 s) is
    interpolated linearly between the two solver points around 10.0 s.
Droop check (both cases)
  * Each case is re-run to 120 s (same case file, same step) only for the
    check; the CSVs come from the 15-s runs. At steady state (D = 0, no load
    frequency dependence) dw = -dPm / sum(Tn_i / (R_i * 100)) over the units
    in service (113.5 for all three, 87.9 for G1 + G2). The summary gives, at
    15, 30, 60 and 120 s, dw simulated, dPm measured (sum of TGOV1 pout
    changes) with its prediction, and the 'nominal' prediction from the added
    shunt power 0.30 (V/V_pf)^2 summed (load step) or 0.85 pu (trip). The
    nominal one is off by the change of the base constant-Z loads (voltages
    sag with the proportional IEEET1 regulators) and of the losses, which
    are also reported.
ANDES conventions worth knowing when comparing with an EMT model
  * GENROU is used with ANDES's stator flux equations psi_d = vq,
    psi_q = -vd (no stator transients, no speed factor), so te = Pe and the
    swing equation is M dw/dt = tm - te with tm the TGOV1 output: mechanical
    power and torque are the same pu quantity (no P = T w). The network is at
    nominal frequency (reactances do not change with speed).
  * A tripped GENROU keeps its states frozen (ue = 0): G3_speed_pu in
    andes_trip_g3.csv stays at its pre-trip value 1.0 after 1.0 s and means
    nothing.
"""

import json
import math
import os
import sys

import numpy as np

import andes

HERE = os.path.dirname(os.path.abspath(__file__))
F_N = 60.0
S_BASE = 100.0
H_STEP = 1.0 / 600.0
T_EVENT = 1.0
T_FINAL = 15.0
T_DROOP = 120.0

# --------------------------------------------------------------------------
# Data (configs/grids/ieee9.yaml, configs/units/ieee9.yaml)
# --------------------------------------------------------------------------
BUSES = [  # idx, kV
    (1, 16.5), (2, 18.0), (3, 13.8),
    (4, 230.0), (5, 230.0), (6, 230.0), (7, 230.0), (8, 230.0), (9, 230.0),
]
TRANSFORMERS = [  # from (gen bus), to, R, X, B
    (1, 4, 0.0, 0.0576, 0.0),
    (2, 7, 0.0, 0.0625, 0.0),
    (3, 9, 0.0, 0.0586, 0.0),
]
LINES = [
    (4, 5, 0.0100, 0.0850, 0.176),
    (4, 6, 0.0170, 0.0920, 0.158),
    (5, 7, 0.0320, 0.1610, 0.306),
    (6, 9, 0.0390, 0.1700, 0.358),
    (7, 8, 0.0085, 0.0720, 0.149),
    (8, 9, 0.0119, 0.1008, 0.209),
]
LOADS = [(5, 1.25, 0.50), (6, 0.90, 0.30), (8, 1.00, 0.35)]  # pu on 100 MVA

# H, Xd, X'd, Xq, X'q, Xl, T'd0, T'q0
MACHINES = {
    1: (23.64, 0.1460, 0.0608, 0.0969, 0.0969, 0.0336, 8.96, 0.310),
    2: (6.40, 0.8958, 0.1198, 0.8645, 0.1969, 0.0521, 6.00, 0.535),
    3: (3.01, 1.3125, 0.1813, 1.2578, 0.2500, 0.0742, 5.89, 0.600),
}
RATING = {1: 247.5, 2: 192.0, 3: 128.0}  # MVA, for the governor data
TD20, TQ20 = 0.03, 0.05  # typical, not published

EXC = dict(TR=0.02, KA=20.0, TA=0.2, KE=1.0, TE=0.314, KF=0.063, TF=0.35,
           VRMAX=5.0, VRMIN=-5.0, Switch=0)
E1, E2 = 2.0, 3.0


def se_exp(efd):
    """Design exciter saturation factor S_E(Efd) = 0.0039 exp(1.555 Efd)."""
    return 0.0039 * math.exp(1.555 * efd)


GOV = dict(R=0.05, T1=0.49, T2=2.1, T3=7.0, Dt=0.0, VMAX=1.2, VMIN=0.0)

LOAD_STEP_P = 0.30     # pu on 100 MVA per bus, at the power-flow voltage
LOAD_STEP_Q = 0.0001   # pu (0.01 Mvar), inductive
STEP_BUSES = (5, 6, 8)

CONFIG = {  # section -> key -> value, written into the JSON _config block
    'PQ': dict(pq2z=0, p2p=0.0, p2i=0.0, p2z=1.0, q2q=0.0, q2i=0.0, q2z=1.0),
    'TDS': dict(method='trapezoid', tf=T_FINAL, tstep=H_STEP, fixt=1,
                shrinkt=0, tol=1e-6, no_tqdm=1, criteria=0),
    'PFlow': dict(tol=1e-10, max_iter=30),
}


def xpp(xd1, xl):
    return xl + 0.6 * (xd1 - xl)


# --------------------------------------------------------------------------
# Case construction
# --------------------------------------------------------------------------
def base_records():
    """ANDES JSON records (model name -> list of dicts) without events."""
    kv = dict(BUSES)
    rec = {'_config': [], 'Bus': [], 'Line': [], 'PQ': [], 'Slack': [], 'PV': [],
           'GENROU': [], 'IEEET1': [], 'TGOV1': []}
    for sec, kvs in CONFIG.items():
        for k, v in kvs.items():
            rec['_config'].append({'section': sec, 'key': k, 'value': v})

    for b, vn in BUSES:
        rec['Bus'].append(dict(idx=b, u=1, name=f'Bus{b}', Vn=vn, v0=1.0, a0=0.0,
                               vmax=1.5, vmin=0.5, area=1, zone=1, owner=1))
    for i, (f, t, r, x, bb) in enumerate(TRANSFORMERS):
        rec['Line'].append(dict(idx=f'T{f}-{t}', u=1, name=f'T{f}-{t}', bus1=f, bus2=t,
                                Sn=S_BASE, fn=F_N, Vn1=kv[f], Vn2=kv[t],
                                r=r, x=x, b=bb, g=0.0, b1=0.0, g1=0.0, b2=0.0, g2=0.0,
                                trans=1, tap=1.0, phi=0.0))
    for f, t, r, x, bb in LINES:
        rec['Line'].append(dict(idx=f'L{f}-{t}', u=1, name=f'L{f}-{t}', bus1=f, bus2=t,
                                Sn=S_BASE, fn=F_N, Vn1=kv[f], Vn2=kv[t],
                                r=r, x=x, b=bb, g=0.0, b1=0.0, g1=0.0, b2=0.0, g2=0.0,
                                trans=0, tap=1.0, phi=0.0))
    for b, p, q in LOADS:
        rec['PQ'].append(dict(idx=f'PQ{b}', u=1, name=f'Load{b}', bus=b, Vn=kv[b],
                              p0=p, q0=q, vmax=1.5, vmin=0.5, owner=1))
    rec['Slack'].append(dict(idx=1, u=1, name='G1', bus=1, busr=1, Sn=S_BASE, Vn=kv[1],
                             p0=0.716, q0=0.27, v0=1.04, a0=0.0,
                             pmax=999.0, pmin=-999.0, qmax=999.0, qmin=-999.0,
                             vmax=1.5, vmin=0.5, ra=0.0, xs=0.3))
    for g, p in ((2, 1.63), (3, 0.85)):
        rec['PV'].append(dict(idx=g, u=1, name=f'G{g}', bus=g, busr=g, Sn=S_BASE, Vn=kv[g],
                              p0=p, q0=0.0, v0=1.025,
                              pmax=999.0, pmin=-999.0, qmax=999.0, qmin=-999.0,
                              vmax=1.5, vmin=0.5, ra=0.0, xs=0.3))
    for g, (H, xd, xd1, xq, xq1, xl, td10, tq10) in MACHINES.items():
        x2 = xpp(xd1, xl)
        rec['GENROU'].append(dict(idx=g, u=1, name=f'GENROU{g}', bus=g, gen=g,
                                  Sn=S_BASE, Vn=kv[g], fn=F_N, M=2.0 * H, D=0.0,
                                  ra=0.0, xl=xl, xd=xd, xq=xq, xd1=xd1, xq1=xq1,
                                  xd2=x2, xq2=x2, Td10=td10, Tq10=tq10,
                                  Td20=TD20, Tq20=TQ20, S10=0.0, S12=0.0,
                                  kp=0.0, kw=0.0, gammap=1.0, gammaq=1.0))
        rec['IEEET1'].append(dict(idx=g, u=1, name=f'IEEET1_{g}', syn=g, **EXC,
                                  E1=E1, SE1=se_exp(E1), E2=E2, SE2=se_exp(E2)))
        rec['TGOV1'].append(dict(idx=g, u=1, name=f'TGOV1_{g}', syn=g,
                                 Tn=RATING[g], wref0=1.0, **GOV))
    return rec


def ybus():
    """Network bus admittance matrix from the data above (pi lines, tap 1)."""
    order = [b for b, _ in BUSES]
    Y = np.zeros((len(order), len(order)), dtype=complex)
    for f, t, r, x, bb in TRANSFORMERS + LINES:
        i, j = order.index(f), order.index(t)
        y = 1.0 / complex(r, x)
        Y[i, i] += y + 0.5j * bb
        Y[j, j] += y + 0.5j * bb
        Y[i, j] -= y
        Y[j, i] -= y
    return Y, order


def pf_bus_voltages():
    """Solve the base power flow once (no events) for the shunt sizing."""
    path = os.path.join(HERE, '_tmp_pf_only.json')
    with open(path, 'w') as f:
        json.dump(base_records(), f, indent=1)
    try:
        ss = load(path)
        run_pf(ss)
        return {b: float(v) for b, v in zip(ss.Bus.idx.v, ss.Bus.v.v)}
    finally:
        os.remove(path)


def case_records(case, vpf):
    rec = base_records()
    if case == 'loadstep':
        rec['Shunt'] = []
        rec['Toggle'] = []
        kv = dict(BUSES)
        for b in STEP_BUSES:
            v2 = vpf[b] ** 2
            rec['Shunt'].append(dict(idx=f'SH{b}', u=0, name=f'Step{b}', bus=b,
                                     Sn=S_BASE, Vn=kv[b], fn=F_N,
                                     g=LOAD_STEP_P / v2, b=-LOAD_STEP_Q / v2))
            rec['Toggle'].append(dict(idx=f'ON_SH{b}', u=1, name=f'ON_SH{b}',
                                      model='Shunt', dev=f'SH{b}', t=T_EVENT))
    elif case == 'trip_g3':
        rec['Toggle'] = [dict(idx='TRIP_G3', u=1, name='TRIP_G3',
                              model='GENROU', dev=3, t=T_EVENT)]
    else:
        raise ValueError(case)
    return rec


# --------------------------------------------------------------------------
# ANDES helpers
# --------------------------------------------------------------------------
def load(path, tf=T_FINAL):
    ss = andes.load(path, default_config=True, no_output=True, setup=True)
    # set (again) and assert the configuration that matters
    for k, v in CONFIG['PQ'].items():
        setattr(ss.PQ.config, k, v)
    for k, v in CONFIG['TDS'].items():
        setattr(ss.TDS.config, k, v)
    ss.TDS.config.tf = tf
    for k, v in CONFIG['PFlow'].items():
        setattr(ss.PFlow.config, k, v)
    c = ss.PQ.config
    assert (c.p2p, c.p2i, c.p2z, c.q2q, c.q2i, c.q2z, c.pq2z) == (0, 0, 1, 0, 0, 1, 0), c.as_dict()
    assert ss.TDS.config.fixt == 1 and abs(ss.TDS.config.tstep - H_STEP) < 1e-15
    return ss


def run_pf(ss):
    ok = ss.PFlow.run()
    if not ok or not ss.PFlow.converged:
        raise RuntimeError('power flow did not converge')


def pf_results(ss):
    bus = {}
    for i, b in enumerate(ss.Bus.idx.v):
        bus[str(b)] = dict(v_pu=float(ss.Bus.v.v[i]),
                           angle_deg=float(np.degrees(ss.Bus.a.v[i])))
    units = {}
    for i, g in enumerate(ss.Slack.idx.v):
        units[f'G{g}'] = dict(P_MW=float(ss.Slack.p.v[i]) * S_BASE,
                              Q_Mvar=float(ss.Slack.q.v[i]) * S_BASE)
    for i, g in enumerate(ss.PV.idx.v):
        units[f'G{g}'] = dict(P_MW=float(ss.PV.p.v[i]) * S_BASE,
                              Q_Mvar=float(ss.PV.q.v[i]) * S_BASE)
    units = dict(sorted(units.items()))
    return dict(bus=bus, units=units)


def check_pf(pf):
    exp = {'G1': (71.6, 27.0), 'G2': (163.0, 6.7), 'G3': (85.0, -10.9)}
    for g, (p, q) in exp.items():
        u = pf['units'][g]
        assert abs(u['P_MW'] - p) < 0.1 and abs(u['Q_Mvar'] - q) < 0.1, (g, u)
    vexp = {4: 1.026, 5: 0.996, 6: 1.013, 7: 1.026, 8: 1.016, 9: 1.032}
    for b, v in vexp.items():
        assert abs(pf['bus'][str(b)]['v_pu'] - v) < 6e-4, (b, pf['bus'][str(b)])


def check_params(ss):
    """Assert the per-unit conversions ANDES applied."""
    for i, g in enumerate(ss.TGOV1.syn.v):
        r100 = GOV['R'] * S_BASE / RATING[g]
        vmax100 = GOV['VMAX'] * RATING[g] / S_BASE
        assert abs(ss.TGOV1.R.v[i] - r100) < 1e-12, (g, ss.TGOV1.R.v[i], r100)
        assert abs(ss.TGOV1.VMAX.v[i] - vmax100) < 1e-12, (g, ss.TGOV1.VMAX.v[i])
        assert abs(ss.TGOV1.VMIN.v[i]) < 1e-12
    for i, g in enumerate(ss.GENROU.idx.v):
        assert abs(ss.GENROU.M.v[i] - 2 * MACHINES[g][0]) < 1e-12
        assert abs(ss.GENROU.xd.v[i] - MACHINES[g][1]) < 1e-12
        assert ss.GENROU.SAT_B.v[i] == 0.0, ('GENROU saturation not off', g)
    for name in ('r', 'x', 'b'):
        p = getattr(ss.Line, name)
        assert np.allclose(p.v, p.vin), ('Line pu conversion not 1', name)


def gen_rows(ss, model, idx_list, var):
    """Column indices into dae.ts.x / dae.ts.y for model.var of devices."""
    mdl = getattr(ss, model)
    pos = [mdl.idx.v.index(i) for i in idx_list]
    v = getattr(mdl, var)
    return [int(v.a[p]) for p in pos]


class Series:
    """Plain time series (t, x, y) copied out of ANDES's DAETimeSeries."""

    def __init__(self, t, x, y):
        self.t, self.x, self.y = t, x, y


def run_tds(ss, tf=T_FINAL):
    """Initialise and run the TDS; return t, x, y with the t = 0 point.

    ANDES 2.0.0 does not keep the initial point in dae.ts, so the initial
    x, y (after TDS.init) are prepended at t = 0. If the last point is stored
    twice (tf reached up to round-off), only the later copy is kept.
    """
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


def extract(ss, ts):
    t = np.asarray(ts.t, dtype=float)
    xi = gen_rows(ss, 'GENROU', [1, 2, 3], 'omega')
    vi = [int(ss.Bus.v.a[ss.Bus.idx.v.index(b)]) for b in (5, 8)]
    w = ts.x[:, xi]
    v = ts.y[:, vi]
    return t, w, v


def check_steps(t):
    """Fixed step h everywhere except ANDES's event sub-steps.

    ANDES (System.store_switch_times, eps = 1e-4 s) inserts solver points at
    t_e - 1e-4, t_e and t_e + 1e-4 around an event at t_e, then continues with
    the fixed step h from t_e + 1e-4. Only the point stored AT t_e is
    pre-event (the switch is applied after it is stored). Since the post-event
    points are t_e + 1e-4 + k h, the last step is shortened to end at tf.
    """
    dt = np.diff(t)
    assert np.all(dt > 0), 'non-increasing time'
    near = (np.abs(t[1:] - T_EVENT) < 2e-4 + 1e-9) | (np.abs(t[:-1] - T_EVENT) < 2e-4 + 1e-9)
    near[-1] = True  # the last step is shortened to land on tf
    regular = dt[~near]
    assert np.allclose(regular, H_STEP, rtol=1e-6, atol=1e-10), (regular.min(), regular.max())
    assert np.all(dt[near] <= H_STEP * (1 + 1e-6)), dt[near]


def coi(t, w, trip):
    H = np.array([MACHINES[g][0] for g in (1, 2, 3)])
    hw = np.tile(H, (len(t), 1))
    if trip:
        hw[t > T_EVENT + 1e-9, 2] = 0.0  # G3 out of service after the event
    return F_N * np.sum(hw * w, axis=1) / np.sum(hw, axis=1)


def sample(t, cols, grid):
    """Values on the output grid.

    Grid times <= T_EVENT: exact solver points (the grid coincides with the
    fixed-step points there; the 1.00-s point is the pre-event value).
    Grid times > T_EVENT: ANDES's post-event points are offset by 1e-4 s from
    the 0.01-s grid, so these are linearly interpolated between the two
    neighbouring post-event solver points (interpolation error ~ h * 1e-4 *
    |f''| / 2, far below the printed precision for the smooth speed and
    voltage traces).
    """
    out = np.empty((len(grid), cols.shape[1]))
    pre = t <= T_EVENT + 1e-9
    post = ~pre
    for j, tg in enumerate(grid):
        if tg <= T_EVENT + 1e-9:
            k = int(np.argmin(np.abs(t - tg)))
            if abs(t[k] - tg) > 1e-9 or not pre[k]:
                raise RuntimeError(f'grid time {tg} not a pre-event solver point')
            out[j] = cols[k]
        else:
            tp = t[post]
            for c in range(cols.shape[1]):
                out[j, c] = np.interp(tg, tp, cols[post, c])
    return out


def at_time(t, y, tq):
    """Linear interpolation of a raw series at tq (post-event branch)."""
    m = t > T_EVENT + 1e-9 if tq > T_EVENT else t <= T_EVENT + 1e-9
    return float(np.interp(tq, t[m], y[m]))


def write_csv(path, grid, w, f, v):
    hdr = 'time_s,G1_speed_pu,G2_speed_pu,G3_speed_pu,coi_freq_hz,bus5_v_pu,bus8_v_pu'
    with open(path, 'w') as fh:
        fh.write(hdr + '\n')
        for j, tg in enumerate(grid):
            fh.write(f'{tg:.2f},{w[j, 0]:.10f},{w[j, 1]:.10f},{w[j, 2]:.10f},'
                     f'{f[j]:.8f},{v[j, 0]:.8f},{v[j, 1]:.8f}\n')


def nadir(t, f):
    m = (t >= T_EVENT - 1e-9) & (t <= T_FINAL + 1e-9)
    k = int(np.argmin(np.where(m, f, np.inf)))
    return dict(coi_nadir_hz=float(f[k]), t_nadir_s=float(t[k]),
                coi_freq_at_10s_hz=at_time(t, f, 10.0),
                coi_freq_at_15s_hz=float(f[-1]))


def exciter_info(ss):
    out = {}
    for i, g in enumerate(ss.IEEET1.syn.v):
        A = float(ss.IEEET1.SAT_A.v[i])
        B = float(ss.IEEET1.SAT_B.v[i])
        efd0 = float(ss.IEEET1.vf0.v[i])
        out[f'G{g}'] = dict(
            E1=E1, SE1=se_exp(E1), E2=E2, SE2=se_exp(E2),
            andes_quad_A=A, andes_quad_B=B, Efd0=efd0,
            SE_exponential_at_Efd0=se_exp(efd0),
            SE_andes_at_Efd0=(B * (efd0 - A) ** 2 / efd0 if efd0 > A else 0.0))
    return out


# --------------------------------------------------------------------------
# Main
# --------------------------------------------------------------------------
def main():
    andes.config_logger(stream_level=30)
    vpf = pf_bus_voltages()
    summary = dict(
        description='ANDES phasor-domain reference, IEEE 9-bus (configs/grids/ieee9.yaml); '
                    'see make_andes_ieee9.py docstring for modelling choices',
        andes_version=andes.__version__, python=sys.version.split()[0],
        integration=dict(method='trapezoid', h_s=H_STEP, fixed_step=True, tf_s=T_FINAL,
                         newton_tol=CONFIG['TDS']['tol']),
        csv_note='0.01-s samples; the 1.00-s row holds the pre-event value',
        cases={})
    grid = np.round(np.arange(0, int(round(T_FINAL / 0.01)) + 1) * 0.01, 10)

    for case, csvname in (('loadstep', 'andes_loadstep.csv'),
                          ('trip_g3', 'andes_trip_g3.csv')):
        jpath = os.path.join(HERE, f'andes_ieee9_{case}.json')
        with open(jpath, 'w') as fh:
            json.dump(case_records(case, vpf), fh, indent=1)
        ss = load(jpath)
        run_pf(ss)
        pf = pf_results(ss)
        check_pf(pf)
        check_params(ss)
        if 'powerflow' not in summary:
            summary['powerflow'] = pf
        ts = run_tds(ss)
        if 'exciter_saturation_fit' not in summary:
            summary['exciter_saturation_fit'] = exciter_info(ss)
        t, w, v = extract(ss, ts)
        check_steps(t)
        assert abs(t[-1] - T_FINAL) < 1e-9, t[-1]
        f = coi(t, w, trip=(case == 'trip_g3'))
        data = np.column_stack([w, f, v])
        s = sample(t, data, grid)
        write_csv(os.path.join(HERE, csvname), grid, s[:, 0:3], s[:, 3], s[:, 4:6])
        res = nadir(t, f)
        dl = ts.x[:, gen_rows(ss, 'GENROU', [1, 2, 3], 'delta')]
        ins = np.ones_like(dl, dtype=bool)
        if case == 'trip_g3':
            ins[t > T_EVENT + 1e-9, 2] = False
        dmax = np.where(ins, dl, -np.inf).max(axis=1)
        dmin = np.where(ins, dl, np.inf).min(axis=1)
        res['max_inservice_rotor_angle_spread_deg'] = float(np.degrees(np.max(dmax - dmin)))
        assert res['max_inservice_rotor_angle_spread_deg'] < 180.0
        res['csv'] = csvname
        res['case_file'] = os.path.basename(jpath)

        if case == 'loadstep':
            # Added P, Q at t = 1+ (first post-event point, 1.0001 s), measured
            # from the network: withdrawal at the bus = -Re/Im(V conj(Ybus V))
            # from the ANDES bus phasors, minus the constant-Z PQ load
            # P0 (V/V_pf)^2; compared with 0.30 (V/V_pf)^2 and 0.0001 (V/V_pf)^2.
            kpost = int(np.searchsorted(t, T_EVENT + 1e-9))
            assert abs(t[kpost] - (T_EVENT + 1e-4)) < 1e-9, t[kpost]
            Y, order = ybus()
            vm = np.array([ts.y[kpost, int(ss.Bus.v.a[ss.Bus.idx.v.index(b)])] for b in order])
            va = np.array([ts.y[kpost, int(ss.Bus.a.a[ss.Bus.idx.v.index(b)])] for b in order])
            V = vm * np.exp(1j * va)
            S_inj = V * np.conj(Y @ V)
            loads = {b: (p, q) for b, p, q in LOADS}
            chk = {}
            for b in STEP_BUSES:
                k = order.index(b)
                r2 = (vm[k] / vpf[b]) ** 2
                p_sh = -S_inj[k].real - loads[b][0] * r2
                q_sh = -S_inj[k].imag - loads[b][1] * r2
                chk[str(b)] = dict(t_s=float(t[kpost]), V_pf=vpf[b], V_1plus=float(vm[k]),
                                   g=float(ss.Shunt.g.v[ss.Shunt.idx.v.index(f'SH{b}')]),
                                   b=float(ss.Shunt.b.v[ss.Shunt.idx.v.index(f'SH{b}')]),
                                   P_added_pu_measured=float(p_sh),
                                   P_expected_0p30_V2ratio=float(0.30 * r2),
                                   Q_added_pu_measured=float(q_sh),
                                   Q_expected_0p0001_V2ratio=float(LOAD_STEP_Q * r2))
                assert abs(p_sh - 0.30 * r2) < 1e-5, chk[str(b)]
                assert abs(q_sh - LOAD_STEP_Q * r2) < 1e-5, chk[str(b)]
            res['load_step_check_t1plus'] = chk
            res['shunt_sign_convention'] = ('ANDES Shunt: P = g V^2 consumed, Q = -b V^2 consumed '
                                            '(b>0 capacitive); b<0 here draws +0.01 Mvar')
        else:
            ig = ss.GENROU.idx.v.index(3)
            ie = ss.IEEET1.syn.v.index(3)
            it = ss.TGOV1.syn.v.index(3)
            assert ss.GENROU.u.v[ig] == 0
            assert ss.IEEET1.ue.v[ie] == 0 and ss.TGOV1.ue.v[it] == 0
            res['trip_check'] = dict(GENROU3_u=float(ss.GENROU.u.v[ig]),
                                     IEEET1_3_ue=float(ss.IEEET1.ue.v[ie]),
                                     TGOV1_3_ue=float(ss.TGOV1.ue.v[it]),
                                     GENROU3_Pe_end=float(ss.GENROU.Pe.v[ig]))
            res['coi_note'] = 'f_coi over G1, G2 after t = 1.0 s (all three before)'
        summary['cases'][case] = res
        print(f'{case}: nadir {res["coi_nadir_hz"]:.5f} Hz at {res["t_nadir_s"]:.4f} s, '
              f'f(10 s) {res["coi_freq_at_10s_hz"]:.5f} Hz')

    # ---------------- droop checks: both cases re-run to T_DROOP ------------
    for case in ('loadstep', 'trip_g3'):
        out = droop_check(case, vpf)
        summary['cases'][case]['droop_check'] = out
        for k in (f't={T_FINAL:g}s', f't={T_DROOP:g}s'):
            d = out[k]
            print(f'{case} droop {k}: dw_sim {d["dw_sim_pu"]:.6f} pu, '
                  f'pred(dPm) {d["dw_pred_from_dPm_pu"]:.6f}, '
                  f'pred(nominal) {d["dw_pred_nominal_pu"]:.6f}')
    order = ['description', 'andes_version', 'python', 'integration', 'csv_note',
             'powerflow', 'cases', 'exciter_saturation_fit']
    summary = {k: summary[k] for k in order}
    with open(os.path.join(HERE, 'andes_summary.json'), 'w') as fh:
        json.dump(summary, fh, indent=2)


def droop_check(case, vpf):
    """Re-run a case to T_DROOP and compare dw with the governor droop.

    Steady state (D = 0, loads without frequency dependence, network at
    nominal frequency): sum of dPm over the units in service = the change of
    total electrical load + losses, and every in-service governor sits at
    dPm_i = -dw / R_i (R_i on 100 MVA), so dw = -dPm / sum(Tn_i / (R_i 100)).
    'nominal' predictions: load step dP = sum 0.30 (V/V_pf)^2 of the added
    shunts; trip dP = 0.85 pu (G3's pre-trip output).
    """
    units = (1, 2, 3) if case == 'loadstep' else (1, 2)
    ss = load(os.path.join(HERE, f'andes_ieee9_{case}.json'), tf=T_DROOP)
    run_pf(ss)
    ts = run_tds(ss, tf=T_DROOP)
    t, w, v = extract(ss, ts)
    assert abs(t[-1] - T_DROOP) < 1e-9, t[-1]
    y = ts.y
    tm_all = gen_rows(ss, 'TGOV1', [1, 2, 3], 'pout')
    tm_in = gen_rows(ss, 'TGOV1', list(units), 'pout')
    pm0_in = float(y[0, tm_in].sum())
    pm0_all = float(y[0, tm_all].sum())
    gain = sum(RATING[g] / (GOV['R'] * S_BASE) for g in units)
    H = np.array([MACHINES[g][0] for g in units])
    wi = [(1, 2, 3).index(g) for g in units]
    out = dict(units_in_service=[f'G{g}' for g in units], sum_gain_pu_per_pu=gain,
               tf_s=T_DROOP)
    for tq in (T_FINAL, 30.0, 60.0, T_DROOP):
        k = int(np.argmin(np.abs(t - tq)))
        w_coi = float(np.dot(H, w[k, wi]) / H.sum())
        dpm_in = float(y[k, tm_in].sum()) - pm0_in
        dpm_total = float(y[k, tm_all].sum()) - pm0_all  # = dPe of all loads + losses
        dbase = 0.0
        for bb, p0, _ in LOADS:
            col = int(ss.Bus.v.a[ss.Bus.idx.v.index(bb)])
            dbase += p0 * ((float(y[k, col]) / vpf[bb]) ** 2 - 1.0)
        d = dict(dw_sim_pu=w_coi - 1.0, df_sim_hz=(w_coi - 1.0) * F_N,
                 spread_of_unit_speeds_pu=float(w[k, wi].max() - w[k, wi].min()),
                 dPm_in_service_pu=dpm_in, dw_pred_from_dPm_pu=-dpm_in / gain,
                 ratio_sim_over_pred_dPm=(w_coi - 1.0) / (-dpm_in / gain),
                 dP_base_constZ_loads_pu=dbase)
        if case == 'loadstep':
            added = 0.0
            for bb in STEP_BUSES:
                col = int(ss.Bus.v.a[ss.Bus.idx.v.index(bb)])
                added += LOAD_STEP_P * (float(y[k, col]) / vpf[bb]) ** 2
            d.update(added_shunt_P_pu=added, dw_pred_nominal_pu=-added / gain,
                     dP_losses_pu=dpm_total - added - dbase)
        else:
            d.update(tripped_P_pu=0.85, dw_pred_nominal_pu=-0.85 / gain,
                     dP_losses_pu=dpm_total - dbase)
        out[f't={tq:g}s'] = d
    return out


if __name__ == '__main__':
    main()
