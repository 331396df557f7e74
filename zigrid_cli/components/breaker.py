"""Three-pole breaker between two sets of phase nodes.

Each pole is a resistance ``r_on`` while closed and an open circuit (exactly no
current, nothing in the matrix) while open. An open order opens each pole at the
first step at which its current has crossed zero since the order (so the current
chopped is at most one step's worth of change, ``w I dt``: 1.9% of the peak at
50 us and 60 Hz); an ``immediate`` order opens all poles at once. A close order
closes all poles at once. Every change is a topology change: the matrix is
refactorised and the next step uses the critical damping adjustment.
"""

from __future__ import annotations

from dataclasses import dataclass

from zigrid_cli.network.builder import PHASES, NetworkBuilder

#: Closed-pole resistance, per unit (0.53 mOhm at 230 kV): small enough to be ideal
#: for the network (drop < 1e-6 pu at rated current), large enough to keep the
#: conditioning of G harmless.
R_ON_PU = 1e-6


@dataclass(frozen=True)
class Breaker:
    name: str
    nodes_1: tuple[int, int, int]
    nodes_2: tuple[int, int, int]
    closed: bool = True
    r_on_pu: float = R_ON_PU

    def build(self, nb: NetworkBuilder) -> None:
        for p, ph in enumerate(PHASES):
            nb.switch(self.nodes_1[p], self.nodes_2[p], self.r_on_pu, self.closed, self.name, name=f"{self.name}.{ph}")
