"""IEEEST power-system stabiliser (PSS/E; ANDES 2.0.0 andes/models/pss/ieeest.py).
Per unit, time constants in s (A2, A4, A6 in s^2)::

    u    = w - 1 (input code 1: rotor speed deviation),  T_e S_base/MBASE (3: electrical power, machine rating),
           or V_t (5: the unit's bus voltage magnitude, pu; as ANDES's MODE 5)
    y_1  = 1/(1 + A1 s + A2 s^2) u
    y_2  = (1 + A5 s + A6 s^2)/(1 + A3 s + A4 s^2) y_1
    y_3  = (1 + s T1)/(1 + s T2) (1 + s T3)/(1 + s T4) y_2
    V_SS = clamp(K_S T5 s/(1 + s T6) y_3, L_Smin, L_Smax)      (T5 = 0: K_S/(1 + s T6), ANDES's WashoutOrLag)
    V_S  = V_SS while V_CL < V_t < V_CU, else 0                (V_CU, V_CL = 0: no cut-off)

V_S adds into the exciter's summing junction (every exciter model). Degenerate
filters: A2 = 0 makes F1 first order (A1 = 0: a unit gain); A4 = 0 makes F2 the
lead-lag (1 + A5 s)/(1 + A3 s) (A3 = 0 too: a unit gain; A6 must then be 0, A5
too); T2 = 0 (T4 = 0) makes that lead-lag a unit gain, as ANDES's zero_out does.
(ANDES bypasses F2 entirely when A4 = 0; the ANDES cases have A4 = 0 with A3 = A5
= 0 or A4 > 0, where the two readings agree.)

Input codes 2 (bus frequency), 4 (accelerating power), 6 (the bus voltage's
derivative) and a remote bus are not supported (refused by the PSS/E reader and
by this model). States (layout.py): S1, S2 (F1), S3, S4 (F2), S5, S6 (lead-lags),
S7 (washout); model code PSS_IEEEST. Initialised at equilibrium with the input's
steady value u_0: every filter at u_0 (derivative states 0), the washout's state at
K_S u_0, V_S = 0.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, model_validator

from zigrid_cli.machines import layout as L

INPUT_CODES = {1: "rotor speed deviation", 3: "electrical power"}


class IeeestParams(BaseModel):
    """IEEEST data, per unit (the output on the exciter's voltage base; the power
    input on the machine's rating), time constants in s."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    model: Literal["ieeest"] = Field(default="ieeest", description="stabiliser model", json_schema_extra={"unit": "-"})
    input_code: Literal[1, 3, 5] = Field(description="input signal (PSS/E ICS): 1 rotor speed deviation (pu), "
                                         "3 electrical power (pu on the machine rating), 5 bus voltage (pu)",
                                         json_schema_extra={"unit": "-"})
    a1_s: float = Field(default=0.0, ge=0, description="filter F1 denominator A1", json_schema_extra={"unit": "s"})
    a2_s2: float = Field(default=0.0, ge=0, description="filter F1 denominator A2", json_schema_extra={"unit": "s^2"})
    a3_s: float = Field(default=0.0, ge=0, description="filter F2 denominator A3", json_schema_extra={"unit": "s"})
    a4_s2: float = Field(default=0.0, ge=0, description="filter F2 denominator A4", json_schema_extra={"unit": "s^2"})
    a5_s: float = Field(default=0.0, ge=0, description="filter F2 numerator A5", json_schema_extra={"unit": "s"})
    a6_s2: float = Field(default=0.0, ge=0, description="filter F2 numerator A6", json_schema_extra={"unit": "s^2"})
    t1_s: float = Field(default=0.0, ge=0, description="first lead-lag, lead T1", json_schema_extra={"unit": "s"})
    t2_s: float = Field(default=0.0, ge=0, description="first lead-lag, lag T2 (0: unit gain)", json_schema_extra={"unit": "s"})
    t3_s: float = Field(default=0.0, ge=0, description="second lead-lag, lead T3", json_schema_extra={"unit": "s"})
    t4_s: float = Field(default=0.0, ge=0, description="second lead-lag, lag T4 (0: unit gain)", json_schema_extra={"unit": "s"})
    t5_s: float = Field(ge=0, description="washout numerator T5 (0: a lag)", json_schema_extra={"unit": "s"})
    t6_s: float = Field(gt=0, description="washout denominator T6", json_schema_extra={"unit": "s"})
    ks: float = Field(description="stabiliser gain K_S", json_schema_extra={"unit": "pu/pu"})
    ls_max_pu: float = Field(description="output limit L_Smax", json_schema_extra={"unit": "pu"})
    ls_min_pu: float = Field(description="output limit L_Smin", json_schema_extra={"unit": "pu"})
    vcu_pu: float = Field(default=0.0, ge=0, description="terminal voltage above which the output is cut off (0: none)",
                          json_schema_extra={"unit": "pu"})
    vcl_pu: float = Field(default=0.0, ge=0, description="terminal voltage below which the output is cut off (0: none)",
                          json_schema_extra={"unit": "pu"})

    @model_validator(mode="after")
    def _proper(self) -> "IeeestParams":
        if self.a4_s2 == 0 and self.a6_s2 != 0:
            raise ValueError("IEEEST filter F2 with A4 = 0 needs A6 = 0 (an improper transfer function)")
        if self.a4_s2 == 0 and self.a3_s == 0 and self.a5_s != 0:
            raise ValueError("IEEEST filter F2 with A3 = A4 = 0 needs A5 = 0 (an improper transfer function)")
        if self.ls_min_pu > self.ls_max_pu:
            raise ValueError("IEEEST needs L_Smin <= L_Smax")
        return self

    def pack(self, row: np.ndarray, k_base: float = 1.0) -> None:
        """``k_base`` = S_base / MBASE (the power input from the system base to the machine's)."""
        row[L.PSS] = L.PSS_IEEEST
        row[L.NX] = L.N_STATE
        row[L.PSS_IN], row[L.PSS_KIN] = float(self.input_code), k_base
        row[L.PA1], row[L.PA2], row[L.PA3], row[L.PA4], row[L.PA5], row[L.PA6] = (
            self.a1_s, self.a2_s2, self.a3_s, self.a4_s2, self.a5_s, self.a6_s2)
        row[L.PT1], row[L.PT2], row[L.PT3], row[L.PT4], row[L.PT5], row[L.PT6] = (
            self.t1_s, self.t2_s, self.t3_s, self.t4_s, self.t5_s, self.t6_s)
        row[L.PKS], row[L.PLSMAX], row[L.PLSMIN] = self.ks, self.ls_max_pu, self.ls_min_pu
        row[L.PVCU] = self.vcu_pu if self.vcu_pu > 0 else 999.0
        row[L.PVCL] = self.vcl_pu if self.vcl_pu > 0 else -999.0

    def input_value(self, te: float, k_base: float, vt: float) -> float:
        """The input's steady value (w = 1) at electrical torque ``te`` and bus voltage ``vt``."""
        return {1: 0.0, 3: te * k_base, 5: vt}[self.input_code]

    def init_states(self, u0: float, x: np.ndarray) -> None:
        x[L.S1], x[L.S2], x[L.S4] = u0, 0.0, u0
        x[L.S3] = 0.0 if self.a4_s2 > 0 else u0  # F2's derivative state, or its first-order state
        x[L.S5], x[L.S6], x[L.S7] = u0, u0, self.ks * u0
