"""Space vectors, compiled: the one place that turns three phase values into one.

Amplitude-invariant: ``x_s = (2/3)(x_a + a x_b + a^2 x_c)``, so a balanced set of
amplitude X is a vector of length X (for a per-unit network, the RMS per-unit
positive-sequence value). Returned as (real, imaginary) = (alpha, beta).
"""

from __future__ import annotations

import numpy as np

from zigrid_cli._numba import jit_inline

INV_SQ3 = 1.0 / np.sqrt(3.0)


@jit_inline
def alpha_beta(xa, xb, xc):
    return (2.0 * xa - xb - xc) / 3.0, (xb - xc) * INV_SQ3
