#!/usr/bin/env python3
"""Part 3 of README.md: the full Kundur models (GENROU + EXDC2 + TGOV1, the data of
``grid: kundur`` read unchanged by ANDES, as ``../make_andes_kundur.py``), G4 tripped at
1 s, 15 s, in this folder's own phasor reference (``make_phasor_reference.py``'s two
network engines):

* ``at60``: network algebraic at 60 Hz (ANDES's model; must reproduce
  ``../andes_kundur_trip_g4.csv``: the check of this script's machine, exciter and
  governor equations);
* ``dynamic``: the network with its transients (the positive-sequence EMT model of
  ``DynamicNet``), phasor-like stator, with the stator's transformer voltage
  (1/w_b) d psi''/dt that zigrid's interface keeps (``dynamic_no_dpsi``: without it);
* ``dynamic_sv``: also the speed voltage (zigrid's default EMT stator).

Equations (per unit, system base; the textbook forms, Sauer & Pai 1998 sec. 3/7,
and ANDES 2.0.0's block definitions for the controllers):

GENROU (no saturation: S(1.0) = S(1.2) = 0 in kundur.dyr), rotor-frame currents i_d,
i_q out of the machine::

    T'd0 dE'q/dt  = -E'q - (Xd - X'd)[i_d - k_d (psi1d + (X'd - Xl) i_d - E'q)] + Efd,  k_d = (X'd - X''d)/(X'd - Xl)^2
    T''d0 dpsi1d/dt = -psi1d + E'q - (X'd - Xl) i_d
    T'q0 dE'd/dt  = -E'd + (Xq - X'q)[i_q - k_q (psi2q + (X'q - Xl) i_q + E'd)],  k_q = (X'q - X''q)/(X'q - Xl)^2
    T''q0 dpsi2q/dt = -psi2q - E'd - (X'q - Xl) i_q
    psi''_d = (X''d - Xl)/(X'd - Xl) E'q + (X'd - X''d)/(X'd - Xl) psi1d
    psi''_q = -(X''q - Xl)/(X'q - Xl) E'd + (X'q - X''q)/(X'q - Xl) psi2q
    E'' (dq) = j w^s psi''_dq [+ (1/w_b) d psi''_dq/dt],  s = 0 phasor stator, 1 speed voltage
    T_e = psi''_d i_q - psi''_q i_d,   2H dw/dt = T_m - T_e,   d delta/dt = w_b (w - 1)

EXDC2 (E1 = SE1 = 0: no saturation; TB = TC = 1: the lead-lag is 1)::

    TR dv_m/dt = |V_t| - v_m;   v_i = v_ref - v_m - v_f
    TA dV_R/dt = KA v_i - V_R, V_R in [VRMIN, VRMAX] (anti-windup)
    TE dv_p/dt = V_R - KE v_p;  v_f = (KF/TF)(v_p - x_f),  TF dx_f/dt = v_p - x_f
    Efd = w v_p (ANDES 2.0.0's EXDC2: ``vout = omega * vp``; written Efd below)

TGOV1 (R, VMAX, VMIN on the system base, as ANDES converts them; Dt = 0)::

    T1 dx_1/dt = P_m0 - (w - 1)/R - x_1, x_1 in [VMIN, VMAX] (anti-windup)
    T3 dx_2/dt = x_1 - x_2;   T_m = x_2 + (T2/T3)(x_1 - x_2)

Initial state from the power flow: E'' = V + j X'' I, q axis along V + j Xq I, and
every derivative zero (asserted). Parameters from ANDES's parse (system base).

Output: ``full_kundur_trip_g4.csv`` (time_s, COI frequency of G1-G3 of each variant;
0.01-s samples) and ``full_reference_summary.json`` (nadir and time of each variant,
the at60 check against ANDES's stored run).

Run:  /work/andes-venv/bin/python tests/grid/reference/excursion/make_full_reference.py
(about 5-10 minutes: the dynamic network is integrated explicitly).
"""

import json
import os
import sys

import numpy as np
from scipy.integrate import solve_ivp

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

import make_phasor_reference as P  # noqa: E402
from cases import F_N, T_EVENT  # noqa: E402

