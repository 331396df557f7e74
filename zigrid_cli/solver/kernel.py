"""The compiled EMT time loop.

One step from ``t_k = k dt`` to ``t_{k+1}``, for every primitive branch and in this
order (Dommel's method, see :mod:`zigrid_cli.network.companion`)::

    1. sources     e = Re(E exp(j w t_{k+1}));  rhs += w g e        (EMFs at the new time;
                   the units write theirs: machines, inverters)
    2. solve       v = G^-1 rhs, block by block                 (precomputed inverses)
    3. update      u = w_f v_f + w_t v_t - e,   i = g u + h;  the units correct their states
    4. history     h' = a i + b u for the next step, rhs = -sum w h'   (same pass as 3)
    5. switches    a pole ordered open whose current crossed zero -> stop the block
    6. record      every ``rec.every`` steps: node voltages, chosen branch currents

After a topology change the next step is taken as two backward-Euler half steps
(critical damping adjustment): same ``g``, different history coefficients, so the
trapezoidal rule's undamped oscillation after a current chop never starts.

Python calls :func:`advance` for a block of steps (to the next event, output flush
or progress tick); nothing in here allocates or calls back into Python. The
blocks of arrays (named tuples) are unpacked once per call of :func:`advance`,
and the stages take plain arrays: unpacking or slicing inside the step would
cost numba an atomic reference-count pair per array per step.
"""

from __future__ import annotations

from collections import namedtuple

import numpy as np

from zigrid_cli._numba import jit, jit_inline
from zigrid_cli.inverters.kernel import inverters_correct, inverters_predict
from zigrid_cli.machines.kernel import units_correct, units_predict

#: Per-branch arrays. f, t: nodes, ground mapped to the extra node ``n`` (whose
#: voltage stays 0), so the loops need no test for ground; wf, wt: terminal weights;
#: g, a_tr, b_tr, a_be, b_be: companion coefficients (zero while a switch is open);
#: e: series EMF at the current step (written by the sources stage, 0 elsewhere);
#: i, u: current and element voltage at the last step; h: history work array;
#: cls: boundaries of the branch classes (see network.merge.MergePlan.classes).
Branches = namedtuple("Branches", "f t wf wt g a_tr b_tr a_be b_be e i u h cls")
#: Sinusoidal EMFs: branch index and phasor parts, e(t) = ec cos(w t) - es sin(w t).
Emfs = namedtuple("Emfs", "branch ec es")
#: Switch poles. branch: the branch index; pending: 1 while an open-at-current-zero
#: order waits; i_last: current at the previous step; fired: set when a pole must open.
Switches = namedtuple("Switches", "branch pending i_last fired")
#: Block inverses (see network.factor.Factor); rhs and v have n + 1 entries
#: (ground last); buf: work.
Solve = namedtuple("Solve", "size inv_ptr inv set_ptr node_ptr nodes rhs v buf")
#: Recorder: every-th step, rows of node voltages, chosen branch currents, the
#: states (ux) and algebraic values (ua) of the synchronous units and those (ix,
#: ia) of the inverter units.
Record = namedtuple("Record", "every t v i branches ux ua ix ia row")

STATUS_DONE, STATUS_SWITCH, STATUS_DIVERGED = 0, 1, 2


@jit_inline
def _solve(size, inv_ptr, inv, set_ptr, node_ptr, nodes, rhs, v, buf):
    # Column-oriented products with each inverse (column-major): the inner loop is a
    # contiguous axpy. Node sets that share an inverse (the phases) go together, so
    # each column of the inverse is loaded once for all of them.
    for uu in range(size.size):
        m = size[uu]
        s0 = set_ptr[uu]
        ns = set_ptr[uu + 1] - s0
        off = inv_ptr[uu]
        for r in range(ns * m):
            buf[r] = 0.0
        for j in range(m):
            col = off + j * m
            for q in range(ns):
                x = rhs[nodes[node_ptr[s0 + q] + j]]
                base = q * m
                for r in range(m):
                    buf[base + r] += inv[col + r] * x
        for q in range(ns):
            p0 = node_ptr[s0 + q]
            base = q * m
            for r in range(m):
                v[nodes[p0 + r]] = buf[base + r]


