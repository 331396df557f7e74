"""STAB2A power-sensitive stabilising unit (ASEA), as PSS/E models it (PSS/E Model
Library, STAB2A; OpenIPSL's Electrical/Controls/PSSE/PSS/STAB2A.mo reads it the same
way). Per unit (the output on the exciter's voltage base; the power input on the
machine's rating), time constants in s::

    u    = P_e = T_e S_base/MBASE                              (electrical power, machine rating)
    y_1  = -K_2 s T_2/(1 + s T_2) u                            (three washouts, the first negated)
    y_2  =  K_2 s T_2/(1 + s T_2) y_1
    y_3  =  K_2 s T_2/(1 + s T_2) y_2
    y_4  =  K_3/(1 + s T_3) y_3 + K_4 y_3                       (T_3 = 0: K_3 y_3 + K_4 y_3)
    V_S  =  clamp(K_5/(1 + s T_5) K_5/(1 + s T_5) y_4, -H_LIM, H_LIM)   (T_5 = 0: K_5^2 y_4)

so that, with the limit inactive, V_S = -K_2^3 (s T_2)^3/(1 + s T_2)^3 (K_3/(1 + s T_3)
+ K_4) K_5^2/(1 + s T_5)^2 P_e. V_S adds into the exciter's summing junction (every
exciter model). The electrical power is the machine's air-gap power T_e on the
machine's rating (as IEEEST's input code 3 and ANDES's stabilisers; PSS/E's PELEC
is the terminal power: the two differ by the stator's R_a losses). T_2 must be > 0
(the washouts).

States (the stabiliser's shared columns S1..S7): S1, S2, S3 the washouts' lags, S4
the T_3 lag, S5, S6 the T_5 lags. Initialised at equilibrium from the input's
steady value u_0: S1 = u_0, every other state 0 (the washouts' steady outputs are
zero), V_S = 0.

PSS/E DYR record (8 CONs): K2 T2 K3 T3 K4 K5 T5 HLIM.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from zigrid_cli._numba import jit_inline
from zigrid_cli.machines import layout as L
from zigrid_cli.machines.stabilizers.st2cut import lag

K = L.PAR.take("stabilizer", "PSS_KIN", "SK2", "SIT2", "SK3", "SIT3", "SK4", "SK5", "SIT5", "SHLIM")
S = L.STATE.take("stabilizer", "S1", "S2", "S3", "S4", "S5", "S6")


def _inv(x: float) -> float:
    return 1.0 / x if x != 0.0 else 0.0


class Stab2aParams(BaseModel):
    """STAB2A data, per unit (the output on the exciter's voltage base; the power input
    on the machine's rating), time constants in s."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    model: Literal["stab2a"] = Field(default="stab2a", description="stabiliser model", json_schema_extra={"unit": "-"})
    k2: float = Field(description="washout gain K2 (each of the three)", json_schema_extra={"unit": "pu/pu"})
    t2_s: float = Field(gt=0, description="washout time constant T2", json_schema_extra={"unit": "s"})
    k3: float = Field(description="low-pass branch gain K3", json_schema_extra={"unit": "pu/pu"})
    t3_s: float = Field(ge=0, description="low-pass branch time constant T3 (0: a gain)", json_schema_extra={"unit": "s"})
    k4: float = Field(description="proportional branch gain K4", json_schema_extra={"unit": "pu/pu"})
    k5: float = Field(description="output lag gain K5 (each of the two)", json_schema_extra={"unit": "pu/pu"})
    t5_s: float = Field(ge=0, description="output lag time constant T5 (each of the two; 0: gains)",
                        json_schema_extra={"unit": "s"})
    h_lim_pu: float = Field(ge=0, description="output limit H_LIM (the output in [-H_LIM, H_LIM])",
                            json_schema_extra={"unit": "pu"})

    def pack(self, row: np.ndarray, k_base: float = 1.0, **_) -> None:
        """``k_base`` = S_base / MBASE (the power input from the system base to the machine's)."""
        row[K.PSS_KIN] = k_base
        row[K.SK2], row[K.SIT2], row[K.SK3], row[K.SIT3] = self.k2, 1.0 / self.t2_s, self.k3, _inv(self.t3_s)
        row[K.SK4], row[K.SK5], row[K.SIT5], row[K.SHLIM] = self.k4, self.k5, _inv(self.t5_s), self.h_lim_pu

    def input_value(self, te: float, k_base: float, vt: float) -> float:
        """The input's steady value (the electrical power on the machine's rating)."""
        return te * k_base

    def init_states(self, u0: float, x: np.ndarray) -> None:
        x[S.S1] = u0
        x[S.S2] = x[S.S3] = x[S.S4] = x[S.S5] = x[S.S6] = 0.0


PARAMS = (Stab2aParams,)


@jit_inline
def derivs(P, m, x, w, te, vt, out):
    """STAB2A derivatives into ``out[m]``; returns its output V_S."""
    u = te * P[m, K.PSS_KIN]
    k2, it2 = P[m, K.SK2], P[m, K.SIT2]
    # K2 s T2/(1 + s T2) y = K2 (y - x), T2 dx/dt = y - x
    out[m, S.S1] = (u - x[m, S.S1]) * it2
    y = -k2 * (u - x[m, S.S1])
    out[m, S.S2] = (y - x[m, S.S2]) * it2
    y = k2 * (y - x[m, S.S2])
    out[m, S.S3] = (y - x[m, S.S3]) * it2
    y = k2 * (y - x[m, S.S3])
    y = lag(x, out, m, S.S4, P[m, K.SK3] * y, P[m, K.SIT3]) + P[m, K.SK4] * y
    y = lag(x, out, m, S.S5, P[m, K.SK5] * y, P[m, K.SIT5])
    y = lag(x, out, m, S.S6, P[m, K.SK5] * y, P[m, K.SIT5])
    return min(max(y, -P[m, K.SHLIM]), P[m, K.SHLIM])


#: PSS/E DYR records read as this model, with their number of values
DYR = {"STAB2A": 8}


def from_dyr(record: str, c: list[float], fail, **_) -> dict:
    """CONs: K2 T2 K3 T3 K4 K5 T5 HLIM."""
    if c[1] <= 0:
        fail(f"T2 = {c[1]:g}: the washouts' time constant must be > 0", field="T2")
    keys = ("k2", "t2_s", "k3", "t3_s", "k4", "k5", "t5_s", "h_lim_pu")
    return {"model": "stab2a", **dict(zip(keys, c[:8]))}
