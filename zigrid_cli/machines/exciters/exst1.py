"""EXST1 static (bus-fed) exciter (PSS/E; ANDES 2.0.0 andes/models/exciter/exst1.py).
Per unit, time constants in s; ``X_ad I_fd`` the machine's field current in pu
field voltage::

    T_R dV_m/dt = V_t - V_m                                   (T_R = 0: V_m = V_t)
    V_i  = V_ref - V_m - V_F + V_S,    V_l = clamp(V_i, V_Imin, V_Imax)
    V_A  = (1 + s T_C)/(1 + s T_B) V_l                        (T_B = 0: V_A = V_l)
    T_A dV_R/dt = K_A V_A - V_R                               (no limit on the state; T_A = 0: V_R = K_A V_A)
    V_F  = K_F s/(1 + s T_F) V_R                              (rate feedback, a washout)
    Efd  = clamp(V_R, V_Rmin - K_C X_ad I_fd, V_Rmax - K_C X_ad I_fd)

As ANDES: the output limits are not multiplied by V_t. (ANDES 2.0.0 tests the output
limiter on the washout's output, not on V_R, which looks like a slip; here the
limits clamp V_R, the IEEE/PSS/E diagram. The two agree while no limit is reached.)

States: VM, XLL (common.py), VR, RF (washout). Efd is not a state (the kernel
writes it to A[m, VF]; X[m, EFD] keeps its initial value). Initialised at equilibrium: V_R = Efd
(inside its limits with X_ad I_fd = Efd, else an error), V_A = Efd / K_A (inside
[V_Imin, V_Imax]), V_F = 0, V_ref = V_t + V_A.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, model_validator

from zigrid_cli._numba import jit_inline
from zigrid_cli.machines import layout as L
from zigrid_cli.machines.exciters import common
from zigrid_cli.machines.exciters.common import inv, lead_lag, transducer
from zigrid_cli.machines.limits import check_within

K = L.PAR.take("exciter", "TR", "VIMAX", "VIMIN", "TC", "TB", "KA", "TA", "VRMAX", "VRMIN", "KC", "KF", "TF",
               "ITA", "ITF", "KFTF")
S = L.STATE.take("exciter", "VM", "VR", "RF", "XLL", "EFD")


class Exst1Params(BaseModel):
    """EXST1 data, per unit (field and terminal voltage), time constants in s."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    model: Literal["exst1"] = Field(default="exst1", description="exciter model", json_schema_extra={"unit": "-"})
    tr_s: float = Field(default=0.0, ge=0, description="voltage transducer time constant T_R (0: none)", json_schema_extra={"unit": "s"})
    vi_max_pu: float = Field(description="input limit V_Imax", json_schema_extra={"unit": "pu"})
    vi_min_pu: float = Field(description="input limit V_Imin", json_schema_extra={"unit": "pu"})
    tc_s: float = Field(default=0.0, ge=0, description="lead-lag lead time constant T_C", json_schema_extra={"unit": "s"})
    tb_s: float = Field(default=0.0, ge=0, description="lead-lag lag time constant T_B (0: no lead-lag)", json_schema_extra={"unit": "s"})
    ka: float = Field(gt=0, description="regulator gain K_A", json_schema_extra={"unit": "pu/pu"})
    ta_s: float = Field(ge=0, description="regulator time constant T_A (0: no lag, then K_F = 0)", json_schema_extra={"unit": "s"})
    vr_max_pu: float = Field(description="output limit V_Rmax (less K_C X_ad I_fd)", json_schema_extra={"unit": "pu"})
    vr_min_pu: float = Field(description="output limit V_Rmin (less K_C X_ad I_fd)", json_schema_extra={"unit": "pu"})
    kc: float = Field(default=0.0, ge=0, description="rectifier loading factor K_C", json_schema_extra={"unit": "pu/pu"})
    kf: float = Field(default=0.0, ge=0, description="rate-feedback gain K_F", json_schema_extra={"unit": "pu/pu"})
    tf_s: float = Field(gt=0, description="rate-feedback time constant T_F", json_schema_extra={"unit": "s"})

    @model_validator(mode="after")
    def _loop(self) -> "Exst1Params":
        if self.ta_s == 0 and self.kf != 0:
            raise ValueError("EXST1 with T_A = 0 needs K_F = 0 (else the rate feedback is an algebraic loop)")
        return self

    def pack(self, row: np.ndarray, **_) -> None:
        row[K.TR], row[K.VIMAX], row[K.VIMIN], row[K.TC], row[K.TB] = self.tr_s, self.vi_max_pu, self.vi_min_pu, self.tc_s, self.tb_s
        row[K.KA], row[K.TA], row[K.VRMAX], row[K.VRMIN] = self.ka, self.ta_s, self.vr_max_pu, self.vr_min_pu
        row[K.KC], row[K.KF], row[K.TF] = self.kc, self.kf, self.tf_s

    def init_states(self, efd: float, vt: float, x: np.ndarray, row: np.ndarray, **_) -> None:
        check_within("Efd", efd, self.vr_min_pu - self.kc * efd, self.vr_max_pu - self.kc * efd,
                     "vr_max_pu" if efd > 0 else "vr_min_pu", " (limits less K_C X_ad I_fd)")
        va = efd / self.ka
        check_within("V_I", va, self.vi_min_pu, self.vi_max_pu, "vi_max_pu" if va > self.vi_max_pu else "vi_min_pu",
                     " (regulator input)")
        x[S.VM], x[S.VR], x[S.RF], x[S.XLL], x[S.EFD] = vt, efd, efd, va, efd
        row[L.VREF] = vt + va


PARAMS = (Exst1Params,)


def derive(row: np.ndarray) -> None:
    common.derive(row)
    row[K.ITA], row[K.ITF] = inv(row[K.TA]), inv(row[K.TF])
    row[K.KFTF] = row[K.KF] * inv(row[K.TF])


@jit_inline
def derivs(P, m, x, vt, v_d, v_q, i_d, i_q, w, xadifd, vs, se, out):
    """Derivatives into ``out[m]``; returns Efd."""
    vm = transducer(P, m, x, vt, out)
    vr = x[m, S.VR]
    vi = P[m, L.VREF] - vm - P[m, K.KFTF] * (vr - x[m, S.RF]) + vs
    vl = min(max(vi, P[m, K.VIMIN]), P[m, K.VIMAX])
    va = lead_lag(P, m, x, out, vl)
    if P[m, K.ITA] > 0.0:
        out[m, S.VR] = (P[m, K.KA] * va - vr) * P[m, K.ITA]
    else:  # T_A = 0 (allowed with K_F = 0 only: no algebraic loop)
        out[m, S.VR] = 0.0
        vr = P[m, K.KA] * va
    out[m, S.RF] = (vr - x[m, S.RF]) * P[m, K.ITF]
    ifd = P[m, K.KC] * xadifd
    return min(max(vr, P[m, K.VRMIN] - ifd), P[m, K.VRMAX] - ifd)


#: PSS/E DYR records read as this model, with their number of values
DYR = {"EXST1": 12}


def from_dyr(record: str, c: list[float], fail, **_) -> dict:
    """CONs: TR VIMAX VIMIN TC TB KA TA VRMAX VRMIN KC KF TF."""
    keys = ("tr_s", "vi_max_pu", "vi_min_pu", "tc_s", "tb_s", "ka", "ta_s", "vr_max_pu", "vr_min_pu", "kc", "kf", "tf_s")
    return dict(zip(keys, c[:12]), model="exst1")
