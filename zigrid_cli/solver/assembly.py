"""The network stage of a run: a built :class:`Network` made into the kernel's
branch arrays, once, before any unit is packed.

A study goes down once: grid -> network (solver/grid_network.py) -> this stage
(:func:`assemble`: parallel branches merged and machines folded with their step-up
transformers, network/merge.py; the companion coefficients at the step; the
Bergeron lines' ring buffers and the angle followers; the discrete periodic steady
state, network/phasor.py, and every branch state from it) -> the units packed and
initialised from that steady state (solver/simulation.py) -> the time loop. What
the units need of the network is said before it is assembled, as data: the
branches to keep apart (a cascaded inverter's filter capacitor, recorded branches)
and the machine branches that may be folded; the network is not revisited from
the units' side.

Numerical choices made here:

- Companion coefficients: trapezoidal rule (Dommel) at the step ``dt``
  (network/companion.py); switches open at the start have zero rows.
- Bergeron lines: ring buffers of ``2 ceil(tau_max/dt) + RING_MARGIN`` steps,
  allocated here once; a steady start fills them with the periodic steady state's
  past (the discrete two-port of each line, network/bergeron.py).
- Steady start: the discrete periodic steady state at the rated frequency, so a
  run with no event is flat from the first step (network/phasor.py).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from zigrid_cli.errors import InputError, SimulationError
from zigrid_cli.network import columns as C
from zigrid_cli.network.builder import Network
from zigrid_cli.network.companion import KIND_L, coefficients
from zigrid_cli.network.follower import M_RS, MOTOR_ON, N_Z, N_ZS, ZIP_ON, Followers
from zigrid_cli.network.merge import MergePlan, plan_merge
from zigrid_cli.network.phasor import SteadyState, steady_state
from zigrid_cli.solver import kernel as K
from zigrid_cli.solver import substep as SS

#: Ring-buffer slots of the Bergeron lines beyond 2 tau/dt: room for the extra
#: stored steps (shortened steps, half steps after a switching) within one travel
#: time; about 30 switchings within one travel time would be needed to exhaust it.
RING_MARGIN = 64


@dataclass
class Assembly:
    """The kernel's network arrays at the start of a run (step ``dt``, s)."""

    net: Network
    dt: float
    omega: float
    #: nominal companion coefficients of the original branches at ``dt`` (every switch closed)
    nominal: np.ndarray
    plan: MergePlan
    br: K.Branches
    emf: K.Emfs
    sw: K.Switches
    tw: K.Travelling | None  # None without Bergeron lines: the loop is compiled without their stage
    fl: Followers | None  # None without angle followers
    v: np.ndarray  # node voltages at t = 0, per unit (the last entry is ground)
    steady: SteadyState | None  # None for a de-energised start
    #: the substep's rows (a Branches over rows [plan.n_main, n_comp) of ``br.d``) and its
    #: interface links, None in a single-rate run (solver/substep.py)
    sub_br: K.Branches | None = None
    link: SS.Link | None = None


@dataclass(frozen=True)
class SubstepPlan:
    """What runs in the substep: ``k`` substeps per main step, the original branches
    and the nodes of the substep (solver/substep.py)."""

    k: int
    branches: frozenset[int]
    nodes: np.ndarray

    @staticmethod
    def of(net: Network, k: int, nodes: Iterable[int]) -> "SubstepPlan":
        """The substep of the units at ``nodes``: every branch with a terminal there;
        none may have one elsewhere but ground (the interface links join the rates)."""
        ns = {int(n) for n in nodes}
        third = net.x if net.x.size else np.full(net.n_branches, -1, np.int64)
        br = set()
        for b in range(net.n_branches):
            ends = {int(net.f[b]), int(net.t[b]), int(third[b])} - {-1}
            if ends & ns:
                if not ends <= ns:
                    raise SimulationError(f"branch {net.branch_names[b]} joins a substep node to the main network: "
                                          "only the interface links may")
                br.add(b)
        return SubstepPlan(int(k), frozenset(br), np.array(sorted(ns), np.int64))


def step_coefficients(net: Network, dt: float, sub: SubstepPlan | None) -> np.ndarray:
    """The nominal companion rows at ``dt``, the substep's branches at ``dt / k``."""
    coef = coefficients(net.kind, net.r, net.l, net.c, dt)
    if sub is not None and sub.branches:
        rows = np.array(sorted(sub.branches), np.int64)
        coef[rows] = coefficients(net.kind, net.r, net.l, net.c, dt / sub.k)[rows]
    return coef


