#!/usr/bin/env python3
"""Independent phasor-domain (RMS) reference for zigrid: critical clearing
time of a mid-line fault on line 5-7 of the IEEE 9-bus system, in ANDES.

What
----
Same IEEE 9-bus case as ``make_andes_ieee9.py`` (GENROU + IEEET1 + TGOV1 on
every unit, constant-impedance loads, Sauer-Pai data, 60 Hz, 100 MVA; all
case-building and ANDES helper functions are imported from that script, see
its docstring for every modelling choice and per-unit conversion), except
that line 5-7 is split at its middle:

* a new bus 10 (230 kV) is added and line 5-7 (R 0.032, X 0.161, total
  charging B 0.306 pu on 100 MVA) is replaced by two half-length sections
  5-10 and 10-7, each an ANDES Line with R/2 = 0.016, X/2 = 0.0805 and total
  charging B/2 = 0.153 (i.e. 0.0765 at each end): two pi sections in cascade.
  (This is not exactly the single pi of the base case -- the cascade's
  equivalent shunt and series elements differ at second order -- so the
  power flow moves slightly, e.g. G1 Q by ~0.1 Mvar; the changes are
  recorded in ``powerflow_change_vs_unsplit`` and asserted small.)

Event sequence (one simulation per fault duration D):

* t = 1.0 s: bolted-ish three-phase-to-ground fault at bus 10, ANDES
  ``Fault`` device with rf = 0.01 ohm / 529 ohm = 1.890e-5 pu and xf = 0
  (ANDES accepts xf = 0 when rf > 0: gf = 1/rf, bf = 0).
* t = 1.0 + D: the fault is removed (``Fault.tc``) AND both halves 5-10 and
  10-7 are taken out of service (one ``Toggle`` each) at the same instant.
  Bus 10 is then isolated; ANDES's connectivity check (TDS.check_conn = 1)
  marks it as an islanded bus and freezes its voltage variables.
* case ``no_reclose``: nothing else; the post-fault network is the 9-bus
  system without line 5-7.
* case ``reclose_0p5s``: both halves are switched back in (a second Toggle
  each) at t = 1.0 + D + 0.5 s; the fault is gone by then, so this is a
  successful reclosure onto the intact network.

Integration and solver settings
-------------------------------
Each run goes to t = 5 s with ANDES's implicit trapezoidal rule at the fixed
step h = 1/600 s, fixt = 1, shrinkt = 0, Newton tolerance 1e-6 and
TDS.criteria = 0 (ANDES's own stop on a rotor-angle separation > 180 deg is
off), exactly the configuration of ``make_andes_ieee9.py``, plus:

* TDS.honest = 1 (Jacobian refactorised at every Newton iteration). With
  fixt = 1 ANDES 2.0.0 still shortens the step when Newton needs >= 7
  iterations (ImplicitIter.niter_next_h: x0.95, x0.5 at >= 15, then x1.1
  back up to h); with the default dishonest Newton that happened for
  hundreds of steps after the fault clearing in the marginal cases. With
  honest Newton every step is h except ANDES's event sub-steps and, in some
  pole-slipping runs, a few dozen steps during the slip (never larger than
  h; the count is in ``step_statistics``).
* TDS.max_iter = 50 instead of 15, as a safety margin only: it lets Newton
  converge on hard steps (with the unseeded start below, applying the
  rf = 1.89e-5 pu fault took > 15 iterations), it does not change the
  converged solution.
* Newton starting point after each event: the bus voltages are set to the
  exact solution of the linear network for the new topology (class
  ``Network``: GENROU with ra = 0, xd2 = xq2 and no saturation is exactly
  E'' = (psi2d - j psi2q) e^{j delta} behind j xd2, E'' depending on the
  states only; loads are constant admittances; lines are pi sections), set
  through ANDES's perturbation hook TDS.callpert on the first step after the
  event. This only changes where Newton starts. Without it ANDES failed to
  converge at reclosing after a large swing, or, when only bus 10 was
  seeded, converged to a SPURIOUS solution with V10 = 0 (the polar
  power-balance equations of a node without sources or constant-power loads
  are satisfied by V = 0), which amounts to re-applying the fault. As a
  guard, every stored ANDES point is compared with the exact linear network
  solution for its topology and the difference must be < 1e-5 pu
  (``max_network_residual_pu``, ~1e-7 in practice).

ANDES inserts extra solver points 1e-4 s either side of every event time,
so the fault lasts exactly D in the phasor model. Step-size check: the two
ends of each final bracket are re-run with h/2 = 1/1200 s and must give the
same stable / unstable classification (``half_step_check_runs``).

Recorded per run
----------------
max over t of (max_i delta_i - min_i delta_i) over the three machines
(``max_angle_diff_deg``, rotor angles unwrapped), its time, the first time
the spread exceeds 180 deg, lost_synchronism = (max spread > 180 deg),
pole_slip = (max spread > 360 deg), the spread at 5 s, the COI frequency
60 sum(H_i w_i)/sum(H_i) at t = 5 s (``coi_freq_end_hz``), whether the
solver reached 5 s, the network-residual check, step statistics and the
wall-clock time. If the Newton iteration fails after the spread has passed
180 deg (pole slipping) the run is kept as unstable with ``completed =
false``; a failure before that aborts the script.

Critical clearing time
----------------------
First bracketed by the given D list (last stable / first unstable value;
stability is asserted to be monotonic in D over the list), then bisected on
a 1-ms grid (integer milliseconds) to [stable_D, unstable_D] with
unstable_D - stable_D = 1 ms: ``cct_s`` for the 180-deg criterion asked
for, ``cct_pole_slip_s`` for the 360-deg one. Without reclosing both give
the same bracket ([0.150, 0.151] s). With reclosing they differ by 1 ms:
180 deg gives [0.159, 0.160] s, 360 deg [0.160, 0.161] s -- at D = 0.160 s
the spread peaks at 182.5 deg during the slow first swing (the lines come
back at 1.66 s, near that peak) and then recovers without a slip.

EMT comparison caveat
---------------------
Here the fault removal and the trip of both line halves happen at the same
instant t = 1.0 + D in all three phases (and the reclosure, too, is
simultaneous in all phases). In the EMT model the breaker poles
open at their individual current zeros, up to half a cycle (8.3 ms at 60 Hz)
after the trip command, and the fault current carries a DC offset; ANDES
(phasor model, network at nominal frequency, no stator transients) cannot
represent either. The EMT bracket may therefore sit a few ms below this one
(effective fault duration longer than D) or differ by the DC-offset braking
effect; a few-ms shift is not a discrepancy.

How to re-run
-------------
    python3 -m venv /tmp/andesvenv && /tmp/andesvenv/bin/pip install andes
    /tmp/andesvenv/bin/python tests/machines/reference/make_andes_cct.py

Writes ``andes_cct.json`` beside this file (keys sorted, floats at full
precision). The temporary ANDES case files go to a temporary directory and
are deleted. ANDES 2.0.0 was used (version recorded in the JSON). Runtime
(2 cores): about 10-14 s per 5-s simulation at h = 1/600 s (20-25 s at
h/2), 31 simulations, about 6.5 minutes in total; the per-run and total
wall times are recorded in the JSON.
"""

