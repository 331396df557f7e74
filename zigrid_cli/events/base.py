"""What every event type shares: the scenario entry's base, the network devices an
event asks for, the actions it takes, and what resolving an entry can use.

An event type is one module of this package: its scenario entry (pydantic, with
``type: Literal[...]``), its :meth:`Entry.resolve` (checks against the grid and the
scenario, units to per unit) and the timed event it resolves to, which says which
devices the network must hold for it (``needs``) and which actions it takes at
which exact times (``actions``). Registered in ``events/__init__.py``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Protocol

from pydantic import BaseModel, ConfigDict, Field

from zigrid_cli.solver.grid_network import NetworkNeeds

#: (time, what the events log says, what it does to the simulation)
Action = tuple[float, str, Callable[["object"], None]]


class Event(Protocol):
    """A timed event, as the study runs it: the devices it needs and its actions."""

    at: float

    def needs(self, grid, req: NetworkNeeds) -> None: ...

    def actions(self, grid) -> list[Action]: ...


def line_devices(grid, label: str) -> tuple[str, str]:
    """The names of the breakers at the two ends of a line."""
    ln = grid.line(label)
    return f"BRK {label} @{ln.from_bus}", f"BRK {label} @{ln.to_bus}"


@dataclass
class Context:
    """What an entry is resolved against: the grid, the scenario's unit names and
    those in service, the entry's index, a ``fail(loc, message)`` that raises the
    input error at the entry's line, and a counter per event type (names)."""

    grid: Any
    names: list[str]
    on: set[str]
    index: int
    fail: Callable[[tuple, str], None]
    counts: dict[str, int] = field(default_factory=dict)

    def count(self, kind: str) -> int:
        self.counts[kind] = self.counts.get(kind, 0) + 1
        return self.counts[kind]


#: the time an event starts, s (each entry declares it after its ``type``, the order
#: the resolved scenario writes them in)
At = Field(ge=0, json_schema_extra={"unit": "s"})


class Entry(BaseModel):
    """A scenario's event entry: ``type``, then the time ``at`` (s), then its data."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)

    def end(self) -> float:
        """When the event's last action is taken (s)."""
        return self.at

    def resolve(self, ctx: Context) -> Any:  # pragma: no cover - every type defines it
        raise NotImplementedError
