#!/usr/bin/env python3
"""An independent phasor (RMS) reference of the classical-machine cases of
``cases.py``, with the network either at 60 Hz (as ANDES's) or quasi-statically at
the actual frequency (as zigrid's EMT network), own code: numpy + scipy's solve_ivp.

Model (textbook classical model, Kundur sec. 5.1 / Sauer & Pai sec. 7.1), per unit
on 100 MVA, phasors in the frame rotating at the nominal 60 Hz:

    d delta_i / dt = w_b (w_i - 1)
    2 H_i d w_i / dt = T_m,i - T_e,i                    (D = 0)
    T_m,i = P_m,i = Re(E_i conj(I_i)) at the power flow (constant torque)
    E_i = |E'_i| e^{j delta_i}           phasor-like stator:  T_e,i = P_e,i = Re(E_i conj(I_i))
    E_i = w_i |E'_i| e^{j delta_i}       speed voltage (EMT): T_e,i = P_e,i / w_i

(ANDES's GENCLS is the first: psi_d = v_q, psi_q = -v_d, te = P_e, tm = tm0;
zigrid's two-axis machine with ``stator_speed_voltage`` false is the first, with it
true the second: the EMF is j w psi'', T_e = psi x i.)
The network is algebraic, I = Y E solved each evaluation from the bus admittance
matrix with each machine's 1 / (j X'd) to its EMF, and the loads as constant
admittances at their power-flow voltage V0: y = (P0 - j Q0) / V0^2.

Frequency of the network: ``freq=None`` (the uncorrected reference): every
reactance and susceptance at 60 Hz. Otherwise each bus of an island takes that
island's COI speed w (sum H w / sum H over its machines) and, per the ``follow``
set,

* ``series``:   line and transformer reactances  x -> w x
* ``charging``: line charging                    b -> w b
* ``loads``:    the load's parallel L (Q0 > 0: B = -Q0 / (w V0^2)) or C
                (Q0 < 0: B = -w Q0 / V0^2), its R unchanged (zigrid's
                components/load.py: R || L or R || C at the power-flow voltage)
* ``xd``:       each machine's X'd -> w X'd (zigrid's interface inductor)

and the EMFs' phases advance with the actual speeds (delta above). Quasi-static:
the phasors' own rates of change (network transients, d psi / dt) are left out,
only their rotation is kept (X = w L is the leading term of j w_b L I + L dI/dt
for I rotating at w w_b).

Network data, power flow and the machines' constants are read from ANDES's parse of
the same case (``make_andes_classical.py``'s builders; the script runs in the ANDES
venv) so that the only thing that differs from ANDES's run is the dynamics code.

Outputs, beside this script:

* ``phasor_<case>.csv``: time_s, then for each variant (below) the COI frequency of
  each island (Hz), 0.01-s samples, the 1.00-s row the pre-event value.
* ``phasor_reference_summary.json``: per case and variant the COI frequency at
  0.5-s marks; the check against ANDES (largest difference of the 60-Hz variant
  from ``andes_<case>.csv``); the opening time used.

Variants: ``at60`` (uncorrected, ANDES's model), ``freq`` (everything follows the
frequency, phasor-like stator: the model of zigrid's ``stator_speed_voltage: false``
run), ``freq_sv`` (also the speed voltage: zigrid's default EMT stator),
``series_only``, ``charging_only``, ``loads_only``, ``xd_only`` (one element follows
the frequency, the rest at 60 Hz: the contributions), ``sv_only`` (the speed voltage
alone, network at 60 Hz).

Run:  /work/andes-venv/bin/python tests/grid/reference/excursion/make_phasor_reference.py
(about 1-2 minutes).
"""

import json
import os
import sys

import numpy as np
from scipy.integrate import solve_ivp

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

from cases import CASES, F_N, S_BASE, T_EVENT, h_sys  # noqa: E402