import copy
import json
import os
import sys
import tempfile
import time

import numpy as np

import andes

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.dont_write_bytecode = True  # no __pycache__ beside the reference files
import make_andes_ieee9 as base  # noqa: E402  (case data and ANDES helpers)

T_FAULT = 1.0
T_END = 5.0
RECLOSE_DELAY = 0.5
Z_BASE_230 = 230.0 ** 2 / base.S_BASE      # 529 ohm
RF_OHM = 0.01
RF_PU = RF_OHM / Z_BASE_230
XF_PU = 0.0
MID_BUS = 10
SPLIT_LINE = (5, 7)
HALVES = ('L5-10', 'L10-7')
D_NO_RECLOSE = (0.10, 0.12, 0.14, 0.15, 0.155, 0.16, 0.17, 0.20, 0.30)
D_RECLOSE = (0.14, 0.16, 0.18, 0.20)
LOS_DEG = 180.0
TDS_MAX_ITER = 50   # Newton iterations per step (ANDES default 15, see docstring)


# --------------------------------------------------------------------------
# Case construction
# --------------------------------------------------------------------------
def split_records():
    """Base 9-bus records with line 5-7 replaced by 5-10 + 10-7 (no events)."""
    rec = base.base_records()
    f, t = SPLIT_LINE
    old = [ln for ln in rec['Line'] if ln['idx'] == f'L{f}-{t}']
    assert len(old) == 1
    old = old[0]
    ref = [ln for ln in base.LINES if (ln[0], ln[1]) == SPLIT_LINE][0]
    assert (old['r'], old['x'], old['b']) == ref[2:] == (0.032, 0.161, 0.306)
    rec['Line'] = [ln for ln in rec['Line'] if ln['idx'] != old['idx']]
    bus_tmpl = [b for b in rec['Bus'] if b['idx'] == f][0]
    rec['Bus'].append(dict(bus_tmpl, idx=MID_BUS, name=f'Bus{MID_BUS}', Vn=230.0,
                           v0=1.0, a0=0.0))
    for name, b1, b2 in ((HALVES[0], f, MID_BUS), (HALVES[1], MID_BUS, t)):
        ln = copy.deepcopy(old)
        ln.update(idx=name, name=name, bus1=b1, bus2=b2, Vn1=230.0, Vn2=230.0,
                  r=old['r'] / 2, x=old['x'] / 2, b=old['b'] / 2)
        rec['Line'].append(ln)
    return rec


