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
by this model). States: S1, S2 (F1), S3, S4 (F2), S5, S6 (lead-lags), S7
(washout). Initialised at equilibrium with the input's
steady value u_0: every filter at u_0 (derivative states 0), the washout's state at
K_S u_0, V_S = 0.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, model_validator

from zigrid_cli._numba import jit_inline
from zigrid_cli.machines import layout as L

K = L.PAR.take("stabilizer", "PSS_IN", "PSS_KIN", "PA1", "PA2", "PA3", "PA4", "PA5", "PA6", "PT1", "PT2", "PT3", "PT4",
               "PT5", "PT6", "PKS", "PLSMAX", "PLSMIN", "PVCU", "PVCL")
S = L.STATE.take("stabilizer", "S1", "S2", "S3", "S4", "S5", "S6", "S7")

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

    def pack(self, row: np.ndarray, k_base: float = 1.0, **_) -> None:
        """``k_base`` = S_base / MBASE (the power input from the system base to the machine's)."""
        row[K.PSS_IN], row[K.PSS_KIN] = float(self.input_code), k_base
        row[K.PA1], row[K.PA2], row[K.PA3], row[K.PA4], row[K.PA5], row[K.PA6] = (
            self.a1_s, self.a2_s2, self.a3_s, self.a4_s2, self.a5_s, self.a6_s2)
        row[K.PT1], row[K.PT2], row[K.PT3], row[K.PT4], row[K.PT5], row[K.PT6] = (
            self.t1_s, self.t2_s, self.t3_s, self.t4_s, self.t5_s, self.t6_s)
        row[K.PKS], row[K.PLSMAX], row[K.PLSMIN] = self.ks, self.ls_max_pu, self.ls_min_pu
        row[K.PVCU] = self.vcu_pu if self.vcu_pu > 0 else 999.0
        row[K.PVCL] = self.vcl_pu if self.vcl_pu > 0 else -999.0

    def input_value(self, te: float, k_base: float, vt: float) -> float:
        """The input's steady value (w = 1) at electrical torque ``te`` and bus voltage ``vt``."""
        return {1: 0.0, 3: te * k_base, 5: vt}[self.input_code]

    def init_states(self, u0: float, x: np.ndarray) -> None:
        x[S.S1], x[S.S2], x[S.S4] = u0, 0.0, u0
        x[S.S3] = 0.0 if self.a4_s2 > 0 else u0  # F2's derivative state, or its first-order state
        x[S.S5], x[S.S6], x[S.S7] = u0, u0, self.ks * u0


PARAMS = (IeeestParams,)


@jit_inline
def derivs(P, m, x, w, te, vt, out):
    """IEEEST stabiliser derivatives into ``out[m]``; returns its output V_S."""
    if P[m, K.PSS_IN] == 1.0:
        u = w - 1.0  # rotor speed deviation, pu
    elif P[m, K.PSS_IN] == 5.0:
        u = vt  # bus voltage magnitude, pu
    else:
        u = te * P[m, K.PSS_KIN]  # electrical power (air-gap), on the machine base
    # F1 = 1/(1 + A1 s + A2 s^2)
    if P[m, K.PA2] > 0.0:
        out[m, S.S1] = x[m, S.S2]
        out[m, S.S2] = (u - x[m, S.S1] - P[m, K.PA1] * x[m, S.S2]) / P[m, K.PA2]
        y = x[m, S.S1]
    elif P[m, K.PA1] > 0.0:
        out[m, S.S1] = (u - x[m, S.S1]) / P[m, K.PA1]
        out[m, S.S2] = 0.0
        y = x[m, S.S1]
    else:
        out[m, S.S1] = 0.0
        out[m, S.S2] = 0.0
        y = u
    # F2 = (1 + A5 s + A6 s^2)/(1 + A3 s + A4 s^2)
    if P[m, K.PA4] > 0.0:
        d3 = (y - x[m, S.S4] - P[m, K.PA3] * x[m, S.S3]) / P[m, K.PA4]
        out[m, S.S3] = d3
        out[m, S.S4] = x[m, S.S3]
        y = x[m, S.S4] + P[m, K.PA5] * x[m, S.S3] + P[m, K.PA6] * d3
    elif P[m, K.PA3] > 0.0:
        out[m, S.S3] = (y - x[m, S.S3]) / P[m, K.PA3]
        out[m, S.S4] = 0.0
        y = x[m, S.S3] + P[m, K.PA5] / P[m, K.PA3] * (y - x[m, S.S3])
    else:
        out[m, S.S3] = 0.0
        out[m, S.S4] = 0.0
    # lead-lags (1 + s T1)/(1 + s T2), (1 + s T3)/(1 + s T4); T2, T4 = 0: unit gain
    if P[m, K.PT2] > 0.0:
        out[m, S.S5] = (y - x[m, S.S5]) / P[m, K.PT2]
        y = x[m, S.S5] + P[m, K.PT1] / P[m, K.PT2] * (y - x[m, S.S5])
    else:
        out[m, S.S5] = 0.0
    if P[m, K.PT4] > 0.0:
        out[m, S.S6] = (y - x[m, S.S6]) / P[m, K.PT4]
        y = x[m, S.S6] + P[m, K.PT3] / P[m, K.PT4] * (y - x[m, S.S6])
    else:
        out[m, S.S6] = 0.0
    # K_S, then the washout T5 s/(1 + s T6) (T5 = 0: the lag 1/(1 + s T6))
    y = P[m, K.PKS] * y
    out[m, S.S7] = (y - x[m, S.S7]) / P[m, K.PT6]
    if P[m, K.PT5] > 0.0:
        y = P[m, K.PT5] / P[m, K.PT6] * (y - x[m, S.S7])
    else:
        y = x[m, S.S7]
    y = min(max(y, P[m, K.PLSMIN]), P[m, K.PLSMAX])
    if vt <= P[m, K.PVCL] or vt >= P[m, K.PVCU]:
        return 0.0  # output cut off outside (V_CL, V_CU)
    return y


#: PSS/E DYR records read as this model, with their number of values
DYR = {"IEEEST": 19}
#: IEEEST input codes (ICS) in PSS/E, for the message that refuses the ones not here
ICS_ALL = {0: "none", 1: "rotor speed deviation", 2: "bus frequency deviation", 3: "electrical power",
           4: "accelerating power", 5: "bus voltage", 6: "derivative of the bus voltage"}
#: the input codes this model has
ICS = {1: "rotor speed deviation", 3: "electrical power", 5: "bus voltage"}


def from_dyr(record: str, c: list[float], fail, **_) -> dict:
    """ICS IB A1 .. A6 T1 .. T6 KS LSMAX LSMIN VCU VCL."""
    ics, ib = c[0], c[1]
    if ics not in ICS:
        what = ICS_ALL.get(int(ics), "unknown") if float(ics).is_integer() else "unknown"
        fail(f"input signal code ICS = {ics:g} ({what}) is not supported (zigrid has "
             + ", ".join(f"{k}: {v}" for k, v in ICS.items()) + ")", field="ICS")
    if ib != 0:
        fail(f"a remote bus for the input (IB = {ib:g}) is not supported", field="IB")
    keys = ("a1_s", "a2_s2", "a3_s", "a4_s2", "a5_s", "a6_s2", "t1_s", "t2_s", "t3_s", "t4_s", "t5_s", "t6_s", "ks",
            "ls_max_pu", "ls_min_pu", "vcu_pu", "vcl_pu")
    return {"model": "ieeest", "input_code": int(ics), **dict(zip(keys, c[2:19]))}
