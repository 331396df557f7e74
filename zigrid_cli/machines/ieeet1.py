"""IEEE Type 1 (DC1A) exciter, Sauer & Pai (1998) sec. 4, with a voltage transducer lag.

Per unit; ``V_t`` the terminal voltage magnitude::

    T_R dV_m/dt  = V_t - V_m
    T_E dEfd/dt  = -(K_E + S_E(Efd)) Efd + V_R,        S_E = A exp(B Efd)
    T_A dV_R/dt  = -V_R + K_A R_F - (K_A K_F / T_F) Efd + K_A (V_ref - V_m),   V_R in [V_Rmin, V_Rmax]
    T_F dR_F/dt  = -R_F + (K_F / T_F) Efd

Initialised at equilibrium: V_R = (K_E + S_E) Efd, R_F = K_F Efd / T_F,
V_ref = V_t + V_R / K_A. A stabiliser's output V_S adds to V_ref - V_m.
Columns (layout.py): the states VM, VR, RF, EFD; model code EXC_IEEET1.
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from zigrid_cli.machines import layout as L
from zigrid_cli.machines.limits import check_within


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

    def pack(self, row: np.ndarray) -> None:
        row[L.EXC] = L.EXC_IEEET1
        row[L.KA], row[L.TA], row[L.KE], row[L.TE] = self.ka, self.ta_s, self.ke, self.te_s
        row[L.KF], row[L.TF], row[L.TR] = self.kf, self.tf_s, self.tr_s
        row[L.VRMAX], row[L.VRMIN] = self.vr_max_pu, self.vr_min_pu
        row[L.SEA] = 0.0 if self.saturation is None else self.saturation.a
        row[L.SEB] = 0.0 if self.saturation is None else self.saturation.b

    def init_states(self, efd: float, vt: float, x: np.ndarray, row: np.ndarray, **_) -> None:
        x[L.EFD] = efd
        x[L.VM] = vt
        x[L.VR] = (self.ke + self.se(efd)) * efd
        check_within("V_R", x[L.VR], self.vr_min_pu, self.vr_max_pu, "vr_max_pu" if x[L.VR] > 0 else "vr_min_pu",
                     f" (Efd {efd:.3f})")
        x[L.RF] = self.kf / self.tf_s * efd
        row[L.VREF] = vt + x[L.VR] / self.ka