def event_records(duration, reclose):
    rec = split_records()
    tc = T_FAULT + duration
    rec['Fault'] = [dict(idx='F10', u=1, name='F10', bus=MID_BUS, tf=T_FAULT, tc=tc,
                         rf=RF_PU, xf=XF_PU)]
    rec['Toggle'] = [dict(idx=f'TRIP_{ln}', u=1, name=f'TRIP_{ln}', model='Line',
                          dev=ln, t=tc) for ln in HALVES]
    if reclose:
        rec['Toggle'] += [dict(idx=f'RECL_{ln}', u=1, name=f'RECL_{ln}', model='Line',
                               dev=ln, t=tc + RECLOSE_DELAY) for ln in HALVES]
    return rec


def load_records(rec, tmpdir, name, h=base.H_STEP):
    path = os.path.join(tmpdir, name + '.json')
    with open(path, 'w') as fh:
        json.dump(rec, fh, indent=1)
    ss = base.load(path, tf=T_END)   # sets and asserts the base-case config
    ss.TDS.config.max_iter = TDS_MAX_ITER
    ss.TDS.config.honest = 1
    ss.TDS.config.tstep = h
    assert ss.TDS.config.fixt == 1 and ss.TDS.config.shrinkt == 0
    assert ss.TDS.config.criteria == 0 and ss.TDS.config.check_conn == 1
    return ss


