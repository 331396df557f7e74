"""The compiled EMT time loop.

One step from ``t_a`` to ``t_b = t_a + h``, for every primitive branch and in this
order (Dommel's method, see :mod:`zigrid_cli.network.companion`), written once in
the loop of :func:`advance`::

    1. sources     e = Re(E exp(j w t_b));  rhs += w g e          (EMFs at the new time;
                   the units write theirs: machines, inverters (their converter stage),
                   and the angle followers theirs, network/follower.py)
    2. solve       v = G^-1 rhs, block by block                 (precomputed inverses)
    3. update      u = w_f v_f + w_t v_t - e,   i = g u + h;  the units correct their states
    4. history     h' = a i + b u for the next step, rhs = -sum w h'   (same pass as 3)

A machine folded with its step-up transformer (network/merge.py) is one shunt row
at the far bus; its update (3) also recovers the voltage of the unit's bus, which
the solve does not see, before the units read it.

Bergeron lines (``tw``, when the run has any) add their history sources to rhs
just before the solve, from their ring buffers, and store the solved step's end
voltages and currents just after it (network/bergeron.py).

and then, in :func:`advance` once per step:

    5. switches    a pole ordered open whose current crossed zero -> stop the block
    6. record      every ``rec.every`` steps: node voltages, chosen branch currents, unit states

After a topology change the next step is taken as two backward-Euler half steps
(critical damping adjustment): same ``g``, different history coefficients, so the
trapezoidal rule's undamped oscillation after a current chop never starts. The
rule in use sits in fixed columns of the branch rows (network/columns.py), copied
in when the rule changes: loops that index constant columns are what LLVM
optimises best (docs/benchmarks.md for the measurement). An EMF given as an exact integral over the step needs to know
which rule made the history it starts from (see ``inverters/converter``).

Python calls :func:`advance` for a block of steps (to the next event, output flush
or progress tick); nothing in here allocates or calls back into Python. The
blocks of arrays are named tuples; a family's stages take its tuple as one argument
(the kernels are compiled without numba's reference counting, ``_numba.py``, so
taking an array out of a tuple inside the step costs nothing). The branch data is
one row per branch (network/columns.py).

Optional families are arguments that may be None (``un``, ``iv``: the synchronous
units and the inverters, None when the run has none; ``casc``: the cascaded inner
control; ``conv``: the general converter stage, see ``inverters/kernel.py``):
numba then compiles a loop without their code, which keeps the common cases fast
and compiles only what the run uses (the stages of each family are compiled and
cached once, and shared by the loop's variants: see ``_numba.py``).
"""

from __future__ import annotations

from collections import namedtuple

import numpy as np

from zigrid_cli._numba import jit, jit_call, jit_inline
from zigrid_cli.inverters.kernel import inverters_correct, inverters_predict
from zigrid_cli.machines.kernel import units_correct, units_predict
from zigrid_cli.network.columns import (
    A, A_BE, A_TR, B, B_BE, B_TR, E, G, H, I, S_AM, S_AM_BE, S_AM_TR, S_AT, S_AT_BE, S_AT_TR, S_BM, S_BM_BE, S_BM_TR,
    S_BT, S_BT_BE, S_BT_TR, S_HM, S_HT, S_RM, S_RT, S_UT, U, WF, WT,
)
from zigrid_cli.network.follower import followers_emf, followers_track
from zigrid_cli.solver.ring import ring_at, ring_push
from zigrid_cli.solver.substep import (
    link_inject_main, link_inject_sub, link_integrals, link_store_main, link_store_sub,
)

#: d: the branch rows (columns in network.columns); f, t: nodes, ground mapped to the extra node ``n`` (whose voltage stays 0), so the
#: loops need no test for ground; cls: boundaries of the branch classes (see
#: network.merge.MergePlan.classes); s: the section rows of the folded branches
#: (the first cls[0] rows of d; columns ``S_*``), sn: the bus node of each, which
#: the solve does not see and the update writes; xn, xw: the third terminal and its
#: weight of each row from cls[4] on (delta windings), empty without them.
Branches = namedtuple("Branches", "d f t cls s sn xn xw")
#: Sinusoidal EMFs: branch index and phasor parts, e(t) = ec cos(w t) - es sin(w t).
Emfs = namedtuple("Emfs", "branch ec es")
#: Switch poles. branch: the branch index; pending: 1 while an open-at-current-zero
#: order waits; i_last: current at the previous step; fired: set when a pole must open.
Switches = namedtuple("Switches", "branch pending i_last fired")
#: Block inverses (see network.factor.Factor); rhs and v have n + 1 entries
#: (ground last); buf: work.
Solve = namedtuple("Solve", "size inv_ptr inv set_ptr node_ptr nodes rhs v buf sparse perm_ptr perm_r perm_c "
                   "row_ptr l_ptr l_idx l_val u_ptr u_idx u_val u_dinv")
