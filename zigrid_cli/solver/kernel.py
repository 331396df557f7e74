"""The compiled EMT time loop.

One step from ``t_k = k dt`` to ``t_{k+1}``, for every primitive branch and in this
order (Dommel's method, see :mod:`zigrid_cli.network.companion`)::

    1. sources     e = Re(E exp(j w t_{k+1}));  rhs = rhs_hist + w g e  (EMFs at the new time)
    2. solve       v = G^-1 rhs, block by block                 (precomputed inverses)
    3. update      u = w_f v_f + w_t v_t - e,   i = g u + h
    4. history     h' = a i + b u for the next step, rhs_hist = -sum w h'   (same pass as 3)
    5. switches    a pole ordered open whose current crossed zero -> stop the block
    6. record      every ``rec.every`` steps: node voltages, chosen branch currents

After a topology change the next step is taken as two backward-Euler half steps
(critical damping adjustment): same ``g``, different history coefficients, so the
trapezoidal rule's undamped oscillation after a current chop never starts.

Python calls :func:`advance` for a block of steps (to the next event, output flush
or progress tick); nothing in here allocates or calls back into Python.
"""

from __future__ import annotations

from collections import namedtuple

import numpy as np

from zigrid_cli._numba import jit, jit_inline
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
#: Block inverses (see network.factor.Factor); rhs, rhs_hist (the history part of
#: rhs) and v have n + 1 entries (ground last); buf: work.
Solve = namedtuple("Solve", "size inv_ptr inv set_ptr node_ptr nodes rhs rhs_hist v buf")
#: Recorder: every-th step, rows of node voltages, chosen branch currents and the
#: states (ux) and algebraic values (ua) of the synchronous units.
Record = namedtuple("Record", "every t v i branches ux ua row")

STATUS_DONE, STATUS_SWITCH, STATUS_DIVERGED = 0, 1, 2


@jit_inline
def _solve(sol):
    # Column-oriented products with each inverse (column-major): the inner loop is a
    # contiguous axpy. Node sets that share an inverse (the phases) go together, so
    # each column of the inverse is loaded once for all of them.
    size, inv_ptr, inv, set_ptr, node_ptr, nodes = sol.size, sol.inv_ptr, sol.inv, sol.set_ptr, sol.node_ptr, sol.nodes
    rhs, v, buf = sol.rhs, sol.v, sol.buf
    for u in range(size.size):
        m = size[u]
        s0 = set_ptr[u]
        ns = set_ptr[u + 1] - s0
        off = inv_ptr[u]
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
def _history(use_be, br, rhs_hist):
    """h = a i + b u for every branch, and its injection into ``rhs_hist``."""
    a = br.a_be if use_be else br.a_tr
    b = br.b_be if use_be else br.b_tr
    f, t, wf, wt, i, u, h = br.f, br.t, br.wf, br.wt, br.i, br.u, br.h
    rhs_hist[:] = 0.0
    for k in range(f.size):
        hk = a[k] * i[k] + b[k] * u[k]
        h[k] = hk
        rhs_hist[f[k]] -= wf[k] * hk
        rhs_hist[t[k]] -= wt[k] * hk


@jit_inline
def _substep(t_new, h_step, omega, next_be, br, emf, un, sol):
    """One solve at ``t_new``; leaves the history of the *next* (sub)step in place.

    ``sol.rhs_hist`` holds the history injection of this step on entry. The update
    loop computes the next history as it goes (one pass over the branches instead
    of two), with the backward-Euler factors if ``next_be``. One loop per branch
    class, each with only the operations its class needs.
    """
    # 1. sources: their EMF enters as w g e at their nodes
    cw = np.cos(omega * t_new)
    sw = np.sin(omega * t_new)
    e, g, f, t, wf, wt = br.e, br.g, br.f, br.t, br.wf, br.wt
    rhs = sol.rhs
    rh = sol.rhs_hist
    for n in range(rhs.size):  # an explicit loop: a slice copy may allocate
        rhs[n] = rh[n]
    for j in range(emf.branch.size):
        k = emf.branch[j]
        ek = emf.ec[j] * cw - emf.es[j] * sw
        e[k] = ek
        rhs[f[k]] += wf[k] * g[k] * ek
        rhs[t[k]] += wt[k] * g[k] * ek
    units_predict(t_new, h_step, omega, un, br, rhs)
    # 2. solve (the ground entry of v stays 0)
    _solve(sol)
    # 3. update, and the next step's history
    v = sol.v
    i, u, h = br.i, br.u, br.h
    a = br.a_be if next_be else br.a_tr
    b = br.b_be if next_be else br.b_tr
    c0, c1, c2 = br.cls[0], br.cls[1], br.cls[2]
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
    # 4. the units' states, with the currents and voltages just solved
    units_correct(h_step, omega, un, br, v)
    un.hp[0] = h_step


@jit
def advance(t0, k0, n_steps, dt, omega, cda, vmax, br, emf, un, sw, sol, rec):
    """Take up to ``n_steps`` steps of ``dt`` from time ``t0`` (step count ``k0``, for
    the output decimation).

    Returns ``(steps_taken, status, cda_left)``; status is STATUS_DONE,
    STATUS_SWITCH (a pole must open: refactorise, then call again) or
    STATUS_DIVERGED (a node voltage beyond ``vmax`` or not finite).
    """
    # Coefficients may have changed since the last call (a switching): history afresh.
    _history(cda > 0, br, sol.rhs_hist)
    for s in range(n_steps):
        t_end = t0 + (s + 1) * dt
        if cda > 0:
            _substep(t0 + (s + 0.5) * dt, 0.5 * dt, omega, True, br, emf, un, sol)
            cda -= 1
            _substep(t_end, 0.5 * dt, omega, cda > 0, br, emf, un, sol)
        else:
            _substep(t_end, dt, omega, False, br, emf, un, sol)

        fired = False
        for p in range(sw.branch.size):
            if sw.pending[p] == 1:
                i_now = br.i[sw.branch[p]]
                if i_now * sw.i_last[p] <= 0.0:
                    sw.fired[p] = 1
                    fired = True
                sw.i_last[p] = i_now

        # Divergence (a node voltage not finite or beyond vmax) is looked for at every
        # recorded step and at the end of the block: a run that blows up is caught
        # within one output interval and its last row shows it.
        v = sol.v
        record = (k0 + s + 1) % rec.every == 0
        bad = False
        if record or s == n_steps - 1 or fired:
            for n in range(v.size - 1):
                if not (abs(v[n]) <= vmax):
                    bad = True
        if record or bad:
            r = rec.row[0]
            if r < rec.t.size:
                rec.t[r] = t_end
                for n in range(v.size - 1):
                    rec.v[r, n] = v[n]
                for q in range(rec.branches.size):
                    rec.i[r, q] = br.i[rec.branches[q]]
                for m in range(un.X.shape[0]):
                    for c in range(un.X.shape[1]):
                        rec.ux[r, m, c] = un.X[m, c]
                    for c in range(un.A.shape[1]):
                        rec.ua[r, m, c] = un.A[m, c]
                rec.row[0] = r + 1
        if bad:
            return s + 1, STATUS_DIVERGED, cda
        if fired:
            return s + 1, STATUS_SWITCH, cda
    return n_steps, STATUS_DONE, cda
