"""P-f droop with a power filter (the grid-forming baseline).

Per unit on the unit's rating; ``P_f`` a second, slower filter of the power::

    T_pf dP_f/dt = P_out − P_f,     ω = m_p (P_ref − P_f),     dθ/dt = ω_b ω,    f = f_n (1 + ω)

(m_p = 0.05: 5 % droop; P_f is kept in the γ column of the state array.)
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import ConfigDict, Field

from zigrid_cli._numba import jit_inline
from zigrid_cli.inverters import layout as L
from zigrid_cli.inverters.controls.base import ControlLaw

K = L.PAR.take("control", "MP", "TAU_PF")
S = L.STATE.take("control", "GAMMA")  # P_f, in the dynamic VSG's γ column


class DroopParams(ControlLaw):
    """The P-f droop's parameters, per unit on the unit's rating and the rated frequency."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    control: Literal["droop"] = Field(default="droop", description="the control law (set by the unit's control:)",
                                      json_schema_extra={"unit": "-"})
    m_p: float = Field(default=0.05, gt=0, description="droop m_p, pu frequency per pu power (0.05: 5 %)",
                       json_schema_extra={"unit": "pu/pu"})
    tau_pf_s: float = Field(default=0.1, gt=0, description="time constant of the droop's power filter",
                            json_schema_extra={"unit": "s"})

    def pack(self, row: np.ndarray) -> None:
        row[K.MP], row[K.TAU_PF] = self.m_p, self.tau_pf_s

    def init_states(self, q: np.ndarray, y: np.ndarray, b: np.ndarray, s: complex, ref: complex) -> None:
        y[S.GAMMA] = s.real  # P_f = P


PARAMS = (DroopParams,)


@jit_inline
def derivs(Q, m, Y, wb, out, B):
    w = Q[m, K.MP] * (Q[m, L.PREF] - Y[m, S.GAMMA])
    out[m, S.GAMMA] = (Y[m, L.PF] - Y[m, S.GAMMA]) / Q[m, K.TAU_PF]
    out[m, L.THETA] = wb * w
    B[m, L.FREQ_PU] = 1.0 + w
    return Y[m, L.THETA]
