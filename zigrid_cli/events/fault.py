"""A fault on a line or a bus, cleared and optionally reclosed.

On a line (at ``location``, the fraction of its length from its first-named bus):
applied at ``at``; the breakers at both ends are ordered open at ``at + duration``
(each pole at its current zero) and the fault is extinguished when the last pole
has opened; with ``reclose_after`` R the line closes again at ``at + duration + R``.
A bus fault is removed at ``at + duration``. The fault resistance is given in ohm
and converted to per unit on the nominal voltage of the faulted bus (a line fault:
its first-named bus).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from pydantic import Field, model_validator

from zigrid_cli.components.fault import parse_phases
from zigrid_cli.events.base import At, Action, Context, Entry, NetworkNeeds, line_devices
from zigrid_cli.solver.grid_network import FaultSpec


class FaultEntry(Entry):
    type: Literal["fault"]
    at: float = At
    duration: float = Field(gt=0, json_schema_extra={"unit": "s"})
    line: str | None = Field(default=None, description='line label, e.g. "5-7"')
    bus: int | None = None
    phases: str = Field(default="abcg", pattern=r"^[abcg]{2,4}$", description="faulted phases, g = ground: abcg, ag, bc, bcg, ...")
    resistance_ohm: float = Field(default=0.01, gt=0, json_schema_extra={"unit": "ohm"})
    location: float = Field(default=0.5, gt=0, lt=1, description="fraction of the line from its first-named bus")
    reclose_after: float | None = Field(default=None, gt=0, json_schema_extra={"unit": "s"})

    @model_validator(mode="after")
    def _where(self) -> "FaultEntry":
        if (self.line is None) == (self.bus is None):
            raise ValueError("a fault needs exactly one of line or bus")
        if self.reclose_after is not None and self.line is None:
            raise ValueError("reclose_after applies to a line fault")
        parse_phases(self.phases)  # raises ValueError with the reason
        return self

    def end(self) -> float:
        return self.at + self.duration + (self.reclose_after or 0.0)

    def resolve(self, ctx: Context) -> "FaultEvent":
        grid = ctx.grid
        if self.reclose_after is not None and self.reclose_after < 1.0 / grid.frequency_hz:
            # the breaker poles need up to half a cycle to open at their zeros;
            # reclosing before that would never clear the fault
            ctx.fail(("reclose_after",), f"reclose_after must be at least one cycle ({1e3 / grid.frequency_hz:.1f} ms)")
        n = ctx.count("fault")
        buses = {b.id: b for b in grid.buses}
        kv = buses[self.bus].v_base_kv if self.bus is not None else buses[grid.line(self.line).from_bus].v_base_kv
        r_pu = self.resistance_ohm / (kv**2 / grid.s_base_mva)
        return FaultEvent(self.at, self.duration, r_pu, self.phases, self.line, self.bus, self.location,
                          self.reclose_after, name=f"F{n}")


@dataclass(frozen=True)
class FaultEvent:
    at: float
    duration: float
    r_pu: float
    phases: str = "abcg"
    line: str | None = None
    bus: int | None = None
    location: float = 0.5
    reclose_after: float | None = None
    name: str = "F1"

    def needs(self, grid, req: NetworkNeeds) -> None:
        req.faults.append(FaultSpec(self.name, self.phases, self.r_pu, bus=self.bus, line=self.line, location=self.location))
        if self.line is not None:
            req.line_breakers.add(self.line)

    def actions(self, grid) -> list[Action]:
        acts: list[Action] = [(self.at, f"fault {self.name} on", lambda sim: sim.close(self.name))]
        t_clear = self.at + self.duration
        if self.line is None:
            acts.append((t_clear, f"fault {self.name} off", lambda sim: sim.open(self.name, immediate=True)))
            return acts
        devs = line_devices(grid, self.line)

        def clear(sim) -> None:
            for d in devs:
                sim.open(d)
            sim.when_open(devs, lambda: sim.open(self.name, immediate=True))

        acts.append((t_clear, f"line {self.line} trip", clear))
        if self.reclose_after is not None:
            def reclose(sim) -> None:
                for d in devs:
                    sim.close(d)

            acts.append((t_clear + self.reclose_after, f"line {self.line} reclose", reclose))
        return acts


PARAMS = (FaultEntry,)