def assemble(net: Network, dt: float, *, keep_apart: Iterable[int] = (), fold: Sequence[Sequence[int]] = (),
             steady: bool = True, sub: SubstepPlan | None = None) -> Assembly:
    """``keep_apart``: original branches never merged with others; ``fold``: machine
    interface branches (a unit's phases a group) that may be folded with their bus's
    one series branch; ``steady``: start every branch at the discrete periodic
    steady state (False: de-energised); ``sub``: the substep, None for a single rate."""
    omega = 2 * math.pi * net.frequency_hz
    nominal = step_coefficients(net, dt, sub)
    coef = nominal.copy()
    coef[net.switch_branch[net.switch_closed0 == 0]] = 0.0
    n = net.n_nodes
    plan = plan_merge(net, nominal, set(keep_apart), ground=n, fold=fold,
                      sub=set(sub.branches) if sub is not None else None)
    cmap = plan.comp_of
    d = np.zeros((plan.n_comp, C.N_COL))
    d[:, [C.G, C.A_TR, C.B_TR, C.A_BE, C.B_BE]] = plan.coefficients(coef)
    d[:, C.WF], d[:, C.WT] = plan.wf, plan.wt
    sec = np.zeros((plan.n_fold, C.S_N_COL))
    sec[:, : C.S_N_COEF] = plan.section_coefficients(coef)
    nm = plan.n_main
    c3 = int(plan.classes[4])  # the rows with a third terminal (delta windings) come last
    br = K.Branches(d, plan.f[:nm], plan.t[:nm], plan.classes, sec, plan.fold_node.copy(), plan.x[c3:nm].copy(),
                    plan.wx[c3:nm].copy())
    sub_br = None
    if sub is not None:
        s3 = nm + int(plan.sub_classes[4])
        sub_br = K.Branches(d[nm:], plan.f[nm:], plan.t[nm:], plan.sub_classes, np.zeros((0, C.S_N_COL)),
                            np.zeros(0, np.int64), plan.x[s3:].copy(), plan.wx[s3:].copy())
    has = net.src >= 0
    sine = np.flatnonzero(has & ~np.isin(net.src, np.flatnonzero(net.emf_driven)))
    phasors = net.emf[net.src[sine]]
    emf = K.Emfs(cmap[sine], phasors.real.copy(), phasors.imag.copy())
    allsrc = np.flatnonzero(has)
    d[cmap[allsrc], C.E] = net.emf[net.src[allsrc]].real  # e at t = 0
    ns = net.switch_branch.size
    sw = K.Switches(cmap[net.switch_branch], np.zeros(ns, np.int64), np.zeros(ns), np.zeros(ns, np.int64))
    v = np.zeros(n + 1)
    tw = _travelling(net, dt)
    fl = _followers(net, cmap)
    link = _links(net, dt, sub) if sub is not None else None
    ss = None
    if steady:
        if omega == 0.0 and np.any(net.kind == KIND_L):
            raise SimulationError("a steady start needs a frequency > 0 (a DC network with inductors has no steady state to start from)")
        branch_dt = None
        if sub is not None:
            branch_dt = np.full(net.n_branches, float(dt))
            branch_dt[sorted(sub.branches)] = dt / sub.k
        ss = steady_state(net, coef, omega, dt, branch_dt)
        d[:, C.I] = plan.sum_current(ss.i.real)
        d[:, C.U] = plan.element_voltage(ss.u.real)
        sec[:, C.S_UT] = plan.partner_voltage(ss.u.real)
        v[:n] = ss.v.real
        if fl is not None:  # the angle each follower holds: its bus voltage's in this steady state
            a = np.exp(2j * np.pi / 3)
            for j, x in enumerate(net.followers):
                va, vb, vc = (ss.v[k] for k in x.nodes)
                fl.theta0[j] = np.angle((2.0 / 3.0) * (va + a * vb + a * a * vc))
                if not x.motor:  # a ZIP load's filtered |v| (positive sequence); a motor's E' is its own
                    fl.zs[j, 0] = abs((va + a * vb + a * a * vc) / 3.0)
        if tw is not None:  # the lines' past: the periodic steady state at t = n dt, n <= 0
            S = tw.bt.size
            zn = np.exp(1j * omega * dt * (np.arange(S) - (S - 1)))
            for j, line in enumerate(net.travelling):
                cols = (ss.v[line.k], ss.tw_i[j, 0], ss.v[line.m], ss.tw_i[j, 1])
                for q, x in enumerate(cols):
                    tw.buf[:, 4 * j + q] = (x * zn).real
        if link is not None:  # the links' past: each end's port values at its own steps
            for bt, buf, h, side, w in ((link.bm, link.am, dt, 1, link.wm), (link.bs, link.as_, dt / sub.k, 0, link.wk)):
                S = bt.size
                zn = np.exp(1j * omega * h * (np.arange(S) - (S - 1)))
                for j, ln in enumerate(net.interfaces):
                    node = ln.m if side else ln.k
                    buf[:, 2 * j] = (w[j] * ss.v[node] * zn).real
                    buf[:, 2 * j + 1] = (ss.link_i[j, side] * zn).real
    return Assembly(net, float(dt), omega, nominal, plan, br, emf, sw, tw, fl, v, ss, sub_br, link)


