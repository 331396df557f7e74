"""The compiled EMT time loop.

One step from ``t_k = k dt`` to ``t_{k+1}``, for every primitive branch and in this
order (Dommel's method, see :mod:`zigrid_cli.network.companion`)::

    1. sources     e = Re(E exp(j w t_{k+1}))                  (EMFs at the new time)
    2. history     h = a i_k + b u_k                           (trapezoidal, or BE half step)
    3. inject      rhs[f] -= w_f (h - g e),  rhs[t] -= w_t (h - g e)
    4. solve       v = G^-1 rhs, block by block                 (precomputed inverses)
    5. update      u = w_f v_f + w_t v_t - e,   i = g u + h
    6. switches    a pole ordered open whose current crossed zero -> stop the block
    7. record      every ``rec.every`` steps: node voltages, chosen branch currents

After a topology change the next step is taken as two backward-Euler half steps
(critical damping adjustment): same ``g``, different history coefficients, so the
trapezoidal rule's undamped oscillation after a current chop never starts.

Python calls :func:`advance` for a block of steps (to the next event, output flush
or progress tick); nothing in here allocates or calls back into Python.
"""

from __future__ import annotations

from collections import namedtuple

import numpy as np

from zigrid_cli._numba import jit

#: Per-branch arrays. f, t: nodes, ground mapped to the extra node ``n`` (whose
#: voltage stays 0), so the loops need no test for ground; wf, wt: terminal weights;
#: g, a_tr, b_tr, a_be, b_be: companion coefficients (zero while a switch is open);
#: e: series EMF at the current step (written by the sources stage, 0 elsewhere);
#: i, u: current and element voltage at the last step; h: history work array.
Branches = namedtuple("Branches", "f t wf wt g a_tr b_tr a_be b_be e i u h")
#: Sinusoidal EMFs: branch index and phasor parts, e(t) = ec cos(w t) - es sin(w t).
Emfs = namedtuple("Emfs", "branch ec es")
#: Switch poles. branch: the branch index; pending: 1 while an open-at-current-zero
#: order waits; i_last: current at the previous step; fired: set when a pole must open.
Switches = namedtuple("Switches", "branch pending i_last fired")
#: Block inverses (see network.factor.Factor); rhs and v have n + 1 entries (ground last).
Solve = namedtuple("Solve", "ptr nodes inv_ptr inv rhs v buf")
#: Recorder: every-th step, rows of node voltages and chosen branch currents.
Record = namedtuple("Record", "every t v i branches row")

STATUS_DONE, STATUS_SWITCH, STATUS_DIVERGED = 0, 1, 2


@jit
def _solve(sol):
    ptr, nodes, inv_ptr, inv, rhs, v, buf = sol.ptr, sol.nodes, sol.inv_ptr, sol.inv, sol.rhs, sol.v, sol.buf
    for c in range(ptr.size - 1):
        p0 = ptr[c]
        m = ptr[c + 1] - p0
        off = inv_ptr[c]
        for j in range(m):
            buf[j] = rhs[nodes[p0 + j]]
        for r in range(m):
            s = 0.0
            row = off + r * m
            for j in range(m):
                s += inv[row + j] * buf[j]
            v[nodes[p0 + r]] = s


@jit
def _substep(t_new, omega, use_be, br, emf, sol):
    # 1. sources
    cw = np.cos(omega * t_new)
    sw = np.sin(omega * t_new)
    e = br.e
    for j in range(emf.branch.size):
        e[emf.branch[j]] = emf.ec[j] * cw - emf.es[j] * sw
    # 2.-3. history and injection
    rhs = sol.rhs
    rhs[:] = 0.0
    a = br.a_be if use_be else br.a_tr
    b = br.b_be if use_be else br.b_tr
    f, t, wf, wt, g, i, u, h = br.f, br.t, br.wf, br.wt, br.g, br.i, br.u, br.h
    for k in range(f.size):
        hk = a[k] * i[k] + b[k] * u[k]
        h[k] = hk
        j = hk - g[k] * e[k]
        rhs[f[k]] -= wf[k] * j
        rhs[t[k]] -= wt[k] * j
    # 4. solve (the ground entry of v stays 0)
    _solve(sol)
    # 5. update
    v = sol.v
    for k in range(f.size):
        uk = wf[k] * v[f[k]] + wt[k] * v[t[k]] - e[k]
        u[k] = uk
        i[k] = g[k] * uk + h[k]


@jit
def advance(k0, n_steps, dt, omega, cda, vmax, br, emf, sw, sol, rec):
    """Take up to ``n_steps`` steps from step index ``k0``.

    Returns ``(steps_taken, status, cda_left)``; status is STATUS_DONE,
    STATUS_SWITCH (a pole must open: refactorise, then call again) or
    STATUS_DIVERGED (a node voltage beyond ``vmax`` or not finite).
    """
    for s in range(n_steps):
        k = k0 + s
        t0 = k * dt
        if cda > 0:
            _substep(t0 + 0.5 * dt, omega, True, br, emf, sol)
            _substep((k + 1) * dt, omega, True, br, emf, sol)
            cda -= 1
        else:
            _substep((k + 1) * dt, omega, False, br, emf, sol)

        fired = False
        for p in range(sw.branch.size):
            if sw.pending[p] == 1:
                i_now = br.i[sw.branch[p]]
                if i_now * sw.i_last[p] <= 0.0:
                    sw.fired[p] = 1
                    fired = True
                sw.i_last[p] = i_now

        if (k + 1) % rec.every == 0:
            r = rec.row[0]
            if r < rec.t.size:
                rec.t[r] = (k + 1) * dt
                bad = False
                for n in range(sol.v.size - 1):
                    x = sol.v[n]
                    rec.v[r, n] = x
                    if not (abs(x) <= vmax):
                        bad = True
                for q in range(rec.branches.size):
                    rec.i[r, q] = br.i[rec.branches[q]]
                rec.row[0] = r + 1
                if bad:
                    return s + 1, STATUS_DIVERGED, cda
        if fired:
            return s + 1, STATUS_SWITCH, cda
    return n_steps, STATUS_DONE, cda
