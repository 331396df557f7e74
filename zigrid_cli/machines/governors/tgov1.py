"""TGOV1 steam-turbine governor (PSS/E), per unit on the machine rating.

::

    T_1 dx_1/dt = P_ref - (w - 1)/R - x_1,   x_1 in [V_min, V_max]   (valve, non-windup)
    T_3 dx_2/dt = (1 - T_2/T_3) x_1 - x_2
    T_m = (T_2/T_3) x_1 + x_2 - D_t (w - 1)

By default the output is the mechanical torque (as ANDES's TGOV1 drives its
GENROU); ``output: power`` makes it the mechanical power, the torque then being
P_m / w (the steam turbine's physics, and PSS/E's reading of PMECH). Packed on
the system base: R_sys = R S_base/S_rating, limits and D_t times S_rating/S_base.
There is no secondary (AGC) loop: after a load step the frequency stays low.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from zigrid_cli._numba import jit_inline
from zigrid_cli.machines import layout as L

K = L.PAR.take("governor", "GR", "GT1", "GT2", "GT3", "GDT", "GVMAX", "GVMIN", "GPOWER", "IGR", "IGT1", "IGT3", "GT23")
S = L.STATE.take("governor", "GX1", "GX2")


class Tgov1Params(BaseModel):
    """TGOV1 data, per unit on the machine's rating (MVA), time constants in s."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    model: Literal["tgov1"] = Field(default="tgov1", description="governor model", json_schema_extra={"unit": "-"})
    r_pu: float = Field(gt=0, description="droop R, pu speed per pu power on the machine rating", json_schema_extra={"unit": "pu/pu"})
    t1_s: float = Field(gt=0, description="valve time constant T_1", json_schema_extra={"unit": "s"})
    t2_s: float = Field(ge=0, description="turbine lead time constant T_2", json_schema_extra={"unit": "s"})
    t3_s: float = Field(gt=0, description="turbine lag time constant T_3", json_schema_extra={"unit": "s"})
    dt_pu: float = Field(default=0.0, ge=0, description="turbine damping D_t, pu torque per pu speed deviation",
                         json_schema_extra={"unit": "pu/pu"})
    v_max_pu: float = Field(description="valve upper limit V_max, on the machine rating", json_schema_extra={"unit": "pu"})
    v_min_pu: float = Field(description="valve lower limit V_min, on the machine rating", json_schema_extra={"unit": "pu"})
    output: Literal["torque", "power"] = Field(default="torque", description="'torque': the output is the mechanical torque "
                                               "(as ANDES's TGOV1); 'power': the mechanical power (torque P_m / w)",
                                               json_schema_extra={"unit": "-"})

    def pack(self, row: np.ndarray, rating_mva: float = 100.0, s_base_mva: float = 100.0, **_) -> None:
        k = rating_mva / s_base_mva
        row[K.GR] = self.r_pu / k
        row[K.GT1], row[K.GT2], row[K.GT3] = self.t1_s, self.t2_s, self.t3_s
        row[K.GDT] = self.dt_pu * k
        row[K.GVMAX], row[K.GVMIN] = self.v_max_pu * k, self.v_min_pu * k
        row[K.GPOWER] = 1.0 if self.output == "power" else 0.0

    def init_states(self, tm: float, x: np.ndarray, row: np.ndarray) -> None:
        x[S.GX1] = tm
        x[S.GX2] = (1.0 - self.t2_s / self.t3_s) * tm
        row[L.PREF] = tm

    def limits(self, row: np.ndarray) -> tuple[float, float]:
        """The valve limits on the system base, as packed."""
        return row[K.GVMIN], row[K.GVMAX]


PARAMS = (Tgov1Params,)


def _inv(x: float) -> float:
    return 1.0 / x if x != 0.0 else 0.0


def derive(row: np.ndarray) -> None:
    row[K.IGR], row[K.IGT1], row[K.IGT3] = _inv(row[K.GR]), _inv(row[K.GT1]), _inv(row[K.GT3])
    row[K.GT23] = row[K.GT2] * _inv(row[K.GT3])


@jit_inline
def derivs(P, m, x, w, out):
    """Derivatives into ``out[m]``; returns the mechanical torque T_m (system base)."""
    pin = P[m, L.PREF] - (w - 1.0) * P[m, K.IGR]
    d1 = (pin - x[m, S.GX1]) * P[m, K.IGT1]
    if (x[m, S.GX1] >= P[m, K.GVMAX] and d1 > 0.0) or (x[m, S.GX1] <= P[m, K.GVMIN] and d1 < 0.0):
        d1 = 0.0
    out[m, S.GX1] = d1
    out[m, S.GX2] = ((1.0 - P[m, K.GT23]) * x[m, S.GX1] - x[m, S.GX2]) * P[m, K.IGT3]
    tm = P[m, K.GT23] * x[m, S.GX1] + x[m, S.GX2] - P[m, K.GDT] * (w - 1.0)
    if P[m, K.GPOWER] > 0.0:
        tm = tm / w
    return tm


@jit_inline
def clamp(P, m, X):
    """The valve's non-windup limits on the corrected state."""
    X[m, S.GX1] = min(max(X[m, S.GX1], P[m, K.GVMIN]), P[m, K.GVMAX])


#: PSS/E DYR records read as this model, with their number of values
DYR = {"TGOV1": 7}
#: records it may stand in for by the grid's opt-in ``dyr_substitute`` (docs/grids.md)
SUBSTITUTES = {"IEEEG1": 22}


def from_dyr(record: str, c: list[float], fail, **_) -> dict:
    """TGOV1: R T1 VMAX VMIN T2 T3 Dt; IEEEG1 (stood in for): IBUS2 IMACH2 | K T1 T2 T3
    UO UC PMAX PMIN T4 ... as a valve lag T3 and a turbine lag T4 with droop 1/K."""
    if record == "TGOV1":
        r, t1, vmax, vmin, t2, t3, dt = c[:7]
    else:
        k, _t1, _t2, t3, _uo, _uc, pmax, pmin, t4 = c[2:11]
        r, t1, t2, t3, vmax, vmin, dt = 1.0 / k if k > 0 else 0.0, t3, 0.0, t4, pmax, pmin, 0.0
    return {"model": "tgov1", "r_pu": r, "t1_s": t1, "t2_s": t2, "t3_s": t3, "dt_pu": dt,
            "v_max_pu": vmax, "v_min_pu": vmin}