WB = P.WB
T_END = 15.0
UNITS = (1, 2, 3, 4)
TRIP = 4
RAW = os.path.join(HERE, '..', '..', '..', '..', 'zigrid_cli', 'data', 'configs', 'grids', 'kundur.raw')
DYR = RAW[:-4] + '.dyr'


def load_full():
    import andes
    import make_andes_classical as A
    andes.config_logger(stream_level=40)
    ss = andes.load(RAW, addfile=DYR, default_config=True, no_output=True, setup=False)
    ss.setup()
    A.tds_config(ss, T_END)
    assert ss.PFlow.run() and ss.PFlow.converged
    ss.TDS.init()
    return ss


class Machines:
    def __init__(self, ss):
        g = ss.GENROU
        pos = [[int(b) for b in g.bus.v].index(u) for u in UNITS]
        get = lambda m, k: np.array([float(getattr(m, k).v[p]) for p in pos])  # noqa: E731
        for k in ('xd', 'xq', 'xd1', 'xq1', 'xd2', 'xq2', 'xl', 'Td10', 'Td20', 'Tq10', 'Tq20', 'M', 'D', 'ra'):
            setattr(self, k, get(g, k))
        assert np.allclose(self.ra, 0) and np.allclose(self.D, 0) and np.allclose(self.xd2, self.xq2)
        assert np.all(np.asarray(g.SAT_B.v) == 0)
        self.H = self.M / 2
        syn = [g.idx.v[p] for p in pos]
        e = ss.EXDC2
        pe = [list(e.syn.v).index(s) for s in syn]
        gete = lambda k: np.array([float(getattr(e, k).v[p]) for p in pe])  # noqa: E731
        for k in ('TR', 'KA', 'TA', 'TB', 'TC', 'VRMAX', 'VRMIN', 'KE', 'TE', 'KF1', 'TF1'):
            setattr(self, k, gete(k))
        assert np.allclose(self.TB, self.TC) and np.all(np.asarray(e.SAT_B.v) == 0)
        t = ss.TGOV1
        pt = [list(t.syn.v).index(s) for s in syn]
        gett = lambda k: np.array([float(getattr(t, k).v[p]) for p in pt])  # noqa: E731
        for k in ('R', 'T1', 'T2', 'T3', 'VMAX', 'VMIN', 'Dt'):
            setattr(self, 'g' + k, gett(k))
        assert np.allclose(self.gDt, 0)
        self.kd = (self.xd1 - self.xd2) / (self.xd1 - self.xl) ** 2
        self.kq = (self.xq1 - self.xq2) / (self.xq1 - self.xl) ** 2
        self.nm = len(UNITS)
        # states per machine: eq1 psi1d ed1 psi2q delta w vm vr efd xf x1 x2
        self.ns = 12

    def init(self, vt, it):
        """States at equilibrium for terminal voltage and current phasors (60 Hz frame)."""
        n = self.nm
        x = np.zeros((n, self.ns))
        delta = np.angle(vt + 1j * self.xq * it)
        rot = np.exp(-1j * (delta - np.pi / 2))
        idq, vdq = it * rot, vt * rot
        i_d, i_q = idq.real, idq.imag
        e2 = (vt + 1j * self.xd2 * it) * rot  # E''_dq = j psi''_dq
        psid2, psiq2 = e2.imag, -e2.real
        eq1 = psid2 + (self.xd1 - self.xd2) * i_d
        ed1 = (self.xq - self.xq1) * i_q
        x[:, 0] = eq1
        x[:, 1] = eq1 - (self.xd1 - self.xl) * i_d
        x[:, 2] = ed1
        x[:, 3] = -ed1 - (self.xq1 - self.xl) * i_q
        x[:, 4] = delta
        x[:, 5] = 1.0
        efd = eq1 + (self.xd - self.xd1) * i_d
        x[:, 6] = np.abs(vt)
        x[:, 7] = self.KE * efd
        x[:, 8] = efd
        x[:, 9] = efd
        self.vref = np.abs(vt) + x[:, 7] / self.KA
        self.pm0 = psid2 * i_q - psiq2 * i_d
        x[:, 10] = self.pm0
        x[:, 11] = self.pm0
        assert np.allclose(self.psi2(x)[0], psid2) and np.allclose(self.psi2(x)[1], psiq2)
        return x

    def psi2(self, x):
        a = (self.xd2 - self.xl) / (self.xd1 - self.xl)
        b = (self.xq2 - self.xl) / (self.xq1 - self.xl)
        return a * x[:, 0] + (1 - a) * x[:, 1], -b * x[:, 2] + (1 - b) * x[:, 3]

    def derivs(self, x, i_d, i_q, vt_mag, on):
        eq1, psi1d, ed1, psi2q, delta, w, vm, vr, efd, xf, x1, x2 = x.T
        dx = np.zeros_like(x)
        dx[:, 0] = (-eq1 - (self.xd - self.xd1) * (i_d - self.kd * (psi1d + (self.xd1 - self.xl) * i_d - eq1))
                    + w * efd) / self.Td10
        dx[:, 1] = (-psi1d + eq1 - (self.xd1 - self.xl) * i_d) / self.Td20
        dx[:, 2] = (-ed1 + (self.xq - self.xq1) * (i_q - self.kq * (psi2q + (self.xq1 - self.xl) * i_q + ed1))) / self.Tq10
        dx[:, 3] = (-psi2q - ed1 - (self.xq1 - self.xl) * i_q) / self.Tq20
        pd, pq = self.psi2(x)
        te = pd * i_q - pq * i_d
        tm = x2 + self.gT2 / self.gT3 * (np.clip(x1, self.gVMIN, self.gVMAX) - x2)
        dx[:, 4] = WB * (w - 1)
        dx[:, 5] = (tm - te) / (2 * self.H)
        dx[:, 6] = (vt_mag - vm) / self.TR
        vf = self.KF1 / self.TF1 * (efd - xf)
        vrc = np.clip(vr, self.VRMIN, self.VRMAX)
        d = (self.KA * (self.vref - vm - vf) - vrc) / self.TA
        dx[:, 7] = np.where(((vr >= self.VRMAX) & (d > 0)) | ((vr <= self.VRMIN) & (d < 0)), 0.0, d)
        dx[:, 8] = (vrc - self.KE * efd) / self.TE
        dx[:, 9] = (efd - xf) / self.TF1
        x1c = np.clip(x1, self.gVMIN, self.gVMAX)
        d = (self.pm0 - (w - 1) / self.gR - x1c) / self.gT1
        dx[:, 10] = np.where(((x1 >= self.gVMAX) & (d > 0)) | ((x1 <= self.gVMIN) & (d < 0)), 0.0, d)
        dx[:, 11] = (x1c - x2) / self.gT3
        dx[~on] = 0.0
        return dx, te

    def emf(self, x, dx, sv, dpsi):
        """E'' in the 60-Hz frame: rotor-frame j w^s psi'' (+ d psi''/dt / w_b)."""
        pd, pq = self.psi2(x)
        w = x[:, 5] if sv else 1.0
        e = 1j * w * (pd + 1j * pq)
        if dpsi and dx is not None:
            dd, dq = self.psi2(dx)
            e = e + (dd + 1j * dq) / WB
        return e * np.exp(1j * (x[:, 4] - np.pi / 2))


