"""Scenario file schema (the user contract; README): every key, its unit, range and default.

Times in s, powers in MW/Mvar, resistances in ohm (converted to per unit on the
nominal voltage of the faulted bus or line). The JSON Schema (``zigrid schema``)
is generated from these models.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal, Union

from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from zigrid_cli.components import LINE_MODELS, LOAD_MODELS
from zigrid_cli.events import EVENTS
from zigrid_cli.inverters.converter import CONVERTERS
from zigrid_cli.protection.spec import ProtectionSpec

#: a converter model (the inverters' registry)
InverterModel = CONVERTERS.literal()


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)


class UnitChoice(_Strict):
    kind: Literal["sg", "ibr", "off"] = Field(description="synchronous generator, inverter (grid-forming or grid-following by its control), or out of the grid")
    control: str | None = Field(default=None, description="inverter control (ibr only), e.g. dynamic_vsg")
    params: dict[str, Any] = Field(
        default_factory=dict,
        description="overrides of the unit's parameter set in configs/units/ (flat names or nested blocks); "
                    "`zigrid params KIND CONTROL` lists them, docs/parameters.md",
    )

    @field_validator("kind", mode="before")
    @classmethod
    def _yaml_off(cls, v: Any) -> Any:
        # YAML 1.1 reads a bare `off` as the boolean false
        return "off" if v is False else v

    @model_validator(mode="after")
    def _control_only_for_ibr(self) -> "UnitChoice":
        if self.control is not None and self.kind != "ibr":
            raise ValueError("control applies to kind ibr only")
        return self


#: an entry of ``events:``, told apart by its ``type`` (the event modules, zigrid_cli/events/)
Event = EVENTS.params_union()


class Substep(_Strict):
    """Units in a substep (docs/substep.md): their bridges, filters and the unit side of
    their step-up transformers at ``dt``, the rest of the network at the main step,
    joined through each transformer's leakage as a travelling-wave link of one main
    step."""

    dt: float = Field(gt=0, description="the substep: the network step divided by a whole number",
                      json_schema_extra={"unit": "s"})
    units: list[Annotated[str, Field(min_length=1)]] = Field(
        min_length=1, description="the inverter units that run in the substep; each behind a step-up transformer "
                                  "that is the only other element on its bus")
    waveforms: bool = Field(
        default=False, description="also write waveforms_substep.parquet: these units' bus voltages and bridge "
                                   "currents at every substep (docs/outputs.md)")


class Simulation(_Strict):
    t_end: float = Field(default=10.0, gt=0, le=3600, json_schema_extra={"unit": "s"})
    dt: float = Field(default=50e-6, gt=0, le=1e-3, description="network step", json_schema_extra={"unit": "s"})
    inverter_model: InverterModel = "averaged"  # type: ignore[valid-type]
    output_rate_hz: float = Field(
        default=1000.0, ge=500, le=1e6, json_schema_extra={"unit": "Hz"},
        description="rate of timeseries.parquet; the bus PLLs run on these samples, so at least 500 Hz",
    )
    waveforms: bool = Field(
        default=False,
        description="also write waveforms.parquet: instantaneous bus voltages and unit currents "
                    "(waveform_rate_hz, waveform_channels, waveform_dtype)",
    )
    waveform_rate_hz: float | None = Field(
        default=None, gt=0, le=1e8, json_schema_extra={"unit": "Hz"},
        description="sample rate of waveforms.parquet: the samples are every k-th network step (rate 1/(k dt), "
                    "k whole; a rate within 1 ppm of one is taken as it; a step shortened to an event's "
                    "exact time counts as one), the step's own values, no interpolation; at most 1/dt; "
                    "null: every step (1/dt)",
    )
    waveform_dtype: Literal["float64", "float32"] = Field(
        default="float64",
        description="storage of the waveform values (computed in float64, then cast): float32 halves the file "
                    "(7 significant digits); time_s stays float64",
    )
    substep: Substep | None = Field(
        default=None, description="units that run in a substep of the network step (the paper's RTDS way: "
                                  "{dt: 2e-6, units: [G1, G2]}); none by default")
    waveform_channels: list[Annotated[str, Field(min_length=1)]] = Field(
        default=["bus_voltages", "unit_currents"], min_length=1,
        description="the channels of waveforms.parquet: groups (bus_voltages: bus<k>_v<a|b|c>_kv, kV phase to "
                    "ground; unit_currents: <U>_i<a|b|c>_ka, kA into the bus) or glob patterns over those names "
                    "(bus7_v*, G2_i*); each must name at least one channel",
    )

    @model_validator(mode="after")
    def _rates(self) -> "Simulation":
        if 1.0 / self.output_rate_hz < self.dt * (1 - 1e-9):
            raise ValueError("output_rate_hz is faster than the step (1/dt)")
        if self.t_end < self.dt:
            raise ValueError("t_end is shorter than one step")
        return self


class LineChoice(_Strict):
    model: LINE_MODELS.literal() = Field(  # type: ignore[valid-type]
        description="EMT model of the line: pi (nominal pi section) or bergeron (travelling waves; its travel time "
                    "sqrt(X B)/w must be at least one step; docs/method.md)")


class LoadChoice(_Strict):
    """A load's EMT model, set from the scenario (the grid file's otherwise): its
    fields as a grid load takes them (docs/models.md, "Load models")."""

    model: LOAD_MODELS.literal() = Field(  # type: ignore[valid-type]
        description="constant_impedance or zip (ZIP fractions, frequency dependence, PQBRAK)")
    zip_p: dict[str, float] | None = Field(default=None, description="zip: fractions {z, i, p} of P (sum 1)")
    zip_q: dict[str, float] | None = Field(default=None, description="zip: fractions {z, i, p} of Q (sum 1)")
    k_pf: float | None = Field(default=None, description="zip: P proportional to (f/f_n)^k_pf")
    k_qf: float | None = Field(default=None, description="zip: Q proportional to (f/f_n)^k_qf")
    v_brk_pu: float | None = Field(default=None, description="zip: below it the I and P parts are constant impedance")
    motor: dict[str, Any] | None = Field(default=None, description="motor: its share of P and data (docs/models.md)")


class Scenario(_Strict):
    name: str = Field(pattern=r"^[A-Za-z0-9][A-Za-z0-9._-]{0,99}$", description="output folder name (a safe file name)")
    description: str = ""
    grid: str = Field(default="ieee9", description="built-in grid name or path to a grid YAML (relative to the scenario)")
    units: dict[str, UnitChoice] = Field(default_factory=dict, description="every unit of the grid, by name; default sg")
    lines: dict[str, LineChoice] = Field(default_factory=dict, description='per line, by name ("5-7"): its EMT model; '
                                         "default the grid file's (pi)")
    loads: dict[str, LoadChoice] = Field(default_factory=dict, description='per load bus ("5", every load at it) or '
                                         '"all": the loads\' EMT model; default the grid file\'s (constant_impedance)')
    events: list[Event] = Field(default_factory=list)
    protection: ProtectionSpec | None = Field(default=None, description="relays: under-frequency load shedding, unit "
                                              "frequency / voltage / RoCoF trips (docs/protection.md); none by default")
    simulation: Simulation = Field(default_factory=Simulation)

    @field_validator("loads", mode="before")
    @classmethod
    def _bus_keys(cls, v: Any) -> Any:
        # YAML reads an unquoted bus number as an int key
        return {str(k): x for k, x in v.items()} if isinstance(v, dict) else v
