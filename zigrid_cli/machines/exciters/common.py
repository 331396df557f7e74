"""Blocks the exciter models share, compiled: the voltage transducer, the lead-lag
and the lag with non-windup limits; and the derived columns they read.

Columns (taken by each exciter that uses them; one quantity per name): ``VM`` the
transducer state, ``XLL`` the lead-lag state; ``TR``, ``ITR`` = 1/T_R; ``TB``,
``TC``, ``ITB`` = 1/T_B, ``LLR`` = T_C/T_B (1 when T_B = 0).
"""

from __future__ import annotations

import numpy as np

from zigrid_cli._numba import jit_inline
from zigrid_cli.machines import layout as L

K = L.PAR.take("exciter", "TR", "ITR", "TB", "TC", "ITB", "LLR")
S = L.STATE.take("exciter", "VM", "XLL")


@jit_inline
def transducer(P, m, x, vt, out):
    """The measured terminal voltage V_m: T_R dV_m/dt = V_t - V_m (T_R = 0: V_t)."""
    if P[m, K.TR] > 0.0:
        out[m, S.VM] = (vt - x[m, S.VM]) * P[m, K.ITR]
        return x[m, S.VM]
    out[m, S.VM] = 0.0
    return vt


@jit_inline
def lag_aw(P, m, x, out, col, ku, it, lo, hi):
    """Output of a lag ``K/(1 + sT)`` with non-windup limits [lo, hi] whose state is
    ``x[m, col]`` (``it`` = 1/T; T = 0: the clamped gain, no state); its derivative
    into ``out[m, col]``."""
    if it > 0.0:
        y = x[m, col]
        d = (ku - y) * it
        if (y >= hi and d > 0.0) or (y <= lo and d < 0.0):
            d = 0.0
        out[m, col] = d
        return y
    out[m, col] = 0.0
    return min(max(ku, lo), hi)


@jit_inline
def lead_lag(P, m, x, out, u):
    """Output of the lead-lag ``(1 + s T_C)/(1 + s T_B)`` (state ``XLL``; T_B = 0: a
    unit gain, as ANDES's zero_out)."""
    out[m, S.XLL] = (u - x[m, S.XLL]) * P[m, K.ITB]
    return x[m, S.XLL] + P[m, K.LLR] * (u - x[m, S.XLL])


def inv(x: float) -> float:
    """1/x, or 0 for x = 0 (a time constant of zero: the block has no state)."""
    return 1.0 / x if x != 0.0 else 0.0


def derive(row: np.ndarray) -> None:
    """The transducer's and lead-lag's reciprocals and ratio (the step divides nothing)."""
    row[K.ITR], row[K.ITB] = inv(row[K.TR]), inv(row[K.TB])
    row[K.LLR] = row[K.TC] * row[K.ITB] if row[K.TB] > 0.0 else 1.0
