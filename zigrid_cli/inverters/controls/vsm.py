"""Fixed virtual synchronous machine (the baseline with constant H and D).

Per unit on the unit's rating::

    2H dω/dt = P_ref − P_out − D ω,     dθ/dt = ω_b ω,     θ_set = θ,   f = f_n (1 + ω)
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import ConfigDict, Field

from zigrid_cli._numba import jit_inline
from zigrid_cli.inverters import layout as L
from zigrid_cli.inverters.controls.base import ControlLaw

K = L.PAR.take("control", "H_VSM", "D_VSM")
S = L.STATE.take("control", "W")


class VsmParams(ControlLaw):
    """The fixed VSM's parameters, per unit on the unit's rating."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    control: Literal["vsm"] = Field(default="vsm", description="the control law (set by the unit's control:)",
                                    json_schema_extra={"unit": "-"})
    h_s: float = Field(default=5.0, gt=0, description="virtual inertia constant H, on the unit's rating",
                       json_schema_extra={"unit": "s"})
    d_pu: float = Field(default=20.0, ge=0, description="virtual damping D, pu power per pu speed deviation",
                        json_schema_extra={"unit": "pu/pu"})

    def pack(self, row: np.ndarray) -> None:
        row[K.H_VSM], row[K.D_VSM] = self.h_s, self.d_pu

    def inertia_s(self) -> float:
        return self.h_s


PARAMS = (VsmParams,)


@jit_inline
def derivs(Q, m, Y, wb, out, B):
    out[m, S.W] = (Q[m, L.PREF] - Y[m, L.PF] - Q[m, K.D_VSM] * Y[m, S.W]) / (2.0 * Q[m, K.H_VSM])
    out[m, L.THETA] = wb * Y[m, S.W]
    B[m, L.FREQ_PU] = 1.0 + Y[m, S.W]
    return Y[m, L.THETA]
