"""Multirate: units in a substep ``h_s = h / k``, the rest of the network at ``h``.

The paper runs its converters as RTDS does: the bridges, their filters and the
transformer windings they feed in a substep of microseconds, the grid at the main
step, joined by substep interface transformers. zigrid does the same:

- **What runs in the substep.** Each unit named in ``simulation.substep.units``: its
  bridge branch (the converter's EMF behind R_f + L_f), its filter capacitor, and
  the substep end of its step-up transformer, all at the unit's bus node per phase.
  The transformer is the interface (network/interface.py): its leakage inductance as
  a travelling-wave link whose travel time is one main step. The link has no matrix
  entry between its ends, so the substep's nodes are blocks of their own
  (network/factor.py factorises the two rates apart) and their branches rows of their
  own, after the main network's (network/merge.py).
- **One time loop.** The main step from ``t`` to ``t + h`` (solver/kernel.py
  ``advance``) first calls its substep stage (``kernel._substep``), which takes the k
  substeps from ``t`` to ``t + h`` with the same stages the main step uses (the
  inverters' converter and control, the solve, the update of the branches, the
  link's history), then takes its own step. Neither waits for the other within a
  step: the substep end of the link needs the main end's values one main step back
  (known: up to ``t``), the main end the substep end's (known). After a switching
  the main step is damped (two backward-Euler half steps); the substep's first step
  of it is damped too.
- **A step of another length** (an event off the step grid) is k substeps of its
  k-th part (simulation.py refactorises both rates).
- **Outputs** are recorded at the main step from the same node voltages and branch
  rows; the substep writes its rows every substep, so they are its own at the
  recorded step's end. A capture (the harmonic window) of a substep unit's channels
  is taken at every substep.

Here: ``Substep``, the stage's arrays; ``Link``, the interface links' two ring
buffers (the main end's values at its steps, the substep end's at its substeps,
each with their times), and the links' compiled stages.
"""

from __future__ import annotations

from collections import namedtuple

from zigrid_cli._numba import jit_inline
from zigrid_cli.solver.ring import ring_at, ring_push

#: Substep interface links, L phases (network/interface.py). node: 2L nodes (2j the
#: substep end k, 2j+1 the main end m); wk, wm: the port weights; y: 1/(Z_c + R/4);
#: q: (Z_c - R/4)/(Z_c + R/4); tau: travel time (s). Ring of the main end: bm (Sm,)
#: times, am (Sm, 2L) per phase j the port voltage w_m v_m and current i_mk at columns
#: 2j, 2j+1, hm[0] the newest slot, hm[1] slots overwritten while still needed; the
#: substep end's likewise (bs, as_, hs; values w_k v_k, i_km). Cursors (one entry: every
#: link has the same travel time) of the newest slot at or before t - tau: cmm (the main
#: end reading its own ring), cms (the main end reading the substep's), css, csm. ih: the
#: history sources of the last injection (2j: I_k, 2j+1: I_m). vint: per phase, the
#: integral of the substep end's port voltage since the last main step (the bus
#: measurements' running integrals, link_integrals).
Link = namedtuple("Link", "node wk wm y q tau bm am hm bs as_ hs cmm cms css csm ih vint")
#: The substep: k[0] substeps per main step; br: the substep's rows (a Branches of the
#: rows [n_main, n_comp), a view of the main one's d); sol: the solve of its blocks
#: (its own right-hand side, the main one's node voltages); d, f: every row and its
#: from node (the inverters' rows are numbered in the whole d); cap: the capture of its
#: channels (kernel.Capture, at every substep).
Substep = namedtuple("Substep", "k br sol link d f cap")

#: (No step-state declaration: the small-signal analysis refuses a run with a substep.)


@jit_inline
def _link_source(y, q, vs, is_, vo, io):
    """The history source I of an end from the far end's (vo, io) and its own (vs, is_)
    port values one travel time back (network/interface.py)."""
    a = 0.5 * (1.0 + q)
    b = 0.5 * (1.0 - q)
    return -(a * (y * vo + q * io) + b * (y * vs + q * is_))