# --------------------------------------------------------------------------
# Simulation
# --------------------------------------------------------------------------
class Network:
    """Linear phasor network of the ANDES case, used to seed and to check.

    With ra = 0, xd2 = xq2 and saturation off, ANDES's GENROU is exactly a
    voltage E'' = (psi2d - j psi2q) exp(j delta) behind j xd2 (E'' depends on
    the machine states only); the loads are constant admittances
    Req - j Xeq (PQ with p2z = q2z = 1), lines and transformers are pi
    sections (tap 1, phi 0), the fault is 1/(rf + j xf). So for given
    machine states the bus voltages solve a linear system
    (Y_net + Y_load + Y_gen + Y_fault) V = E'' / (j xd2), the topology
    depending on whether the fault is on and the line halves are in.

    Used (a) as the Newton starting point of the bus voltages right after
    every event (``seed``) and (b) to check every stored ANDES point against
    this exact solution (``check``), which excludes spurious solutions of the
    polar power-balance equations (V = 0 at a node without sources or
    constant-power loads; ANDES did land on V10 = 0 after reclosing when only
    the mid-bus voltage was seeded).
    """

    def __init__(self, ss):
        self.ss = ss
        B = ss.Bus
        self.nb = B.n
        self.uid10 = B.idx.v.index(MID_BUS)
        self.ia = np.array([int(B.a.a[i]) for i in range(B.n)])
        self.iv = np.array([int(B.v.a[i]) for i in range(B.n)])
        L = ss.Line
        assert np.all(L.tap.v == 1.0) and np.all(L.phi.v == 0.0)
        for nm in ('g', 'g1', 'b1', 'g2', 'b2'):
            assert np.all(getattr(L, nm).v == 0.0), nm
        G = ss.GENROU
        assert np.all(G.ra.v == 0.0) and np.allclose(G.xd2.v, G.xq2.v)
        assert np.all(G.SAT_B.v == 0.0)
        self.gbus = np.array([B.idx.v.index(b) for b in G.bus.v])
        self.xd2 = np.array(G.xd2.v, dtype=float)
        self.idelta = np.array([int(a) for a in G.delta.a])
        self.ipsd = np.array([int(a) for a in G.psi2d.a])
        self.ipsq = np.array([int(a) for a in G.psi2q.a])
        self.cache = {}

    def ymat(self, fault_on, lines_in):
        key = (bool(fault_on), bool(lines_in))
        if key in self.cache:
            return self.cache[key]
        ss, B = self.ss, self.ss.Bus
        Y = np.zeros((self.nb, self.nb), dtype=complex)
        L = ss.Line
        for i in range(L.n):
            if L.idx.v[i] in HALVES and not lines_in:
                continue
            f, t = B.idx.v.index(L.bus1.v[i]), B.idx.v.index(L.bus2.v[i])
            y = 1.0 / complex(L.r.v[i], L.x.v[i])
            ysh = 0.5j * L.b.v[i]
            Y[f, f] += y + ysh
            Y[t, t] += y + ysh
            Y[f, t] -= y
            Y[t, f] -= y
        P = ss.PQ
        for i in range(P.n):
            k = B.idx.v.index(P.bus.v[i])
            Y[k, k] += complex(P.Req.v[i], -P.Xeq.v[i])
        for k, x in zip(self.gbus, self.xd2):
            Y[k, k] += 1.0 / (1j * x)
        if fault_on:
            F = ss.Fault
            Y[self.uid10, self.uid10] += 1.0 / complex(F.rf.v[0], F.xf.v[0])
        keep = np.arange(self.nb)
        if not lines_in:  # bus 10 is isolated: no equation, leave it out
            keep = keep[keep != self.uid10]
        self.cache[key] = (Y[np.ix_(keep, keep)], keep)
        return self.cache[key]

    def emf(self, x, y):
        """E'' of the machines, rows of (x, y) -> (rows, ngen) complex."""
        return ((y[..., self.ipsd] - 1j * y[..., self.ipsq])
                * np.exp(1j * x[..., self.idelta]))

    def solve(self, x, y, fault_on, lines_in):
        """Bus voltage phasors (rows, nb); NaN for an isolated bus 10."""
        Y, keep = self.ymat(fault_on, lines_in)
        x, y = np.atleast_2d(x), np.atleast_2d(y)
        inj = np.zeros((x.shape[0], self.nb), dtype=complex)
        inj[:, self.gbus] = self.emf(x, y) / (1j * self.xd2)
        V = np.full((x.shape[0], self.nb), np.nan + 0j)
        V[:, keep] = np.linalg.solve(Y, inj[:, keep].T).T
        return V

    def andes_v(self, y):
        y = np.atleast_2d(y)
        return y[:, self.iv] * np.exp(1j * y[:, self.ia])

    def seed(self, fault_on, lines_in):
        """Overwrite the bus a, v in dae.y with the exact network solution."""
        dae = self.ss.dae
        V = self.solve(dae.x, dae.y, fault_on, lines_in)[0]
        for k in range(self.nb):
            if np.isnan(V[k]):
                continue
            a_old = dae.y[self.ia[k]]
            a_new = float(np.angle(V[k]))
            a_new += 2 * np.pi * round((a_old - a_new) / (2 * np.pi))  # keep unwrapped
            dae.y[self.ia[k]] = a_new
            dae.y[self.iv[k]] = abs(V[k])
        self.ss.vars_to_models()


