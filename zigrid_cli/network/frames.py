"""Space vectors and rotating frames, compiled: the one place that turns three phase
values into one, and a frame's angle into its cos and sin.

Amplitude-invariant: ``x_s = (2/3)(x_a + a x_b + a^2 x_c)``, so a balanced set of
amplitude X is a vector of length X (for a per-unit network, the RMS per-unit
positive-sequence value). Returned as (real, imaginary) = (alpha, beta).
"""

from __future__ import annotations

import numpy as np

from zigrid_cli._numba import jit_inline
from zigrid_cli.network.columns import E, G, H, WF

INV_SQ3 = 1.0 / np.sqrt(3.0)
THIRD = 1.0 / 3.0
SQ3_2 = np.sqrt(3.0) / 2.0


@jit_inline
def alpha_beta(xa, xb, xc):
    # times 1/3 rather than divided by 3: a division is several times the latency
    # of a product, and this is on every unit's path in every step (the result
    # may differ in the last bit)
    return (2.0 * xa - xb - xc) * THIRD, (xb - xc) * INV_SQ3


@jit_inline
def set_emf_abc(xr, xi, k0, k1, k2, d, f, rhs, x0=0.0):
    """Write the phase EMFs of the space vector ``xr + j xi`` plus a zero-sequence
    part ``x0`` into branches k0, k1, k2 (shunts to ground; ``d`` the branch rows,
    network/columns.py) and add their injections w_f g e (w_f = 1 but for a machine
    folded behind a tapped transformer, network/merge.py)."""
    d[k0, E] = xr + x0
    d[k1, E] = -0.5 * xr + SQ3_2 * xi + x0
    d[k2, E] = -0.5 * xr - SQ3_2 * xi + x0
    rhs[f[k0]] += d[k0, WF] * d[k0, G] * d[k0, E]
    rhs[f[k1]] += d[k1, WF] * d[k1, G] * d[k1, E]
    rhs[f[k2]] += d[k2, WF] * d[k2, G] * d[k2, E]


@jit_inline
def _emf_average(ek, k, d, f, rhs, bh):
    # The history h = a i + b (v - e_old) of the step's start was made with the old
    # EMF; with the new one written, the companion step integrates the EMF as
    # (h/2)(e + e) = h e: the exact step average, not the trapezoid of endpoints.
    dh = d[k, bh] * (d[k, E] - ek)
    d[k, H] += dh
    rhs[f[k]] += d[k, G] * ek - dh
    d[k, E] = ek


@jit_inline
def set_emf_step_average(ea, eb, ec, k0, k1, k2, d, f, rhs, bh, x0):
    """Write the phase EMFs ``e_k + x0`` as their exact average over the coming step
    into branches k0, k1, k2 (unit-weight shunts to ground). ``bh`` is the column of
    the ``b`` coefficient that made the step's history (network/columns.py): with the
    trapezoidal rule ``i' = g (v' - e) + a i + b (v - e)``, with b = g for an inductor,
    so the step sees ``∫ e dt = h e`` exactly (backward Euler: b = 0, likewise)."""
    _emf_average(ea + x0, k0, d, f, rhs, bh)
    _emf_average(eb + x0, k1, d, f, rhs, bh)
    _emf_average(ec + x0, k2, d, f, rhs, bh)


#: turns between two exact evaluations of a turned frame's cos and sin
EXACT_EVERY = 256.0


@jit_inline
def turned_frame(t_new, h, wb, ang, off, R, m, cc, cs, ca, ct, cn):
    """cos and sin of a frame's angle theta = w_b t + ang - off at ``t_new``, kept in
    row ``m`` of ``R``: columns ``cc``, ``cs`` (cos, sin), ``ca`` (the ``ang`` they were
    taken at), ``ct`` (its time), ``cn`` (turns left before the next exact evaluation).

    From one step to the next theta moves by phi = w_b h + (ang - ang_prev) (0.019
    rad at 50 us): the previous (cos, sin) turned by phi, whose cos and sin are
    their Taylor series to phi^8 and phi^9 (truncation below 3e-17 for |phi| <=
    0.1). A library sin and cos cost more than the rest of the rotation; after
    EXACT_EVERY turns, on a first step or one that does not follow the last (the time
    is checked: a frame not advanced meanwhile; a shortened step does follow its
    neighbours and is turned) or after a larger turn, they are taken exactly, so the
    rounding the turns accumulate stays below 1e-14. Against an exact evaluation at
    the step's time the turned frame differs by about 1e-12 at 10 s, and that is the
    time's rounding: the turn is by w_b h, the exact argument w_b t carries t's last
    bit (2e-15 s at 10 s, 7e-13 rad)."""
    phi = wb * h + (ang - R[m, ca])
    if R[m, cn] > 0.0 and abs(phi) <= 0.1 and abs(t_new - h - R[m, ct]) <= 1e-3 * h:
        u = phi * phi
        cp = 1.0 - u * (0.5 - u * (1.0 / 24.0 - u * (1.0 / 720.0 - u * (1.0 / 40320.0))))
        sp = phi * (1.0 - u * (1.0 / 6.0 - u * (1.0 / 120.0 - u * (1.0 / 5040.0 - u * (1.0 / 362880.0)))))
        c0 = R[m, cc]
        s0 = R[m, cs]
        c = c0 * cp - s0 * sp
        s_ = s0 * cp + c0 * sp
        R[m, cn] -= 1.0
    else:
        th = wb * t_new + ang - off
        c = np.cos(th)
        s_ = np.sin(th)
        R[m, cn] = EXACT_EVERY
    R[m, cc] = c
    R[m, cs] = s_
    R[m, ca] = ang
    R[m, ct] = t_new
    return c, s_
