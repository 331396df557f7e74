"""Constant-impedance load, grounded wye, from P and Q at a voltage.

Per phase, per unit, with ``|V|`` the power-flow voltage magnitude::

    R = |V|^2 / P                     (omitted when P = 0)
    L = |V|^2 / (Q w_b)   for Q > 0   (parallel to R)
    C = -Q / (|V|^2 w_b)  for Q < 0

so the load draws exactly P + jQ at |V| and rated frequency, and ``|V|^2`` times
that at another voltage. A load step connects another such load.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, ClassVar

from zigrid_cli.network.builder import PHASES, NetworkBuilder

if TYPE_CHECKING:
    from zigrid_cli.components.context import GridContext
    from zigrid_cli.grid.model import Load


@dataclass(frozen=True)
class ConstantImpedanceLoad:
    name: str
    bus: int
    p_pu: float
    q_pu: float
    v_pu: float = 1.0
    nodes: tuple[int, int, int] | None = None  # override (a load behind its own breaker)

    grid_section: ClassVar[str] = "loads"

    @classmethod
    def from_grid(cls, ld: "Load", ctx: "GridContext") -> "ConstantImpedanceLoad":
        sb = ctx.grid.s_base_mva
        vm = abs(ctx.pf.bus_v(ld.bus))
        return cls(ld.name or f"load{ld.bus}", ld.bus, ld.p_mw / sb, ld.q_mvar / sb, vm)

    def build(self, nb: NetworkBuilder) -> None:
        wb = 2 * math.pi * nb.frequency_hz
        v2 = self.v_pu**2
        nodes = self.nodes or nb.bus_nodes[self.bus]
        if self.p_pu < 0:
            raise ValueError(f"load {self.name}: P must be >= 0 (a negative load is a source)")
        if self.p_pu == 0 and self.q_pu == 0:
            raise ValueError(f"load {self.name}: P and Q are both zero")
        for p, ph in enumerate(PHASES):
            if self.p_pu > 0:
                nb.resistor(nodes[p], -1, v2 / self.p_pu, name=f"{self.name}.r.{ph}", group=self.name)
            if self.q_pu > 0:
                nb.inductor(nodes[p], -1, v2 / (self.q_pu * wb), name=f"{self.name}.l.{ph}", group=self.name)
            elif self.q_pu < 0:
                nb.capacitor(nodes[p], -1, -self.q_pu / (v2 * wb), name=f"{self.name}.c.{ph}", group=self.name)
