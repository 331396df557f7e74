"""Sixth-order synchronous machine (GENROU type), Sauer & Pai (1998) sec. 3.

Per unit on the system base; time constants in s; ``i_d, i_q`` generator currents
(out of the machine) in the rotor frame; ``w`` rotor speed (pu); ``Efd`` field voltage::

    T'd0  dE'q/dt  = -E'q - (Xd - X'd)[i_d - (X'd - X''d)/(X'd - Xl)^2 (psi1d + (X'd - Xl) i_d - E'q)] + Efd
    T''d0 dpsi1d/dt = -psi1d + E'q - (X'd - Xl) i_d
    T'q0  dE'd/dt  = -E'd + (Xq - X'q)[i_q - (X'q - X''q)/(X'q - Xl)^2 (psi2q + (X'q - Xl) i_q + E'd)]
    T''q0 dpsi2q/dt = -psi2q - E'd - (X'q - Xl) i_q
    psi''_d = (X''d - Xl)/(X'd - Xl) E'q + (X'd - X''d)/(X'd - Xl) psi1d
    psi''_q = -(X''q - Xl)/(X'q - Xl) E'd + (X'q - X''q)/(X'q - Xl) psi2q
    psi_d = -X''d i_d + psi''_d,   psi_q = -X''q i_q + psi''_q
    T_e = psi_d i_q - psi_q i_d
    d delta/dt = w_b (w - 1),      2H dw/dt = T_m - T_e - D (w - 1)

The stator (with its flux transients) is the network's R-L branch behind
``e''`` (see :mod:`zigrid_cli.machines.kernel`); this needs X''d = X''q, which the
typical subtransient data of the 9-bus units satisfy. No magnetic saturation.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, model_validator

from zigrid_cli.machines import layout as L


class GenrouParams(BaseModel):
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    model: Literal["genrou"] = "genrou"
    h_s: float = Field(gt=0, description="inertia constant on the system base")
    d_pu: float = Field(default=0.0, ge=0, description="damping torque per pu speed deviation")
    ra_pu: float = Field(default=0.0, ge=0)
    stator_speed_voltage: bool = Field(
        default=True, description="speed voltage with the rotor speed; false: at 1 pu, as phasor tools do"
    )
    xd_pu: float = Field(gt=0)
    xq_pu: float = Field(gt=0)
    xd1_pu: float = Field(gt=0, description="X'd")
    xq1_pu: float = Field(gt=0, description="X'q")
    xd2_pu: float = Field(gt=0, description="X''d")
    xq2_pu: float = Field(gt=0, description="X''q")
    xl_pu: float = Field(gt=0, description="leakage reactance")
    td10_s: float = Field(gt=0, description="T'd0")
    tq10_s: float = Field(gt=0, description="T'q0")
    td20_s: float = Field(gt=0, description="T''d0")
    tq20_s: float = Field(gt=0, description="T''q0")

    @model_validator(mode="after")
    def _ordering(self) -> "GenrouParams":
        if not (self.xd_pu >= self.xd1_pu > self.xd2_pu > self.xl_pu):
            raise ValueError("need Xd >= X'd > X''d > Xl")
        if not (self.xq_pu >= self.xq1_pu > self.xq2_pu > self.xl_pu):
            raise ValueError("need Xq >= X'q > X''q > Xl")
        if abs(self.xd2_pu - self.xq2_pu) > 1e-12:
            raise ValueError("the EMT interface of this GENROU needs X''d = X''q")
        return self

    @property
    def x_interface_pu(self) -> float:
        return self.xd2_pu

    def pack(self, row: np.ndarray) -> None:
        row[L.MODEL] = L.MODEL_GENROU
        row[L.H], row[L.D], row[L.RA] = self.h_s, self.d_pu, self.ra_pu
        row[L.SPEEDV] = 1.0 if self.stator_speed_voltage else 0.0
        row[L.XD], row[L.XQ], row[L.XD1], row[L.XQ1] = self.xd_pu, self.xq_pu, self.xd1_pu, self.xq1_pu
        row[L.XD2], row[L.XQ2], row[L.XL] = self.xd2_pu, self.xq2_pu, self.xl_pu
        row[L.TD10], row[L.TQ10], row[L.TD20], row[L.TQ20] = self.td10_s, self.tq10_s, self.td20_s, self.tq20_s
        row[L.XINT] = self.x_interface_pu

    def init_states(self, i_dq: complex, x: np.ndarray) -> float:
        """Rotor states at equilibrium for a given dq current and E'q; returns Efd.

        ``x[EQ1]`` must hold E'q on entry (from the stator flux, see unit.py)."""
        i_d, i_q = i_dq.real, i_dq.imag
        x[L.ED1] = (self.xq_pu - self.xq1_pu) * i_q
        x[L.PSI2Q] = -x[L.ED1] - (self.xq1_pu - self.xl_pu) * i_q
        x[L.PSI1D] = x[L.EQ1] - (self.xd1_pu - self.xl_pu) * i_d
        return x[L.EQ1] + (self.xd_pu - self.xd1_pu) * i_d