WB = 2 * np.pi * F_N
ALL = frozenset(('series', 'charging', 'loads', 'xd'))
VARIANTS = {
    'at60': (None, False),
    'freq': (ALL, False),
    'freq_sv': (ALL, True),
    'series_only': (frozenset({'series'}), False),
    'charging_only': (frozenset({'charging'}), False),
    'loads_only': (frozenset({'loads'}), False),
    'xd_only': (frozenset({'xd'}), False),
    'sv_only': (None, True),
    'dynamic': ('dynamic', False),
    'dynamic_sv': ('dynamic', True),
}


class Net:
    """The case's network and machines, from ANDES's parse and power flow."""

    def __init__(self, case, ss):
        c = CASES[case]
        self.case = case
        self.buses = [int(b) for b in ss.Bus.idx.v]
        self.ix = {b: k for k, b in enumerate(self.buses)}
        v = np.asarray(ss.Bus.v.v) * np.exp(1j * np.asarray(ss.Bus.a.v))
        self.v0 = v
        L = ss.Line
        assert np.allclose(L.tap.v, 1.0) and np.allclose(L.phi.v, 0.0)
        assert np.allclose(L.g.v, 0) and np.allclose(L.g1.v, 0) and np.allclose(L.g2.v, 0)
        self.lines = []
        for k in range(L.n):
            self.lines.append(dict(name=str(L.idx.v[k]), i=self.ix[int(L.bus1.v[k])], j=self.ix[int(L.bus2.v[k])],
                                   r=float(L.r.v[k]) + 1e-8, x=float(L.x.v[k]) + 1e-8,  # ANDES's 1e-8
                                   b1=float(L.b1.v[k] + 0.5 * L.b.v[k]), b2=float(L.b2.v[k] + 0.5 * L.b.v[k])))
        self.open = set()
        for a, b in c['open_lines']:
            hit = [ln['name'] for ln in self.lines if {self.buses[ln['i']], self.buses[ln['j']]} == {a, b}]
            assert len(hit) == 1, (a, b, hit)
            self.open.add(hit[0])
        assert ss.Shunt.n == 0
        self.loads = []
        for k in range(ss.PQ.n):
            b = self.ix[int(ss.PQ.bus.v[k])]
            self.loads.append(dict(i=b, p=float(ss.PQ.p0.v[k]), q=float(ss.PQ.q0.v[k]), v0=abs(v[b])))
        self.units = list(c['units'])
        H = h_sys(case)
        self.H = np.array([H[g] for g in self.units])
        pos = {int(ss.GENCLS.idx.v[k]): k for k in range(ss.GENCLS.n)}
        self.gbus = np.array([self.ix[int(ss.GENCLS.bus.v[pos[g]])] for g in self.units])
        self.xd1 = np.array([c['xd1'][g] * S_BASE / c['sn'] for g in self.units])
        # the units' injections from the power-flow voltages and this script's own 60-Hz
        # bus admittance matrix (no machines): S = V conj(Y V) + the load at the bus
        Y0, _ = self.ybus(np.ones(len(self.buses)), None, False, np.zeros(len(self.units), bool))
        s_bus = v * np.conj(Y0 @ v)
        s = s_bus[self.gbus]
        others = np.setdiff1d(np.arange(len(self.buses)), self.gbus)
        assert np.max(np.abs(s_bus[others])) < 1e-8, s_bus[others]  # the power flow holds at the other buses
        vg = v[self.gbus]
        i0 = np.conj(s / vg)
        e = vg + 1j * self.xd1 * i0
        self.emag, self.delta0 = np.abs(e), np.angle(e)
        self.pm = (e * np.conj(i0)).real
        # ANDES's own initialisation of the same machines (a check of the data path)
        self.andes_tm0 = np.array([float(ss.GENCLS.tm0.v[pos[g]]) for g in self.units])
        self.andes_e = np.array([float(ss.GENCLS.vf0.v[pos[g]]) for g in self.units])
        assert np.allclose(self.pm, self.andes_tm0, atol=1e-8), (self.pm, self.andes_tm0)
        assert np.allclose(self.emag, self.andes_e, atol=1e-8), (self.emag, self.andes_e)
        self.trip = self.units.index(c['trip']) if c['trip'] else None

    def islands(self, post):
        """Bus -> island number, and machine -> island number, for the topology."""
        n = len(self.buses)
        parent = list(range(n))

        def find(a):
            while parent[a] != a:
                parent[a] = parent[parent[a]]
                a = parent[a]
            return a
        for ln in self.lines:
            if post and ln['name'] in self.open:
                continue
            parent[find(ln['i'])] = find(ln['j'])
        roots = sorted({find(k) for k in range(n)})
        bus_isl = np.array([roots.index(find(k)) for k in range(n)])
        return bus_isl, bus_isl[self.gbus]

    def ybus(self, wb_, follow, post, on):
        """Bus admittance matrix with the machines' 1/(j X'd); ``wb_`` per-bus speed."""
        n = len(self.buses)
        Y = np.zeros((n, n), complex)
        f = follow or frozenset()
        for ln in self.lines:
            if post and ln['name'] in self.open:
                continue
            i, j = ln['i'], ln['j']
            w = wb_[i]
            ys = 1.0 / (ln['r'] + 1j * ln['x'] * (w if 'series' in f else 1.0))
            kb = w if 'charging' in f else 1.0
            Y[i, i] += ys + 1j * ln['b1'] * kb
            Y[j, j] += ys + 1j * ln['b2'] * kb
            Y[i, j] -= ys
            Y[j, i] -= ys
        for ld in self.loads:
            i = ld['i']
            g = ld['p'] / ld['v0'] ** 2
            b = -ld['q'] / ld['v0'] ** 2
            if 'loads' in f:
                b = b / wb_[i] if ld['q'] > 0 else b * wb_[i]
            Y[i, i] += g + 1j * b
        yg = np.zeros(len(self.units), complex)
        for m, i in enumerate(self.gbus):
            if on[m]:
                yg[m] = 1.0 / (1j * self.xd1[m] * (wb_[i] if 'xd' in f else 1.0))
                Y[i, i] += yg[m]
        return Y, yg

    def rhs(self, follow, sv, post):
        bus_isl, gen_isl = self.islands(post)
        on = np.ones(len(self.units), bool)
        if post and self.trip is not None:
            on[self.trip] = False
        nm = len(self.units)

        def coi_speeds(w):
            out = np.ones(bus_isl.max() + 1)
            for k in range(out.size):
                m = (gen_isl == k) & on
                if m.any():
                    out[k] = np.dot(self.H[m], w[m]) / self.H[m].sum()
            return out

        def pe(y):
            d, w = y[:nm], y[nm:]
            wi = coi_speeds(w)
            wbus = wi[bus_isl] if follow else np.ones(len(self.buses))
            Y, yg = self.ybus(wbus, follow, post, on)
            e = self.emag * (w if sv else 1.0) * np.exp(1j * d)
            vb = np.linalg.solve(Y, np.bincount(self.gbus, weights=(yg * e).real, minlength=len(self.buses))
                                 + 1j * np.bincount(self.gbus, weights=(yg * e).imag, minlength=len(self.buses)))
            i = yg * (e - vb[self.gbus])
            p = (e * np.conj(i)).real
            return p / w if sv else p, vb

        def f(t, y):
            d, w = y[:nm], y[nm:]
            te, _ = pe(y)
            dw = np.where(on, (self.pm - te) / (2 * self.H), 0.0)
            dd = np.where(on, WB * (w - 1.0), 0.0)
            return np.concatenate([dd, dw])
        return f, pe, coi_speeds, on, gen_isl