def run_at60(ss, net, mc, x0, post=True):
    """Network algebraic at 60 Hz: Y V = y'' E'' at the generator buses (no iteration:
    the phasor-stator E'' depends on the states only)."""
    on = np.array([u != TRIP or not post for u in UNITS])
    Y, yg = net.ybus(np.ones(len(net.buses)), None, True, on)
    Yi = np.linalg.inv(Y)
    nm, ns = mc.nm, mc.ns

    def f(t, y):
        x = y.reshape(nm, ns)
        e = mc.emf(x, None, False, False)
        inj = np.zeros(len(net.buses), complex)
        np.add.at(inj, net.gbus, yg * e)
        v = Yi @ inj
        vt = v[net.gbus]
        it = yg * (e - vt)
        rot = np.exp(-1j * (x[:, 4] - np.pi / 2))
        idq = it * rot
        dx, _ = mc.derivs(x, idq.real, idq.imag, np.abs(vt), on)
        return dx.ravel()
    return f, on


def run_dynamic(dn, mc, sv, dpsi, post=True):
    on = np.array([u != TRIP or not post for u in UNITS])
    nl, nm, nli, nn = dn.nl, dn.nm, dn.nli, dn.nn
    nz = nl + nm + nli + nn
    B = dn.B

    def f(t, y):
        z = y[:nz] + 1j * y[nz:2 * nz]
        il, ig, ii, v = z[:nl], z[nl:nl + nm], z[nl + nm:nl + nm + nli], z[nl + nm + nli:]
        ig = np.where(on, ig, 0.0)
        x = y[2 * nz:].reshape(nm, mc.ns)
        rot = np.exp(-1j * (x[:, 4] - np.pi / 2))
        idq = ig * rot
        # the terminal voltage (between X'' and the transformer) needs dI/dt, which needs
        # E'', which (with d psi''/dt) needs the machine derivatives, which need |V_t|
        # only through the exciter's transducer: take |V_t| from E'' without d psi''/dt
        # and iterate once
        e = mc.emf(x, None, sv, False)
        for _ in range(2 if dpsi else 1):
            dig = WB / dn.gen_x * (e - v[dn.gto] - (dn.gen_r + 1j * dn.gen_x) * ig)
            vt = e - 1j * mc.xd2 * ig - mc.xd2 / WB * dig
            dx, _ = mc.derivs(x, idq.real, idq.imag, np.abs(vt), on)
            if dpsi:
                e = mc.emf(x, dx, sv, True)
        dig = np.where(on, WB / dn.gen_x * (e - v[dn.gto] - (dn.gen_r + 1j * dn.gen_x) * ig), 0.0)
        dil = WB / dn.lx * (v[dn.lf] - v[dn.lt] - (dn.lr + 1j * dn.lx) * il)
        dii = WB / dn.lix * (v[dn.lin] - 1j * dn.lix * ii) if nli else np.zeros(0, complex)
        inj = np.zeros(nn, complex)
        np.add.at(inj, dn.lt, il)
        np.add.at(inj, dn.lf, -il)
        np.add.at(inj, dn.gto, ig)
        if nli:
            np.add.at(inj, dn.lin, -ii)
        dv = WB / B * (inj - (dn.G + 1j * B) * v)
        dz = np.concatenate([dil, dig, dii, dv])
        return np.concatenate([dz.real, dz.imag, dx.ravel()])
    return f, on