#: Recorder: every-th step, rows of node voltages, chosen branch currents, the
#: states (ux) and algebraic values (ua) of the synchronous units and those (ix,
#: ia) of the inverter units, and the followers' states (fz: network/follower.py's zs,
#: the motors' EMFs and slips); vi: the running integrals of the bus nodes' voltages
#: (``advance``'s ``acc``: the first acc.size nodes), each step's end value times its
#: length, from which the box means between recorded rows come (Simulation.bus_v_mean:
#: the bus measurements, free of what the output rate would alias); no columns in a run
#: without them.
Record = namedtuple("Record", "every t v i branches ux ua ix ia fz row vi")
#: Capture: every step from time t_from[0] on (until its rows are full), the voltages
#: of chosen nodes, the currents of chosen branches and the EMFs of others (each
#: step's, as the step saw it), at full rate (the window the harmonic metrics are
#: computed over).
Capture = namedtuple("Capture", "t_from t x nodes branches emfs row")
#: Bergeron line phases (network/bergeron.py), L of them. node: the 2L end nodes
#: (2j: end k, 2j+1: end m of phase j); y: 1/(Z_c + R/4); hh: h; tau: travel time
#: (s); ring buffer of S stored steps: bt (S,) their times, buf (S, 4L) per step
#: and phase j the values v_k, i_km, v_m, i_mk at columns 4j..4j+3; head[0]: slot of
#: the newest step, head[1]: slots overwritten while still needed; cur: per phase, the slot of the newest stored step at or
#: before t - tau; ih: the history sources I_k of the step (2L).
Travelling = namedtuple("Travelling", "node y hh tau bt buf head cur ih")

STATUS_DONE, STATUS_SWITCH, STATUS_DIVERGED = 0, 1, 2

#: What carries from one step to the next, which analysis/floquet.py linearises the step map
#: over: per named-tuple field, None (every entry) or the columns of its last axis. Of the
#: branch rows: the EMF, current, voltage and history (the coefficients and weights are data);
#: of the folded rows' sections: their voltage and histories; of the solve: its right-hand
#: side and node voltages. Entries that a step overwrites before it reads them are found as
#: such by the analysis (a zero column), so the declaration may be generous, never short.
BRANCH_STEP_STATE = {"d": (E, I, U, H), "s": (S_UT, S_HT, S_HM)}
SOLVE_STEP_STATE = {"rhs": None, "v": None}


@jit_inline
def _row_sums3(a, b, val, idx, buf, y0, r):
    """Row ``r`` of three interleaved sets minus the factor's entries ``a .. b-1`` times
    the rows they name, each set's sum in the entries' order (``_solve_lu``)."""
    x0 = buf[r]
    x1 = buf[r + 1]
    x2 = buf[r + 2]
    for k in range(a, b):
        w = val[k]
        c = y0 + 3 * idx[k]
        x0 -= w * buf[c]
        x1 -= w * buf[c + 1]
        x2 -= w * buf[c + 2]
    return x0, x1, x2


@jit_inline
def _solve_lu(m, ns, s0, o, p, node_ptr, nodes, perm_r, perm_c, l_ptr, l_idx, l_val, u_ptr, u_idx, u_val, u_dinv,
              rhs, v, buf):
    # One sparse LU (network/factor.py) for the ns node sets that share it, their
    # right-hand sides interleaved (row i of set q at i ns + q): y = P_r b, forward
    # substitution with L (unit diagonal), back substitution with U, x = P_c y.
    # Every sum in a fixed order: bit for bit the same from run to run. Three sets
    # (the phases) are substituted together, each entry of L and U loaded once for
    # three independent sums (each in the same order as one set alone), not chains of
    # dependent multiply-subtracts one set after the other (docs/benchmarks.md).
    y0 = m * ns
    for q in range(ns):
        p0 = node_ptr[s0 + q]
        for i in range(m):
            buf[y0 + perm_r[o + i] * ns + q] = rhs[nodes[p0 + i]]
    if ns == 3:  # the three phases: one load of each factor entry, three independent sums
        for i in range(m):
            r = y0 + 3 * i
            x0, x1, x2 = _row_sums3(l_ptr[p + i], l_ptr[p + i + 1], l_val, l_idx, buf, y0, r)
            buf[r] = x0
            buf[r + 1] = x1
            buf[r + 2] = x2
        for i in range(m - 1, -1, -1):
            r = y0 + 3 * i
            x0, x1, x2 = _row_sums3(u_ptr[p + i], u_ptr[p + i + 1], u_val, u_idx, buf, y0, r)
            dinv = u_dinv[o + i]
            buf[r] = x0 * dinv
            buf[r + 1] = x1 * dinv
            buf[r + 2] = x2 * dinv
        for q in range(3):
            p0 = node_ptr[s0 + q]
            for i in range(m):
                v[nodes[p0 + i]] = buf[y0 + perm_c[o + i] * 3 + q]
        return
    for i in range(m):
        a = l_ptr[p + i]
        b = l_ptr[p + i + 1]
        for q in range(ns):
            x = buf[y0 + i * ns + q]
            for k in range(a, b):
                x -= l_val[k] * buf[y0 + l_idx[k] * ns + q]
            buf[y0 + i * ns + q] = x
    for i in range(m - 1, -1, -1):
        a = u_ptr[p + i]
        b = u_ptr[p + i + 1]
        dinv = u_dinv[o + i]
        for q in range(ns):
            x = buf[y0 + i * ns + q]
            for k in range(a, b):
                x -= u_val[k] * buf[y0 + u_idx[k] * ns + q]
            buf[y0 + i * ns + q] = x * dinv
    for q in range(ns):
        p0 = node_ptr[s0 + q]
        for i in range(m):
            v[nodes[p0 + i]] = buf[y0 + perm_c[o + i] * ns + q]


