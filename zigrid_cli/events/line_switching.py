"""Line switching: both breakers of a line ordered open (each pole at its current
zero) or closed. Islanding the IEEE 9-bus system is opening 5-7 and 6-9."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from zigrid_cli.events.base import At, Action, Context, Entry, NetworkNeeds, line_devices


class LineOpenEntry(Entry):
    type: Literal["line_open"]
    at: float = At
    line: str

    def resolve(self, ctx: Context) -> "LineOpenEvent":
        return LineOpenEvent(self.at, self.line)


class LineCloseEntry(Entry):
    type: Literal["line_close"]
    at: float = At
    line: str

    def resolve(self, ctx: Context) -> "LineCloseEvent":
        return LineCloseEvent(self.at, self.line)


@dataclass(frozen=True)
class _LineSwitching:
    at: float
    line: str
    _closing = False

    def needs(self, grid, req: NetworkNeeds) -> None:
        req.line_breakers.add(self.line)

    def actions(self, grid) -> list[Action]:
        devs = line_devices(grid, self.line)
        verb = "close" if self._closing else "open"

        def act(sim) -> None:
            for d in devs:
                sim.close(d) if self._closing else sim.open(d)

        return [(self.at, f"line {self.line} {verb}", act)]


class LineOpenEvent(_LineSwitching):
    """Both breakers of the line ordered open (each pole at its current zero)."""


class LineCloseEvent(_LineSwitching):
    """Both breakers of the line closed."""

    _closing = True


PARAMS = (LineOpenEntry, LineCloseEntry)