class DynamicNet:
    """The same network with its transients: a positive-sequence EMT model written in
    the frame rotating at 60 Hz (dynamic phasors), for a balanced network exactly what
    an EMT network solves. Per unit, X and B at 60 Hz, L = X / w_b, C = B / w_b:

        series R-L branch k (f -> t):  (X_k / w_b) dI_k/dt = V_f - V_t - (R_k + j X_k) I_k
        node n (its charging and capacitive loads B_n, load conductance G_n):
                                       (B_n / w_b) dV_n/dt = sum of branch currents in - (G_n + j B_n) V_n
        load inductance (Q0 > 0):      (X_L / w_b) dI_L/dt = V_n - j X_L I_L,   X_L = V0^2 / Q0

    Each machine's X'd and its step-up transformer (the generator bus has no shunt in
    either grid) are one branch from the EMF to the high-voltage bus. The EMF:
    |E'| e^{j delta} (phasor-like stator) or w |E'| e^{j delta} (speed voltage); the
    power at the EMF Re(E conj(I)) is T_e (T_e w with the speed voltage). No frequency
    is chosen anywhere: X = w L comes out of the equations (jX I + (X/w_b) dI/dt)."""

    def __init__(self, net: Net):
        self.net = net
        nb = len(net.buses)
        gb = set(int(b) for b in net.gbus)
        # merge each generator bus's transformer into its machine branch
        self.gen_r, self.gen_x, self.gen_to = np.zeros(len(net.units)), net.xd1.copy(), np.zeros(len(net.units), int)
        br = []
        for ln in net.lines:
            i, j = ln['i'], ln['j']
            if i in gb or j in gb:
                m = list(net.gbus).index(i if i in gb else j)
                assert ln['b1'] == 0 and ln['b2'] == 0
                self.gen_r[m] += ln['r']
                self.gen_x[m] += ln['x']
                self.gen_to[m] = j if i in gb else i
                assert sum(1 for l2 in net.lines if net.gbus[m] in (l2['i'], l2['j'])) == 1
            else:
                br.append(ln)
        self.br = br
        self.nodes = sorted({ln['i'] for ln in br} | {ln['j'] for ln in br})
        self.nx = {n: k for k, n in enumerate(self.nodes)}
        nn = len(self.nodes)
        self.B = np.zeros(nn)
        self.G = np.zeros(nn)
        for ln in br:
            self.B[self.nx[ln['i']]] += ln['b1']
            self.B[self.nx[ln['j']]] += ln['b2']
        self.lind = []  # (node, X_L) of the loads' inductances
        for ld in net.loads:
            k = self.nx[ld['i']]
            self.G[k] += ld['p'] / ld['v0'] ** 2
            if ld['q'] > 0:
                self.lind.append((k, ld['v0'] ** 2 / ld['q']))
            elif ld['q'] < 0:
                self.B[k] += -ld['q'] / ld['v0'] ** 2
        assert np.all(self.B > 0), 'a node without capacitance'
        self.nl, self.nm, self.nn, self.nli = len(br), len(net.units), nn, len(self.lind)
        self.lf = np.array([self.nx[ln['i']] for ln in br])
        self.lt = np.array([self.nx[ln['j']] for ln in br])
        self.lr = np.array([ln['r'] for ln in br])
        self.lx = np.array([ln['x'] for ln in br])
        self.gto = np.array([self.nx[int(k)] for k in self.gen_to])
        self.lin = np.array([k for k, _ in self.lind], int)
        self.lix = np.array([x for _, x in self.lind])
        self.line_names = [ln['name'] for ln in br]

    def initial(self):
        """Complex state [line I, machine branch I, load-inductance I, node V] at the
        power flow, and the machines' delta."""
        n = self.net
        v = n.v0[self.nodes]
        il = (v[self.lf] - v[self.lt]) / (self.lr + 1j * self.lx)
        e = n.emag * np.exp(1j * n.delta0)
        ig = (e - v[self.gto]) / (self.gen_r + 1j * self.gen_x)
        ii = v[self.lin] / (1j * self.lix)
        return np.concatenate([il, ig, ii, v])

    def rhs(self, sv, post):
        n = self.net
        nl, nm, nli, nn = self.nl, self.nm, self.nli, self.nn
        lon = np.array([not (post and nm_ in n.open) for nm_ in self.line_names])
        gon = np.ones(nm, bool)
        if post and n.trip is not None:
            gon[n.trip] = False
        nz = nl + nm + nli + nn  # complex states
        # an opened line leaves with its charging (zigrid's breakers are at its ends,
        # between the bus and the line's pi; the quasi-static Y-bus drops it the same way)
        B = self.B.copy()
        for k in np.flatnonzero(~lon):
            B[self.lf[k]] -= self.br[k]['b1']
            B[self.lt[k]] -= self.br[k]['b2']
        assert np.all(B > 0), 'a node without capacitance'

        def split(y):
            z = y[:nz] + 1j * y[nz:2 * nz]
            d, w = y[2 * nz:2 * nz + nm], y[2 * nz + nm:]
            return z[:nl], z[nl:nl + nm], z[nl + nm:nl + nm + nli], z[nl + nm + nli:], d, w

        def emf(d, w):
            return n.emag * (w if sv else 1.0) * np.exp(1j * d)

        def f(t, y):
            il, ig, ii, v, d, w = split(y)
            il = np.where(lon, il, 0.0)
            ig = np.where(gon, ig, 0.0)
            e = emf(d, w)
            dil = np.where(lon, WB / self.lx * (v[self.lf] - v[self.lt] - (self.lr + 1j * self.lx) * il), 0.0)
            dig = np.where(gon, WB / self.gen_x * (e - v[self.gto] - (self.gen_r + 1j * self.gen_x) * ig), 0.0)
            dii = WB / self.lix * (v[self.lin] - 1j * self.lix * ii)
            inj = (np.bincount(self.lt, weights=il.real, minlength=nn) - np.bincount(self.lf, weights=il.real, minlength=nn)
                   + np.bincount(self.gto, weights=ig.real, minlength=nn)
                   - np.bincount(self.lin, weights=ii.real, minlength=nn)) + 1j * (
                   np.bincount(self.lt, weights=il.imag, minlength=nn) - np.bincount(self.lf, weights=il.imag, minlength=nn)
                   + np.bincount(self.gto, weights=ig.imag, minlength=nn)
                   - np.bincount(self.lin, weights=ii.imag, minlength=nn))
            dv = WB / B * (inj - (self.G + 1j * B) * v)
            p = (e * np.conj(ig)).real
            te = p / w if sv else p
            dw = np.where(gon, (n.pm - te) / (2 * n.H), 0.0)
            dd = np.where(gon, WB * (w - 1.0), 0.0)
            dz = np.concatenate([dil, dig, dii, dv])
            return np.concatenate([dz.real, dz.imag, dd, dw])
        return f, split, gon


