"""Build the three-phase EMT network of a grid at its power-flow operating point.

Buses become three phase nodes each; lines pi sections, transformers leakage
branches, loads constant impedances at their power-flow voltage, and each unit
either a synchronous machine (its interface branch behind ``E''``) or the
stand-in EMF behind its impedance, with the EMF that delivers the unit's
power-flow P and Q: ``E = V + (r + jx) conj(S / V)``. Breakers (at both ends of a
line), faults (on a bus or at a fraction of a line) and switched loads (load
steps, motors started from rest) are added only where a study asks for them, so the matrix stays as small
as the study allows.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from zigrid_cli.components import GRID_SECTIONS, Breaker, ConstantImpedanceLoad, Fault, VoltageSource
from zigrid_cli.components.injection import CurrentInjection
from zigrid_cli.components.motor_load import build_motor
from zigrid_cli.components.substep_interface import interface_transformer
from zigrid_cli.errors import SimulationError
from zigrid_cli.inverters.unit import IbrUnit
from zigrid_cli.machines.unit import SgUnit
from zigrid_cli.components.context import GridContext
from zigrid_cli.grid.model import Grid
from zigrid_cli.grid.units import SourceParams, UnitParams
from zigrid_cli.network.builder import Network, NetworkBuilder
from zigrid_cli.powerflow.newton import PowerFlowResult


@dataclass(frozen=True)
class LoadStepSpec:
    """A constant-impedance load behind its own (open) breaker ``LOAD {name}``."""

    name: str
    bus: int
    p_pu: float
    q_pu: float


@dataclass(frozen=True)
class LoadShedSpec:
    """A share of a bus's load (of its constant-impedance loads with P > 0) behind its
    own closed breaker ``SHED {name}``, which a load-shedding relay opens
    (zigrid_cli/protection/); the bus's loads keep the rest."""

    name: str
    bus: int
    fraction: float


@dataclass(frozen=True)
class MotorStartSpec:
    """An induction motor at standstill behind its own (open) breaker ``MOTOR {name}``
    (components/motor_load.py; rating and load torque at rated speed, system pu)."""

    name: str
    bus: int
    rating_pu: float
    torque_pu: float
    motor: Any


@dataclass
class NetworkNeeds:
    """What the events ask the network to be built with: breakers at both ends of
    these lines, fault branches, switchable load steps (each event's ``needs`` adds
    to it; zigrid_cli/events/)."""

    line_breakers: set[str] = field(default_factory=set)
    faults: list["FaultSpec"] = field(default_factory=list)
    load_steps: list[LoadStepSpec] = field(default_factory=list)
    load_sheds: list[LoadShedSpec] = field(default_factory=list)
    motor_starts: list[MotorStartSpec] = field(default_factory=list)
    #: buses where an impedance scan injects its current (components/injection.py)
    injections: set[int] = field(default_factory=set)


@dataclass(frozen=True)
class StudyNetwork:
    net: Network
    units: list[SgUnit]
    inverters: list[IbrUnit] = field(default_factory=list)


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
    """The grid with every unit as its stand-in source (no machine dynamics)."""
    return _build(grid, pf, {n: ("source", p) for n, p in sources.items()}, line_breakers, faults, ()).net


def build_study_network(
    grid: Grid,
    pf: PowerFlowResult,
    params: dict[str, UnitParams],
    kinds: dict[str, str],
    *,
    line_breakers: tuple[str, ...] = (),
    faults: tuple[FaultSpec, ...] = (),
    load_steps: tuple[LoadStepSpec, ...] = (),
    load_sheds: tuple[LoadShedSpec, ...] = (),
    motor_starts: tuple[MotorStartSpec, ...] = (),
    injections: tuple[int, ...] = (),
    substep: dict[str, float] | None = None,
) -> StudyNetwork:
    """``kinds``: per unit ``"sg"`` (synchronous machine), ``"ibr"`` (grid-forming
    inverter) or ``"source"`` (ideal EMF behind an impedance). ``injections``: the
    buses of an impedance scan's current injections. ``substep``: inverter units that
    run in a substep, each with its interface's travel time (the main step, s): their
    step-up transformers are built as interface links (components/substep_interface.py)."""
    spec: dict[str, tuple[str, object]] = {}
    for u in grid.units:
        kind = kinds.get(u.name, "sg")
        p = params[u.name]
        if kind == "sg":
            if p.sg is None:
                raise SimulationError(f"unit {u.name} has no synchronous machine parameters")
            spec[u.name] = ("sg", p)
        elif kind == "ibr":
            if p.ibr is None:
                raise SimulationError(f"unit {u.name} has no inverter parameters")
            spec[u.name] = ("ibr", p.ibr)
        elif kind == "source":
            spec[u.name] = ("source", p.source)
        else:
            raise SimulationError(f"unit {u.name}: unknown kind {kind!r}")
    return _build(grid, pf, spec, line_breakers, faults, load_steps, load_sheds, motor_starts, injections, substep or {})


