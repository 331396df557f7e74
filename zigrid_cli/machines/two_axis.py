"""Two-axis synchronous machine (fourth order), Sauer & Pai (1998) sec. 3.

Per unit on the system base::

    T'd0 dE'q/dt = -E'q - (Xd - X'd) i_d + Efd
    T'q0 dE'd/dt = -E'd + (Xq - X'q) i_q
    psi_d = -X'd i_d + E'q,   psi_q = -X'q i_q - E'd,   T_e = psi_d i_q - psi_q i_d
    d delta/dt = w_b (w - 1),  2H dw/dt = T_m - T_e - D (w - 1)

EMT interface: the network branch has X_int = X'd; the transient saliency
(X'q - X'd) i_q enters the q-axis flux behind it with i_q extrapolated from the two
previous steps (an explicit compensation, accurate to O(dt^2), no iteration).
"""

from __future__ import annotations

import cmath
from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, model_validator

from zigrid_cli.machines import layout as L


class TwoAxisParams(BaseModel):
    """Two-axis machine data, per unit on the system base (100 MVA), time constants
    in s. Needs Xd >= X'd and Xq >= X'q."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    model: Literal["two_axis"] = Field(default="two_axis", description="machine model", json_schema_extra={"unit": "-"})
    h_s: float = Field(gt=0, description="inertia constant H, on the system base", json_schema_extra={"unit": "s"})
    d_pu: float = Field(default=0.0, ge=0, description="damping torque per pu speed deviation", json_schema_extra={"unit": "pu/pu"})
    ra_pu: float = Field(default=0.0, ge=0, description="stator resistance R_a", json_schema_extra={"unit": "pu"})
    stator_speed_voltage: bool = Field(
        default=True, description="speed voltage with the rotor speed; false: at 1 pu, as phasor tools do",
        json_schema_extra={"unit": "-"},
    )
    xd_pu: float = Field(gt=0, description="synchronous reactance Xd", json_schema_extra={"unit": "pu"})
    xq_pu: float = Field(gt=0, description="synchronous reactance Xq", json_schema_extra={"unit": "pu"})
    xd1_pu: float = Field(gt=0, description="transient reactance X'd (the EMT interface)", json_schema_extra={"unit": "pu"})
    xq1_pu: float = Field(gt=0, description="transient reactance X'q", json_schema_extra={"unit": "pu"})
    xl_pu: float = Field(default=0.0, ge=0, description="leakage reactance Xl: unused by the model; kept for data sets",
                         json_schema_extra={"unit": "pu"})
    td10_s: float = Field(gt=0, description="d-axis transient open-circuit time constant T'd0", json_schema_extra={"unit": "s"})
    tq10_s: float = Field(gt=0, description="q-axis transient open-circuit time constant T'q0", json_schema_extra={"unit": "s"})

    @model_validator(mode="after")
    def _ordering(self) -> "TwoAxisParams":
        if not (self.xd_pu >= self.xd1_pu and self.xq_pu >= self.xq1_pu):
            raise ValueError("need Xd >= X'd and Xq >= X'q")
        return self

    @property
    def x_interface_pu(self) -> float:
        return self.xd1_pu

    def pack(self, row: np.ndarray) -> None:
        row[L.MODEL] = L.MODEL_TWO_AXIS
        row[L.H], row[L.D], row[L.RA] = self.h_s, self.d_pu, self.ra_pu
        row[L.SPEEDV] = 1.0 if self.stator_speed_voltage else 0.0
        row[L.XD], row[L.XQ], row[L.XD1], row[L.XQ1] = self.xd_pu, self.xq_pu, self.xd1_pu, self.xq1_pu
        row[L.XD2], row[L.XQ2], row[L.XL] = self.xd1_pu, self.xq1_pu, self.xl_pu
        row[L.TD10], row[L.TQ10], row[L.TD20], row[L.TQ20] = self.td10_s, self.tq10_s, 1.0, 1.0
        row[L.XINT] = self.x_interface_pu

    def rotor_angle(self, emf: complex, i: complex) -> float:
        """delta in equilibrium: the q axis along ``E'' + j (Xq - X_int) I`` (unit.py)."""
        return cmath.phase(emf + 1j * (self.xq_pu - self.x_interface_pu) * i)

    def init_states(self, i_dq: complex, e_dq: complex, x: np.ndarray) -> float:
        """Rotor states at equilibrium for the dq current and EMF; returns Efd."""
        i_d, i_q = i_dq.real, i_dq.imag
        x[L.EQ1] = e_dq.imag
        x[L.ED1] = (self.xq_pu - self.xq1_pu) * i_q
        x[L.PSI1D] = 0.0
        x[L.PSI2Q] = 0.0
        return x[L.EQ1] + (self.xd_pu - self.xd1_pu) * i_d