def simulate_dynamic(net, sv, t_end, t_open=T_EVENT):
    dn = DynamicNet(net)
    z0 = dn.initial()
    y0 = np.concatenate([z0.real, z0.imag, net.delta0, np.ones(len(net.units))])
    f0, _, _ = dn.rhs(sv, False)
    assert np.max(np.abs(f0(0.0, y0))) < 1e-7, np.max(np.abs(f0(0.0, y0)))  # flat start
    f1, split, on = dn.rhs(sv, True)
    grid = np.round(np.arange(0, int(round(t_end / 0.01)) + 1) * 0.01, 10)
    tp = grid[grid > t_open + 1e-9]
    sol = solve_ivp(f1, (t_open, t_end), y0, method='DOP853', t_eval=tp, rtol=1e-9, atol=1e-10)
    assert sol.success, sol.message
    return grid, _coi_table(net, sol.y[-len(net.units):], on, grid, tp)


def _coi_table(net, w_rows, on, grid, tp):
    nm = len(net.units)
    keys = list(CASES[net.case]['islands'])
    out = np.full((len(grid), len(keys)), F_N)
    k0 = len(grid) - len(tp)
    for c, key in enumerate(keys):
        m = np.zeros(nm, bool)
        m[[net.units.index(g) for g in CASES[net.case]['islands'][key]]] = True
        m &= on
        out[k0:, c] = F_N * (net.H[m] @ w_rows[m]) / net.H[m].sum()
    return out