def _build(grid, pf, spec, line_breakers, faults, load_steps, load_sheds=(), motor_starts=(),
           injections=(), substep=None) -> StudyNetwork:
    nb = NetworkBuilder(frequency_hz=grid.frequency_hz)
    for bus in grid.buses:
        nb.add_bus(bus.id)
    ctx = GridContext(grid, pf)
    for name, tau in (substep or {}).items():
        if spec[name][0] != "ibr":
            raise SimulationError(f"unit {name}: only inverter units run in a substep")
        tr = interface_transformer(grid, name)
        if isinstance(tr, str):
            raise SimulationError(tr)
        bus = next(u.bus for u in grid.units if u.name == name)
        busy = [f.bus for f in faults if f.bus == bus] + [x.bus for x in (*load_steps, *load_sheds, *motor_starts)
                                                          if x.bus == bus] + [b for b in injections if b == bus]
        if busy:
            raise SimulationError(f"unit {name}: the study puts a device on its bus {bus}, which runs in the substep; "
                                  "put it on the transformer's other side")
        ctx.interfaces[tr.label] = (float(tau), bus, name)
    for sh in load_sheds:
        ctx.load_scale[sh.bus] = ctx.load_scale.get(sh.bus, 1.0) - sh.fraction
    for label in line_breakers:
        ln = grid.line(label)
        ends = (nb.add_phase_nodes(f"line{label}.end{ln.from_bus}"), nb.add_phase_nodes(f"line{label}.end{ln.to_bus}"))
        ctx.line_ends[label] = ends
        Breaker(f"BRK {label} @{ln.from_bus}", nb.bus_nodes[ln.from_bus], ends[0]).build(nb)
        Breaker(f"BRK {label} @{ln.to_bus}", nb.bus_nodes[ln.to_bus], ends[1]).build(nb)
    for fs in faults:
        if fs.line is not None:
            ctx.line_splits[fs.line] = ctx.line_splits.get(fs.line, ()) + (fs.location,)
    for section, component in GRID_SECTIONS:
        for item in getattr(grid, section):
            comp = component(item, ctx)
            ctx.built[comp.name] = comp.build(nb)
    for sh in load_sheds:
        # the shed share of the bus's loads, drawing at the power-flow voltage what it drew in them
        lds = [ld for ld in grid.loads if ld.bus == sh.bus and ld.p_mw > 0]
        p = sh.fraction * sum(ld.p_mw for ld in lds) / grid.s_base_mva
        q = sh.fraction * sum(ld.q_mvar for ld in lds) / grid.s_base_mva
        nodes = nb.add_phase_nodes(f"shed {sh.name}")
        Breaker(f"SHED {sh.name}", nb.bus_nodes[sh.bus], nodes, closed=True).build(nb)
        ConstantImpedanceLoad(f"shed {sh.name}", sh.bus, p, q, abs(pf.bus_v(sh.bus)), nodes=nodes).build(nb)
    for ls in load_steps:
        nodes = nb.add_phase_nodes(f"load {ls.name}")
        Breaker(f"LOAD {ls.name}", nb.bus_nodes[ls.bus], nodes, closed=False).build(nb)
        ConstantImpedanceLoad(f"load {ls.name}", ls.bus, ls.p_pu, ls.q_pu, abs(pf.bus_v(ls.bus)), nodes=nodes).build(nb)
    for ms in motor_starts:
        nodes = nb.add_phase_nodes(f"motor {ms.name}")
        Breaker(f"MOTOR {ms.name}", nb.bus_nodes[ms.bus], nodes, closed=False).build(nb)
        build_motor(nb, ms.name, nodes, ms.motor, ms.rating_pu, at_rest=True, t_load=ms.torque_pu, label=ms.name)
    units: list[SgUnit] = []
    inverters: list[IbrUnit] = []
    for u in grid.units:
        v = pf.bus_v(u.bus)
        s = pf.unit_s[u.name]
        i = (s / v).conjugate()
        kind, p = spec[u.name]
        if kind == "sg":
            m = p.sg.machine
            emf = v + complex(m.ra_pu, m.x_interface_pu) * i
            units.append(SgUnit.build(nb, u.name, u.bus, p.rating_mva, p.sg, emf))
        elif kind == "ibr":
            inverters.append(IbrUnit.build(nb, u.name, u.bus, p, grid.s_base_mva, v, s))
        else:
            z = complex(p.r_pu, p.x_pu)
            VoltageSource(u.name, u.bus, v + z * i, z.real, z.imag).build(nb)
    for fs in faults:
        if fs.bus is not None:
            Fault(fs.name, nb.bus_nodes[fs.bus], fs.phases, fs.r_pu).build(nb)
        else:
            inner = ctx.built[fs.line]
            Fault(fs.name, inner[fs.location], fs.phases, fs.r_pu).build(nb)
    for bus in injections:
        CurrentInjection(bus).build(nb)
    return StudyNetwork(nb.build(), units, inverters)
