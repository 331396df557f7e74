"""A unit's step-up transformer as the substep interface (network/interface.py).

Where a unit runs in a substep, its two-winding transformer (grounded wye on both
sides, per-phase leakage R + L, an off-nominal tap as an ideal n:1 transformer on
its side; components/transformer.py) is built as one travelling-wave link per
phase of travel time ``tau`` (one main step) instead of a series R-L: the leakage
``L = X / w_b`` is the link's inductance, ``Z_c = L / tau``; the resistance is
lumped R/4, R/2, R/4. The link's side at the unit's bus is the substep's, the
other the main network's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from zigrid_cli.network.builder import PHASES, NetworkBuilder
from zigrid_cli.network.interface import InterfaceLink, constants


@dataclass(frozen=True)
class SubstepInterface:
    name: str
    bus_f: int
    bus_t: int
    r_pu: float
    x_pu: float
    ratio: float
    tau: float
    unit_bus: int  # bus_f or bus_t: the substep's side
    unit: str = ""

    def build(self, nb: NetworkBuilder) -> list[int]:
        wb = 2 * math.pi * nb.frequency_hz
        zc = constants(self.x_pu, wb, self.tau)
        sub_is_from = self.unit_bus == self.bus_f
        w_from = 1.0 / self.ratio
        wk, wm = (w_from, 1.0) if sub_is_from else (1.0, w_from)
        nk = nb.bus_nodes[self.unit_bus]
        nm = nb.bus_nodes[self.bus_t if sub_is_from else self.bus_f]
        return [nb.interface_link(InterfaceLink(f"{self.name}.{ph}", nk[p], nm[p], wk, wm, zc, self.r_pu, self.tau,
                                                self.unit, self.name), group=self.name)
                for p, ph in enumerate(PHASES)]


def interface_transformer(grid, unit: str):
    """The grid transformer that unit ``unit`` runs behind in a substep, or a string
    saying why it has none: its bus must carry nothing but the unit and one
    two-winding transformer without a phase shift (the interface's substep side is
    the unit's bus node; anything else on it would be in the substep too)."""
    u = next(x for x in grid.units if x.name == unit)
    bus = u.bus
    trs = [t for t in grid.transformers if bus in (t.from_bus, t.to_bus)]
    others = [f"line {ln.label}" for ln in grid.lines if bus in (ln.from_bus, ln.to_bus)]
    others += [f"transformer {t.label}" for t in trs[1:]]
    others += [f"load at bus {ld.bus}" for ld in grid.loads if ld.bus == bus]
    others += [f"unit {x.name}" for x in grid.units if x.bus == bus and x.name != unit]
    if not trs:
        return (f"unit {unit}: no transformer to interface through (a substep unit runs behind its step-up "
                f"transformer, whose leakage is the interface; bus {bus} has none)")
    if others:
        return (f"unit {unit}: its bus {bus} carries more than the unit and its step-up transformer "
                f"({', '.join(others)}): the interface needs a bus with only those two")
    tr = trs[0]
    if tr.phase_deg != 0.0:
        return (f"unit {unit}: its transformer {tr.label} has a {tr.phase_deg:g} deg phase shift (a delta winding); "
                "the substep interface is a per-phase link (grounded wye on both sides)")
    return tr