def simulate(net, follow, sv, t_end, t_open=T_EVENT):
    nm = len(net.units)
    y0 = np.concatenate([net.delta0, np.ones(nm)])
    f0, pe0, _, _, _ = net.rhs(follow, sv, False)
    assert np.max(np.abs(f0(0.0, y0))) < 1e-9, f0(0.0, y0)  # flat start
    f1, _, coi1, on, gen_isl = net.rhs(follow, sv, True)
    grid = np.round(np.arange(0, int(round(t_end / 0.01)) + 1) * 0.01, 10)
    tp = grid[grid > t_open + 1e-9]
    sol = solve_ivp(f1, (t_open, t_end), y0, method='DOP853', t_eval=tp, rtol=1e-10, atol=1e-12, max_step=0.005)
    assert sol.success, sol.message
    keys = list(CASES[net.case]['islands'])
    out = np.full((len(grid), len(keys)), F_N)
    k0 = len(grid) - len(tp)
    for j in range(len(tp)):
        w = sol.y[nm:, j]
        for c, key in enumerate(keys):
            members = [net.units.index(g) for g in CASES[net.case]['islands'][key]]
            m = np.zeros(nm, bool)
            m[members] = True
            m &= on
            out[k0 + j, c] = F_N * np.dot(net.H[m], w[m]) / net.H[m].sum()
    return grid, out


