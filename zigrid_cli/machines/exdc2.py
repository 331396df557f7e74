"""DC exciters EXDC2 and IEEEX1 (IEEE 421.5 DC2A family, as PSS/E and ANDES 2.0.0
model them): one block diagram, two variants. Per unit (field voltage, terminal
voltage), time constants in s; ``V_t`` the terminal voltage, ``w`` the rotor speed::

    T_R dV_m/dt = V_t - V_m                                     (transducer; T_R = 0: V_m = V_t)
    V_i  = V_ref - V_m - V_F + V_S                              (V_S: the stabiliser's output)
    V_A  = (1 + s T_C)/(1 + s T_B) V_i                          (T_B = 0: V_A = V_i)
    T_A dV_R/dt = K_A V_A - V_R,   V_R in [V_Rmin, V_Rmax]      (non-windup; T_A = 0: V_R = clamp(K_A V_A))
    T_E dV_P/dt = V_R - K_E V_P - S_E(V_P) V_P,   S_E(E) E = B (E - A)^2 for E > A
    V_F  = K_F s/(1 + s T_F) V_P                                (rate feedback, a washout)
    Efd  = V_P          (IEEEX1)        Efd = w V_P        (EXDC2)

and for IEEEX1 the regulator limits are V_Rmax V_t, V_Rmin V_t. This is ANDES's
reading (andes/models/exciter/exdc2.py, ieeex1.py): the speed multiplier on EXDC2,
the terminal-voltage limits on IEEEX1, the quadratic saturation (limits.QuadSaturation).

States (layout.py): VM, XLL (lead-lag), VR, EFD (= V_P), RF (washout); model code
EXC_DC2 with the flags VTLIM (IEEEX1) and WMULT (EXDC2).

Initialised at equilibrium from the machine's Efd (w = 1): V_P = Efd, V_R = K_E V_P +
S_E V_P (inside the limits, else an error), V_F = 0, V_A = V_R / K_A, V_ref = V_t + V_A.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from zigrid_cli.machines import layout as L
from zigrid_cli.machines.limits import QuadSaturation, check_within


class _Dc2Params(BaseModel):
    """DC2-type exciter data, per unit (field and terminal voltage), time constants in s."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    tr_s: float = Field(default=0.0, ge=0, description="voltage transducer time constant T_R (0: none)", json_schema_extra={"unit": "s"})
    ka: float = Field(gt=0, description="regulator gain K_A", json_schema_extra={"unit": "pu/pu"})
    ta_s: float = Field(ge=0, description="regulator time constant T_A (0: no lag)", json_schema_extra={"unit": "s"})
    tb_s: float = Field(default=0.0, ge=0, description="lead-lag lag time constant T_B (0: no lead-lag)", json_schema_extra={"unit": "s"})
    tc_s: float = Field(default=0.0, ge=0, description="lead-lag lead time constant T_C", json_schema_extra={"unit": "s"})
    vr_max_pu: float = Field(description="regulator upper limit V_Rmax", json_schema_extra={"unit": "pu"})
    vr_min_pu: float = Field(description="regulator lower limit V_Rmin", json_schema_extra={"unit": "pu"})
    ke: float = Field(description="exciter constant K_E", json_schema_extra={"unit": "pu/pu"})
    te_s: float = Field(gt=0, description="exciter time constant T_E", json_schema_extra={"unit": "s"})
    kf: float = Field(ge=0, description="rate-feedback gain K_F", json_schema_extra={"unit": "pu/pu"})
    tf_s: float = Field(gt=0, description="rate-feedback time constant T_F", json_schema_extra={"unit": "s"})
    saturation: QuadSaturation | None = Field(default=None, description="saturation through (E1, SE1), (E2, SE2) "
                                              "(none: no saturation)", json_schema_extra={"unit": "-"})

    _vt_limits = False
    _speed_multiplier = False

    def pack(self, row: np.ndarray) -> None:
        row[L.EXC] = L.EXC_DC2
        row[L.NX] = max(row[L.NX], L.NX_EXC)
        row[L.TR], row[L.KA], row[L.TA], row[L.TB], row[L.TC] = self.tr_s, self.ka, self.ta_s, self.tb_s, self.tc_s
        row[L.VRMAX], row[L.VRMIN], row[L.KE], row[L.TE] = self.vr_max_pu, self.vr_min_pu, self.ke, self.te_s
        row[L.KF], row[L.TF] = self.kf, self.tf_s
        a, b = self.saturation.ab() if self.saturation is not None else (0.0, 0.0)
        row[L.SQA], row[L.SQB] = a, b
        row[L.VTLIM] = 1.0 if self._vt_limits else 0.0
        row[L.WMULT] = 1.0 if self._speed_multiplier else 0.0

    def init_states(self, efd: float, vt: float, x: np.ndarray, row: np.ndarray, **_) -> None:
        vp = efd
        sat = self.saturation.se_times_e(vp) if self.saturation is not None else 0.0
        vr = self.ke * vp + sat
        k = vt if self._vt_limits else 1.0
        check_within("V_R", vr, k * self.vr_min_pu, k * self.vr_max_pu, "vr_max_pu" if vr > 0 else "vr_min_pu",
                     f" (Efd {efd:.3f})")
        va = vr / self.ka
        x[L.VM], x[L.EFD], x[L.VR], x[L.RF], x[L.XLL] = vt, vp, vr, vp, va
        row[L.VREF] = vt + va


class Exdc2Params(_Dc2Params):
    """EXDC2 DC exciter (ANDES's reading: field voltage times the rotor speed, fixed
    regulator limits)."""

    model: Literal["exdc2"] = Field(default="exdc2", description="exciter model", json_schema_extra={"unit": "-"})
    _speed_multiplier = True


class Ieeex1Params(_Dc2Params):
    """IEEEX1 DC exciter (the regulator limits times the terminal voltage)."""

    model: Literal["ieeex1"] = Field(default="ieeex1", description="exciter model", json_schema_extra={"unit": "-"})
    _vt_limits = True