def topology(t, tc, t_reclose):
    """(fault_on, lines_in) for a STORED point at time t (the point stored at
    an event time is the pre-event solution)."""
    eps = 1e-9
    fault_on = (t > T_FAULT + eps) and (t <= tc + eps)
    lines_in = (t <= tc + eps) or (t_reclose is not None and t > t_reclose + eps)
    return fault_on, lines_in


def run_tds_tolerant(ss, tc, t_reclose):
    """Like base.run_tds, but returns (series, completed, seeds, net) instead of
    raising when the Newton iteration fails (pole slipping), and seeds the bus
    voltages with the exact network solution on the first step after every
    event (through ANDES's perturbation hook TDS.callpert, which is called at
    the start of each step, after the event has been applied)."""
    events = [T_FAULT, tc] + ([t_reclose] if t_reclose is not None else [])
    pending = list(events)
    seeds = []

    def pert(t, system):
        if pending and t > pending[0] + 1e-9:
            te = pending.pop(0)
            fault_on, lines_in = topology(te + 1e-6, tc, t_reclose)
            net.seed(fault_on, lines_in)
            seeds.append(float(te))

    ss.TDS.init()
    if not ss.TDS.initialized:
        raise RuntimeError('TDS init failed')
    x0, y0 = ss.dae.x.copy(), ss.dae.y.copy()
    net = Network(ss)  # after TDS.init: the DAE addresses are final
    # E'' at the initial point equals V + j xd2 It (It from Pe, Qe)
    V0 = net.andes_v(y0)[0][net.gbus]
    S0 = y0[[int(a) for a in ss.GENROU.Pe.a]] + 1j * y0[[int(a) for a in ss.GENROU.Qe.a]]
    E0 = net.emf(x0, y0)
    assert np.allclose(E0, V0 + 1j * net.xd2 * np.conj(S0 / V0), atol=1e-9, rtol=0), (E0, V0)
    ss.TDS.callpert = pert
    ss.TDS.config.tf = T_END
    ok = ss.TDS.run()
    completed = (ok is not False) and ss.exit_code == 0 and not ss.TDS.busted
    ss.dae.ts.unpack()
    t = np.asarray(ss.dae.ts.t, dtype=float)
    x, y = ss.dae.ts.x, ss.dae.ts.y
    if t[0] > 1e-12:
        t = np.concatenate([[0.0], t])
        x = np.vstack([x0, x])
        y = np.vstack([y0, y])
    keep = np.ones(len(t), dtype=bool)
    keep[:-1] = np.diff(t) > 1e-9
    completed = completed and abs(t[keep][-1] - T_END) < 1e-9
    return base.Series(t[keep], x[keep], y[keep]), completed, seeds, net


def check_network(net, ts, tc, t_reclose):
    """Max |V_andes - V_exact| over all stored points (islanded bus 10 left
    out), per topology segment."""
    worst = 0.0
    segs = {}
    for k, tk in enumerate(ts.t):
        segs.setdefault(topology(tk, tc, t_reclose), []).append(k)
    for (fault_on, lines_in), rows in segs.items():
        rows = np.array(rows)
        V = net.solve(ts.x[rows], ts.y[rows], fault_on, lines_in)
        Va = net.andes_v(ts.y[rows])
        err = np.abs(V - Va)
        worst = max(worst, float(np.nanmax(err)))
    return worst


def check_steps(t, events, completed, h):
    """Every step <= h, and ANDES's event points (t_e - 1e-4, t_e, t_e + 1e-4)
    present. Returns statistics of the steps shorter than h.

    With fixt = 1 ANDES 2.0.0 still applies its Newton-iteration heuristic
    (ImplicitIter.niter_next_h): after a step needing >= 15 iterations the
    next step is halved, after <= 6 it grows by 1.1, in between by 0.95,
    always capped at tstep = h. Right after the fault application / clearing
    a few steps are therefore shorter than h and recover to h within ~10
    steps; the count and the shortest such step are recorded.
    """
    dt = np.diff(t)
    assert np.all(dt > 0), 'non-increasing time'
    assert np.all(dt <= h * (1 + 1e-6)), dt.max()
    near = np.zeros(len(dt), dtype=bool)
    for te in events:
        near |= (np.abs(t[1:] - te) < 2e-4 + 1e-9) | (np.abs(t[:-1] - te) < 2e-4 + 1e-9)
    near[-1] = True
    for te in events:
        if completed or te < t[-1]:
            for tq in (te - 1e-4, te, te + 1e-4):
                assert np.min(np.abs(t - tq)) < 1e-9, ('missing event point', tq)
    short = (~near) & (dt < h * (1 - 1e-6))
    ks = np.nonzero(short)[0]
    return dict(n_steps=int(len(dt)),
                n_steps_shorter_than_h_excl_event_substeps=int(short.sum()),
                min_step_excl_event_substeps_s=float(dt[~near].min()),
                shorter_steps_between_s=([float(t[ks[0]]), float(t[ks[-1] + 1])]
                                         if len(ks) else None))