@jit_inline
def _history(a, b, f, t, wf, wt, i, u, h, rh):
    """h = a i + b u for every branch, and its injection into ``rh``."""
    for n in range(rh.size):
        rh[n] = 0.0
    for k in range(f.size):
        hk = a[k] * i[k] + b[k] * u[k]
        h[k] = hk
        rh[f[k]] -= wf[k] * hk
        rh[t[k]] -= wt[k] * hk


@jit_inline
def _sources(t_new, omega, eb, ec, es, e, f, t, wf, wt, g, rhs):
    """Add the sinusoidal EMFs' injections w g e at t_new to rhs (which holds the
    history part, written by the previous update)."""
    cw = np.cos(omega * t_new)
    sw = np.sin(omega * t_new)
    for j in range(eb.size):
        k = eb[j]
        ek = ec[j] * cw - es[j] * sw
        e[k] = ek
        rhs[f[k]] += wf[k] * g[k] * ek
        rhs[t[k]] += wt[k] * g[k] * ek


@jit_inline
def _update(a, b, cls, f, t, wf, wt, g, e, i, u, h, v, rh):
    """u, i from the solved v; the next step's history h' = a i + b u and its
    injection ``rh`` in the same pass (``rh`` is the next step's right-hand side:
    the solve is done with it). One loop per branch class, each with only the
    operations its class needs."""
    c0, c1, c2 = cls[0], cls[1], cls[2]
    for n in range(rh.size):
        rh[n] = 0.0
    for k in range(c0):  # shunts with an EMF
        uk = v[f[k]] - e[k]
        ik = g[k] * uk + h[k]
        u[k] = uk
        i[k] = ik
        hk = a[k] * ik + b[k] * uk
        h[k] = hk
        rh[f[k]] -= hk
    for k in range(c0, c1):  # shunts
        uk = v[f[k]]
        ik = g[k] * uk + h[k]
        u[k] = uk
        i[k] = ik
        hk = a[k] * ik + b[k] * uk
        h[k] = hk
        rh[f[k]] -= hk
    for k in range(c1, c2):  # series, weights (1, -1)
        uk = v[f[k]] - v[t[k]]
        ik = g[k] * uk + h[k]
        u[k] = uk
        i[k] = ik
        hk = a[k] * ik + b[k] * uk
        h[k] = hk
        rh[f[k]] -= hk
        rh[t[k]] += hk
    for k in range(c2, f.size):  # anything else
        uk = wf[k] * v[f[k]] + wt[k] * v[t[k]] - e[k]
        ik = g[k] * uk + h[k]
        u[k] = uk
        i[k] = ik
        hk = a[k] * ik + b[k] * uk
        h[k] = hk
        rh[f[k]] -= wf[k] * hk
        rh[t[k]] -= wt[k] * hk


