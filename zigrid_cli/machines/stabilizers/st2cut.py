"""ST2CUT dual-input power-system stabiliser (PSS/E; as ANDES 2.0.0 implements it,
andes/models/pss/st2cut.py). Per unit (the output on the exciter's voltage base; the
power input on the machine's rating), time constants in s::

    u_k  = 0 (input code 0: no signal),  w - 1 (1: rotor speed deviation),
           T_e S_base/MBASE (3: electrical power, machine rating),
           V_t (5: the unit's bus voltage magnitude)                       k = 1, 2 (MODE, MODE2)
    y_k  = K_k/(1 + s T_k) u_k                                            (transducers; T_k = 0: K_k u_k)
    y_W  = T3 s/(1 + s T4) (y_1 + y_2)                                    (washout; T3 = 0: 1/(1 + s T4), ANDES's WashoutOrLag)
    y_L  = (1 + s T5)/(1 + s T6) (1 + s T7)/(1 + s T8) (1 + s T9)/(1 + s T10) y_W
                                                                          (T6, T8, T10 = 0: that lead-lag a unit gain, zero_out)
    V_SS = clamp(y_L, L_Smin, L_Smax)
    V_S  = V_SS while V_t0 + V_CL < V_t < V_t0 + V_CU, else 0             (V_CU = 0: +999, V_CL = 0: -999)

V_S adds into the exciter's summing junction (every exciter model). The voltage
cut-offs are taken relative to the initial bus voltage V_t0, as ANDES 2.0.0 reads
ST2CUT (its VOU = VCU + v0, VOL = VCL + v0; IEEEST's are absolute): with the usual
PSS/E data VCU = VCL = 0 (no cut-off) the readings agree.

Input codes 2 (bus frequency), 4 (accelerating power: ANDES takes T_m - T_m0),
6 (the bus voltage's derivative) and remote buses are not supported (the stabiliser
is given the rotor speed, the electrical torque and the bus voltage; refused by the
PSS/E reader and by this model). T3 = 0 (a lag in place of the washout) needs every
input's steady value to be zero (codes 0, 1, or a gain of 0), else the output is not
zero at the steady start.

States (the stabiliser's shared columns S1..S7): S1, S2 the transducers, S3 the
washout, S4, S5, S6 the lead-lags, S7 the initial bus voltage V_t0 (a constant: its
derivative is zero). Initialised at equilibrium from the inputs' steady values
u_k0: S1 = K_1 u_10, S2 = K_2 u_20, S3 = S1 + S2, the lead-lags at 0 (the washout's
steady output), V_S = 0.

PSS/E DYR record (ICONs MODE BUSR MODE2 BUSR2, CONs K1 K2 T1 .. T10 LSMAX LSMIN VCU VCL;
20 values, andes/io/psse-dyr.yaml's order).
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, model_validator

from zigrid_cli._numba import jit_inline
from zigrid_cli.machines import layout as L

K = L.PAR.take("stabilizer", "PSS_IN", "PSS_IN2", "PSS_KIN", "CK1", "CK2", "CIT1", "CIT2", "CT3", "CIT4", "CT3T4",
               "CIT6", "CLR1", "CIT8", "CLR2", "CIT10", "CLR3", "PLSMAX", "PLSMIN", "CVCU", "CVCL")
S = L.STATE.take("stabilizer", "S1", "S2", "S3", "S4", "S5", "S6", "S7")

#: the input codes this model has
ICS = {0: "no signal", 1: "rotor speed deviation", 3: "electrical power", 5: "bus voltage"}
#: ST2CUT input codes in PSS/E (and ANDES), for the message that refuses the ones not here
ICS_ALL = {0: "no signal", 1: "rotor speed deviation", 2: "bus frequency deviation", 3: "electrical power",
           4: "accelerating power", 5: "bus voltage", 6: "derivative of the bus voltage"}
#: the voltage cut-off of a VCU / VCL of 0 (none), as ANDES
V_NONE = 999.0


def _inv(x: float) -> float:
    return 1.0 / x if x != 0.0 else 0.0


class St2cutParams(BaseModel):
    """ST2CUT data, per unit (the output on the exciter's voltage base; the power input
    on the machine's rating), time constants in s."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    model: Literal["st2cut"] = Field(default="st2cut", description="stabiliser model", json_schema_extra={"unit": "-"})
    input_code: Literal[0, 1, 3, 5] = Field(description="first input signal (PSS/E MODE): 0 none, 1 rotor speed "
                                            "deviation (pu), 3 electrical power (pu on the machine rating), 5 bus "
                                            "voltage (pu)", json_schema_extra={"unit": "-"})
    input_code2: Literal[0, 1, 3, 5] = Field(default=0, description="second input signal (PSS/E MODE2), codes as "
                                             "input_code", json_schema_extra={"unit": "-"})
    k1: float = Field(default=1.0, description="first input's transducer gain K1", json_schema_extra={"unit": "pu/pu"})
    k2: float = Field(default=0.0, description="second input's transducer gain K2", json_schema_extra={"unit": "pu/pu"})
    t1_s: float = Field(default=0.0, ge=0, description="first transducer time constant T1 (0: none)", json_schema_extra={"unit": "s"})
    t2_s: float = Field(default=0.0, ge=0, description="second transducer time constant T2 (0: none)", json_schema_extra={"unit": "s"})
    t3_s: float = Field(ge=0, description="washout numerator T3 (0: a lag 1/(1 + s T4))", json_schema_extra={"unit": "s"})
    t4_s: float = Field(gt=0, description="washout denominator T4", json_schema_extra={"unit": "s"})
    t5_s: float = Field(default=0.0, ge=0, description="first lead-lag, lead T5", json_schema_extra={"unit": "s"})
    t6_s: float = Field(default=0.0, ge=0, description="first lead-lag, lag T6 (0: unit gain)", json_schema_extra={"unit": "s"})
    t7_s: float = Field(default=0.0, ge=0, description="second lead-lag, lead T7", json_schema_extra={"unit": "s"})
    t8_s: float = Field(default=0.0, ge=0, description="second lead-lag, lag T8 (0: unit gain)", json_schema_extra={"unit": "s"})
    t9_s: float = Field(default=0.0, ge=0, description="third lead-lag, lead T9", json_schema_extra={"unit": "s"})
    t10_s: float = Field(default=0.0, ge=0, description="third lead-lag, lag T10 (0: unit gain)", json_schema_extra={"unit": "s"})
    ls_max_pu: float = Field(description="output limit L_Smax", json_schema_extra={"unit": "pu"})
    ls_min_pu: float = Field(description="output limit L_Smin", json_schema_extra={"unit": "pu"})
    vcu_pu: float = Field(default=0.0, description="output cut off when the bus voltage exceeds its initial value by "
                          "more than V_CU (0: none)", json_schema_extra={"unit": "pu"})
    vcl_pu: float = Field(default=0.0, description="output cut off when the bus voltage is below its initial value "
                          "plus V_CL (0: none)", json_schema_extra={"unit": "pu"})

    @model_validator(mode="after")
    def _consistent(self) -> "St2cutParams":
        if self.ls_min_pu > self.ls_max_pu:
            raise ValueError("ST2CUT needs L_Smin <= L_Smax")
        steady = [c for c, k in ((self.input_code, self.k1), (self.input_code2, self.k2)) if c in (3, 5) and k != 0]
        if self.t3_s == 0 and steady:
            raise ValueError(f"ST2CUT with T3 = 0 (a lag, no washout) and input code {steady[0]} (a non-zero steady "
                             "value) would not start at zero output; give T3 > 0")
        return self

    def pack(self, row: np.ndarray, k_base: float = 1.0, **_) -> None:
        """``k_base`` = S_base / MBASE (the power input from the system base to the
        machine's); reciprocals and ratios of the time constants (the step divides nothing)."""
        row[K.PSS_IN], row[K.PSS_IN2], row[K.PSS_KIN] = float(self.input_code), float(self.input_code2), k_base
        row[K.CK1], row[K.CK2], row[K.CIT1], row[K.CIT2] = self.k1, self.k2, _inv(self.t1_s), _inv(self.t2_s)
        row[K.CT3], row[K.CIT4], row[K.CT3T4] = self.t3_s, 1.0 / self.t4_s, self.t3_s / self.t4_s
        for lead, lag, it, lr in ((self.t5_s, self.t6_s, K.CIT6, K.CLR1), (self.t7_s, self.t8_s, K.CIT8, K.CLR2),
                                  (self.t9_s, self.t10_s, K.CIT10, K.CLR3)):
            row[it], row[lr] = _inv(lag), (lead / lag if lag > 0 else 1.0)
        row[K.PLSMAX], row[K.PLSMIN] = self.ls_max_pu, self.ls_min_pu
        row[K.CVCU] = self.vcu_pu if self.vcu_pu != 0 else V_NONE
        row[K.CVCL] = self.vcl_pu if self.vcl_pu != 0 else -V_NONE

    def input_value(self, te: float, k_base: float, vt: float) -> tuple[float, float, float]:
        """The inputs' steady values (w = 1) at electrical torque ``te`` and bus voltage
        ``vt``, and ``vt`` itself (the cut-offs' reference)."""
        value = {0: 0.0, 1: 0.0, 3: te * k_base, 5: vt}
        return value[self.input_code], value[self.input_code2], vt

    def init_states(self, u0: tuple[float, float, float], x: np.ndarray) -> None:
        u1, u2, vt0 = u0
        x[S.S1], x[S.S2] = self.k1 * u1, self.k2 * u2
        x[S.S3] = x[S.S1] + x[S.S2]
        x[S.S4] = x[S.S5] = x[S.S6] = 0.0
        x[S.S7] = vt0


PARAMS = (St2cutParams,)


@jit_inline
def _signal(code, w, p, vt):
    """Input signal of code ``code``: speed deviation, power ``p`` (machine base), bus voltage."""
    if code == 1.0:
        return w - 1.0
    if code == 3.0:
        return p
    if code == 5.0:
        return vt
    return 0.0


@jit_inline
def lag(x, out, m, col, u, it):
    """A lag of unit gain (state ``col``; ``it`` = 1/T, 0: no lag)."""
    if it > 0.0:
        out[m, col] = (u - x[m, col]) * it
        return x[m, col]
    out[m, col] = 0.0
    return u


@jit_inline
def _lead_lag(x, out, m, col, u, it, lr):
    """(1 + s T_lead)/(1 + s T_lag) (``it`` = 1/T_lag, ``lr`` = T_lead/T_lag; T_lag = 0: unit gain)."""
    out[m, col] = (u - x[m, col]) * it
    return x[m, col] + lr * (u - x[m, col])


@jit_inline
def derivs(P, m, x, w, te, vt, out):
    """ST2CUT derivatives into ``out[m]``; returns its output V_S."""
    p = te * P[m, K.PSS_KIN]
    y1 = lag(x, out, m, S.S1, P[m, K.CK1] * _signal(P[m, K.PSS_IN], w, p, vt), P[m, K.CIT1])
    y2 = lag(x, out, m, S.S2, P[m, K.CK2] * _signal(P[m, K.PSS_IN2], w, p, vt), P[m, K.CIT2])
    u = y1 + y2
    # washout T3 s/(1 + s T4), or (T3 = 0) the lag 1/(1 + s T4)
    out[m, S.S3] = (u - x[m, S.S3]) * P[m, K.CIT4]
    y = P[m, K.CT3T4] * (u - x[m, S.S3]) if P[m, K.CT3] > 0.0 else x[m, S.S3]
    y = _lead_lag(x, out, m, S.S4, y, P[m, K.CIT6], P[m, K.CLR1])
    y = _lead_lag(x, out, m, S.S5, y, P[m, K.CIT8], P[m, K.CLR2])
    y = _lead_lag(x, out, m, S.S6, y, P[m, K.CIT10], P[m, K.CLR3])
    y = min(max(y, P[m, K.PLSMIN]), P[m, K.PLSMAX])
    out[m, S.S7] = 0.0  # the initial bus voltage, held
    if vt <= x[m, S.S7] + P[m, K.CVCL] or vt >= x[m, S.S7] + P[m, K.CVCU]:
        return 0.0  # output cut off outside (V_t0 + V_CL, V_t0 + V_CU)
    return y


#: PSS/E DYR records read as this model, with their number of values (ICONs, CONs)
DYR = {"ST2CUT": 20}


def from_dyr(record: str, c: list[float], fail, **_) -> dict:
    """ICONs MODE BUSR MODE2 BUSR2, then CONs K1 K2 T1 .. T10 LSMAX LSMIN VCU VCL."""
    out: dict = {"model": "st2cut"}
    for key, name, code, bus, bus_name in (("input_code", "MODE", c[0], c[1], "BUSR"),
                                           ("input_code2", "MODE2", c[2], c[3], "BUSR2")):
        if code not in ICS:
            what = ICS_ALL.get(int(code), "unknown") if float(code).is_integer() else "unknown"
            fail(f"input signal code {name} = {code:g} ({what}) is not supported (zigrid has "
                 + ", ".join(f"{k}: {v}" for k, v in ICS.items()) + ")", field=name)
        if bus != 0:
            fail(f"a remote bus for the input ({bus_name} = {bus:g}) is not supported", field=bus_name)
        out[key] = int(code)
    if c[9] <= 0:
        fail(f"T4 = {c[9]:g}: the washout's time constant must be > 0", field="T4")
    keys = ("k1", "k2", "t1_s", "t2_s", "t3_s", "t4_s", "t5_s", "t6_s", "t7_s", "t8_s", "t9_s", "t10_s",
            "ls_max_pu", "ls_min_pu", "vcu_pu", "vcl_pu")
    return {**out, **dict(zip(keys, c[4:20]))}