#: blocks of up to this many nodes per phase are solved row by row with the phases
#: as lanes (``_solve_lanes``), larger ones column by column
LANES_MAX = 8
#: blocks of this many nodes or more take four columns a pass in the column loop
QUAD_MIN = 16


@jit_inline
def _solve_lanes(m, ld, off, s0, node_ptr, nodes, inv, rhs, v, buf):
    """The three phases of a small block (m <= LANES_MAX nodes each) that share one
    inverse: row by row, each row's three dot products side by side (and a fourth of
    zeros), so that one product and one sum of four lanes serve every phase and the sums
    stay in registers. Each output is the sum over j = 0 .. m-1 of inv[r, j] b[j], from
    0.0, in that order, as in the column-by-column products: the same bits. Why: at
    six nodes (the folded 9-bus) the column loop's accumulators live in ``buf``, a
    load and a store per product, and its rows (eight, padded) are too few for the
    vectorised loop to pay; this wins up to eight nodes and loses beyond (each row's
    sum is one chain of m additions; docs/benchmarks.md). ``buf`` holds the
    right-hand sides interleaved by fours, then the spare lane's sum."""
    p0 = np.uint64(node_ptr[s0])
    p1 = np.uint64(node_ptr[s0 + 1])
    p2 = np.uint64(node_ptr[s0 + 2])
    for j in range(m):
        jj = np.uint64(j)
        b4 = np.uint64(4 * j)
        buf[b4] = rhs[np.uint64(nodes[p0 + jj])]
        buf[b4 + np.uint64(1)] = rhs[np.uint64(nodes[p1 + jj])]
        buf[b4 + np.uint64(2)] = rhs[np.uint64(nodes[p2 + jj])]
        buf[b4 + np.uint64(3)] = 0.0
    for r in range(m):
        a0 = 0.0
        a1 = 0.0
        a2 = 0.0
        a3 = 0.0
        for j in range(m):
            w = inv[np.uint64(off + j * ld + r)]
            b4 = np.uint64(4 * j)
            a0 += w * buf[b4]
            a1 += w * buf[b4 + np.uint64(1)]
            a2 += w * buf[b4 + np.uint64(2)]
            a3 += w * buf[b4 + np.uint64(3)]
        rr = np.uint64(r)
        v[np.uint64(nodes[p0 + rr])] = a0
        v[np.uint64(nodes[p1 + rr])] = a1
        v[np.uint64(nodes[p2 + rr])] = a2
        # kept (a zero) so that the four sums stay one operation of four lanes
        buf[np.uint64(4 * m)] = a3


@jit_inline
def _columns4(m, ld, off, inv, buf, acc, a1, a2):
    """The column loop of three phases four columns a pass (each accumulator read and
    written once for four products, added in the order of the columns: the same bits
    as one at a time); returns the first column left."""
    j0 = 0
    while j0 + 4 <= m:
        xa0 = buf[3 * j0]
        xb0 = buf[3 * j0 + 1]
        xc0 = buf[3 * j0 + 2]
        xa1 = buf[3 * j0 + 3]
        xb1 = buf[3 * j0 + 4]
        xc1 = buf[3 * j0 + 5]
        xa2 = buf[3 * j0 + 6]
        xb2 = buf[3 * j0 + 7]
        xc2 = buf[3 * j0 + 8]
        xa3 = buf[3 * j0 + 9]
        xb3 = buf[3 * j0 + 10]
        xc3 = buf[3 * j0 + 11]
        c0 = np.uint64(off + j0 * ld)
        c1 = c0 + np.uint64(ld)
        c2 = c1 + np.uint64(ld)
        c3 = c2 + np.uint64(ld)
        for rr in range(ld):
            r = np.uint64(rr)
            w0 = inv[c0 + r]
            w1 = inv[c1 + r]
            w2 = inv[c2 + r]
            w3 = inv[c3 + r]
            buf[acc + r] = (((buf[acc + r] + w0 * xa0) + w1 * xa1) + w2 * xa2) + w3 * xa3
            buf[a1 + r] = (((buf[a1 + r] + w0 * xb0) + w1 * xb1) + w2 * xb2) + w3 * xb3
            buf[a2 + r] = (((buf[a2 + r] + w0 * xc0) + w1 * xc1) + w2 * xc2) + w3 * xc3
        j0 += 4
    return j0