def _links(net: Network, dt: float, sub: SubstepPlan) -> SS.Link:
    """The interface links' kernel data: each end's ring buffer of its port values,
    ``2 + RING_MARGIN`` main steps and ``2 k + RING_MARGIN`` substeps (one travel time
    of each, and the extra slots of shortened and half steps)."""
    links = net.interfaces
    if not links:
        raise SimulationError("a substep without interface links")
    for ln in links:
        if not math.isclose(ln.tau, dt, rel_tol=1e-12):
            raise SimulationError(f"{ln.name}: the interface's travel time {ln.tau:g} s is not the main step {dt:g} s")
    L = len(links)
    node = np.array([[ln.k, ln.m] for ln in links], dtype=np.int64).ravel()
    y = np.array([1.0 / (ln.zc + ln.r / 4) for ln in links])
    q = np.array([(ln.zc - ln.r / 4) / (ln.zc + ln.r / 4) for ln in links])
    sm, ss_ = 2 + RING_MARGIN, 2 * sub.k + RING_MARGIN
    bm = (np.arange(sm) - (sm - 1)) * dt
    bs = (np.arange(ss_) - (ss_ - 1)) * (dt / sub.k)
    # every cursor starts at the slot of t = -tau, at or before its first look (one reads a
    # ring first only after the other end has stored into it: not at the slot written next)
    cm = lambda: np.full(1, sm - 2, np.int64)  # noqa: E731
    cs = lambda: np.full(1, ss_ - 1 - sub.k, np.int64)  # noqa: E731
    return SS.Link(node, np.array([ln.wk for ln in links]), np.array([ln.wm for ln in links]), y, q,
                   np.array([ln.tau for ln in links]), bm, np.zeros((sm, 2 * L)), np.array([sm - 1, 0], np.int64),
                   bs, np.zeros((ss_, 2 * L)), np.array([ss_ - 1, 0], np.int64), cm(), cs(), cs(), cm(),
                   np.zeros(2 * L), np.zeros(L))


def _followers(net: Network, cmap: np.ndarray) -> Followers | None:
    """The EMFs that follow a bus voltage's angle (None without any)."""
    fs = net.followers
    if not fs:
        return None
    branch_of = {int(s): b for b, s in enumerate(net.src) if s >= 0}
    br = np.array([[cmap[branch_of[s]] for s in x.src] for x in fs], dtype=np.int64)
    node = np.array([list(x.nodes) for x in fs], dtype=np.int64)
    E = np.array([[x.emf.real, x.emf.imag] for x in fs])
    Z = np.zeros((len(fs), N_Z))
    zs = np.zeros((len(fs), N_ZS))
    for j, x in enumerate(fs):
        if x.zip:
            Z[j, 0] = ZIP_ON
            Z[j, 1:1 + len(x.zip)] = x.zip
        elif x.motor:
            Z[j, 0] = MOTOR_ON
            Z[j, M_RS:M_RS + len(x.motor)] = x.motor
            zs[j] = (x.emf.real, x.emf.imag, x.motor_s0, x.motor_e1.real, x.motor_e1.imag)  # EMFs and slip at the start
    return Followers(br, node, E, np.array([x.v_angle_rad for x in fs]), np.array([1.0 / x.t_follow_s for x in fs]),
                     np.zeros(len(fs)), Z, zs)


def _travelling(net: Network, dt: float) -> K.Travelling | None:
    """The Bergeron lines' kernel data (None without any). A line shorter than one
    step is bad input."""
    tws = net.travelling
    if not tws:
        return None
    for tw in tws:
        if tw.tau < dt * (1 - 1e-12):
            raise InputError(
                f"line {tw.line or tw.name}: the Bergeron model needs a travel time of at least one step, "
                f"tau = {tw.tau * 1e6:.4g} us < dt = {dt * 1e6:.4g} us: use model: pi for this line "
                f"or dt <= {tw.tau:.4g} s", field=tw.field or None)
    S = 2 * int(math.ceil(max(tw.tau for tw in tws) / dt)) + RING_MARGIN
    L = len(tws)
    node = np.array([[tw.k, tw.m] for tw in tws], dtype=np.int64).ravel()
    y = np.array([1.0 / (tw.zc + tw.r / 4) for tw in tws])
    hh = np.array([(tw.zc - tw.r / 4) / (tw.zc + tw.r / 4) for tw in tws])
    tau = np.array([tw.tau for tw in tws])
    # slot s holds step n = s - (S - 1) (time n dt); the newest is the last slot,
    # so the oldest (where every cursor starts) is slot 0
    bt = (np.arange(S) - (S - 1)) * dt
    # head[0]: the newest slot; head[1]: how often a slot still needed was overwritten
    return K.Travelling(node, y, hh, tau, bt, np.zeros((S, 4 * L)), np.array([S - 1, 0], np.int64),
                        np.zeros(L, np.int64), np.zeros(2 * L))