def coi(mc, w, on):
    return F_N * (mc.H[on] @ w[on]) / mc.H[on].sum()


def main():
    ss = load_full()
    # the Net of make_phasor_reference (network data and power flow from ANDES), with
    # the machines' X'' at the generator buses
    P.CASES['kundur_full'] = dict(P.CASES['kundur_trip_g4'])
    cfg = P.CASES['kundur_full']
    cfg['xd1'] = {u: float(ss.GENROU.xd2.v[[int(b) for b in ss.GENROU.bus.v].index(u)]) * 9 for u in UNITS}
    net = P.Net.__new__(P.Net)
    mc = Machines(ss)
    _net_init(net, ss, cfg, mc)
    grid = np.round(np.arange(0, int(round(T_END / 0.01)) + 1) * 0.01, 10)
    tp = grid[grid > T_EVENT + 1e-9]
    out, summ = {}, {}
    # at60
    vg = net.v0[net.gbus]
    x0 = mc.init(vg, net.i0)
    f0, _ = run_at60(ss, net, mc, x0, post=False)
    assert np.max(np.abs(f0(0.0, x0.ravel()))) < 1e-9, np.max(np.abs(f0(0.0, x0.ravel())))  # flat start
    f, on = run_at60(ss, net, mc, x0)
    sol = solve_ivp(f, (T_EVENT, T_END), x0.ravel(), method='LSODA', t_eval=tp, rtol=1e-9, atol=1e-11, max_step=0.01)
    assert sol.success
    w = sol.y.reshape(mc.nm, mc.ns, -1)[:, 5, :]
    out['at60'] = coi(mc, w, on)
    dn = P.DynamicNet(net)
    z0 = dn.initial()
    for var, sv, dpsi in (('dynamic', False, True), ('dynamic_no_dpsi', False, False), ('dynamic_sv', True, True)):
        y0 = np.concatenate([z0.real, z0.imag, x0.ravel()])
        f0, _ = run_dynamic(dn, mc, sv, dpsi, post=False)
        assert np.max(np.abs(f0(0.0, y0))) < 1e-7, np.max(np.abs(f0(0.0, y0)))  # flat start
        f, on = run_dynamic(dn, mc, sv, dpsi)
        sol = solve_ivp(f, (T_EVENT, T_END), y0, method='DOP853', t_eval=tp, rtol=1e-8, atol=1e-10)
        assert sol.success, sol.message
        w = sol.y[-mc.nm * mc.ns:].reshape(mc.nm, mc.ns, -1)[:, 5, :]
        out[var] = coi(mc, w, on)
        print(var, 'done')
    andes = np.loadtxt(os.path.join(HERE, '..', 'andes_kundur_trip_g4.csv'), delimiter=',', skiprows=1)
    a = np.interp(tp, andes[:, 0], andes[:, 5])
    for var, fv in out.items():
        k = int(np.argmin(fv))
        summ[var] = dict(coi_nadir_hz=float(fv[k]), t_nadir_s=float(tp[k]),
                         coi_freq_at_15s_hz=float(fv[-1]),
                         max_abs_diff_to_andes_hz=float(np.max(np.abs(fv - a))))
        print(var, summ[var])
    with open(os.path.join(HERE, 'full_kundur_trip_g4.csv'), 'w') as fh:
        fh.write('time_s,' + ','.join(f'{v}_coi_hz' for v in out) + '\n')
        for j, tg in enumerate(tp):
            fh.write(f'{tg:.2f},' + ','.join(f'{out[v][j]:.8f}' for v in out) + '\n')
    with open(os.path.join(HERE, 'full_reference_summary.json'), 'w') as fh:
        json.dump(dict(description='Kundur G4 trip, GENROU + EXDC2 + TGOV1, own phasor reference; see '
                                   'make_full_reference.py', csv='full_kundur_trip_g4.csv', variants=summ), fh, indent=1)
        fh.write('\n')


