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

States (layout.py): VM, XLL, VR, RF (washout); model code EXC_EXST1. Efd is not a
state (the kernel writes it to A[m, VF]). Initialised at equilibrium: V_R = Efd
(inside its limits with X_ad I_fd = Efd, else an error), V_A = Efd / K_A (inside
[V_Imin, V_Imax]), V_F = 0, V_ref = V_t + V_A.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, model_validator

from zigrid_cli.machines import layout as L
from zigrid_cli.machines.limits import check_within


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

    def pack(self, row: np.ndarray, k_base: float = 1.0) -> None:
        row[L.EXC] = L.EXC_EXST1
        row[L.NX] = max(row[L.NX], L.NX_EXC)
        row[L.TR], row[L.VIMAX], row[L.VIMIN], row[L.TC], row[L.TB] = self.tr_s, self.vi_max_pu, self.vi_min_pu, self.tc_s, self.tb_s
        row[L.KA], row[L.TA], row[L.VRMAX], row[L.VRMIN] = self.ka, self.ta_s, self.vr_max_pu, self.vr_min_pu
        row[L.KC], row[L.KF], row[L.TF] = self.kc, self.kf, self.tf_s

    def init_states(self, efd: float, vt: float, x: np.ndarray, row: np.ndarray, **_) -> None:
        check_within("Efd", efd, self.vr_min_pu - self.kc * efd, self.vr_max_pu - self.kc * efd,
                     "vr_max_pu" if efd > 0 else "vr_min_pu", " (limits less K_C X_ad I_fd)")
        va = efd / self.ka
        check_within("V_I", va, self.vi_min_pu, self.vi_max_pu, "vi_max_pu" if va > self.vi_max_pu else "vi_min_pu",
                     " (regulator input)")
        x[L.VM], x[L.VR], x[L.RF], x[L.XLL], x[L.EFD] = vt, efd, efd, va, efd
        row[L.VREF] = vt + va
