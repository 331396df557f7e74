"""Build the three-phase EMT network of a grid at its power-flow operating point.

Buses become three phase nodes each; lines pi sections, transformers leakage
branches, loads constant impedances at their power-flow voltage, and each unit an
EMF behind its stand-in impedance with the EMF that delivers the unit's
power-flow P and Q: ``E = V + (r + jx) conj(S / V)``. Breakers (at both ends of a
line) and faults (on a bus or at a fraction of a line) are added only where a
study asks for them, so the matrix stays as small as the study allows.
"""

from __future__ import annotations

from dataclasses import dataclass

from zigrid_cli.components import REGISTRY, Breaker, Fault, VoltageSource
from zigrid_cli.components.context import GridContext
from zigrid_cli.grid.model import Grid
from zigrid_cli.grid.units import SourceParams
from zigrid_cli.network.builder import Network, NetworkBuilder
from zigrid_cli.powerflow.newton import PowerFlowResult


@dataclass(frozen=True)
class FaultSpec:
    name: str
    phases: str = "abcg"
    r_pu: float = 1e-6
    bus: int | None = None
    line: str | None = None
    location: float = 0.5


def build_grid_network(
    grid: Grid,
    pf: PowerFlowResult,
    sources: dict[str, SourceParams],
    *,
    line_breakers: tuple[str, ...] = (),
    faults: tuple[FaultSpec, ...] = (),
) -> Network:
    nb = NetworkBuilder(frequency_hz=grid.frequency_hz)
    for bus in grid.buses:
        nb.add_bus(bus.id)
    ctx = GridContext(grid, pf)
    for label in line_breakers:
        ln = grid.line(label)
        ends = (nb.add_phase_nodes(f"line{label}.end{ln.from_bus}"), nb.add_phase_nodes(f"line{label}.end{ln.to_bus}"))
        ctx.line_ends[label] = ends
        Breaker(f"BRK {label} @{ln.from_bus}", nb.bus_nodes[ln.from_bus], ends[0]).build(nb)
        Breaker(f"BRK {label} @{ln.to_bus}", nb.bus_nodes[ln.to_bus], ends[1]).build(nb)
    for fs in faults:
        if fs.line is not None:
            ctx.line_splits[fs.line] = ctx.line_splits.get(fs.line, ()) + (fs.location,)
    for cls in REGISTRY:
        section = getattr(cls, "grid_section", None)
        if section is None:
            continue
        for item in getattr(grid, section):
            comp = cls.from_grid(item, ctx)
            ctx.built[comp.name] = comp.build(nb)
    for u in grid.units:
        v = pf.bus_v(u.bus)
        s = pf.unit_s[u.name]
        z = complex(sources[u.name].r_pu, sources[u.name].x_pu)
        VoltageSource(u.name, u.bus, v + z * (s / v).conjugate(), z.real, z.imag).build(nb)
    for fs in faults:
        if fs.bus is not None:
            Fault(fs.name, nb.bus_nodes[fs.bus], fs.phases, fs.r_pu).build(nb)
        else:
            inner = ctx.built[fs.line]
            Fault(fs.name, inner[fs.location], fs.phases, fs.r_pu).build(nb)
    return nb.build()
