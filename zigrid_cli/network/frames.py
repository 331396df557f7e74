"""Space vectors, compiled: the one place that turns three phase values into one.

Amplitude-invariant: ``x_s = (2/3)(x_a + a x_b + a^2 x_c)``, so a balanced set of
amplitude X is a vector of length X (for a per-unit network, the RMS per-unit
positive-sequence value). Returned as (real, imaginary) = (alpha, beta).
"""

from __future__ import annotations

import numpy as np

from zigrid_cli._numba import jit_inline

INV_SQ3 = 1.0 / np.sqrt(3.0)
SQ3_2 = np.sqrt(3.0) / 2.0


@jit_inline
def alpha_beta(xa, xb, xc):
    return (2.0 * xa - xb - xc) / 3.0, (xb - xc) * INV_SQ3


@jit_inline
def set_emf_abc(xr, xi, k0, k1, k2, e, f, g, rhs, x0=0.0):
    """Write the phase EMFs of the space vector ``xr + j xi`` plus a zero-sequence
    part ``x0`` into branches k0, k1, k2 (shunts to ground) and add their injections g e."""
    e[k0] = xr + x0
    e[k1] = -0.5 * xr + SQ3_2 * xi + x0
    e[k2] = -0.5 * xr - SQ3_2 * xi + x0
    rhs[f[k0]] += g[k0] * e[k0]
    rhs[f[k1]] += g[k1] * e[k1]
    rhs[f[k2]] += g[k2] * e[k2]