def main():
    import andes
    import make_andes_classical as A
    andes.config_logger(stream_level=40)
    summary = dict(description='independent phasor reference of the classical cases, network at 60 Hz or at '
                               'the island COI frequency; see make_phasor_reference.py',
                   variants={k: dict(follow=v[0] if isinstance(v[0], str) else sorted(v[0] or []), speed_voltage=v[1])
                             for k, v in VARIANTS.items()},
                   cases={})
    for case, c in CASES.items():
        ss = A.build_kundur(c) if c['grid'] == 'kundur' else A.build_ieee9(c)
        A.tds_config(ss, c['t_end'])
        assert ss.PFlow.run() and ss.PFlow.converged
        ss.TDS.init()  # GENCLS's tm0, vf0 for the check in Net
        net = Net(case, ss)
        andes_csv = np.loadtxt(os.path.join(HERE, f'andes_{case}.csv'), delimiter=',', skiprows=1)
        hdr = open(os.path.join(HERE, f'andes_{case}.csv')).readline().strip().split(',')
        cols, res = ['time_s'], {}
        data = []
        for var, (follow, sv) in VARIANTS.items():
            if follow == 'dynamic':
                grid, f = simulate_dynamic(net, sv, c['t_end'])
            else:
                grid, f = simulate(net, follow, sv, c['t_end'])
            data.append(f)
            marks = {}
            for k, key in enumerate(c['islands']):
                cols.append(f'{var}_{key}_hz')
                marks[key] = {f'{tm:.1f}': float(np.interp(tm, grid, f[:, k]))
                              for tm in np.arange(1.5, c['t_end'] + 1e-9, 0.5)}
            res[var] = dict(coi_freq_hz_at=marks)
            if var == 'at60':
                err = {key: float(np.max(np.abs(f[:, k] - andes_csv[:, hdr.index(f'coi_freq_{key}_hz')])))
                       for k, key in enumerate(c['islands'])}
                res[var]['max_abs_diff_to_andes_hz'] = err
                print(case, 'at60 vs ANDES: largest difference', err)
            print(case, var, {k: round(v[f'{c["t_end"]:.1f}'], 5) for k, v in marks.items()})
        table = np.column_stack([grid] + data)
        with open(os.path.join(HERE, f'phasor_{case}.csv'), 'w') as fh:
            fh.write(','.join(cols) + '\n')
            for row in table:
                fh.write(f'{row[0]:.2f},' + ','.join(f'{x:.8f}' for x in row[1:]) + '\n')
        summary['cases'][case] = dict(csv=f'phasor_{case}.csv', t_event_s=T_EVENT, t_end_s=c['t_end'],
                                      machines={f'G{g}': dict(E_pu=float(net.emag[m]), Pm_pu=float(net.pm[m]),
                                                              H_s=float(net.H[m]), xd1_pu=float(net.xd1[m]))
                                                for m, g in enumerate(net.units)},
                                      variants=res)
    with open(os.path.join(HERE, 'phasor_reference_summary.json'), 'w') as fh:
        json.dump(summary, fh, indent=1)
        fh.write('\n')


if __name__ == '__main__':
    main()