@jit_inline
def _columns1(j0, m, ld, off, inv, buf, acc, a1, a2):
    """The column loop of three phases from column ``j0``, one column a pass."""
    for j in range(j0, m):
        xa = buf[3 * j]
        xb = buf[3 * j + 1]
        xc = buf[3 * j + 2]
        col = np.uint64(off + j * ld)
        for rr in range(ld):
            r = np.uint64(rr)
            w = inv[col + r]
            buf[acc + r] += w * xa
            buf[a1 + r] += w * xb
            buf[a2 + r] += w * xc


@jit_inline
def _solve(size, inv_ptr, inv, set_ptr, node_ptr, nodes, rhs, v, buf, sparse, perm_ptr, perm_r, perm_c, row_ptr,
           l_ptr, l_idx, l_val, u_ptr, u_idx, u_val, u_dinv):
    # Products with each inverse, stored column-major with its leading dimension
    # padded to a multiple of 4 (network/factor.py). The right-hand sides of the node
    # sets that share an inverse (the phases) are gathered interleaved into ``buf``
    # first; the products are then taken column by column (x += inv[:, j] b[j], the
    # rows of a column contiguous), into accumulators after them in ``buf``. Each
    # output is the sum over j = 0 .. m-1 of inv[r, j] b[j], from 0.0, in that order:
    # bit for bit the row-by-row dot product. Column by column, the loop over the rows
    # is one LLVM vectorises (four rows per operation).
    for uu in range(size.size):
        m = size[uu]
        ld = (m + 3) // 4 * 4
        s0 = set_ptr[uu]
        ns = set_ptr[uu + 1] - s0
        off = inv_ptr[uu]
        if sparse[uu] != 0:
            _solve_lu(m, ns, s0, perm_ptr[uu], row_ptr[uu], node_ptr, nodes, perm_r, perm_c, l_ptr, l_idx, l_val,
                      u_ptr, u_idx, u_val, u_dinv, rhs, v, buf)
            continue
        if ns == 3 and m <= LANES_MAX:
            _solve_lanes(m, ld, off, s0, node_ptr, nodes, inv, rhs, v, buf)
            continue
        for q in range(ns):
            p0 = np.uint64(node_ptr[s0 + q])
            for j in range(m):
                buf[j * ns + q] = rhs[np.uint64(nodes[p0 + np.uint64(j)])]
        # unsigned indices: numba then does not test each for a negative index to
        # wrap around (that test on every load kept LLVM from vectorising)
        acc = np.uint64(m * ns)
        for r in range(ns * ld):
            buf[acc + np.uint64(r)] = 0.0
        if ns == 3:  # the three phases of a balanced network: one load of each column for all three
            a1 = acc + np.uint64(ld)
            a2 = acc + np.uint64(2 * ld)
            # from QUAD_MIN nodes, four columns a pass (``_columns4``), where it pays
            # (docs/benchmarks.md). Two call sites, so that the smaller blocks' loop
            # starts at a constant 0, which LLVM optimises better than a variable start
            if m >= QUAD_MIN:
                _columns1(_columns4(m, ld, off, inv, buf, acc, a1, a2), m, ld, off, inv, buf, acc, a1, a2)
            else:
                _columns1(0, m, ld, off, inv, buf, acc, a1, a2)
        else:
            for q in range(ns):
                aq = acc + np.uint64(q * ld)
                for j in range(m):
                    x = buf[j * ns + q]
                    col = np.uint64(off + j * ld)
                    for rr in range(ld):
                        r = np.uint64(rr)
                        buf[aq + r] += inv[col + r] * x
        for q in range(ns):
            p0 = np.uint64(node_ptr[s0 + q])
            aq = acc + np.uint64(q * ld)
            for r in range(m):
                v[np.uint64(nodes[p0 + np.uint64(r)])] = buf[aq + np.uint64(r)]


@jit_inline
def _use_rule(be, d, s, n):
    """Put the history coefficients of a rule in use: backward Euler (``be``) or
    trapezoidal, in the first ``n`` branch rows and the folded branches' section rows."""
    ca, cb = (A_BE, B_BE) if be else (A_TR, B_TR)
    for k in range(n):
        d[k, A] = d[k, ca]
        d[k, B] = d[k, cb]
    for k in range(s.shape[0]):
        s[k, S_AT] = s[k, S_AT_BE] if be else s[k, S_AT_TR]
        s[k, S_BT] = s[k, S_BT_BE] if be else s[k, S_BT_TR]
        s[k, S_AM] = s[k, S_AM_BE] if be else s[k, S_AM_TR]
        s[k, S_BM] = s[k, S_BM_BE] if be else s[k, S_BM_TR]


