"""The grid description, declared once with units and ranges.

Per-unit values are on the system base ``s_base_mva`` and the nominal voltage of the
bus they attach to (``v_base_kv``, line-to-line RMS). A transformer's ``ratio`` is the
off-nominal tap on the ``from`` side (1.0 = nominal ratio of the two bus bases).
"""

from __future__ import annotations

from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, model_serializer, model_validator

from zigrid_cli.components import LINE_MODELS, LOAD_MODELS
from zigrid_cli.protection.spec import ProtectionSpec


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", populate_by_name=True, frozen=True, allow_inf_nan=False)


class Bus(_Strict):
    id: int = Field(ge=1, description="bus number")
    v_base_kv: float = Field(gt=0, description="nominal line-to-line voltage", json_schema_extra={"unit": "kV"})
    name: str | None = None


class Line(_Strict):
    """Three-phase transposed line (no mutual coupling between phases), in the EMT
    model its ``model`` names (``components.LINE_MODELS``)."""

    from_bus: int = Field(alias="from")
    to_bus: int = Field(alias="to")
    r_pu: float = Field(ge=0, description="series resistance")
    x_pu: float = Field(description="series reactance at the rated frequency (< 0: a series capacitor, "
                        "model: series_capacitor)")
    b_pu: float = Field(ge=0, description="total shunt susceptance (half at each end)")
    name: str | None = Field(default=None, description='defaults to "from-to", e.g. "5-7"')
    model: LINE_MODELS.literal() = Field(  # type: ignore[valid-type]
        default="pi",
        description="EMT model: pi (nominal pi section), bergeron (travelling waves, Dommel, with R/4, "
                    "R/2, R/4 lumped losses; needs a travel time sqrt(X B)/w of at least one step; the "
                    "power flow then uses the distributed line's exact two-port at the rated frequency) or "
                    "series_capacitor (X < 0: R in series with C = 1/(w |X|))",
    )

    @model_validator(mode="after")
    def _reactance_fits_the_model(self) -> "Line":
        if self.x_pu == 0:
            raise ValueError("x_pu = 0: a zero-impedance branch (merge its buses)")
        if (self.x_pu < 0) != (self.model == "series_capacitor"):
            raise ValueError(f"x_pu = {self.x_pu:g} with model {self.model}: a negative reactance is a series "
                             "capacitor (model: series_capacitor), and a series capacitor has x_pu < 0")
        return self

    @property
    def label(self) -> str:
        return self.name or f"{self.from_bus}-{self.to_bus}"


class Transformer(_Strict):
    """Two-winding transformer, grounded wye on both sides; with a phase shift of +-30 deg
    its from side a delta winding (components/transformer.py)."""

    from_bus: int = Field(alias="from")
    to_bus: int = Field(alias="to")
    r_pu: float = Field(default=0.0, ge=0, description="leakage resistance")
    x_pu: float = Field(gt=0, description="leakage reactance at the rated frequency")
    ratio: float = Field(default=1.0, gt=0, description="off-nominal tap on the from side")
    name: str | None = None
    phase_deg: float = Field(default=0.0, ge=-90, le=90, description="phase shift of the from side's voltage ahead "
                             "of the to side's (PSS/E's ANG1): any angle in the power flow; the EMT takes 0 and +-30 (a delta "
                             "winding on the from side) and refuses others",
                             json_schema_extra={"unit": "deg"})

    @model_serializer(mode="wrap")
    def _no_shift_unwritten(self, handler: Any) -> dict:
        # a transformer without a phase shift is written as before phase shifts existed
        d = handler(self)
        if d.get("phase_deg", 1.0) == 0.0:
            d.pop("phase_deg")
        return d

    @property
    def label(self) -> str:
        return self.name or f"T{self.from_bus}-{self.to_bus}"


class ZipFractions(_Strict):
    """Fractions of a load's P (or Q) drawn as constant impedance, current and power."""

    z: float = Field(ge=0)
    i: float = Field(ge=0)
    p: float = Field(ge=0)

    @model_validator(mode="after")
    def _sum_one(self) -> "ZipFractions":
        if abs(self.z + self.i + self.p - 1.0) > 1e-9:
            raise ValueError(f"ZIP fractions must sum to 1, got z + i + p = {self.z + self.i + self.p:g}")
        return self

    def as_tuple(self) -> tuple[float, float, float]:
        return (self.z, self.i, self.p)


_ZIP_DEFAULTS = {"zip_p": None, "zip_q": None, "k_pf": 0.0, "k_qf": 0.0, "v_brk_pu": 0.7}


