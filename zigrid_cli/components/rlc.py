"""Single-phase R, L, C and series R-L elements between two nodes (``-1`` = ground).

    resistor   v = R i
    inductor   v = L di/dt
    capacitor  i = C dv/dt
    series RL  v = R i + L di/dt

Units are those of the network (ohm/H/F in SI, or pu/pu*s on a per-unit network).
"""

from __future__ import annotations

from dataclasses import dataclass

from zigrid_cli.network.builder import NetworkBuilder


@dataclass(frozen=True)
class Resistor:
    name: str
    f: int
    t: int
    r: float

    def build(self, nb: NetworkBuilder) -> None:
        nb.resistor(self.f, self.t, self.r, name=self.name, group=self.name)


@dataclass(frozen=True)
class Inductor:
    name: str
    f: int
    t: int
    l: float

    def build(self, nb: NetworkBuilder) -> None:
        nb.inductor(self.f, self.t, self.l, name=self.name, group=self.name)


@dataclass(frozen=True)
class Capacitor:
    name: str
    f: int
    t: int
    c: float

    def build(self, nb: NetworkBuilder) -> None:
        nb.capacitor(self.f, self.t, self.c, name=self.name, group=self.name)


@dataclass(frozen=True)
class SeriesRL:
    name: str
    f: int
    t: int
    r: float
    l: float

    def build(self, nb: NetworkBuilder) -> None:
        nb.series_rl(self.f, self.t, self.r, self.l, name=self.name, group=self.name)
