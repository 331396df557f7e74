"""SEXS simplified excitation system (PSS/E; ANDES 2.0.0 andes/models/exciter/sexs.py).
Per unit, time constants in s::

    V_A = (1 + s T_A)/(1 + s T_B) (V_ref - V_t + V_S),    T_A = (T_A/T_B) T_B   (T_B = 0: V_A = V_i)
    T_E dEfd/dt = K V_A - Efd,   Efd in [E_min, E_max]    (non-windup; T_E = 0: Efd = clamp(K V_A))

No transducer lag (the input is the terminal voltage itself). States: XLL
(lead-lag, common.py), EFD; K in the KA column, E_min/E_max in VRMIN/VRMAX. Initialised at equilibrium: Efd inside [E_min, E_max] (else an error),
V_A = Efd / K, V_ref = V_t + Efd / K.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from zigrid_cli._numba import jit_inline
from zigrid_cli.machines import layout as L
from zigrid_cli.machines.exciters import common
from zigrid_cli.machines.exciters.common import inv, lag_aw, lead_lag, transducer
from zigrid_cli.machines.limits import check_within

K = L.PAR.take("exciter", "TR", "TB", "TC", "KA", "TE", "VRMAX", "VRMIN", "ITE")
S = L.STATE.take("exciter", "VM", "XLL", "EFD")


class SexsParams(BaseModel):
    """SEXS data, per unit (field and terminal voltage), time constants in s."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    model: Literal["sexs"] = Field(default="sexs", description="exciter model", json_schema_extra={"unit": "-"})
    ta_tb: float = Field(ge=0, description="lead-lag ratio T_A/T_B", json_schema_extra={"unit": "-"})
    tb_s: float = Field(ge=0, description="lead-lag lag time constant T_B (0: no lead-lag)", json_schema_extra={"unit": "s"})
    k: float = Field(gt=0, description="gain K", json_schema_extra={"unit": "pu/pu"})
    te_s: float = Field(ge=0, description="exciter time constant T_E (0: no lag)", json_schema_extra={"unit": "s"})
    e_min_pu: float = Field(description="field voltage lower limit E_min", json_schema_extra={"unit": "pu"})
    e_max_pu: float = Field(description="field voltage upper limit E_max", json_schema_extra={"unit": "pu"})

    def pack(self, row: np.ndarray, **_) -> None:
        row[K.TR] = 0.0
        row[K.TB], row[K.TC] = self.tb_s, self.ta_tb * self.tb_s
        row[K.KA], row[K.TE] = self.k, self.te_s
        row[K.VRMAX], row[K.VRMIN] = self.e_max_pu, self.e_min_pu

    def init_states(self, efd: float, vt: float, x: np.ndarray, row: np.ndarray, **_) -> None:
        check_within("Efd", efd, self.e_min_pu, self.e_max_pu, "e_max_pu" if efd > 0 else "e_min_pu")
        x[S.VM], x[S.EFD], x[S.XLL] = vt, efd, efd / self.k
        row[L.VREF] = vt + efd / self.k


PARAMS = (SexsParams,)


def derive(row: np.ndarray) -> None:
    common.derive(row)
    row[K.ITE] = inv(row[K.TE])


@jit_inline
def derivs(P, m, x, vt, v_d, v_q, i_d, i_q, w, xadifd, vs, se, out):
    """Derivatives into ``out[m]``; returns Efd."""
    vm = transducer(P, m, x, vt, out)
    va = lead_lag(P, m, x, out, P[m, L.VREF] - vm + vs)
    return lag_aw(P, m, x, out, S.EFD, P[m, K.KA] * va, P[m, K.ITE], P[m, K.VRMIN], P[m, K.VRMAX])


@jit_inline
def clamp(P, m, X, vt):
    """The field voltage's non-windup limits on the corrected state."""
    X[m, S.EFD] = min(max(X[m, S.EFD], P[m, K.VRMIN]), P[m, K.VRMAX])


#: PSS/E DYR records read as this model, with their number of values
DYR = {"SEXS": 6}


def from_dyr(record: str, c: list[float], fail, **_) -> dict:
    """CONs: TA/TB TB K TE EMIN EMAX."""
    return dict(zip(("ta_tb", "tb_s", "k", "te_s", "e_min_pu", "e_max_pu"), c[:6]), model="sexs")
