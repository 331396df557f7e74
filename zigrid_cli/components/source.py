"""Ideal balanced three-phase EMF behind a series R-L impedance, star grounded.

Per phase k (0, 1, 2 for a, b, c), per unit, ``E`` the phase-a EMF phasor (peak =
RMS per unit, amplitude-invariant scaling)::

    e_k(t) = Re(E exp(j (w t - 2 pi k / 3)))
    v_bus,k - e_k = R i_k + L di_k/dt,     L = X / w_b,   i_k flowing into the source

The stand-in for a generating unit until the machine models land.
"""

from __future__ import annotations

import cmath
import math
from dataclasses import dataclass

from zigrid_cli.network.builder import PHASES, NetworkBuilder

A120 = cmath.exp(-2j * math.pi / 3)


@dataclass(frozen=True)
class VoltageSource:
    name: str
    bus: int
    emf_pu: complex
    r_pu: float
    x_pu: float
    nodes: tuple[int, int, int] | None = None

    def build(self, nb: NetworkBuilder) -> None:
        wb = 2 * math.pi * nb.frequency_hz
        nodes = self.nodes or nb.bus_nodes[self.bus]
        if self.r_pu <= 0 and self.x_pu <= 0:
            raise ValueError(f"source {self.name}: needs a series impedance (R or X > 0)")
        for p, ph in enumerate(PHASES):
            nb.series_rl(
                nodes[p], -1, self.r_pu, self.x_pu / wb,
                name=f"{self.name}.{ph}", group=self.name, emf=self.emf_pu * A120**p,
            )