@jit_inline
def _history(f, t, d, s, rh, c3, xn, xw):
    """h = a i + b u for every branch (a folded one: from its sections), and its
    injection into ``rh`` (the rows from ``c3`` on also at their third terminal
    ``xn`` with weight ``xw``)."""
    for n in range(rh.size):
        rh[n] = 0.0
    for k in range(f.size):
        hk = d[k, A] * d[k, I] + d[k, B] * d[k, U]
        d[k, H] = hk
        rh[f[k]] -= d[k, WF] * hk
        rh[t[k]] -= d[k, WT] * hk
    for j in range(xn.size):
        rh[xn[j]] -= xw[j] * d[c3 + j, H]
    for k in range(s.shape[0]):  # folded rows (their A, B are zero): each section's own history
        ht = s[k, S_AT] * d[k, I] + s[k, S_BT] * s[k, S_UT]
        hm = s[k, S_AM] * d[k, I] + s[k, S_BM] * (d[k, U] - s[k, S_UT])
        s[k, S_HT] = ht
        s[k, S_HM] = hm
        hk = d[k, G] * (s[k, S_RT] * ht + s[k, S_RM] * hm)
        d[k, H] = hk
        rh[f[k]] -= d[k, WF] * hk


@jit_inline
def _sources(t_new, omega, eb, ec, es, f, t, d, rhs):
    """Add the sinusoidal EMFs' injections w g e at t_new to rhs (which holds the
    history part, written by the previous update)."""
    if eb.size == 0:
        return
    cw = np.cos(omega * t_new)
    sw = np.sin(omega * t_new)
    for j in range(eb.size):
        k = eb[j]
        ek = ec[j] * cw - es[j] * sw
        d[k, E] = ek
        rhs[f[k]] += d[k, WF] * d[k, G] * ek
        rhs[t[k]] += d[k, WT] * d[k, G] * ek


@jit_inline
def _update(cls, f, t, d, s, sn, xn, xw, v, rh):
    """u, i from the solved v; the next step's history h' = a i + b u and its
    injection ``rh`` in the same pass (``rh`` is the next step's
    right-hand side: the solve is done with it). One loop per branch class, each
    with only the operations its class needs. The indices are taken unsigned
    (``np.uint64``, the same values): numba then does not test each one for a
    negative index to wrap around."""
    cf, c0, c1, c2, c3 = cls[0], cls[1], cls[2], cls[3], cls[4]
    for n in range(rh.size):
        rh[n] = 0.0
    for kk in range(cf):  # folded: a machine (EMF behind R-L) behind its series branch
        k = np.uint64(kk)
        fk = np.uint64(f[k])
        wv = d[k, WF] * v[fk]
        uk = wv - d[k, E]
        ik = d[k, G] * uk + d[k, H]
        ut = (ik - s[k, S_HT]) * s[k, S_RT]  # the series section's voltage, far node to bus
        v[np.uint64(sn[k])] = wv - ut  # the bus the solve did not see
        ht = s[k, S_AT] * ik + s[k, S_BT] * ut
        hm = s[k, S_AM] * ik + s[k, S_BM] * (uk - ut)
        hk = d[k, G] * (s[k, S_RT] * ht + s[k, S_RM] * hm)
        d[k, U] = uk
        d[k, I] = ik
        d[k, H] = hk
        s[k, S_UT] = ut
        s[k, S_HT] = ht
        s[k, S_HM] = hm
        rh[fk] -= d[k, WF] * hk
    for kk in range(cf, c0):  # shunts with an EMF
        k = np.uint64(kk)
        fk = np.uint64(f[k])
        uk = v[fk] - d[k, E]
        ik = d[k, G] * uk + d[k, H]
        d[k, U] = uk
        d[k, I] = ik
        hk = d[k, A] * ik + d[k, B] * uk
        d[k, H] = hk
        rh[fk] -= hk
    for kk in range(c0, c1):  # shunts
        k = np.uint64(kk)
        fk = np.uint64(f[k])
        uk = v[fk]
        ik = d[k, G] * uk + d[k, H]
        d[k, U] = uk
        d[k, I] = ik
        hk = d[k, A] * ik + d[k, B] * uk
        d[k, H] = hk
        rh[fk] -= hk
    for kk in range(c1, c2):  # series, weights (1, -1)
        k = np.uint64(kk)
        fk = np.uint64(f[k])
        tk = np.uint64(t[k])
        uk = v[fk] - v[tk]
        ik = d[k, G] * uk + d[k, H]
        d[k, U] = uk
        d[k, I] = ik
        hk = d[k, A] * ik + d[k, B] * uk
        d[k, H] = hk
        rh[fk] -= hk
        rh[tk] += hk
    for kk in range(c2, c3):  # anything else with two terminals
        k = np.uint64(kk)
        fk = np.uint64(f[k])
        tk = np.uint64(t[k])
        uk = d[k, WF] * v[fk] + d[k, WT] * v[tk] - d[k, E]
        ik = d[k, G] * uk + d[k, H]
        d[k, U] = uk
        d[k, I] = ik
        hk = d[k, A] * ik + d[k, B] * uk
        d[k, H] = hk
        rh[fk] -= d[k, WF] * hk
        rh[tk] -= d[k, WT] * hk
    for j in range(xn.size):  # three terminals (delta windings; no EMF)
        k = np.uint64(c3 + j)
        fk = np.uint64(f[k])
        tk = np.uint64(t[k])
        xk = np.uint64(xn[j])
        uk = d[k, WF] * v[fk] + d[k, WT] * v[tk] + xw[j] * v[xk]
        ik = d[k, G] * uk + d[k, H]
        d[k, U] = uk
        d[k, I] = ik
        hk = d[k, A] * ik + d[k, B] * uk
        d[k, H] = hk
        rh[fk] -= d[k, WF] * hk
        rh[tk] -= d[k, WT] * hk
        rh[xk] -= xw[j] * hk


