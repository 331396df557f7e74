"""Dispatchable virtual oscillator control, dVOC (Colombino, Groß, Dörfler; Tayyebi et al. 2020).

The oscillator's voltage vector v (the bridge EMF with ``inner: direct``, the
filter-voltage reference with ``inner: cascaded``) follows

    dv/dt = ω_0 J v + η (K v − R(κ) i_o + α Φ(v) v),   Φ(v) = (v*² − |v|²) / v*²,
    K = R(κ) [[p*, q*], [−q*, p*]] / v*²

with κ = π/2 (inductive network). In polar form (angle θ, magnitude v = |v|) and per
unit on the unit's rating (powers), the AC phase peak (voltages, as everywhere in
zigrid) and ω_b (frequencies; time in s)::

    dθ/dt = ω_b η (p*/v*² − P/v²)                                   θ_set = θ,  f = f_n (1 + η (p*/v*² − P/v²))
    dv/dt = ω_b η [ (q*/v*² − Q/v²) v + α (v*² − v²)/v*² v ]           V_set = v

``P``, ``Q`` the unit's measured terminal powers (τ_m filter), ``p* = P_ref``,
``q* = Q_ref``, ``v*`` the oscillator's magnitude at the operating point (the bridge
EMF's with ``direct``, the terminal voltage's with ``cascaded``), all set by the
initialisation so that every derivative is zero at the start. The magnitude is a
state of the control (kept in the ξ column): the voltage PI (``c_p``, ``c_i``,
``k_q``) is not applied; with ``direct`` the bridge EMF is ``v ∠ θ_set``, with
``cascaded`` ``v ∠ θ_set`` is the voltage loop's reference.

Units of η and α. In SI (the benchmark's dVOC.m) η has Ω/s and is set to
``η = m_p V_m²`` (m_p in rad/s per W, V_m the phase peak): in this per unit that is
``η = m_p`` (pu frequency per pu power; 0.01 for their 0.5 Hz per pu at 50 Hz, the
default). α is a conductance; the benchmark's ``α = 0.1 V_m²`` is a number in SI that
does not carry over by a per-unit base (0.1 V_m⁴ / S_b ≈ 440 on their 816 V, 100 MVA:
a near-stiff voltage). Here α is per unit of the rating's conductance; the default
α = 10 gives a Q-V slope of 1/(2α) = 5 %.

Steady state (closed form, the equilibrium of the equations above)::

    ω − 1 = η (p*/v*² − P/v²)                  (a P-f droop with m_p = η at v = v*)
    Q / v² = q*/v*² + α (1 − v²/v*²)            (Q-V: ΔV ≈ −ΔQ / (2 (α − q*)) at v = v* = 1)
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import ConfigDict, Field

from zigrid_cli._numba import jit_inline
from zigrid_cli.inverters import layout as L
from zigrid_cli.inverters.controls.base import ControlLaw

K = L.PAR.take("control", "ETA", "ALPHA_VOC", "VSTAR")

#: the oscillator's magnitude is taken as at least this (pu) in the divisions
V_FLOOR = 1e-3


class DvocParams(ControlLaw):
    """dVOC's parameters, per unit on the unit's rating, the AC phase peak and the rated frequency."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    control: Literal["dvoc"] = Field(default="dvoc", description="the control law (set by the unit's control:)",
                                     json_schema_extra={"unit": "-"})
    eta: float = Field(default=0.01, gt=0, description="eta = m_p V^2 (V = 1 pu): pu frequency per pu power (0.01: Tayyebi "
                       "et al.'s m_p, 0.5 Hz per pu at 50 Hz)", json_schema_extra={"unit": "pu/pu"})
    alpha: float = Field(default=10.0, gt=0, description="alpha: voltage-amplitude gain, pu conductance on the rating "
                         "(Q-V slope 1/(2 alpha) at v = v*)", json_schema_extra={"unit": "pu"})

    def pack(self, row: np.ndarray) -> None:
        row[K.ETA], row[K.ALPHA_VOC] = self.eta, self.alpha

    def init_states(self, q: np.ndarray, y: np.ndarray, b: np.ndarray, s: complex, ref: complex) -> None:
        q[K.VSTAR] = abs(ref)  # v*: the oscillator's magnitude at the operating point


PARAMS = (DvocParams,)


@jit_inline
def derivs(Q, m, Y, wb, out, B):
    """Also dξ/dt: the oscillator's magnitude (after the kernel's voltage PI wrote its own)."""
    v = max(Y[m, L.XI], V_FLOOR)
    vs2 = Q[m, K.VSTAR] * Q[m, K.VSTAR]
    eta = Q[m, K.ETA]
    w = eta * (Q[m, L.PREF] / vs2 - Y[m, L.PF] / (v * v))
    out[m, L.THETA] = wb * w
    out[m, L.XI] = wb * eta * ((Q[m, L.QREF] / vs2 - Y[m, L.QF] / (v * v)) * v + Q[m, K.ALPHA_VOC] * (vs2 - v * v) / vs2 * v)
    B[m, L.FREQ_PU] = 1.0 + w
    return Y[m, L.THETA]


@jit_inline
def vset(Q, m, Y):
    """dVOC sets its own magnitude (a state, in the ξ column): no voltage PI on top."""
    return Y[m, L.XI], 0.0
