"""Averaged two-level bridge: each leg follows its modulating voltage exactly.

Per phase k (pu of the AC phase peak), with the DC voltage ``v_dc`` (pu of its
nominal ``V_dc,n``, itself in pu of the AC phase peak)::

    e_k = clip(v*_k, −v_dc V_dc,n / 2, +v_dc V_dc,n / 2) − e_0,     e_0 = mean_k(...)

— the bridge voltage a switching bridge gives on average over a carrier period,
limited to what its DC voltage can reach (over-modulation clips each phase). The
common mode ``e_0`` (the third harmonic, or what clipping adds) is removed: a
three-wire bridge's neutral floats, so it reaches no current. DC side, from the
power balance of the lossless bridge (pu of S_r / V_dc,n)::

    i_dc = p_bridge / v_dc,     p_bridge = (2/3) Σ_k e_k i_k / S_r
"""

from __future__ import annotations

from zigrid_cli._numba import jit_inline
from zigrid_cli.inverters import layout as L


@jit_inline
def emfs(Q, m, va, vb, vc, vdc):
    """(e_a, e_b, e_c, over): the bridge phase voltages and whether a phase was beyond
    the linear range (it is then clipped)."""
    lim = 0.5 * Q[m, L.VDC_N] * vdc
    over = abs(va) > lim or abs(vb) > lim or abs(vc) > lim
    if over:
        va = min(max(va, -lim), lim)
        vb = min(max(vb, -lim), lim)
        vc = min(max(vc, -lim), lim)
    if over or Q[m, L.THIRD] > 0.0:
        e0 = (va + vb + vc) / 3.0
        va -= e0
        vb -= e0
        vc -= e0
    return va, vb, vc, over


@jit_inline
def dc_current(Q, m, B, vdc, p_bridge):
    """Bridge DC current, pu of S_r / V_dc,n, from the step's bridge power (pu of S_r)."""
    return p_bridge / vdc
