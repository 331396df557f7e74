"""The converter's DC side: an ideal source, or a capacitor fed by a first-order,
current-limited DC source.

Per unit on the unit's rating ``S_r`` and the nominal DC voltage ``V_dc,n``: DC
voltage ``v_dc`` (pu of V_dc,n), currents pu of ``S_r / V_dc,n``; the bridge draws
``i_dc`` (from the converter model; ``v_dc i_dc`` is its AC power).

``ideal`` (the default, the paper's converter): ``v_dc = 1``, the source delivers
``i_src = i_dc``.

``capacitor``::

    C_dc dv_dc/dt  = i_src − i_dc                       C_dc = C V_dc,n² / S_r = 2 H_dc  (s)
    τ_dc di_src/dt = i*_src − i_src,   i_src ∈ [i_min, i_max]   (non-windup clamp)
    i*_src         = (1 − k_ff) p_dc,0 + k_ff i_dc + k_dc (1 − v_dc)

``k_ff = 1`` (default): the source follows the bridge's current (a battery's or a
PV string's DC/DC stage with a power feed-forward), and ``k_dc`` holds the voltage
at 1 pu. ``k_ff = 0``: the source delivers the unit's dispatch ``p_dc,0`` (the bridge's
power at the operating point, filter losses included) plus the
proportional voltage regulation, so the DC voltage droops by ``ΔP / k_dc`` (the
DC model of Tayyebi et al. 2020, without its conductance ``G_dc``). With
``k_ff = 0`` the loop ``C_dc s Δv = −k_dc Δv / (1 + s τ_dc)`` has
``ω_n = √(k_dc / (C_dc τ_dc))``, ``ζ = ½ √(C_dc / (k_dc τ_dc))``.

Defaults and where they come from: ``C_dc = 0.095 s`` is the module of Tayyebi et
al. (0.008 F at 2.44 kV per 500 kVA); ``τ_dc = 0.05 s`` and ``i_max = 1.2 pu`` are
theirs; ``k_dc = 1`` gives ζ ≈ 0.7 with ``k_ff = 0``.

Integration: explicit (forward Euler) at the network step, with the step's
average bridge current: every time constant here is thousands of steps long.

``DC_LINKS`` names the kinds (``ideal`` is code 0: no DC dynamics); both are in
this module, with their one parameter block.
"""

from __future__ import annotations

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from zigrid_cli._numba import jit_inline
from zigrid_cli.inverters import layout as L
from zigrid_cli.registry import Registry

#: the DC links (``dc_link: {kind: ...}``)
DC_LINKS = Registry("dc_link", ["capacitor"], key="kind", none="ideal")
IDEAL = DC_LINKS.code("ideal")

K = L.PAR.take("dc_link", "CDC", "TAU_DC", "IDC_MAX", "IDC_MIN", "KDC", "KFF_DC", "PDC")

#: a DC voltage below this (pu) is taken as this, so that a collapsed DC link
#: over-modulates instead of dividing by zero
V_DC_FLOOR = 1e-3


class DcLinkParams(BaseModel):
    """The DC side, per unit on the rating S_r and the nominal DC voltage V_dc,n
    (currents pu of S_r / V_dc,n); the capacitor's data apply to ``kind: capacitor``."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    kind: DC_LINKS.literal() = Field(  # type: ignore[valid-type]
        default="ideal", description="'ideal': a stiff DC voltage (the paper's converter); "
                                     "'capacitor': a DC-link capacitor fed by a first-order, current-limited source",
        json_schema_extra={"unit": "-"})
    c_dc_s: float = Field(default=0.095, gt=0, description="DC-link capacitor as C V_dc^2 / S_r (= 2 H_dc)",
                          json_schema_extra={"unit": "s"})
    tau_dc_s: float = Field(default=0.05, gt=0, description="DC source time constant", json_schema_extra={"unit": "s"})
    i_max_pu: float = Field(default=1.2, gt=0, description="DC source current limit, pu of S_r / V_dc",
                            json_schema_extra={"unit": "pu"})
    i_min_pu: float = Field(default=-1.2, le=0, description="lowest DC source current (negative: it can absorb), pu of S_r / V_dc",
                            json_schema_extra={"unit": "pu"})
    k_dc: float = Field(default=1.0, ge=0, description="DC voltage regulation, pu current per pu voltage",
                        json_schema_extra={"unit": "pu/pu"})
    k_ff: float = Field(default=1.0, ge=0, le=1, description="feed-forward of the bridge's DC current into the source "
                        "(1: a DC/DC stage that follows the bridge; 0: Tayyebi et al.'s drooping DC model)",
                        json_schema_extra={"unit": "-"})

    def pack(self, row: np.ndarray) -> None:
        row[L.DCLINK] = DC_LINKS.code(self.kind)
        row[K.CDC], row[K.TAU_DC] = self.c_dc_s, self.tau_dc_s
        row[K.IDC_MAX], row[K.IDC_MIN] = self.i_max_pu, self.i_min_pu
        row[K.KDC], row[K.KFF_DC] = self.k_dc, self.k_ff


@jit_inline
def step(Q, m, B, h, i_dc):
    """Advance the DC side over a step of ``h`` in which the bridge drew ``i_dc``."""
    B[m, L.IDC] = i_dc
    if Q[m, L.DCLINK] == IDEAL:
        B[m, L.ISRC] = i_dc
        return
    v = B[m, L.VDC]
    i_s = B[m, L.ISRC]
    kff = Q[m, K.KFF_DC]
    ref = (1.0 - kff) * Q[m, K.PDC] + kff * i_dc + Q[m, K.KDC] * (1.0 - v)
    B[m, L.VDC] = v + h * (i_s - i_dc) / Q[m, K.CDC]
    i_s += h * (ref - i_s) / Q[m, K.TAU_DC]
    B[m, L.ISRC] = min(max(i_s, Q[m, K.IDC_MIN]), Q[m, K.IDC_MAX])