@jit_inline
def _tw_inject(t_b, node, y, hh, tau, bt, buf, head, cur, ih, rhs):
    """Bergeron lines: the history sources I_k(t_b) from the values at t_b - tau,
    linearly interpolated between the two stored steps around it, into ``rhs``."""
    hd = head[0]
    for j in range(y.size):
        c, nx, w = ring_at(t_b - tau[j], bt, hd, cur[j])
        cur[j] = c
        q = 4 * j
        vk = buf[c, q]
        ik = buf[c, q + 1]
        vm = buf[c, q + 2]
        im = buf[c, q + 3]
        if c != hd:
            vk += w * (buf[nx, q] - vk)
            ik += w * (buf[nx, q + 1] - ik)
            vm += w * (buf[nx, q + 2] - vm)
            im += w * (buf[nx, q + 3] - im)
        g = y[j]
        h = hh[j]
        a = 0.5 * (1.0 + h)
        b = 0.5 * (1.0 - h)
        wk = g * vk + h * ik  # the wave leaving end k at t_b - tau
        wm = g * vm + h * im
        hk = -(a * wm + b * wk)
        hm = -(a * wk + b * wm)
        ih[2 * j] = hk
        ih[2 * j + 1] = hm
        rhs[node[2 * j]] -= hk
        rhs[node[2 * j + 1]] -= hm


@jit_inline
def _tw_store(t_b, node, y, bt, buf, head, cur, ih, v):
    """Bergeron lines: store the solved step (end voltages and currents into the
    line, i = v/Z + I) in the next slot of the ring buffer."""
    ns = bt.size
    hd = ring_push(t_b, bt, head)
    for j in range(y.size):
        if cur[j] == hd:  # the buffer is too short: history lost (simulation.py stops the run)
            cur[j] = hd + 1 if hd + 1 < ns else 0
            head[1] += 1
        q = 4 * j
        vk = v[node[2 * j]]
        vm = v[node[2 * j + 1]]
        buf[hd, q] = vk
        buf[hd, q + 1] = y[j] * vk + ih[2 * j]
        buf[hd, q + 2] = vm
        buf[hd, q + 3] = y[j] * vm + ih[2 * j + 1]


@jit_inline
def _record_units(r, X, A, rx, ra):
    """Row ``r`` of the recorded states and algebraic values of a family of units."""
    for m in range(X.shape[0]):
        for c in range(X.shape[1]):
            rx[r, m, c] = X[m, c]
        for c in range(A.shape[1]):
            ra[r, m, c] = A[m, c]


@jit_inline
def _capture_row(t_b, cap, v, d):
    """A row of a capture (``Capture``) at ``t_b``, once its window has begun."""
    c_from, ct, cx, cnodes, cbranches, cemfs, crow = cap
    if t_b >= c_from[0] and crow[0] < ct.size:
        r = crow[0]
        ct[r] = t_b
        for q in range(cnodes.size):
            cx[r, q] = v[cnodes[q]]
        for q in range(cbranches.size):
            cx[r, cnodes.size + q] = d[cbranches[q], I]
        for q in range(cemfs.size):
            cx[r, cnodes.size + cbranches.size + q] = d[cemfs[q], E]
        crow[0] = r + 1


