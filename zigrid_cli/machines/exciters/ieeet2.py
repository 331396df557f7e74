"""IEEET2 exciter: IEEE Type 2 (1968), as PSS/E models it. Per unit (field voltage
and terminal voltage on the machine's base), time constants in s; ``V_t`` the
voltage the exciter regulates (the terminal voltage magnitude, or a compensator's)::

    T_R dV_m/dt = V_t - V_m                                     (transducer; T_R = 0: V_m = V_t)
    T_A dV_R/dt = K_A (V_ref - V_m - V_F + V_S) - V_R,   V_R in [V_Rmin, V_Rmax]   (non-windup)
    T_E dEfd/dt = V_R - (K_E + S_E(Efd)) Efd,             S_E = A exp(B Efd)     (IEEET1's)
    V_F = s K_F / ((1 + s T_F1)(1 + s T_F2)) V_R                (rate feedback on V_R, not on Efd)

The rate feedback is two lags: T_F1 dR_1/dt = V_R - R_1 (so dR_1/dt = (V_R - R_1)/T_F1
is the derivative of V_R through 1/(1 + s T_F1)), then T_F2 dV_F/dt = K_F (V_R - R_1)/T_F1
- V_F (T_F2 = 0: V_F = K_F (V_R - R_1)/T_F1, no state). T_F1 must be > 0. The
saturation is IEEET1's (ieeet1.py): A exp(B Efd) through (E1, SE(E1)), (E2, SE(E2))
when all four are positive, taken once per step at the predicted Efd
(``step_constant``).

States VM (common.py), VR, EFD, RF (R_1), RF2 (V_F). Initialised at equilibrium
from the machine's Efd (V_S = 0): V_R = (K_E + S_E) Efd (inside [V_Rmin, V_Rmax],
else an error), R_1 = V_R, V_F = 0, V_ref = V_t + V_R / K_A.

PSS/E DYR record (14 CONs): TR KA TA VRMAX VRMIN KE TE KF TF1 TF2 E1 SE(E1) E2 SE(E2).
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from zigrid_cli._numba import jit_inline
from zigrid_cli.machines import layout as L
from zigrid_cli.machines.exciters import common
from zigrid_cli.machines.exciters.common import inv, transducer
from zigrid_cli.machines.exciters.ieeet1 import Saturation, _exp_saturation
from zigrid_cli.machines.limits import check_within

K = L.PAR.take("exciter", "TR", "KA", "TA", "KE", "TE", "KF", "VRMAX", "VRMIN", "SEA", "SEB", "ITA", "ITE",
               "TF2", "ITF1", "ITF2", "KFTF1")
S = L.STATE.take("exciter", "VM", "VR", "RF", "EFD", "RF2")


class Ieeet2Params(BaseModel):
    """IEEE Type 2 exciter data (rate feedback from the regulator output), per unit
    (field and terminal voltage on the machine's base), time constants in s."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    model: Literal["ieeet2"] = Field(default="ieeet2", description="exciter model", json_schema_extra={"unit": "-"})
    tr_s: float = Field(default=0.0, ge=0, description="voltage transducer time constant T_R (0: none)",
                        json_schema_extra={"unit": "s"})
    ka: float = Field(gt=0, description="regulator gain K_A", json_schema_extra={"unit": "pu/pu"})
    ta_s: float = Field(gt=0, description="regulator time constant T_A", json_schema_extra={"unit": "s"})
    vr_max_pu: float = Field(description="regulator output limit V_Rmax", json_schema_extra={"unit": "pu"})
    vr_min_pu: float = Field(description="regulator output limit V_Rmin", json_schema_extra={"unit": "pu"})
    ke: float = Field(description="exciter constant K_E (negative: self-excited)", json_schema_extra={"unit": "pu/pu"})
    te_s: float = Field(gt=0, description="exciter time constant T_E", json_schema_extra={"unit": "s"})
    kf: float = Field(ge=0, description="rate-feedback gain K_F", json_schema_extra={"unit": "pu/pu"})
    tf1_s: float = Field(gt=0, description="rate-feedback time constant T_F1", json_schema_extra={"unit": "s"})
    tf2_s: float = Field(default=0.0, ge=0, description="rate-feedback second time constant T_F2 (0: none)",
                         json_schema_extra={"unit": "s"})
    saturation: Saturation | None = Field(default=None, description="saturation S_E = A exp(B Efd), {a, b} (none: no saturation)",
                                          json_schema_extra={"unit": "-"})

    def se(self, efd: float) -> float:
        return 0.0 if self.saturation is None else self.saturation.a * float(np.exp(self.saturation.b * efd))

    def pack(self, row: np.ndarray, **_) -> None:
        row[K.TR], row[K.KA], row[K.TA], row[K.KE], row[K.TE] = self.tr_s, self.ka, self.ta_s, self.ke, self.te_s
        row[K.KF], row[K.TF2] = self.kf, self.tf2_s
        row[K.ITF1] = 1.0 / self.tf1_s
        row[K.VRMAX], row[K.VRMIN] = self.vr_max_pu, self.vr_min_pu
        row[K.SEA] = 0.0 if self.saturation is None else self.saturation.a
        row[K.SEB] = 0.0 if self.saturation is None else self.saturation.b

    def init_states(self, efd: float, vt: float, x: np.ndarray, row: np.ndarray, **_) -> None:
        vr = (self.ke + self.se(efd)) * efd
        check_within("V_R", vr, self.vr_min_pu, self.vr_max_pu, "vr_max_pu" if vr > 0 else "vr_min_pu",
                     f" (Efd {efd:.3f})")
        x[S.VM], x[S.EFD], x[S.VR], x[S.RF], x[S.RF2] = vt, efd, vr, vr, 0.0
        row[L.VREF] = vt + vr / self.ka


PARAMS = (Ieeet2Params,)


def derive(row: np.ndarray) -> None:
    common.derive(row)
    row[K.ITA], row[K.ITE], row[K.ITF2] = inv(row[K.TA]), inv(row[K.TE]), inv(row[K.TF2])
    row[K.KFTF1] = row[K.KF] * row[K.ITF1]


@jit_inline
def step_constant(P, m, XP):
    """S_E at the predicted Efd, once per step (both evaluations use it)."""
    return P[m, K.SEA] * np.exp(P[m, K.SEB] * XP[m, S.EFD]) if P[m, K.SEA] > 0.0 else 0.0


@jit_inline
def derivs(P, m, x, vt, v_d, v_q, i_d, i_q, w, xadifd, vs, se, out):
    """Derivatives into ``out[m]``; returns Efd. ``se``: :func:`step_constant`."""
    vm = transducer(P, m, x, vt, out)
    vr = x[m, S.VR]
    drf = vr - x[m, S.RF]  # T_F1 times the derivative of V_R through 1/(1 + s T_F1)
    out[m, S.RF] = drf * P[m, K.ITF1]
    if P[m, K.ITF2] > 0.0:
        vf = x[m, S.RF2]
        out[m, S.RF2] = (P[m, K.KFTF1] * drf - vf) * P[m, K.ITF2]
    else:
        vf = P[m, K.KFTF1] * drf
        out[m, S.RF2] = 0.0
    dvr = (P[m, K.KA] * (P[m, L.VREF] - vm - vf + vs) - vr) * P[m, K.ITA]
    if (vr >= P[m, K.VRMAX] and dvr > 0.0) or (vr <= P[m, K.VRMIN] and dvr < 0.0):
        dvr = 0.0
    out[m, S.VR] = dvr
    out[m, S.EFD] = (vr - (P[m, K.KE] + se) * x[m, S.EFD]) * P[m, K.ITE]
    return x[m, S.EFD]


@jit_inline
def clamp(P, m, X, vt):
    """The regulator's non-windup limits on the corrected state."""
    X[m, S.VR] = min(max(X[m, S.VR], P[m, K.VRMIN]), P[m, K.VRMAX])


#: PSS/E DYR records read as this model, with their number of values
DYR = {"IEEET2": 14}


def from_dyr(record: str, c: list[float], fail, **_) -> dict:
    """CONs: TR KA TA VRMAX VRMIN KE TE KF TF1 TF2 E1 SE(E1) E2 SE(E2)."""
    if c[8] <= 0:
        fail(f"TF1 = {c[8]:g}: the rate feedback's time constant must be > 0", field="TF1")
    keys = ("tr_s", "ka", "ta_s", "vr_max_pu", "vr_min_pu", "ke", "te_s", "kf", "tf1_s", "tf2_s")
    out = {"model": "ieeet2", **dict(zip(keys, c[:10]))}
    sat = _exp_saturation(*c[10:14])
    if sat is not None:
        out["saturation"] = sat
    return out
