"""IEEE Type 1 (DC1A) exciter, Sauer & Pai (1998) sec. 4, with a voltage transducer lag.

Per unit; ``V_t`` the terminal voltage magnitude::

    T_R dV_m/dt  = V_t - V_m
    T_E dEfd/dt  = -(K_E + S_E(Efd)) Efd + V_R,        S_E = A exp(B Efd)
    T_A dV_R/dt  = -V_R + K_A R_F - (K_A K_F / T_F) Efd + K_A (V_ref - V_m),   V_R in [V_Rmin, V_Rmax]
    T_F dR_F/dt  = -R_F + (K_F / T_F) Efd

Initialised at equilibrium: V_R = (K_E + S_E) Efd, R_F = K_F Efd / T_F,
V_ref = V_t + V_R / K_A. A stabiliser's output V_S adds to V_ref - V_m.
States VM (the transducer, common.py), VR, RF, EFD. The saturation S_E is taken
once per step at the predicted Efd (``step_constant``: it moves slowly).
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from zigrid_cli._numba import jit_inline
from zigrid_cli.machines import layout as L
from zigrid_cli.machines.exciters import common
from zigrid_cli.machines.exciters.common import inv, transducer
from zigrid_cli.machines.limits import check_within

K = L.PAR.take("exciter", "TR", "KA", "TA", "KE", "TE", "KF", "TF", "VRMAX", "VRMIN", "SEA", "SEB",
               "ITA", "ITE", "ITF", "KFTF")
S = L.STATE.take("exciter", "VM", "VR", "RF", "EFD")


class Saturation(BaseModel):
    """Exciter saturation S_E(Efd) = A exp(B Efd)."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    a: float = Field(ge=0, description="saturation coefficient A of S_E = A exp(B Efd)", json_schema_extra={"unit": "-"})
    b: float = Field(ge=0, description="saturation exponent B of S_E = A exp(B Efd), per pu Efd", json_schema_extra={"unit": "1/pu"})


class Ieeet1Params(BaseModel):
    """IEEE Type 1 exciter data, per unit (field voltage and terminal voltage on the
    machine's base), time constants in s."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    model: Literal["ieeet1"] = Field(default="ieeet1", description="exciter model", json_schema_extra={"unit": "-"})
    ka: float = Field(gt=0, description="regulator gain K_A", json_schema_extra={"unit": "pu/pu"})
    ta_s: float = Field(gt=0, description="regulator time constant T_A", json_schema_extra={"unit": "s"})
    ke: float = Field(description="exciter constant K_E (negative: self-excited)", json_schema_extra={"unit": "pu/pu"})
    te_s: float = Field(gt=0, description="exciter time constant T_E", json_schema_extra={"unit": "s"})
    kf: float = Field(ge=0, description="rate-feedback gain K_F", json_schema_extra={"unit": "pu/pu"})
    tf_s: float = Field(gt=0, description="rate-feedback time constant T_F", json_schema_extra={"unit": "s"})
    tr_s: float = Field(default=0.0, ge=0, description="voltage transducer time constant T_R (0: none)",
                        json_schema_extra={"unit": "s"})
    vr_max_pu: float = Field(description="regulator output limit V_Rmax", json_schema_extra={"unit": "pu"})
    vr_min_pu: float = Field(description="regulator output limit V_Rmin", json_schema_extra={"unit": "pu"})
    saturation: Saturation | None = Field(default=None, description="saturation S_E = A exp(B Efd), {a, b} (none: no saturation)",
                                          json_schema_extra={"unit": "-"})

    def se(self, efd: float) -> float:
        return 0.0 if self.saturation is None else self.saturation.a * math.exp(self.saturation.b * efd)

    def pack(self, row: np.ndarray, **_) -> None:
        row[K.KA], row[K.TA], row[K.KE], row[K.TE] = self.ka, self.ta_s, self.ke, self.te_s
        row[K.KF], row[K.TF], row[K.TR] = self.kf, self.tf_s, self.tr_s
        row[K.VRMAX], row[K.VRMIN] = self.vr_max_pu, self.vr_min_pu
        row[K.SEA] = 0.0 if self.saturation is None else self.saturation.a
        row[K.SEB] = 0.0 if self.saturation is None else self.saturation.b

    def init_states(self, efd: float, vt: float, x: np.ndarray, row: np.ndarray, **_) -> None:
        x[S.EFD] = efd
        x[S.VM] = vt
        x[S.VR] = (self.ke + self.se(efd)) * efd
        check_within("V_R", x[S.VR], self.vr_min_pu, self.vr_max_pu, "vr_max_pu" if x[S.VR] > 0 else "vr_min_pu",
                     f" (Efd {efd:.3f})")
        x[S.RF] = self.kf / self.tf_s * efd
        row[L.VREF] = vt + x[S.VR] / self.ka


PARAMS = (Ieeet1Params,)


def derive(row: np.ndarray) -> None:
    common.derive(row)
    row[K.ITA], row[K.ITE], row[K.ITF] = inv(row[K.TA]), inv(row[K.TE]), inv(row[K.TF])
    row[K.KFTF] = row[K.KF] * inv(row[K.TF])


@jit_inline
def step_constant(P, m, XP):
    """S_E at the predicted Efd, once per step (both evaluations use it)."""
    return P[m, K.SEA] * np.exp(P[m, K.SEB] * XP[m, S.EFD]) if P[m, K.SEA] > 0.0 else 0.0


@jit_inline
def derivs(P, m, x, vt, v_d, v_q, i_d, i_q, w, xadifd, vs, se, out):
    """Derivatives into ``out[m]``; returns Efd. ``se``: :func:`step_constant`."""
    vm = transducer(P, m, x, vt, out)
    out[m, S.EFD] = (-(P[m, K.KE] + se) * x[m, S.EFD] + x[m, S.VR]) * P[m, K.ITE]
    dvr = (-x[m, S.VR] + P[m, K.KA] * x[m, S.RF] - P[m, K.KA] * P[m, K.KFTF] * x[m, S.EFD]
           + P[m, K.KA] * (P[m, L.VREF] - vm + vs)) * P[m, K.ITA]
    if (x[m, S.VR] >= P[m, K.VRMAX] and dvr > 0.0) or (x[m, S.VR] <= P[m, K.VRMIN] and dvr < 0.0):
        dvr = 0.0
    out[m, S.VR] = dvr
    out[m, S.RF] = (-x[m, S.RF] + P[m, K.KFTF] * x[m, S.EFD]) * P[m, K.ITF]
    return x[m, S.EFD]


@jit_inline
def clamp(P, m, X, vt):
    """The regulator's non-windup limits on the corrected state."""
    X[m, S.VR] = min(max(X[m, S.VR], P[m, K.VRMIN]), P[m, K.VRMAX])


