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

from zigrid_cli.components import Breaker, ConstantImpedanceLoad, Fault, LinePi, Transformer, VoltageSource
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
    for tr in grid.transformers:
        Transformer(tr.label, tr.from_bus, tr.to_bus, tr.r_pu, tr.x_pu, tr.ratio).build(nb)
    line_faults = {f.line: f for f in faults if f.line is not None}
    for ln in grid.lines:
        f_nodes = t_nodes = None
        if ln.label in line_breakers:
            f_nodes = nb.add_phase_nodes(f"line{ln.label}.end{ln.from_bus}")
            t_nodes = nb.add_phase_nodes(f"line{ln.label}.end{ln.to_bus}")
            Breaker(f"BRK {ln.label} @{ln.from_bus}", nb.bus_nodes[ln.from_bus], f_nodes).build(nb)
            Breaker(f"BRK {ln.label} @{ln.to_bus}", nb.bus_nodes[ln.to_bus], t_nodes).build(nb)
        fs = line_faults.get(ln.label)
        split = (fs.location,) if fs is not None else ()
        inner = LinePi(ln.label, ln.from_bus, ln.to_bus, ln.r_pu, ln.x_pu, ln.b_pu, f_nodes, t_nodes, split).build(nb)
        if fs is not None:
            Fault(fs.name, inner[fs.location], fs.phases, fs.r_pu).build(nb)
    sb = grid.s_base_mva
    for k, ld in enumerate(grid.loads):
        vm = abs(pf.bus_v(ld.bus))
        ConstantImpedanceLoad(ld.name or f"load{ld.bus}", ld.bus, ld.p_mw / sb, ld.q_mvar / sb, vm).build(nb)
    for u in grid.units:
        v = pf.bus_v(u.bus)
        s = pf.unit_s[u.name]
        z = complex(sources[u.name].r_pu, sources[u.name].x_pu)
        VoltageSource(u.name, u.bus, v + z * (s / v).conjugate(), z.real, z.imag).build(nb)
    for fs in faults:
        if fs.bus is not None:
            Fault(fs.name, nb.bus_nodes[fs.bus], fs.phases, fs.r_pu).build(nb)
    return nb.build()