@jit_call
def _substep(t_start, t_end, damped, omega, sub, iv, casc, conv, v):
    """The substep's k steps from ``t_start`` to ``t_end`` (solver/substep.py): the
    same stages as a main step, on the substep's rows, solve and units, and the
    interface links' substep ends. In a damped main step (after a switching) its first
    substep is two backward-Euler half steps."""
    sb = sub.br
    d, f, t, cls, sec, sn, xn, xw = sb.d, sb.f, sb.t, sb.cls, sb.s, sb.sn, sb.xn, sb.xw
    (size, inv_ptr, inv, set_ptr, node_ptr, nodes, rhs, _v, buf, sparse, perm_ptr, perm_r, perm_c, row_ptr,
     l_ptr, l_idx, l_val, u_ptr, u_idx, u_val, u_dinv) = sub.sol
    k = sub.k[0]
    hs = (t_end - t_start) / k
    for j in range(k):
        ta0 = t_start + j * hs
        tb0 = t_end if j == k - 1 else t_start + (j + 1) * hs
        n_half = 1
        if damped and j == 0:
            n_half = 2
            _use_rule(True, d, sec, f.size)
            _history(f, t, d, sec, rhs, cls[4], xn, xw)
        hh = (tb0 - ta0) / n_half
        bh = B_BE if n_half == 2 else B_TR
        for q in range(n_half):
            last = q == n_half - 1
            t_a = ta0 if q == 0 else ta0 + hh
            t_b = tb0 if last else ta0 + hh
            if iv is not None:
                inverters_predict(t_a, t_b, hh, bh, omega, iv, sub.d, sub.f, rhs, casc, conv, 1)
            link_inject_sub(t_b, sub.link, rhs)
            _solve(size, inv_ptr, inv, set_ptr, node_ptr, nodes, rhs, v, buf, sparse, perm_ptr, perm_r, perm_c,
                   row_ptr, l_ptr, l_idx, l_val, u_ptr, u_idx, u_val, u_dinv)
            link_store_sub(t_b, sub.link, v)
            if n_half == 2 and last:
                _use_rule(False, d, sec, f.size)
            _update(cls, f, t, d, sec, sn, xn, xw, v, rhs)
            if iv is not None:
                inverters_correct(t_b, hh, omega, iv, sub.d, v, casc, conv, 1)
            _capture_row(t_b, sub.cap, v, sub.d)