#: PSS/E DYR records read as this model, with their number of values
DYR = {"IEEET1": 14}
#: other exciters' records this model may stand in for, by the grid's opt-in
#: ``dyr_substitute`` (docs/grids.md states the mapping), with their number of values
SUBSTITUTES = {"EXDC2": 16, "IEEEX1": 16, "ESST3A": 21, "EXST1": 12, "SEXS": 6}
#: the fast exciter stage of a static exciter stood in for (ke = 1, te small: Efd follows V_R)
STATIC_TE_S = 0.01
#: the smallest regulator time constant of a record stood in for (T_A > 0 here)
MIN_TA_S = 0.01


def _exp_saturation(e1: float, se1: float, e2: float, se2: float) -> dict | None:
    """S_E = A exp(B Efd) through (E1, SE1) and (E2, SE2) when both are positive."""
    if e1 > 0 and e2 > 0 and se1 > 0 and se2 > 0 and e1 != e2:
        b = math.log(se2 / se1) / (e2 - e1)
        if b >= 0:
            return {"a": se1 / math.exp(b * e1), "b": b}
    return None


def from_dyr(record: str, c: list[float], fail, **_) -> dict:
    """An ieeet1 block from an IEEET1 record, or from another exciter's that it stands
    in for (CONs in PSS/E's order)."""
    if record == "IEEET1":  # TR KA TA VRMAX VRMIN KE TE KF TF SWITCH E1 SE1 E2 SE2
        tr, ka, ta, vrmax, vrmin, ke, te, kf, tf = c[:9]
        sat = _exp_saturation(*c[10:14])
    elif record in ("EXDC2", "IEEEX1"):  # TR KA TA TB TC VRMAX VRMIN KE TE KF TF1 SWITCH E1 SE1 E2 SE2
        tr, ka, ta, _tb, _tc, vrmax, vrmin, ke, te, kf, tf = c[:11]
        sat = _exp_saturation(*c[12:16])
    elif record == "ESST3A":  # TR VIMAX VIMIN KM TC TB KA TA VRMAX VRMIN KG KP KI VBMAX ...
        tr, ka, ta, vbmax = c[0], c[6], c[7], c[13]
        ke, te, kf, tf, vrmax, vrmin, sat = 1.0, STATIC_TE_S, 0.0, 1.0, vbmax, -vbmax, None
    elif record == "EXST1":  # TR VIMAX VIMIN TC TB KA TA VRMAX VRMIN KC KF TF
        tr, ka, ta, vrmax, vrmin, kf, tf = c[0], c[5], c[6], c[7], c[8], c[10], c[11]
        ke, te, sat = 1.0, STATIC_TE_S, None
    else:  # SEXS: TA/TB TB K TE EMIN EMAX
        tr, ka, ta, vrmin, vrmax = 0.0, c[2], c[3], c[4], c[5]
        ke, te, kf, tf, sat = 1.0, STATIC_TE_S, 0.0, 1.0, None
    out = {"model": "ieeet1", "ka": ka, "ta_s": max(ta, MIN_TA_S), "ke": ke, "te_s": te, "kf": kf,
           "tf_s": tf if tf > 0 else 1.0, "tr_s": tr, "vr_max_pu": vrmax, "vr_min_pu": vrmin}
    if sat is not None:
        out["saturation"] = sat
    return out
