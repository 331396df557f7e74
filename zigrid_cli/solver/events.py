"""Typed events bound to times, turned into switching actions between steps.

Each event says which devices the network must hold for it (:meth:`needs`) and
which actions it takes at which exact times (:meth:`actions`):

- ``FaultEvent`` on a line (at ``location``, the fraction of its length from its
  first-named bus) or on a bus: applied at ``at``; on a line the breakers at both
  ends are ordered open at ``at + duration`` (each pole at its current zero) and
  the fault is extinguished when the last pole has opened; with ``reclose_after``
  R the line closes again at ``at + duration + R``. A bus fault is removed at
  ``at + duration``.
- ``LoadStepEvent``: a constant-impedance load (P, Q at the power-flow voltage of
  its bus) behind its own breaker, closed at ``at``.
- ``UnitTripEvent``: the unit's breaker opens (each pole at its current zero); the
  unit is out of service once all three are open.
- ``LineOpenEvent`` / ``LineCloseEvent``: both breakers of a line (islanding is
  opening 5-7 and 6-9).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

from zigrid_cli.solver.grid_network import FaultSpec, LoadStepSpec

Action = tuple[float, str, Callable[["object"], None]]


@dataclass
class NetworkNeeds:
    line_breakers: set[str] = field(default_factory=set)
    faults: list[FaultSpec] = field(default_factory=list)
    load_steps: list[LoadStepSpec] = field(default_factory=list)


def _line_devices(grid, label: str) -> tuple[str, str]:
    ln = grid.line(label)
    return f"BRK {label} @{ln.from_bus}", f"BRK {label} @{ln.to_bus}"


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
        devs = _line_devices(grid, self.line)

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


@dataclass(frozen=True)
class UnitTripEvent:
    at: float
    unit: str

    def needs(self, grid, req: NetworkNeeds) -> None:
        pass

    def actions(self, grid) -> list[Action]:
        return [(self.at, f"unit {self.unit} trip", lambda sim: sim.open(f"UNIT {self.unit}"))]


@dataclass(frozen=True)
class _LineSwitching:
    at: float
    line: str
    _closing = False

    def needs(self, grid, req: NetworkNeeds) -> None:
        req.line_breakers.add(self.line)

    def actions(self, grid) -> list[Action]:
        devs = _line_devices(grid, self.line)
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


Event = FaultEvent | LoadStepEvent | UnitTripEvent | LineOpenEvent | LineCloseEvent
