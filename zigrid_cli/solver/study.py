"""One study: a grid at its power flow, the units' models, a list of events, a run.

The core of ``zigrid run``: power flow -> network with the devices the events need
-> steady-state start -> the events' actions at their exact times -> the verdict.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from zigrid_cli.grid.model import Grid
from zigrid_cli.grid.units import UnitParams
from zigrid_cli.powerflow.newton import PowerFlowResult, solve_power_flow
from zigrid_cli.solver.events import Event, NetworkNeeds
from zigrid_cli.solver.grid_network import StudyNetwork, build_study_network
from zigrid_cli.solver.simulation import Simulation
from zigrid_cli.solver.verdict import Verdict, judge


#: whole fundamental cycles at the end of a run over which the inverters' current
#: harmonics and fundamental power are computed
HARMONIC_CYCLES = 6


@dataclass
class StudyResult:
    grid: Grid
    pf: PowerFlowResult
    study: StudyNetwork
    sim: Simulation
    verdict: Verdict
    applied: list[tuple[float, str]]


def run_study(
    grid: Grid,
    params: dict[str, UnitParams],
    kinds: dict[str, str],
    events: Sequence[Event],
    *,
    t_end: float,
    dt: float,
    output_dt: float = 1e-3,
    record_every: int | None = None,
    record_branches: Sequence[str] = (),
    progress: Callable[[float], None] | None = None,
    capture_cycles: int = HARMONIC_CYCLES,
) -> StudyResult:
    """``progress(t)`` is called as the run goes (every 1 % of ``t_end`` at most);
    a KeyboardInterrupt stops the run between two blocks and ``sim.status`` says so.
    The inverters' bus voltages, bridge currents and bridge EMFs are captured at
    every step over the last ``capture_cycles`` fundamental cycles (for their
    harmonic metrics)."""
    pf = solve_power_flow(grid)
    req = NetworkNeeds()
    for ev in events:
        ev.needs(grid, req)
    study = build_study_network(
        grid, pf, params, kinds,
        line_breakers=tuple(sorted(req.line_breakers)), faults=tuple(req.faults), load_steps=tuple(req.load_steps),
    )
    every = record_every or max(1, int(round(output_dt / dt)))
    sim = Simulation(study.net, dt, t_max=t_end, record_every=every, units=study.units, inverters=study.inverters,
                     s_base_mva=grid.s_base_mva, record_branches=record_branches)
    if study.inverters and capture_cycles > 0:
        bridges = [k for u in study.inverters for k in u.branches]
        sim.capture(max(0.0, t_end - capture_cycles / grid.frequency_hz),
                    [n for u in study.inverters for n in u.nodes], bridges, bridges)
    actions = sorted((a for ev in events for a in ev.actions(grid)), key=lambda a: a[0])
    applied: list[tuple[float, str]] = []
    chunk = max(t_end / 100.0, 50 * dt) if progress else None

    def go(t: float) -> None:
        while chunk is not None and sim.status == "running" and sim.time < t - chunk:
            sim.advance_to(sim.time + chunk)
            progress(sim.time)
        if sim.status == "running":
            sim.advance_to(t)
            if progress:
                progress(sim.time)

    try:
        for t, label, fn in actions:
            if t > t_end:
                continue
            go(t)
            if sim.status != "running":
                break
            fn(sim)
            applied.append((sim.time, label))
        go(t_end)
    except KeyboardInterrupt:
        sim.status = "interrupted"
    t_last = max((t for t, _ in applied), default=0.0)
    return StudyResult(grid, pf, study, sim, judge(sim, grid, t_last), applied)


def coi_frequency_hz(sim: Simulation, grid: Grid) -> np.ndarray:
    """Inertia-weighted mean of the in-service units' speeds, Hz (see verdict)."""
    from zigrid_cli.solver.verdict import coi

    return coi(sim, grid)[0]