@jit_inline
def _inject(t_b, ln, rhs, own_t, own, own_head, own_cur, far_t, far, far_head, far_cur, side, w):
    """One end's history sources at ``t_b`` (``side`` 0: the substep end k, 1: the main
    end m) into ``rhs``: its own and the far end's port values one travel time back.
    Every link has the same travel time (the main step), so each ring is looked up
    once for all of them."""
    target = t_b - ln.tau[0]
    c0, c1, wo = ring_at(target, own_t, own_head[0], own_cur[0])
    own_cur[0] = c0
    f0, f1, wf = ring_at(target, far_t, far_head[0], far_cur[0])
    far_cur[0] = f0
    for j in range(ln.y.size):
        q = 2 * j
        vs = own[c0, q]
        is_ = own[c0, q + 1]
        if wo > 0.0:  # (on a stored step, as the end's own past is: nothing to interpolate)
            vs += wo * (own[c1, q] - vs)
            is_ += wo * (own[c1, q + 1] - is_)
        vo = far[f0, q]
        io = far[f0, q + 1]
        if wf > 0.0:
            vo += wf * (far[f1, q] - vo)
            io += wf * (far[f1, q + 1] - io)
        src = _link_source(ln.y[j], ln.q[j], vs, is_, vo, io)
        ln.ih[q + side] = src
        rhs[ln.node[q + side]] -= w[j] * src


@jit_inline
def link_inject_main(t_b, ln, rhs):
    """The main ends' history sources at ``t_b`` into the main right-hand side."""
    _inject(t_b, ln, rhs, ln.bm, ln.am, ln.hm, ln.cmm, ln.bs, ln.as_, ln.hs, ln.cms, 1, ln.wm)


@jit_inline
def link_inject_sub(t_b, ln, rhs):
    """The substep ends' history sources at ``t_b`` into the substep's right-hand side."""
    _inject(t_b, ln, rhs, ln.bs, ln.as_, ln.hs, ln.css, ln.bm, ln.am, ln.hm, ln.csm, 0, ln.wk)


@jit_inline
def _store(t_b, bt, buf, head, c1, c2, node, w, y, ih, side, v):
    """The solved step's port values of one end (``side`` 0: k, 1: m) into the next
    slot of its ring."""
    ns = bt.size
    hd = ring_push(t_b, bt, head)
    for c in (c1, c2):
        if c[0] == hd:  # the ring is too short: history lost (simulation.py stops the run)
            c[0] = hd + 1 if hd + 1 < ns else 0
            head[1] += 1
    for j in range(y.size):
        vp = w[j] * v[node[2 * j + side]]
        buf[hd, 2 * j] = vp
        buf[hd, 2 * j + 1] = y[j] * vp + ih[2 * j + side]


@jit_inline
def link_store_main(t_b, ln, v):
    _store(t_b, ln.bm, ln.am, ln.hm, ln.cmm, ln.csm, ln.node, ln.wm, ln.y, ln.ih, 1, v)


@jit_inline
def link_store_sub(t_b, ln, v):
    hp = ln.hs[0]
    h = t_b - ln.bs[hp]  # this substep's length (the slot before it is the newest yet)
    _store(t_b, ln.bs, ln.as_, ln.hs, ln.css, ln.cms, ln.node, ln.wk, ln.y, ln.ih, 0, v)
    hd = ln.hs[0]
    for j in range(ln.y.size):
        ln.vint[j] += h * ln.as_[hd, 2 * j]


@jit_inline
def link_integrals(t_start, t_end, ln, v, acc):
    """The substep nodes' share of the bus nodes' running integrals (kernel.Record's vi)
    over the main step just taken: the main loop adds ``h v`` at the step's end for every
    bus node; at a substep node that is replaced by the integral over the substeps that
    its link end summed as it stored them (its port voltage over its weight)."""
    h = t_end - t_start
    for j in range(ln.y.size):
        node = ln.node[2 * j]
        acc[node] += ln.vint[j] / ln.wk[j] - h * v[node]
        ln.vint[j] = 0.0