def _net_init(net, ss, cfg, mc):
    """Network data of make_phasor_reference.Net from the full case's parse, and the
    generator currents at the power flow."""
    net.case = 'kundur_full'
    net.buses = [int(b) for b in ss.Bus.idx.v]
    net.ix = {b: k for k, b in enumerate(net.buses)}
    v = np.asarray(ss.Bus.v.v) * np.exp(1j * np.asarray(ss.Bus.a.v))
    net.v0 = v
    L = ss.Line
    net.lines = [dict(name=str(L.idx.v[k]), i=net.ix[int(L.bus1.v[k])], j=net.ix[int(L.bus2.v[k])],
                      r=float(L.r.v[k]) + 1e-8, x=float(L.x.v[k]) + 1e-8,
                      b1=float(L.b1.v[k] + 0.5 * L.b.v[k]), b2=float(L.b2.v[k] + 0.5 * L.b.v[k])) for k in range(L.n)]
    net.open = set()
    net.loads = [dict(i=net.ix[int(ss.PQ.bus.v[k])], p=float(ss.PQ.p0.v[k]), q=float(ss.PQ.q0.v[k]),
                      v0=abs(v[net.ix[int(ss.PQ.bus.v[k])]])) for k in range(ss.PQ.n)]
    net.units = list(UNITS)
    net.H = mc.H
    net.gbus = np.array([net.ix[u] for u in UNITS])
    net.xd1 = mc.xd2.copy()
    Y0, _ = net.ybus(np.ones(len(net.buses)), None, False, np.zeros(len(UNITS), bool))
    s = (v * np.conj(Y0 @ v))[net.gbus]
    net.i0 = np.conj(s / v[net.gbus])
    net.emag = np.abs(v[net.gbus] + 1j * net.xd1 * net.i0)
    net.delta0 = np.angle(v[net.gbus] + 1j * net.xd1 * net.i0)
    net.pm = (v[net.gbus] * np.conj(net.i0)).real
    net.trip = UNITS.index(TRIP)


if __name__ == '__main__':
    main()