def simulate(duration, reclose, tmpdir, h=base.H_STEP):
    t0 = time.perf_counter()
    tc = T_FAULT + duration
    events = [T_FAULT, tc] + ([tc + RECLOSE_DELAY] if reclose else [])
    ss = load_records(event_records(duration, reclose), tmpdir,
                      f'cct_{"rc" if reclose else "nr"}_{duration:.6f}', h=h)
    base.run_pf(ss)
    base.check_params(ss)
    assert ss.TDS.config.criteria == 0
    t_reclose = (tc + RECLOSE_DELAY) if reclose else None
    ts, completed, seeds, net = run_tds_tolerant(ss, tc, t_reclose)
    t = ts.t
    steps = check_steps(t, events, completed, h)
    net_err = check_network(net, ts, tc, t_reclose)
    assert net_err < 1e-5, ('ANDES network solution differs from the exact one', net_err)

    dl = ts.x[:, base.gen_rows(ss, 'GENROU', [1, 2, 3], 'delta')]
    w = ts.x[:, base.gen_rows(ss, 'GENROU', [1, 2, 3], 'omega')]
    spread = np.degrees(dl.max(axis=1) - dl.min(axis=1))
    k = int(np.argmax(spread))
    over = np.nonzero(spread > LOS_DEG)[0]
    lost = bool(spread[k] > LOS_DEG)
    slip = bool(spread[k] > 2 * LOS_DEG)
    if not completed and not lost:
        raise RuntimeError(f'TDS stopped at t={t[-1]} before loss of synchronism (D={duration})')
    H = np.array([base.MACHINES[g][0] for g in (1, 2, 3)])
    fcoi = base.F_N * (w @ H) / H.sum()

    # sanity checks on the event sequence
    iv10 = int(ss.Bus.v.a[ss.Bus.idx.v.index(MID_BUS)])
    kf = int(np.argmin(np.abs(t - (T_FAULT + 1e-4))))
    kc = int(np.argmin(np.abs(t - tc)))           # stored pre-clearance point
    v10_fault = float(ts.y[kf, iv10])
    v10_preclear = float(ts.y[kc, iv10])
    assert v10_fault < 0.01 and v10_preclear < 0.01, (v10_fault, v10_preclear)
    u_end = {ln: float(ss.Line.u.v[ss.Line.idx.v.index(ln)]) for ln in HALVES}
    if completed:
        assert all(u == (1.0 if reclose else 0.0) for u in u_end.values()), u_end
    kpost = int(np.argmin(np.abs(t - (tc + 1e-4))))
    v10_post = float(ts.y[kpost, iv10])

    res = dict(duration_s=float(duration), h_s=float(h),
               fault_clear_and_trip_time_s=float(tc),
               max_angle_diff_deg=float(spread[k]),
               t_max_angle_diff_s=float(t[k]),
               t_first_exceed_180deg_s=(float(t[over[0]]) if len(over) else None),
               lost_synchronism=lost, pole_slip=slip,
               angle_diff_at_end_deg=float(spread[-1]),
               coi_freq_end_hz=float(fcoi[-1]),
               t_end_s=float(t[-1]),
               completed=bool(completed),
               v_bus10_during_fault_pu=v10_fault,
               v_bus10_just_before_clearing_pu=v10_preclear,
               v_bus10_after_trip_pu_frozen=v10_post,
               line_half_status_at_end=u_end, step_statistics=steps,
               max_network_residual_pu=net_err, seeded_after_events_s=seeds,
               wall_time_s=time.perf_counter() - t0)
    if reclose:
        res['reclose_time_s'] = float(tc + RECLOSE_DELAY)
    print(f'  {"reclose" if reclose else "no-reclose"} D={duration:.4f} s: '
          f'max spread {spread[k]:9.2f} deg at {t[k]:.3f} s, '
          f'{"LOST" if lost else "stable"}, f_coi(end) {fcoi[-1]:.5f} Hz, '
          f'completed={completed}, h=1/{1 / h:.0f} s, {res["wall_time_s"]:.1f} s',
          flush=True)
    return res


