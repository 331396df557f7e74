"""ESST1A static (bus-fed, controlled-rectifier) exciter: IEEE 421.5 ST1A as PSS/E
models it. Per unit (field and terminal voltage; ``X_ad I_fd`` the machine's field
current in pu field voltage), time constants in s::

    T_R dV_m/dt = V_t - V_m                                   (T_R = 0: V_m = V_t)
    V_i  = V_ref - V_m - V_F + V_S                            (V_S here with VOS = 1)
    V_l  = clamp(V_i, V_Imin, V_Imax)
    V_1  = (1 + s T_C)/(1 + s T_B) V_l                        (T_B = 0: V_1 = V_l)
    V_2  = (1 + s T_C1)/(1 + s T_B1) V_1                      (T_B1 = 0: V_2 = V_1)
    T_A dV_A/dt = K_A V_2 - V_A,   V_A in [V_Amin, V_Amax]    (non-windup; T_A = 0: V_A = clamp(K_A V_2))
    V_LR = max(0, K_LR (X_ad I_fd - I_LR))                    (field current limiter)
    Efd  = clamp(V_A + V_S - V_LR,                            (V_S here with VOS = 2)
                 V_t V_Rmin, V_t V_Rmax - K_C X_ad I_fd)
    V_F  = K_F s/(1 + s T_F) Efd                              (rate feedback, a washout)

No under-excitation or over-excitation limiter model is attached (zigrid has none):
the UEL code (1, 2, 3: where a UEL signal would enter) is accepted and has no
effect, as in a PSS/E case whose unit has no UEL model, and as ANDES 2.0.0 reads it.
The rate feedback is taken from Efd, after the output limits (the IEEE and PSS/E
diagram; ANDES takes it before them: the same while no output limit is reached).
T_A = 0 needs K_F = 0 (else the rate feedback closes an algebraic loop).

States: VM, XLL (the first lead-lag; both common.py), XLL1 (the second), VR (= V_A),
RF (the washout's state). Efd is not a state (the kernel writes it to A[m, VF]).

Initialised at equilibrium from Efd (X_ad I_fd = Efd, V_S = 0): V_LR from Efd,
V_A = Efd + V_LR (inside [V_Amin, V_Amax]), both lead-lags at V_A / K_A (inside
[V_Imin, V_Imax]), V_F = 0, V_ref = V_t + V_A / K_A; Efd inside its output limits,
else an error.

PSS/E DYR record: ICONs UEL VOS, CONs TR VIMAX VIMIN TC TB TC1 TB1 KA TA VAMAX VAMIN
VRMAX VRMIN KC KF TF KLR ILR (20 values; ANDES 2.0.0's reader expects another order,
tests/machines/reference/exciter_cases.py).
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, model_validator

from zigrid_cli._numba import jit_inline
from zigrid_cli.machines import layout as L
from zigrid_cli.machines.exciters import common
from zigrid_cli.machines.exciters.common import inv, lag_aw, lead_lag, transducer
from zigrid_cli.machines.limits import check_within

K = L.PAR.take("exciter", "TR", "VIMAX", "VIMIN", "TC", "TB", "TC1", "TB1", "ITB1", "LLR1", "KA", "TA", "ITA",
               "VAMAX", "VAMIN", "VRMAX", "VRMIN", "KC", "KF", "TF", "ITF", "KFTF", "KLR", "ILR", "VOS")
S = L.STATE.take("exciter", "VM", "XLL", "XLL1", "VR", "RF")


class Esst1aParams(BaseModel):
    """ESST1A data, per unit (field and terminal voltage, the field current on the
    machine's X_ad base), time constants in s."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    model: Literal["esst1a"] = Field(default="esst1a", description="exciter model", json_schema_extra={"unit": "-"})
    uel: Literal[1, 2, 3] = Field(default=1, description="where an under-excitation limiter's signal would enter "
                                  "(PSS/E UEL code); no UEL model is attached, so it has no effect",
                                  json_schema_extra={"unit": "-"})
    vos: Literal[1, 2] = Field(default=1, description="where the stabiliser's output enters: 1 the voltage-error "
                               "summing junction, 2 the regulator output (PSS/E VOS code)", json_schema_extra={"unit": "-"})
    tr_s: float = Field(default=0.0, ge=0, description="voltage transducer time constant T_R (0: none)", json_schema_extra={"unit": "s"})
    vi_max_pu: float = Field(description="voltage-error limit V_Imax", json_schema_extra={"unit": "pu"})
    vi_min_pu: float = Field(description="voltage-error limit V_Imin", json_schema_extra={"unit": "pu"})
    tc_s: float = Field(default=0.0, ge=0, description="first lead-lag, lead time constant T_C", json_schema_extra={"unit": "s"})
    tb_s: float = Field(default=0.0, ge=0, description="first lead-lag, lag time constant T_B (0: no lead-lag)", json_schema_extra={"unit": "s"})
    tc1_s: float = Field(default=0.0, ge=0, description="second lead-lag, lead time constant T_C1", json_schema_extra={"unit": "s"})
    tb1_s: float = Field(default=0.0, ge=0, description="second lead-lag, lag time constant T_B1 (0: no lead-lag)", json_schema_extra={"unit": "s"})
    ka: float = Field(gt=0, description="regulator gain K_A", json_schema_extra={"unit": "pu/pu"})
    ta_s: float = Field(ge=0, description="regulator time constant T_A (0: no lag, then K_F = 0)", json_schema_extra={"unit": "s"})
    va_max_pu: float = Field(description="regulator output limit V_Amax (non-windup)", json_schema_extra={"unit": "pu"})
    va_min_pu: float = Field(description="regulator output limit V_Amin (non-windup)", json_schema_extra={"unit": "pu"})
    vr_max_pu: float = Field(description="field voltage ceiling V_Rmax: Efd <= V_t V_Rmax - K_C X_ad I_fd", json_schema_extra={"unit": "pu"})
    vr_min_pu: float = Field(description="field voltage floor V_Rmin: Efd >= V_t V_Rmin", json_schema_extra={"unit": "pu"})
    kc: float = Field(default=0.0, ge=0, description="rectifier loading factor K_C", json_schema_extra={"unit": "pu/pu"})
    kf: float = Field(default=0.0, ge=0, description="rate-feedback gain K_F", json_schema_extra={"unit": "pu/pu"})
    tf_s: float = Field(gt=0, description="rate-feedback time constant T_F", json_schema_extra={"unit": "s"})
    klr: float = Field(default=0.0, ge=0, description="field current limiter gain K_LR (0: no limiter)", json_schema_extra={"unit": "pu/pu"})
    ilr_pu: float = Field(default=0.0, ge=0, description="field current limiter reference I_LR (X_ad I_fd)", json_schema_extra={"unit": "pu"})

    @model_validator(mode="after")
    def _consistent(self) -> "Esst1aParams":
        if self.ta_s == 0 and self.kf != 0:
            raise ValueError("ESST1A with T_A = 0 needs K_F = 0 (else the rate feedback is an algebraic loop)")
        if self.va_min_pu > self.va_max_pu or self.vi_min_pu > self.vi_max_pu or self.vr_min_pu > self.vr_max_pu:
            raise ValueError("ESST1A needs every lower limit at or below its upper limit")
        return self

    def pack(self, row: np.ndarray, **_) -> None:
        row[K.TR], row[K.VIMAX], row[K.VIMIN] = self.tr_s, self.vi_max_pu, self.vi_min_pu
        row[K.TC], row[K.TB], row[K.TC1], row[K.TB1] = self.tc_s, self.tb_s, self.tc1_s, self.tb1_s
        row[K.KA], row[K.TA], row[K.VAMAX], row[K.VAMIN] = self.ka, self.ta_s, self.va_max_pu, self.va_min_pu
        row[K.VRMAX], row[K.VRMIN], row[K.KC] = self.vr_max_pu, self.vr_min_pu, self.kc
        row[K.KF], row[K.TF], row[K.KLR], row[K.ILR] = self.kf, self.tf_s, self.klr, self.ilr_pu
        row[K.VOS] = float(self.vos)

    def init_states(self, efd: float, vt: float, x: np.ndarray, row: np.ndarray, **_) -> None:
        check_within("Efd", efd, vt * self.vr_min_pu, vt * self.vr_max_pu - self.kc * efd,
                     "vr_max_pu" if efd > 0 else "vr_min_pu", " (limits V_t V_R less K_C X_ad I_fd)")
        vlr = max(0.0, self.klr * (efd - self.ilr_pu))
        va = efd + vlr
        check_within("V_A", va, self.va_min_pu, self.va_max_pu, "va_max_pu" if va > 0 else "va_min_pu")
        u = va / self.ka
        check_within("V_I", u, self.vi_min_pu, self.vi_max_pu, "vi_max_pu" if u > self.vi_max_pu else "vi_min_pu",
                     " (regulator input)")
        x[S.VM], x[S.XLL], x[S.XLL1], x[S.VR], x[S.RF] = vt, u, u, va, efd
        row[L.VREF] = vt + u


PARAMS = (Esst1aParams,)


def derive(row: np.ndarray) -> None:
    common.derive(row)
    row[K.ITB1] = inv(row[K.TB1])
    row[K.LLR1] = row[K.TC1] * row[K.ITB1] if row[K.TB1] > 0.0 else 1.0
    row[K.ITA], row[K.ITF] = inv(row[K.TA]), inv(row[K.TF])
    row[K.KFTF] = row[K.KF] * inv(row[K.TF])


@jit_inline
def _output(P, m, va, vt, xadifd, vs):
    """Efd from the regulator output: the stabiliser (VOS = 2), the field current
    limiter and the output limits."""
    vlr = max(0.0, P[m, K.KLR] * (xadifd - P[m, K.ILR]))
    vas = va + vs - vlr if P[m, K.VOS] == 2.0 else va - vlr
    return min(max(vas, vt * P[m, K.VRMIN]), vt * P[m, K.VRMAX] - P[m, K.KC] * xadifd)


@jit_inline
def derivs(P, m, x, vt, v_d, v_q, i_d, i_q, w, xadifd, vs, se, out):
    """Derivatives into ``out[m]``; returns Efd."""
    vm = transducer(P, m, x, vt, out)
    vs1 = vs if P[m, K.VOS] == 1.0 else 0.0
    efd = 0.0
    if P[m, K.ITA] > 0.0:
        # V_A is a state: Efd, and with it the rate feedback, come first
        efd = _output(P, m, x[m, S.VR], vt, xadifd, vs)
        out[m, S.RF] = (efd - x[m, S.RF]) * P[m, K.ITF]
        vi = P[m, L.VREF] - vm - P[m, K.KFTF] * (efd - x[m, S.RF]) + vs1
    else:  # T_A = 0 (K_F = 0): no feedback, Efd follows the lead-lags at once
        out[m, S.RF] = 0.0
        vi = P[m, L.VREF] - vm + vs1
    vl = min(max(vi, P[m, K.VIMIN]), P[m, K.VIMAX])
    v1 = lead_lag(P, m, x, out, vl)
    out[m, S.XLL1] = (v1 - x[m, S.XLL1]) * P[m, K.ITB1]
    v2 = x[m, S.XLL1] + P[m, K.LLR1] * (v1 - x[m, S.XLL1])
    va = lag_aw(P, m, x, out, S.VR, P[m, K.KA] * v2, P[m, K.ITA], P[m, K.VAMIN], P[m, K.VAMAX])
    if P[m, K.ITA] > 0.0:
        return efd
    return _output(P, m, va, vt, xadifd, vs)


@jit_inline
def clamp(P, m, X, vt):
    """The regulator's non-windup limits on the corrected state."""
    if P[m, K.ITA] > 0.0:
        X[m, S.VR] = min(max(X[m, S.VR], P[m, K.VAMIN]), P[m, K.VAMAX])


#: PSS/E DYR records read as this model, with their number of values (ICONs, CONs)
DYR = {"ESST1A": 20}


def from_dyr(record: str, c: list[float], fail, **_) -> dict:
    """ICONs UEL VOS, then CONs TR VIMAX VIMIN TC TB TC1 TB1 KA TA VAMAX VAMIN VRMAX VRMIN
    KC KF TF KLR ILR (PSS/E's order)."""
    uel, vos = c[0], c[1]
    if uel not in (1, 2, 3):
        fail(f"UEL code {uel:g} is not one of 1, 2, 3", field="UEL")
    if vos not in (1, 2):
        fail(f"VOS code {vos:g} is not one of 1, 2", field="VOS")
    keys = ("tr_s", "vi_max_pu", "vi_min_pu", "tc_s", "tb_s", "tc1_s", "tb1_s", "ka", "ta_s", "va_max_pu", "va_min_pu",
            "vr_max_pu", "vr_min_pu", "kc", "kf", "tf_s", "klr", "ilr_pu")
    return {"model": "esst1a", "uel": int(uel), "vos": int(vos), **dict(zip(keys, c[2:20]))}
