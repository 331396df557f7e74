"""Space vectors, compiled: the one place that turns three phase values into one.

Amplitude-invariant: ``x_s = (2/3)(x_a + a x_b + a^2 x_c)``, so a balanced set of
amplitude X is a vector of length X (for a per-unit network, the RMS per-unit
positive-sequence value). Returned as (real, imaginary) = (alpha, beta).
"""

from __future__ import annotations

import numpy as np

from zigrid_cli._numba import jit_inline
from zigrid_cli.network.columns import E, G, H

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
    part ``x0`` into branches k0, k1, k2 (unit-weight shunts to ground; ``d`` the
    branch rows, network/columns.py) and add their injections g e."""
    d[k0, E] = xr + x0
    d[k1, E] = -0.5 * xr + SQ3_2 * xi + x0
    d[k2, E] = -0.5 * xr - SQ3_2 * xi + x0
    rhs[f[k0]] += d[k0, G] * d[k0, E]
    rhs[f[k1]] += d[k1, G] * d[k1, E]
    rhs[f[k2]] += d[k2, G] * d[k2, E]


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
