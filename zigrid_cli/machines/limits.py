"""Shared pieces of the exciter and stabiliser modules: the check that a control
block starts inside its limits, and the IEEE quadratic saturation curve."""

from __future__ import annotations

import math

from pydantic import BaseModel, ConfigDict, Field, model_validator


class InitLimitError(ValueError):
    """A block's equilibrium at the power flow lies outside its limits; ``field`` the
    parameter (of the block's data) whose limit is violated. unit.init_units turns
    it into an InputError naming the unit."""

    def __init__(self, field: str, message: str) -> None:
        self.field = field
        super().__init__(message)


def check_within(name: str, value: float, lo: float, hi: float, field: str, what: str = "") -> None:
    """Raise InitLimitError when ``value`` is outside [lo, hi] (1e-9 of slack)."""
    tol = 1e-9 * max(1.0, abs(value))
    if not lo - tol <= value <= hi + tol:
        raise InitLimitError(field, f"initial {name} = {value:.4f} pu{what} is outside its limits "
                                    f"[{lo:g}, {hi:g}] at the power flow")


class QuadSaturation(BaseModel):
    """DC-exciter saturation through two points, S_E(E1) = SE1, S_E(E2) = SE2, as the
    quadratic S_E(E) E = B (E - A)^2 for E > A (0 below): PSS/E's EXDC2/IEEEX1 data
    (E1, SE1, E2, SE2), A and B as ANDES's ExcQuadSat computes them."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    e1_pu: float = Field(gt=0, description="first field voltage E1 of the saturation curve", json_schema_extra={"unit": "pu"})
    se1: float = Field(ge=0, description="saturation factor S_E(E1)", json_schema_extra={"unit": "-"})
    e2_pu: float = Field(gt=0, description="second field voltage E2 of the saturation curve", json_schema_extra={"unit": "pu"})
    se2: float = Field(gt=0, description="saturation factor S_E(E2)", json_schema_extra={"unit": "-"})

    @model_validator(mode="after")
    def _points(self) -> "QuadSaturation":
        if self.e1_pu == self.e2_pu:
            raise ValueError("saturation needs E1 != E2")
        if self.se1 * self.e1_pu == self.se2 * self.e2_pu:
            raise ValueError("saturation: S_E(E1) E1 = S_E(E2) E2 has no quadratic through both points")
        return self

    def ab(self) -> tuple[float, float]:
        """(A, B) of S_E(E) E = B (E - A)^2."""
        a = math.sqrt(self.se1 * self.e1_pu / (self.se2 * self.e2_pu))
        A = self.e2_pu - (self.e1_pu - self.e2_pu) / (a - 1.0)
        B = self.se2 * self.e2_pu * (a - 1.0) ** 2 / (self.e1_pu - self.e2_pu) ** 2 if a > 0 else 0.0
        return A, B

    def se_times_e(self, e: float) -> float:
        A, B = self.ab()
        return B * (e - A) ** 2 if e > A else 0.0


def quad_saturation_points(e1: float, se1: float, e2: float, se2: float) -> dict | None:
    """A DYR record's two saturation points as a :class:`QuadSaturation` block, when both
    are given (as ANDES: none when E1 SE1 = 0 or SE2 = 0)."""
    if e1 > 0 and e2 > 0 and se1 > 0 and se2 > 0 and e1 != e2 and se1 * e1 != se2 * e2:
        return {"e1_pu": e1, "se1": se1, "e2_pu": e2, "se2": se2}
    return None
