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

States: VM, XLL (lead-lag; both common.py), VR, EFD (= V_P), RF (washout); the
flags VTLIM (IEEEX1) and WMULT (EXDC2) tell the variants apart.

Initialised at equilibrium from the machine's Efd (w = 1): V_P = Efd, V_R = K_E V_P +
S_E V_P (inside the limits, else an error), V_F = 0, V_A = V_R / K_A, V_ref = V_t + V_A.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from zigrid_cli._numba import jit_inline
from zigrid_cli.machines import layout as L
from zigrid_cli.machines.exciters import common
from zigrid_cli.machines.exciters.common import inv, lag_aw, lead_lag, transducer
from zigrid_cli.machines.limits import QuadSaturation, check_within

K = L.PAR.take("exciter", "TR", "KA", "TA", "TB", "TC", "VRMAX", "VRMIN", "KE", "TE", "KF", "TF", "SQA", "SQB",
               "VTLIM", "WMULT", "ITA", "ITE", "ITF", "KFTF")
S = L.STATE.take("exciter", "VM", "XLL", "VR", "EFD", "RF")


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

    def pack(self, row: np.ndarray, **_) -> None:
        row[K.TR], row[K.KA], row[K.TA], row[K.TB], row[K.TC] = self.tr_s, self.ka, self.ta_s, self.tb_s, self.tc_s
        row[K.VRMAX], row[K.VRMIN], row[K.KE], row[K.TE] = self.vr_max_pu, self.vr_min_pu, self.ke, self.te_s
        row[K.KF], row[K.TF] = self.kf, self.tf_s
        a, b = self.saturation.ab() if self.saturation is not None else (0.0, 0.0)
        row[K.SQA], row[K.SQB] = a, b
        row[K.VTLIM] = 1.0 if self._vt_limits else 0.0
        row[K.WMULT] = 1.0 if self._speed_multiplier else 0.0

    def init_states(self, efd: float, vt: float, x: np.ndarray, row: np.ndarray, **_) -> None:
        vp = efd
        sat = self.saturation.se_times_e(vp) if self.saturation is not None else 0.0
        vr = self.ke * vp + sat
        k = vt if self._vt_limits else 1.0
        check_within("V_R", vr, k * self.vr_min_pu, k * self.vr_max_pu, "vr_max_pu" if vr > 0 else "vr_min_pu",
                     f" (Efd {efd:.3f})")
        va = vr / self.ka
        x[S.VM], x[S.EFD], x[S.VR], x[S.RF], x[S.XLL] = vt, vp, vr, vp, va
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


PARAMS = (Exdc2Params, Ieeex1Params)


def derive(row: np.ndarray) -> None:
    common.derive(row)
    row[K.ITA], row[K.ITE], row[K.ITF] = inv(row[K.TA]), inv(row[K.TE]), inv(row[K.TF])
    row[K.KFTF] = row[K.KF] * inv(row[K.TF])


@jit_inline
def derivs(P, m, x, vt, v_d, v_q, i_d, i_q, w, xadifd, vs, se, out):
    """Derivatives into ``out[m]``; returns Efd."""
    vm = transducer(P, m, x, vt, out)
    vp = x[m, S.EFD]
    out[m, S.RF] = (vp - x[m, S.RF]) * P[m, K.ITF]
    vi = P[m, L.VREF] - vm - P[m, K.KFTF] * (vp - x[m, S.RF]) + vs
    va = lead_lag(P, m, x, out, vi)
    k = vt if P[m, K.VTLIM] > 0.0 else 1.0
    vr = lag_aw(P, m, x, out, S.VR, P[m, K.KA] * va, P[m, K.ITA], k * P[m, K.VRMIN], k * P[m, K.VRMAX])
    sat = P[m, K.SQB] * (vp - P[m, K.SQA]) ** 2 if vp > P[m, K.SQA] else 0.0
    out[m, S.EFD] = (vr - P[m, K.KE] * vp - sat) * P[m, K.ITE]
    return vp * w if P[m, K.WMULT] > 0.0 else vp


@jit_inline
def clamp(P, m, X, vt):
    """The regulator's non-windup limits (times V_t for IEEEX1) on the corrected state."""
    k = vt if P[m, K.VTLIM] > 0.0 else 1.0
    X[m, S.VR] = min(max(X[m, S.VR], k * P[m, K.VRMIN]), k * P[m, K.VRMAX])


#: PSS/E DYR records read as this model, with their number of values (ICONs, CONs)
DYR = {"EXDC2": 16, "IEEEX1": 16}


def from_dyr(record: str, c: list[float], fail, **_) -> dict:
    """The parameter block of a DYR record (CONs in PSS/E's order: TR KA TA TB TC VRMAX
    VRMIN KE TE KF TF1 SWITCH E1 SE1 E2 SE2; no saturation unless both points are given,
    as ANDES)."""
    from zigrid_cli.machines.limits import quad_saturation_points

    tr, ka, ta, tb, tc, vrmax, vrmin, ke, te, kf, tf = c[:11]
    out = {"model": record.lower(), "tr_s": tr, "ka": ka, "ta_s": ta, "tb_s": tb, "tc_s": tc,
           "vr_max_pu": vrmax, "vr_min_pu": vrmin, "ke": ke, "te_s": te, "kf": kf, "tf_s": tf}
    sat = quad_saturation_points(*c[12:16])
    if sat is not None:
        out["saturation"] = sat
    return out
