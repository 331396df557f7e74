"""Fault branch on a set of phase nodes: to ground or between phases.

``phases`` names the faulted phases and ``g`` the ground: ``abcg``, ``abc``,
``ag``, ``bc``, ``bcg``, ... Each faulted phase connects to a fault point
through ``r_pu`` (the per-phase fault resistance); with ``g`` the fault point is
bonded to ground. So ``abcg`` is ``r_pu`` from each phase to ground and ``bc`` is
``2 r_pu`` between b and c. Without ``g`` the fault point is an internal node
(tied to ground by a 1e6 pu resistance so that it never floats while open).

Each contact is a switch; the fault is applied by closing them all at once and
removed by opening them (immediately: an arc extinguished by the line breakers is
modelled by the breakers, not here).
"""

from __future__ import annotations

from dataclasses import dataclass

from zigrid_cli.network.builder import PHASES, NetworkBuilder

R_FLOAT_PU = 1e6


def parse_phases(spec: str) -> tuple[list[int], bool]:
    spec = spec.lower()
    if not spec or any(ch not in "abcg" for ch in spec) or len(set(spec)) != len(spec):
        raise ValueError(f"fault phases {spec!r}: use letters from 'abc' and optionally 'g', each once")
    phases = [PHASES.index(ch) for ch in spec if ch != "g"]
    ground = "g" in spec
    if not phases or (len(phases) == 1 and not ground):
        raise ValueError(f"fault phases {spec!r}: need a phase to ground or two phases")
    return sorted(phases), ground


@dataclass(frozen=True)
class Fault:
    name: str
    nodes: tuple[int, int, int]
    phases: str = "abcg"
    r_pu: float = 1e-6
    applied: bool = False

    def build(self, nb: NetworkBuilder) -> None:
        phases, ground = parse_phases(self.phases)
        if ground:
            point = -1
        else:
            point = nb.add_node(f"{self.name}.point")
            nb.resistor(point, -1, R_FLOAT_PU, name=f"{self.name}.float", group=self.name)
        for p in phases:
            nb.switch(self.nodes[p], point, self.r_pu, self.applied, self.name, name=f"{self.name}.{PHASES[p]}")
