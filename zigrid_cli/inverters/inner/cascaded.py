"""Cascaded dq voltage and current control with a current limit (DESIGN.md sec. 3).

Frame: d axis at φ = ω_b t + θ_set (the outer law's angle), so the filter-voltage
reference is ``v* = V_set + j0``. Per unit on the unit's rating; ``v`` the filter
(terminal) voltage, ``i`` the bridge current, ``b_f``, ``x_f`` the filter
susceptance and reactance at rated frequency::

    i_o    = i − (b_f/ω_b) dv/dt                            (output current: the bridge's
                                                             minus the capacitor's)
    i*_u   = i_o + j b_f v* + k_pv (v* − v) + ζ_v           (feed-forward + PI)
    i*     = i*_u · min(1, I_max / |i*_u|)                  (limit on the magnitude)
    dζ_v/dt = k_iv (v* − v) + k_aw (i* − i*_u)              (back-calculation anti-windup)
    e      = v + j x_f i + k_pi (i* − i) + ζ_i              (bridge voltage: feed-forward,
    dζ_i/dt = k_ii (i* − i)                                  decoupling, PI)

The capacitor current is the backward difference of the measured αβ voltage over
the step (an output-current sensor, sampled): the feed-forward must be the
dynamic current, since with its steady-state value j b_f v the current loop loses
its feedback and the voltage becomes a double integrator. The measured v and i
are those of the last solved step (a one-step delay, as a sampled controller has; the gains keep the loop bandwidths, ≈ k_pi ω_b/x_f and
k_pv ω_b/b_f, below 1/(5 Δt) at Δt = 50 µs). Defaults: current loop ≈ 4000 rad/s
(k_pi = 1.06 for x_f = 0.1), voltage loop ≈ 750 rad/s (k_pv = 0.1 for b_f = 0.05).
"""

from __future__ import annotations

import math

from pydantic import BaseModel, ConfigDict, Field

from zigrid_cli._numba import jit_inline
from zigrid_cli.inverters import layout as L


class CascadedParams(BaseModel):
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    kp_v: float = Field(default=0.1, ge=0, description="voltage PI, pu current per pu voltage")
    ki_v: float = Field(default=10.0, ge=0, description="voltage PI, 1/s")
    kp_i: float = Field(default=1.06, ge=0, description="current PI, pu voltage per pu current")
    ki_i: float = Field(default=20.0, ge=0, description="current PI, 1/s")
    i_max_pu: float = Field(default=1.2, gt=0, description="current limit, pu of the rating")
    k_aw: float = Field(default=200.0, ge=0, description="anti-windup back-calculation gain, 1/s")


@jit_inline
def current_reference(Q, m, Y, B, vset):
    """(i*_d, i*_q, i*_ud, i*_uq): the limited and the unlimited current reference."""
    b = Q[m, L.BF]
    ed, eq = vset - B[m, L.VD], -B[m, L.VQ]
    ud = B[m, L.IOD] + Q[m, L.KPV] * ed + Y[m, L.ZVD]
    uq = B[m, L.IOQ] + b * vset + Q[m, L.KPV] * eq + Y[m, L.ZVQ]
    mag = math.sqrt(ud * ud + uq * uq)
    k = 1.0
    if mag > Q[m, L.IMAX]:
        k = Q[m, L.IMAX] / mag
    return k * ud, k * uq, ud, uq


@jit_inline
def bridge_voltage(Q, m, Y, B, vset):
    """Bridge voltage (d, q), pu; also records the limited reference."""
    ird, irq, ud, uq = current_reference(Q, m, Y, B, vset)
    B[m, L.IRD], B[m, L.IRQ] = ird, irq
    B[m, L.LIMITED] = 1.0 if ird != ud or irq != uq else 0.0
    x = Q[m, L.XF]
    idd, iq = B[m, L.ID], B[m, L.IQ]
    ed = B[m, L.VD] - x * iq + Q[m, L.KPI] * (ird - idd) + Y[m, L.ZID]
    eq = B[m, L.VQ] + x * idd + Q[m, L.KPI] * (irq - iq) + Y[m, L.ZIQ]
    return ed, eq


@jit_inline
def derivs(Q, m, Y, B, vset, out):
    ird, irq, ud, uq = current_reference(Q, m, Y, B, vset)
    out[m, L.ZVD] = Q[m, L.KIV] * (vset - B[m, L.VD]) + Q[m, L.KAW] * (ird - ud)
    out[m, L.ZVQ] = Q[m, L.KIV] * (-B[m, L.VQ]) + Q[m, L.KAW] * (irq - uq)
    out[m, L.ZID] = Q[m, L.KII] * (ird - B[m, L.ID])
    out[m, L.ZIQ] = Q[m, L.KII] * (irq - B[m, L.IQ])