def study(durations, reclose, tmpdir):
    """Runs for the D list, then 1-ms bisection of the stability boundary.

    Two criteria are bisected (runs are shared through a cache):
    ``cct_s``: lost_synchronism (max rotor-angle spread > 180 deg, the
    criterion asked for); ``cct_pole_slip_s``: pole_slip (spread > 360 deg,
    i.e. a machine really slips a pole within 5 s). They coincide without
    reclosing; with reclosing a spread slightly above 180 deg can recover
    because the line comes back during the slow first swing.
    """
    t0 = time.perf_counter()
    cache = {}

    def run(d_ms, h=base.H_STEP):
        key = (d_ms, h)
        if key not in cache:
            cache[key] = simulate(d_ms / 1000.0, reclose, tmpdir, h=h)
        return cache[key]

    list_ms = [int(round(d * 1000)) for d in durations]
    assert all(abs(k / 1000 - d) < 1e-12 for k, d in zip(list_ms, durations))
    runs = [run(k) for k in list_ms]
    out = dict(runs=runs, durations_list_s=list(durations))

    def bracket(flag):
        flags = [r[flag] for r in runs]
        if not (any(flags) and not all(flags)):
            return None, 'no stable/unstable transition in the list'
        first_bad = flags.index(True)
        assert all(flags[first_bad:]) and not any(flags[:first_bad]), \
            ('stability not monotonic in D', flag, list(zip(durations, flags)))
        lo, hi = list_ms[first_bad - 1], list_ms[first_bad]
        while hi - lo > 1:
            mid = (lo + hi) // 2
            if run(mid)[flag]:
                hi = mid
            else:
                lo = mid
        # step-size check: the two bracket ends again with h/2
        half = [run(k, base.H_STEP / 2)[flag] for k in (lo, hi)]
        assert half == [False, True], ('bracket changes with h/2', flag, lo, hi)
        return [lo / 1000.0, hi / 1000.0], None

    for flag, key in (('lost_synchronism', 'cct_s'), ('pole_slip', 'cct_pole_slip_s')):
        br, note = bracket(flag)
        out[key] = br
        if note:
            out[key + '_note'] = note
    in_list = set((k, base.H_STEP) for k in list_ms)
    extra = sorted((k for k in cache if k not in in_list), key=lambda k: (k[1] < base.H_STEP, k))
    out['bisection_runs'] = [cache[k] for k in extra if k[1] == base.H_STEP]
    out['half_step_check_runs'] = [cache[k] for k in extra if k[1] != base.H_STEP]
    out['cct_resolution_s'] = 0.001
    out['wall_time_s'] = time.perf_counter() - t0
    return out


def powerflow_change(tmpdir):
    """Split-case power flow vs the unsplit base case (both without events)."""
    ss0 = load_records(base.base_records(), tmpdir, 'pf_unsplit')
    base.run_pf(ss0)
    ss1 = load_records(split_records(), tmpdir, 'pf_split')
    base.run_pf(ss1)
    pf0, pf1 = base.pf_results(ss0), base.pf_results(ss1)
    base.check_pf(pf0)  # the unsplit case reproduces the published power flow
    dv = max(abs(pf1['bus'][b]['v_pu'] - pf0['bus'][b]['v_pu']) for b in pf0['bus'])
    da = max(abs(pf1['bus'][b]['angle_deg'] - pf0['bus'][b]['angle_deg']) for b in pf0['bus'])
    dq = max(abs(pf1['units'][g]['Q_Mvar'] - pf0['units'][g]['Q_Mvar']) for g in pf0['units'])
    dp = max(abs(pf1['units'][g]['P_MW'] - pf0['units'][g]['P_MW']) for g in pf0['units'])
    assert dv < 1e-3 and da < 0.1 and dp < 0.1 and dq < 0.5, (dv, da, dp, dq)
    return pf1, dict(max_abs_dv_pu=dv, max_abs_dangle_deg=da, max_abs_dP_MW=dp,
                     max_abs_dQ_Mvar=dq)