@jit
def advance(t0, k0, n_steps, dt, omega, cda, vmax, br, emf, un, iv, sw, sol, rec, casc):
    """Take up to ``n_steps`` steps of ``dt`` from time ``t0`` (step count ``k0``, for
    the output decimation).

    Returns ``(steps_taken, status, cda_left)``; status is STATUS_DONE,
    STATUS_SWITCH (a pole must open: refactorise, then call again) or
    STATUS_DIVERGED (a node voltage beyond ``vmax`` or not finite).

    ``casc``: None, or the filter capacitors' branches of the inverters (n x 3) when
    one runs the cascaded inner control (a direct argument, so that numba prunes
    the cascaded code from the specialisation for None; see inverters/kernel.py).
    """
    f, t, wf, wt, g, a_tr, b_tr, a_be, b_be, e, i, u, h, cls = br
    eb, ec, es = emf
    P, X, F, FP, XP, W, A, ubr, unode, hp = un
    IQ, IY, IF, IFP, IYP, IW, IB, ibr, inode, ihp = iv
    sbr, pending, i_last, fired_flag = sw
    size, inv_ptr, inv, set_ptr, node_ptr, nodes, rhs, v, buf = sol
    every, rt, rv, ri, rbranches, rux, rua, rix, ria, row = rec
    # Coefficients may have changed since the last call (a switching): history afresh.
    if cda > 0:
        _history(a_be, b_be, f, t, wf, wt, i, u, h, rhs)
    else:
        _history(a_tr, b_tr, f, t, wf, wt, i, u, h, rhs)
    n_nodes = v.size - 1
    for s in range(n_steps):
        t_end = t0 + (s + 1) * dt
        if cda > 0:
            # Two backward-Euler half steps (critical damping adjustment). Written out
            # rather than as a loop over sub-steps: the loop form costs 30 % more.
            hs = 0.5 * dt
            tm = t0 + (s + 0.5) * dt
            _sources(tm, omega, eb, ec, es, e, f, t, wf, wt, g, rhs)
            units_predict(tm, hs, omega, P, X, F, FP, XP, W, A, ubr, hp, e, f, g, rhs)
            inverters_predict(tm, hs, omega, IQ, IY, IF, IFP, IYP, IW, IB, ibr, ihp, e, f, g, rhs, casc)
            _solve(size, inv_ptr, inv, set_ptr, node_ptr, nodes, rhs, v, buf)
            _update(a_be, b_be, cls, f, t, wf, wt, g, e, i, u, h, v, rhs)
            units_correct(hs, omega, P, X, F, FP, XP, W, A, ubr, unode, hp, i, v)
            inverters_correct(hs, omega, IQ, IY, IF, IFP, IYP, IW, IB, ibr, inode, ihp, i, v, casc)
            cda -= 1
            _sources(t_end, omega, eb, ec, es, e, f, t, wf, wt, g, rhs)
            units_predict(t_end, hs, omega, P, X, F, FP, XP, W, A, ubr, hp, e, f, g, rhs)
            inverters_predict(t_end, hs, omega, IQ, IY, IF, IFP, IYP, IW, IB, ibr, ihp, e, f, g, rhs, casc)
            _solve(size, inv_ptr, inv, set_ptr, node_ptr, nodes, rhs, v, buf)
            if cda > 0:
                _update(a_be, b_be, cls, f, t, wf, wt, g, e, i, u, h, v, rhs)
            else:
                _update(a_tr, b_tr, cls, f, t, wf, wt, g, e, i, u, h, v, rhs)
            units_correct(hs, omega, P, X, F, FP, XP, W, A, ubr, unode, hp, i, v)
            inverters_correct(hs, omega, IQ, IY, IF, IFP, IYP, IW, IB, ibr, inode, ihp, i, v, casc)
        else:
            _sources(t_end, omega, eb, ec, es, e, f, t, wf, wt, g, rhs)
            units_predict(t_end, dt, omega, P, X, F, FP, XP, W, A, ubr, hp, e, f, g, rhs)
            inverters_predict(t_end, dt, omega, IQ, IY, IF, IFP, IYP, IW, IB, ibr, ihp, e, f, g, rhs, casc)
            _solve(size, inv_ptr, inv, set_ptr, node_ptr, nodes, rhs, v, buf)
            _update(a_tr, b_tr, cls, f, t, wf, wt, g, e, i, u, h, v, rhs)
            units_correct(dt, omega, P, X, F, FP, XP, W, A, ubr, unode, hp, i, v)
            inverters_correct(dt, omega, IQ, IY, IF, IFP, IYP, IW, IB, ibr, inode, ihp, i, v, casc)

        fired = False
        for p in range(sbr.size):
            if pending[p] == 1:
                i_now = i[sbr[p]]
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
                    ri[r, q] = i[rbranches[q]]
                for m in range(X.shape[0]):
                    for c in range(X.shape[1]):
                        rux[r, m, c] = X[m, c]
                    for c in range(A.shape[1]):
                        rua[r, m, c] = A[m, c]
                for m in range(IY.shape[0]):
                    for c in range(IY.shape[1]):
                        rix[r, m, c] = IY[m, c]
                    for c in range(IB.shape[1]):
                        ria[r, m, c] = IB[m, c]
                row[0] = r + 1
        if bad:
            return s + 1, STATUS_DIVERGED, cda
        if fired:
            return s + 1, STATUS_SWITCH, cda
    return n_steps, STATUS_DONE, cda
