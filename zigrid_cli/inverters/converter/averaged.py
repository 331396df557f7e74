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

Controlled at every step, the bridge takes the reference at the step's end
(``endpoint_emfs``: endpoint EMFs, which the trapezoidal rule averages over the
step); this is also the inverter kernel's fast path (every unit averaged,
controlled at every step, on an ideal DC source).
"""

from __future__ import annotations

import math

from zigrid_cli._numba import jit_inline
from zigrid_cli.inverters import layout as L
from zigrid_cli.inverters.converter import modulator
from zigrid_cli.network.columns import E, G
from zigrid_cli.network.frames import set_emf_abc

#: the ``model:`` name
NAME = "averaged"
#: ``control_sampling: auto``: the control at every network step
AUTO_SAMPLING = "step"
#: the kernel's fast path is this model's (with step sampling and an ideal DC link)
FAST_PATH = True

K = L.PAR.take("converter", "VDC_N", "THIRD")


@jit_inline
def clipped(Q, m, va, vb, vc, vdc):
    """(e_a, e_b, e_c, over): the bridge phase voltages and whether a phase was beyond
    the linear range (it is then clipped)."""
    lim = 0.5 * Q[m, K.VDC_N] * vdc
    over = abs(va) > lim or abs(vb) > lim or abs(vc) > lim
    if over:
        va = min(max(va, -lim), lim)
        vb = min(max(vb, -lim), lim)
        vc = min(max(vc, -lim), lim)
    if over or Q[m, K.THIRD] > 0.0:
        e0 = (va + vb + vc) / 3.0
        va -= e0
        vb -= e0
        vc -= e0
    return va, vb, vc, over


@jit_inline
def emfs(Q, m, B, va, vb, vc, vdc, t_a, t_b):
    """The bridge phase voltages over the step (the converter stage's call; see ``clipped``)."""
    return clipped(Q, m, va, vb, vc, vdc)


@jit_inline
def endpoint_emfs(Q, m, B, er, ei, vdc, k0, k1, k2, d, f, rhs):
    """A control at every step: the bridge EMFs at the step's end from the reference
    ``er + j ei``, written into the bridge branches ``k0..k2`` and their injections;
    True (done: no held reference, no converter stage)."""
    va, vb, vc = modulator.references(Q, m, er, ei)
    ea, eb, ec, over = clipped(Q, m, va, vb, vc, vdc)
    B[m, L.SAT] = 1.0 if over else 0.0
    if over:
        B[m, L.OVERMOD] += 1.0
    if over or Q[m, K.THIRD] > 0.0:
        d[k0, E], d[k1, E], d[k2, E] = ea + B[m, L.V0], eb + B[m, L.V0], ec + B[m, L.V0]
        rhs[f[k0]] += d[k0, G] * d[k0, E]
        rhs[f[k1]] += d[k1, G] * d[k1, E]
        rhs[f[k2]] += d[k2, G] * d[k2, E]
    else:
        set_emf_abc(er, ei, k0, k1, k2, d, f, rhs, B[m, L.V0])
    return True


@jit_inline
def dc_current(Q, m, B, d, ibr, sr, vdc, ia, ib, ic):
    """Bridge DC current, pu of S_r / V_dc,n, from the step's bridge power (pu of S_r):
    the step-average leg currents ``ia``.. (out of the legs, system pu) times the
    step's EMFs (endpoint EMFs: the mean of the step's two)."""
    ea, eb, ec = d[ibr[m, 0], E], d[ibr[m, 1], E], d[ibr[m, 2], E]
    if Q[m, L.SAMPLING] == L.SAMPLING_STEP:  # endpoint EMFs: the step saw their mean
        ea, eb, ec = 0.5 * (ea + B[m, L.EP_A]), 0.5 * (eb + B[m, L.EP_B]), 0.5 * (ec + B[m, L.EP_C])
    p_bridge = (2.0 / 3.0) * (ea * ia + eb * ib + ec * ic) / sr
    return p_bridge / vdc


def steady_dc_power(p_bridge: float, q, wb: float, h: float) -> float:
    """The bridge's DC power in the steady state as the kernel computes it from the
    phasors' ``p_bridge`` (``q`` the unit's parameter row, ``h`` the run's step): with
    endpoint EMFs (step sampling) the product of the step means of the EMF and the
    current, cos²(ω_b h / 2) of the phasors' power."""
    if q[L.TS] <= 0.0:
        return p_bridge * math.cos(0.5 * wb * h) ** 2
    return p_bridge