def main():
    andes.config_logger(stream_level=40)
    t_all = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix='andes_cct_') as tmpdir:
        pf, dpf = powerflow_change(tmpdir)
        print('power flow change vs unsplit:', dpf, flush=True)
        print('no reclosing:', flush=True)
        nr = study(D_NO_RECLOSE, False, tmpdir)
        print('  CCT bracket', nr['cct_s'], 'pole-slip bracket', nr['cct_pole_slip_s'], flush=True)
        print(f'reclosing both halves {RECLOSE_DELAY} s after clearing:', flush=True)
        rc = study(D_RECLOSE, True, tmpdir)
        print('  CCT bracket', rc['cct_s'], 'pole-slip bracket', rc['cct_pole_slip_s'], flush=True)
    out = dict(
        description=('ANDES phasor-domain reference: critical clearing time of a '
                     'three-phase-to-ground fault at the middle of line 5-7 (new bus 10) '
                     'of the IEEE 9-bus case of make_andes_ieee9.py, cleared at 1.0 + D '
                     'by tripping both line halves; see make_andes_cct.py docstring'),
        andes_version=andes.__version__, python=sys.version.split()[0],
        script='make_andes_cct.py', base_case_script='make_andes_ieee9.py',
        network=dict(mid_bus=MID_BUS, mid_bus_kV=230.0, replaced_line='5-7',
                     line_5_7_total=dict(r_pu=0.032, x_pu=0.161, b_pu=0.306),
                     halves={h: dict(r_pu=0.016, x_pu=0.0805, b_total_pu=0.153)
                             for h in HALVES},
                     note='two pi sections in cascade, pu on 100 MVA'),
        fault=dict(bus=MID_BUS, type='three-phase-to-ground (ANDES Fault)',
                   t_on_s=T_FAULT, rf_ohm=RF_OHM, rf_pu=RF_PU, xf_pu=XF_PU,
                   z_base_ohm=Z_BASE_230,
                   clearing=('at 1.0 + D: Fault.tc and Toggle of both line halves at '
                             'the same instant (all phases simultaneously)'),
                   emt_caveat=('EMT breaker poles open at current zeros up to half a cycle '
                               '(8.3 ms) later; ANDES cannot represent this, so the EMT '
                               'bracket may shift by a few ms')),
        integration=dict(method='trapezoid', h_s=base.H_STEP, fixed_step=True, tf_s=T_END,
                         newton_tol=base.CONFIG['TDS']['tol'],
                         newton_max_iter=TDS_MAX_ITER, honest_newton=1, criteria=0,
                         newton_start_after_events='exact linear network solution (TDS.callpert)',
                         event_substeps_s=1e-4,
                         half_step_check=('both bracket ends re-run with h/2 = 1/1200 s; '
                                          'same classification asserted')),
        stability_criterion=('lost_synchronism = max over t in [0, 5] s of the largest '
                             'rotor-angle difference between any two machines > 180 deg '
                             '(cct_s); pole_slip = the same > 360 deg (cct_pole_slip_s)'),
        coi_definition='60 * sum(H_i w_i) / sum(H_i), all three machines, at t = 5 s',
        powerflow_split_case=pf,
        powerflow_change_vs_unsplit=dpf,
        no_reclose=nr,
        reclose_0p5s=dict(rc, reclose_delay_after_clearing_s=RECLOSE_DELAY),
        total_wall_time_s=time.perf_counter() - t_all)
    with open(os.path.join(HERE, 'andes_cct.json'), 'w') as fh:
        json.dump(out, fh, indent=2, sort_keys=True)
        fh.write('\n')
    print(f'total {out["total_wall_time_s"]:.1f} s')


if __name__ == '__main__':
    main()