@jit
def advance(t0, k0, n_steps, dt, omega, cda, vmax, br, emf, un, iv, sw, sol, rec, cap, casc, conv, tw, fl, sub, acc):
    """Take up to ``n_steps`` steps of ``dt`` from time ``t0`` (step count ``k0``, for
    the output decimation).

    Returns ``(steps_taken, status, cda_left)``; status is STATUS_DONE,
    STATUS_SWITCH (a pole must open: refactorise, then call again) or
    STATUS_DIVERGED (a node voltage beyond ``vmax`` or not finite).

    ``un``, ``iv``: the synchronous units and the inverters, or None when the run
    has none (their code is then not compiled); ``casc``: None, or the filter
    capacitors' branches of the inverters (n x 3) when one runs the cascaded inner
    control; ``conv``: None, or the converter stage's work array when a unit needs
    it (switching, sampled control, a DC link); ``tw``: None, or the Bergeron
    lines (``Travelling``); ``fl``: None, or the EMFs that follow a bus voltage's angle
    (network/follower.py); ``sub``: None, or the substep (solver/substep.py: its rows,
    solve and interface links), whose k steps each main step takes first; ``acc``: None,
    or the bus nodes' running integrals (``Record``'s vi; a run with a switching bridge,
    whose ripple the output rate would alias). All eight are direct arguments, so that
    numba prunes their code from the specialisation for None (see inverters/kernel.py):
    the integrals' loop, present, costs an averaged 9-bus step a fifth of its time
    (docs/benchmarks.md), which a run without switching does not need.
    """
    # unpacked once here (with reference counting, taking an array out of a tuple in
    # the loop cost an atomic pair per array per step; without it, as compiled now,
    # a field of ``un`` or ``iv`` is a plain load, so those stay tuples that may be None)
    d, f, t, cls, sec, sn, xn, xw = br
    eb, ec, es = emf
    (size, inv_ptr, inv, set_ptr, node_ptr, nodes, rhs, v, buf, sparse, perm_ptr, perm_r, perm_c, row_ptr,
     l_ptr, l_idx, l_val, u_ptr, u_idx, u_val, u_dinv) = sol
    sbr, pending, i_last, fired_flag = sw
    every, rt, rv, ri, rbranches, rux, rua, rix, ria, rfz, row, rvi = rec
    # Coefficients may have changed since the last call (a switching): history afresh.
    _use_rule(cda > 0, d, sec, f.size)
    _history(f, t, d, sec, rhs, cls[4], xn, xw)
    if sub is not None:  # the substep's rows: trapezoidal (its damping is its own, _substep)
        sb = sub.br
        _use_rule(False, sb.d, sb.s, sb.f.size)
        _history(sb.f, sb.t, sb.d, sb.s, sub.sol.rhs, sb.cls[4], sb.xn, sb.xw)
    n_nodes = v.size - 1
    for s in range(n_steps):
        t_start = t0 + s * dt
        t_end = t0 + (s + 1) * dt
        # One step, or after a topology change two backward-Euler half steps
        # (critical damping adjustment), the last of which leaves the trapezoidal
        # rule in use. The step is written once (one call site).
        damped = cda > 0
        n_sub = 1
        if damped:
            n_sub = 2
            cda -= 1
        h = dt / n_sub
        t_mid = t0 + (s + 0.5) * dt
        if sub is not None:  # the substep's k steps over this step first (solver/substep.py)
            _substep(t_start, t_end, damped, omega, sub, iv, casc, conv, v)
        for q in range(n_sub):
            last = q == n_sub - 1
            t_a = t_start if q == 0 else t_mid
            t_b = t_end if last else t_mid
            bh = B_BE if damped else B_TR  # the rule that made this step's history
            # the step (module docstring): sources, units' EMFs, solve, update, units' states
            _sources(t_b, omega, eb, ec, es, f, t, d, rhs)
            if un is not None:
                units_predict(t_b, h, omega, un, d, f, rhs)
            if iv is not None:
                inverters_predict(t_a, t_b, h, bh, omega, iv, d, f, rhs, casc, conv, 0)
            if fl is not None:
                followers_emf(t_b, omega, fl.br, fl.E, fl.psi, fl.theta0, fl.Z, fl.zs, d, f, rhs)
            if tw is not None:
                _tw_inject(t_b, tw.node, tw.y, tw.hh, tw.tau, tw.bt, tw.buf, tw.head, tw.cur, tw.ih, rhs)
            if sub is not None:
                link_inject_main(t_b, sub.link, rhs)
            _solve(size, inv_ptr, inv, set_ptr, node_ptr, nodes, rhs, v, buf, sparse, perm_ptr, perm_r, perm_c, row_ptr,
                   l_ptr, l_idx, l_val, u_ptr, u_idx, u_val, u_dinv)
            if tw is not None:
                _tw_store(t_b, tw.node, tw.y, tw.bt, tw.buf, tw.head, tw.cur, tw.ih, v)
            if sub is not None:
                link_store_main(t_b, sub.link, v)
            if damped and last and cda == 0:
                _use_rule(False, d, sec, f.size)  # the next step's history is trapezoidal again
            _update(cls, f, t, d, sec, sn, xn, xw, v, rhs)
            if un is not None:
                units_correct(h, omega, un, d, v)
            if iv is not None:
                inverters_correct(t_b, h, omega, iv, d, v, casc, conv, 0)
            if fl is not None:
                followers_track(t_b, h, omega, fl.node, fl.theta0, fl.itf, fl.psi, fl.Z, fl.zs, v)

        if acc is not None:  # the bus nodes' running integrals
            hstep = t_end - t_start
            for n in range(acc.size):
                acc[n] += hstep * v[n]
            if sub is not None:  # the substep's nodes: over its substeps
                link_integrals(t_start, t_end, sub.link, v, acc)
        _capture_row(t_end, cap, v, d)

        fired = False
        for p in range(sbr.size):
            if pending[p] == 1:
                i_now = d[sbr[p], I]
                if i_now * i_last[p] <= 0.0:
                    fired_flag[p] = 1
                    fired = True
                i_last[p] = i_now

        # Divergence (a node voltage not finite or beyond vmax) is looked for at every
        # recorded step and at the end of the block: a run that blows up is caught
        # within one output interval and its last row shows it.
        record = (k0 + s + 1) % every == 0
        bad = False
        if record or s == n_steps - 1 or fired:
            for n in range(n_nodes):
                if not (abs(v[n]) <= vmax):
                    bad = True
        if record or bad:
            r = row[0]
            if r < rt.size:
                rt[r] = t_end
                for n in range(n_nodes):
                    rv[r, n] = v[n]
                for q in range(rbranches.size):
                    ri[r, q] = d[rbranches[q], I]
                if acc is not None:
                    for n in range(acc.size):
                        rvi[r, n] = acc[n]
                if un is not None:
                    _record_units(r, un.X, un.A, rux, rua)
                if iv is not None:
                    _record_units(r, iv.Y, iv.B, rix, ria)
                if fl is not None:
                    for j in range(fl.zs.shape[0]):
                        for c in range(fl.zs.shape[1]):
                            rfz[r, j, c] = fl.zs[j, c]
                row[0] = r + 1
        if bad:
            return s + 1, STATUS_DIVERGED, cda
        if fired:
            return s + 1, STATUS_SWITCH, cda
    return n_steps, STATUS_DONE, cda


@jit
def solve_repeat(size, inv_ptr, inv, set_ptr, node_ptr, nodes, rhs, v, buf, sparse, perm_ptr, perm_r, perm_c, row_ptr,
                 l_ptr, l_idx, l_val, u_ptr, u_idx, u_val, u_dinv, n):
    """The network solve alone, ``n`` times (``v`` from ``rhs``; ``Solve``'s fields
    in order): the tests of the sparse path and benchmarks/sparse_threshold.py."""
    for _ in range(n):
        _solve(size, inv_ptr, inv, set_ptr, node_ptr, nodes, rhs, v, buf, sparse, perm_ptr, perm_r, perm_c, row_ptr,
               l_ptr, l_idx, l_val, u_ptr, u_idx, u_val, u_dinv)
    return 0
