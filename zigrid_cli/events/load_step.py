"""A load step: a constant-impedance load (P, Q at the power-flow voltage of its
bus) behind its own breaker, closed at ``at``. Given in MW and Mvar, converted to
per unit on the system base."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from pydantic import Field, model_validator

from zigrid_cli.events.base import At, Action, Context, Entry, NetworkNeeds
from zigrid_cli.solver.grid_network import LoadStepSpec


class LoadStepEntry(Entry):
    type: Literal["load_step"]
    at: float = At
    bus: int
    p_mw: float = Field(ge=0, json_schema_extra={"unit": "MW"})
    q_mvar: float = Field(default=0.0, json_schema_extra={"unit": "Mvar"})

    @model_validator(mode="after")
    def _something(self) -> "LoadStepEntry":
        if self.p_mw == 0 and self.q_mvar == 0:
            raise ValueError("a load step with p_mw = 0 and q_mvar = 0 does nothing")
        return self

    def resolve(self, ctx: Context) -> "LoadStepEvent":
        sb = ctx.grid.s_base_mva
        return LoadStepEvent(self.at, self.bus, self.p_mw / sb, self.q_mvar / sb, name=f"step{ctx.index}")


@dataclass(frozen=True)
class LoadStepEvent:
    at: float
    bus: int
    p_pu: float
    q_pu: float
    name: str

    def needs(self, grid, req: NetworkNeeds) -> None:
        req.load_steps.append(LoadStepSpec(self.name, self.bus, self.p_pu, self.q_pu))

    def actions(self, grid) -> list[Action]:
        return [(self.at, f"load {self.name} on", lambda sim: sim.close(f"LOAD {self.name}"))]


PARAMS = (LoadStepEntry,)