class MotorData(_Strict):
    """An induction motor's share of a load and its data (``model: motor``;
    components/motor_load.py): the equivalent circuit per unit on the motor's rating,
    its inertia and its load torque. Defaults: ANDES 2.0.0's Motor3 (rs, xs, rr1, xr1,
    xm, Hm) and Motor5 (rr2, xr2); the share and the loading are ours."""

    share: float = Field(default=0.5, gt=0, lt=1, description="share of the load's P the motor draws",
                         json_schema_extra={"unit": "-"})
    load_factor: float = Field(default=0.8, gt=0.05, le=1.2, description="P drawn over the motor's rating (its MVA)",
                               json_schema_extra={"unit": "-"})
    rs_pu: float = Field(default=0.01, ge=0, description="stator resistance", json_schema_extra={"unit": "pu"})
    xs_pu: float = Field(default=0.15, gt=0, description="stator leakage reactance", json_schema_extra={"unit": "pu"})
    xm_pu: float = Field(default=5.0, gt=0, description="magnetising reactance", json_schema_extra={"unit": "pu"})
    rr_pu: float = Field(default=0.05, gt=0, description="rotor resistance", json_schema_extra={"unit": "pu"})
    xr_pu: float = Field(default=0.15, gt=0, description="rotor leakage reactance", json_schema_extra={"unit": "pu"})
    h_s: float = Field(default=3.0, gt=0, description="inertia constant, on the motor's rating",
                       json_schema_extra={"unit": "s"})
    torque: Literal["quadratic", "constant"] = Field(default="quadratic", description="load torque: proportional to "
                                                     "speed squared (fans, pumps) or constant", json_schema_extra={"unit": "-"})
    order: Literal[3, 5] = Field(default=3, description="3: one rotor cage (E'); 5: two cages (E', E''; ANDES "
                                 "Motor5's equations)", json_schema_extra={"unit": "-"})
    rr2_pu: float = Field(default=0.001, gt=0, description="order 5: second cage's rotor resistance (ANDES Motor5's "
                          "default)", json_schema_extra={"unit": "pu"})
    xr2_pu: float = Field(default=0.04, gt=0, description="order 5: second cage's rotor leakage reactance (ANDES "
                          "Motor5's default)", json_schema_extra={"unit": "pu"})

    @model_serializer(mode="wrap")
    def _third_order_as_before(self, handler: Any) -> dict:
        # a third-order motor is written without the fifth order's keys: the resolved
        # scenarios (and hashes) of the motors before there was a fifth order stay
        d = handler(self)
        if d.get("order") == 3 and d.get("rr2_pu") == 0.001 and d.get("xr2_pu") == 0.04:
            for k in ("order", "rr2_pu", "xr2_pu"):
                d.pop(k)
        return d

    @model_validator(mode="after")
    def _second_cage_for_order_5(self) -> "MotorData":
        if self.order == 3 and {"rr2_pu", "xr2_pu"} & self.model_fields_set:
            raise ValueError("rr2_pu, xr2_pu: the second cage is for order: 5 only")
        return self


class Load(_Strict):
    """Load given as P, Q at the power-flow voltage, in the EMT model its ``model`` names
    (``components.LOAD_MODELS``; constant impedance, or zip with the fields below). A
    negative P (a PSS/E equivalent of external generation, e.g. in the NPCC case) is an
    injection of ``-(P + jQ)`` in the EMT (components/load.py says why not a negative
    resistance)."""

    bus: int
    p_mw: float = Field(json_schema_extra={"unit": "MW"})
    q_mvar: float = Field(json_schema_extra={"unit": "Mvar"})
    name: str | None = None
    model: LOAD_MODELS.literal() = Field(  # type: ignore[valid-type]
        default="constant_impedance",
        description="EMT model: constant_impedance (the impedance that draws P + jQ at the power-flow voltage); "
                    "zip (ZIP fractions and frequency dependence, components/zip_load.py); motor (a share of P an "
                    "induction motor, components/motor_load.py)",
    )
    zip_p: ZipFractions | None = Field(default=None, description="zip: fractions z, i, p of P (default all z)")
    zip_q: ZipFractions | None = Field(default=None, description="zip: fractions z, i, p of Q (default all z)")
    k_pf: float = Field(default=0.0, description="zip: P proportional to (f/f_n)^k_pf, f at the bus")
    k_qf: float = Field(default=0.0, description="zip: Q proportional to (f/f_n)^k_qf")
    v_brk_pu: float = Field(default=0.7, gt=0, le=1.0,
                            description="zip: below it (of the power-flow voltage) the I and P parts are constant "
                                        "impedance (PSS/E's PQBRAK)")
    motor: MotorData | None = Field(default=None, description="motor: the induction motor's share and data "
                                    "(the rest of the load is constant impedance)")

    @model_serializer(mode="wrap")
    def _default_model_unwritten(self, handler: Any) -> dict:
        # the default model is not written out: the grid data a scenario records (and
        # its hash) stay what they were before loads had a model
        d = handler(self)
        if d.get("model") == "constant_impedance":
            d.pop("model")
        if d.get("motor", 0) is None:
            d.pop("motor")
        for k, v in _ZIP_DEFAULTS.items():  # the zip fields likewise, at their defaults
            if k in d and d[k] == v:
                d.pop(k)
        return d

    @model_validator(mode="after")
    def _not_empty(self) -> "Load":
        if self.p_mw == 0 and self.q_mvar == 0:
            raise ValueError("a load with P = 0 and Q = 0 draws nothing; remove it")
        if self.model != "zip":
            given = [k for k, v in _ZIP_DEFAULTS.items() if getattr(self, k) != v]
            if given:
                raise ValueError(f"{', '.join(given)}: for model: zip only")
        elif self.p_mw < 0:
            raise ValueError("model: zip needs P >= 0 (a P < 0 load is an injection: the default model)")
        if self.model == "motor":
            if self.p_mw <= 0:
                raise ValueError("model: motor needs P > 0")
            if self.motor is None:
                self.motor = MotorData()
        elif self.motor is not None:
            raise ValueError("motor: for model: motor only")
        return self


