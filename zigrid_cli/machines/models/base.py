"""The data every machine model shares: rotor (inertia, damping), stator resistance and
speed voltage, and the synchronous reactances; each model's parameter block adds its
own transient and subtransient data (genrou.py, gensal.py, two_axis.py)."""

from __future__ import annotations

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from zigrid_cli.machines import layout as L


class MachineParams(BaseModel):
    """Per unit on the system base (100 MVA), H in s."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    model: str  # each model's Literal tag (kept first in the schema and the docs)
    h_s: float = Field(gt=0, description="inertia constant H, on the system base", json_schema_extra={"unit": "s"})
    d_pu: float = Field(default=0.0, ge=0, description="damping torque per pu speed deviation", json_schema_extra={"unit": "pu/pu"})
    ra_pu: float = Field(default=0.0, ge=0, description="stator resistance R_a", json_schema_extra={"unit": "pu"})
    stator_speed_voltage: bool = Field(
        default=True, description="speed voltage with the rotor speed; false: at 1 pu, as phasor tools do",
        json_schema_extra={"unit": "-"},
    )
    xd_pu: float = Field(gt=0, description="synchronous reactance Xd", json_schema_extra={"unit": "pu"})
    xq_pu: float = Field(gt=0, description="synchronous reactance Xq", json_schema_extra={"unit": "pu"})

    def pack_rotor(self, row: np.ndarray) -> None:
        """The shared columns: H, D, R_a and the speed-voltage flag."""
        row[L.H], row[L.D], row[L.RA] = self.h_s, self.d_pu, self.ra_pu
        row[L.SPEEDV] = 1.0 if self.stator_speed_voltage else 0.0
