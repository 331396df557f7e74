"""Converter models: reference voltages in, bridge EMFs and DC-side current out.

Implementations of one stage, registered in ``CONVERTERS`` (the inverter kernel
dispatches to the one a unit's ``MODEL`` code names):

- ``averaged.py``   the bridge follows its modulating voltages exactly (within the
                    DC voltage's reach), DC current from the power balance;
- ``switching.py``  a two-level bridge, sine-triangle PWM (``pwm.py``), each leg's
                    exact on-time over the step, dead time, DC current Σ s_k i_k.

``modulator.py`` turns the control's space vector into the three modulating
voltages (optional third harmonic); every model takes those. :class:`ConverterParams`
is the parameter block they share.

A model's module: ``NAME``, ``AUTO_SAMPLING`` (the control's sampling for
``control_sampling: auto``), optional flags (``PWM``: the step must resolve its
carrier; ``NEEDS_FILTER_CAPACITOR``: why it needs ``filter.b_pu > 0``;
``FAST_PATH``: the kernel's fast path is its own), its columns, and its compiled
hooks ``emfs(Q, m, B, va, vb, vc, vdc, t_a, t_b)`` (the bridge EMFs over the step
from the held modulating voltages, and whether it over-modulates),
``dc_current(Q, m, B, d, ibr, sr, vdc, ia, ib, ic)`` (the bridge's DC current over
the step), optionally ``endpoint_emfs`` (a control at every step: EMFs at the
step's end, see averaged.py; without it the reference is held over the step, at
its middle) and ``steady_dc_power`` (unit.py). Adding a model: its module and one
line in ``CONVERTERS``; the scenario's ``inverter_model``, ``converter.model`` and
the kernel's dispatch follow.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, model_validator

from zigrid_cli.inverters import layout as L
from zigrid_cli.inverters.converter import averaged, switching
from zigrid_cli.registry import Registry

#: the converter models (``simulation.inverter_model``, a unit's ``converter.model``)
CONVERTERS = Registry("converter", [averaged, switching])

K = L.PAR.take("converter", "VDC_N", "FSW", "THIRD", "TDEAD", "EDGES")
SAMPLINGS = {"step": L.SAMPLING_STEP, "carrier": L.SAMPLING_CARRIER, "half_carrier": L.SAMPLING_HALF_CARRIER}
EDGES = {"exact": L.EDGES_EXACT, "step_grid": L.EDGES_STEP_GRID}
#: the coarsest step a switching unit accepts, as a fraction of its carrier period
MAX_STEP_PER_CARRIER = 1.0 / 20.0


class ConverterParams(BaseModel):
    """The bridge: its model, DC voltage, PWM and control sampling."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    model: CONVERTERS.literal() | None = Field(  # type: ignore[valid-type]
        default=None, description="converter model of this unit; unset: the scenario's simulation.inverter_model",
        json_schema_extra={"unit": "-"})
    v_dc_pu: float = Field(
        default=3.0, gt=0,
        description="nominal DC voltage, pu of the AC phase peak at the unit's bus (sqrt(2/3) V_LL): "
                    "3.0 is Tayyebi et al.'s 2.44 kV for a 1 kV converter; the linear range of sine-triangle "
                    "PWM is a phase peak of v_dc_pu / 2 (x 2/sqrt(3) with the third harmonic)",
        json_schema_extra={"unit": "pu"})
    f_sw_hz: float = Field(default=5000.0, gt=0, description="PWM carrier frequency", json_schema_extra={"unit": "Hz"})
    third_harmonic: bool = Field(default=False, description="add a 1/6 third harmonic to the modulating signals",
                                 json_schema_extra={"unit": "-"})
    t_dead_s: float = Field(default=0.0, ge=0, description="dead time after each edge (switching model); shorter than half a carrier period",
                            json_schema_extra={"unit": "s"})
    control_sampling: Literal["auto", "step", "carrier", "half_carrier"] = Field(
        default="auto",
        description="when the control runs: 'step' at every network step; 'carrier' / 'half_carrier' once or "
                    "twice per carrier period (regular-sampled PWM, the references held between); "
                    "'auto': half_carrier for the switching model, step for the averaged one",
        json_schema_extra={"unit": "-"})
    pwm_edges: Literal["exact", "step_grid"] = Field(
        default="exact", description="'exact': carrier crossings inside the step in closed form; 'step_grid': "
                                     "the comparison made at each step's end (edges rounded; for validation)",
        json_schema_extra={"unit": "-"})

    @model_validator(mode="after")
    def _dead_time(self) -> "ConverterParams":
        if self.t_dead_s >= 0.5 / self.f_sw_hz:
            raise ValueError(f"t_dead_s = {self.t_dead_s:g} s is not shorter than half a carrier period "
                             f"({0.5 / self.f_sw_hz:g} s at f_sw_hz = {self.f_sw_hz:g})")
        return self

    def resolved_model(self, default: str) -> str:
        return self.model or default

    def sampling(self, model: str) -> str:
        if self.control_sampling != "auto":
            return self.control_sampling
        return CONVERTERS.entry(model).module.AUTO_SAMPLING

    def pack(self, row: np.ndarray, model: str) -> None:
        row[L.MODEL] = CONVERTERS.code(model)
        row[K.VDC_N], row[K.FSW] = self.v_dc_pu, self.f_sw_hz
        row[K.THIRD] = 1.0 if self.third_harmonic else 0.0
        row[K.TDEAD] = self.t_dead_s
        row[K.EDGES] = EDGES[self.pwm_edges]
        smp = self.sampling(model)
        row[L.SAMPLING] = SAMPLINGS[smp]
        row[L.TS] = {"step": 0.0, "carrier": 1.0 / self.f_sw_hz, "half_carrier": 0.5 / self.f_sw_hz}[smp]