class UnitSetpoint(_Strict):
    """A generating unit as the power flow sees it: slack (V, angle) or PV (P, V)."""

    name: str = Field(pattern=r"^[A-Za-z][A-Za-z0-9_]*$")
    bus: int
    v_set_pu: float = Field(gt=0.5, lt=1.5)
    p_mw: float | None = Field(default=None, description="active power; omitted for the slack")
    slack: bool = False
    angle_deg: float = Field(default=0.0, description="slack angle")
    rating_mva: float = Field(gt=0, json_schema_extra={"unit": "MVA"})
    q_max_mvar: float | None = Field(default=None, description="reactive power limit (generation), used when the "
                                     "grid's q_limits is on; none: unlimited", json_schema_extra={"unit": "Mvar"})
    q_min_mvar: float | None = Field(default=None, description="reactive power limit (absorption, usually < 0)",
                                     json_schema_extra={"unit": "Mvar"})
    regulated_bus: int | None = Field(default=None, description="the bus whose voltage the unit holds at v_set_pu "
                                      "(PSS/E's IREG; none: its own bus)")

    @model_serializer(mode="wrap")
    def _own_bus_unwritten(self, handler: Any) -> dict:
        # a unit regulating its own bus is written as before remote regulation existed
        # (the resolved scenarios, and their hashes, stay what they were)
        d = handler(self)
        if d.get("regulated_bus", 0) is None:
            d.pop("regulated_bus")
        return d

    @model_validator(mode="after")
    def _p_or_slack(self) -> "UnitSetpoint":
        if not self.slack and self.p_mw is None:
            raise ValueError("a unit that is not the slack needs p_mw")
        if self.q_max_mvar is not None and self.q_min_mvar is not None and self.q_min_mvar > self.q_max_mvar:
            raise ValueError("q_min_mvar above q_max_mvar")
        if self.regulated_bus == self.bus:
            raise ValueError("regulated_bus is the unit's own bus: leave it out")
        if self.slack and self.regulated_bus is not None:
            raise ValueError("the slack holds its own bus's voltage and angle: no regulated_bus")
        return self


class Grid(_Strict):
    name: str
    description: str = ""
    frequency_hz: float = Field(gt=0, json_schema_extra={"unit": "Hz"})
    s_base_mva: float = Field(gt=0, json_schema_extra={"unit": "MVA"})
    buses: list[Bus] = Field(min_length=1)
    lines: list[Line] = []
    transformers: list[Transformer] = []
    loads: list[Load] = []
    units: list[UnitSetpoint] = Field(min_length=1)
    q_limits: bool = Field(default=False, description="power flow: a PV unit that would leave its Q limits is held "
                           "at the limit (its bus becomes PQ); off: no Q limits (ANDES's default)")
    unit_data: str | None = Field(
        default=None, exclude=True,
        description="the units' dynamic parameter sets (a YAML of sets by unit name, as configs/units/ieee9.yaml), "
                    "relative to this grid file; a grid's unit data come only from where it says (this file, or "
                    "a PSS/E grid's DYR), never from a built-in grid of the same name")
    protection: ProtectionSpec | None = Field(
        default=None, exclude=True,
        description="the grid's relays (the scenario's protection: block's form, docs/protection.md): used when the "
                    "scenario has no protection: block of its own; scheme and curve paths relative to this file")
    notes: list[str] = Field(
        default_factory=list, exclude=True,
        description="what reading the grid's source changed in it (a PSS/E case's merged zero-impedance branches): "
                    "the run's warnings")

    def bus_index(self) -> dict[int, int]:
        """Bus number -> position in ``buses``."""
        return {b.id: i for i, b in enumerate(self.buses)}

    def line(self, label: str) -> Line:
        for ln in self.lines:
            if ln.label == label:
                return ln
        raise KeyError(label)
