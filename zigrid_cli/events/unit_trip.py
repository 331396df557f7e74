"""A unit trip: the unit's breaker opens (each pole at its current zero); the unit
is out of service once all three poles are open."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from zigrid_cli.events.base import At, Action, Context, Entry, NetworkNeeds


class UnitTripEntry(Entry):
    type: Literal["unit_trip"]
    at: float = At
    unit: str

    def resolve(self, ctx: Context) -> "UnitTripEvent":
        if self.unit not in ctx.names:
            ctx.fail(("unit",), f"unknown unit {self.unit}")
        if self.unit not in ctx.on:
            ctx.fail(("unit",), f"unit {self.unit} is off in this scenario: nothing to trip")
        return UnitTripEvent(self.at, self.unit)


@dataclass(frozen=True)
class UnitTripEvent:
    at: float
    unit: str

    def needs(self, grid, req: NetworkNeeds) -> None:
        pass

    def actions(self, grid) -> list[Action]:
        return [(self.at, f"unit {self.unit} trip", lambda sim: sim.open(f"UNIT {self.unit}"))]


PARAMS = (UnitTripEntry,)
