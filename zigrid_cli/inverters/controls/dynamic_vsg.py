"""The paper's VSG with dynamic inertia and damping (docs/models.md).

Per unit on the unit's rating; ``P_out`` the filtered terminal power, ``ω`` the
per-unit frequency deviation, ``θ`` the angle relative to the rated-frequency
frame, ``ω_b`` the rated angular frequency (rad/s)::

    τ_ω dω/dt = −ω + α (P_ref − P_out)
    dθ/dt     = ω_b (ω − c_ω γ)
    τ_γ dγ/dt = −γ + max(0, P_out − P_max) + min(0, P_out − P_min)
    θ_set     = θ − c_θ γ
    α         = clip(α_min + c_α |γ|, α_min, α_max)
    f_unit    = f_n (1 + ω − c_ω γ)

Virtual inertia 2H = τ_ω/α and damping D = 1/α. The default α ∈ [0.005, 0.02]
with τ_ω = 1 s is the paper's Table II (inverter inertia 25-100, damping 50-200,
both finite): inside its limits the unit is a VSG with 2H = 200 s and D = 200 pu,
so units share a lasting deficit by droop and a unit whose demand exceeds P_max
settles on it. α_min = 0 is the isochronous option (the grid returns to rated
frequency, but nothing restores the angles of units whose share was pushed
back inside their limits). ``|γ|`` in α is our resolution of the
paper's α = c_α γ (whose sign would push the power the wrong way at P_min).

Defaults and why (eigenvalues in docs/vsg-tuning.md, from ``analysis/vsg_smib.py``):
τ_ω = 1 s and α ∈ [0.005, 0.02] give 2H = τ_ω/α ∈ [50, 200] s and D = 1/α ∈
[50, 200] pu; c_θ = 3 damps the loop that holds a limit (ζ ≥ 0.5, strong to
weak grid); c_ω = 0.3 keeps the settled excess over P_max, about
|ω_grid| / (c_ω + c_α (P_max − P_ref)), within 1 % for grids up to ~0.25 Hz off;
c_α = 1 lets α reach α_max at a 2 % excess.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import ConfigDict, Field, model_validator

from zigrid_cli._numba import jit_inline
from zigrid_cli.inverters import layout as L
from zigrid_cli.inverters.controls.base import ControlLaw

K = L.PAR.take("control", "TAU_W", "ALPHA_MIN", "ALPHA_MAX", "C_ALPHA", "C_THETA", "C_OMEGA", "TAU_G")
S = L.STATE.take("control", "W", "GAMMA")
A = L.ALG.take("control", "ALPHA")  # α = 1/D, reported


class DynamicVsgParams(ControlLaw):
    """The dynamic VSG's parameters, per unit on the unit's rating (powers) and the
    rated frequency (ω); time constants in s."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    control: Literal["dynamic_vsg"] = Field(default="dynamic_vsg", description="the control law (set by the unit's control:)",
                                            json_schema_extra={"unit": "-"})
    tau_omega: float = Field(default=1.0, gt=0, description="VSG time constant tau_omega (2H = tau_omega / alpha)",
                             json_schema_extra={"unit": "s"})
    alpha_min: float = Field(default=0.005, ge=0, description="lower bound of alpha (= 1/D): 2H = tau/alpha <= 200 s, "
                             "the paper's Table II (0: isochronous inside the limits)", json_schema_extra={"unit": "pu/pu"})
    alpha_max: float = Field(default=0.02, gt=0, description="upper bound of alpha: 2H = tau/alpha >= 50 s",
                             json_schema_extra={"unit": "pu/pu"})
    c_alpha: float = Field(default=1.0, ge=0, description="increase of alpha per pu of the penalty gamma",
                           json_schema_extra={"unit": "pu/pu"})
    c_theta: float = Field(default=3.0, ge=0, description="angle shift per pu of the penalty gamma (damps the loop that holds a limit)",
                           json_schema_extra={"unit": "rad/pu"})
    c_omega: float = Field(default=0.3, ge=0, description="frequency shift per pu of the penalty gamma",
                           json_schema_extra={"unit": "pu/pu"})
    tau_gamma: float = Field(default=0.1, gt=0, description="time constant of the filter of the power-limit penalty gamma",
                             json_schema_extra={"unit": "s"})

    @model_validator(mode="after")
    def _alpha_range(self) -> "DynamicVsgParams":
        # clip(., alpha_min, alpha_max) with the bounds swapped would pin alpha at alpha_max
        if self.alpha_min > self.alpha_max:
            raise ValueError(f"alpha_min ({self.alpha_min:g}) must not exceed alpha_max ({self.alpha_max:g})")
        return self

    def pack(self, row: np.ndarray) -> None:
        row[K.TAU_W], row[K.ALPHA_MIN], row[K.ALPHA_MAX] = self.tau_omega, self.alpha_min, self.alpha_max
        row[K.C_ALPHA], row[K.C_THETA], row[K.C_OMEGA], row[K.TAU_G] = self.c_alpha, self.c_theta, self.c_omega, self.tau_gamma

    def init_states(self, q: np.ndarray, y: np.ndarray, b: np.ndarray, s: complex, ref: complex) -> None:
        b[A.ALPHA] = q[K.ALPHA_MIN]  # γ = 0


PARAMS = (DynamicVsgParams,)


@jit_inline
def derivs(Q, m, Y, wb, out, B):
    p_out = Y[m, L.PF]
    g = Y[m, S.GAMMA]
    alpha = min(max(Q[m, K.ALPHA_MIN] + Q[m, K.C_ALPHA] * abs(g), Q[m, K.ALPHA_MIN]), Q[m, K.ALPHA_MAX])
    out[m, S.W] = (-Y[m, S.W] + alpha * (Q[m, L.PREF] - p_out)) / Q[m, K.TAU_W]
    out[m, L.THETA] = wb * (Y[m, S.W] - Q[m, K.C_OMEGA] * g)
    pen = max(0.0, p_out - Q[m, L.PMAX]) + min(0.0, p_out - Q[m, L.PMIN])
    out[m, S.GAMMA] = (-g + pen) / Q[m, K.TAU_G]
    B[m, A.ALPHA] = alpha
    B[m, L.FREQ_PU] = 1.0 + Y[m, S.W] - Q[m, K.C_OMEGA] * g
    return Y[m, L.THETA] - Q[m, K.C_THETA] * g


@jit_inline
def dtheta_set(Q, m, F):
    """dθ_set/dt = dθ/dt − c_θ dγ/dt."""
    return F[m, L.THETA] - Q[m, K.C_THETA] * F[m, S.GAMMA]
