"""One study: a grid at its power flow, the units' models, a list of events, a run.

The core of ``zigrid run``: power flow -> network with the devices the events need
-> steady-state start -> the events' actions at their exact times -> the verdict.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from typing import Any
from dataclasses import dataclass

import numpy as np

from zigrid_cli.errors import InputError, SimulationError
from zigrid_cli.grid.model import Grid
from zigrid_cli.grid.units import UnitParams
from zigrid_cli.powerflow.newton import PowerFlowResult, solve_power_flow
from zigrid_cli.solver.grid_network import NetworkNeeds, StudyNetwork, build_study_network
from zigrid_cli.solver import simulation as SIM
from zigrid_cli.solver.simulation import Simulation
from zigrid_cli.solver.verdict import Verdict, judge


#: whole fundamental cycles at the end of a run over which the inverters' current
#: harmonics and fundamental power are computed
HARMONIC_CYCLES = 6
#: wall time (s) a progress chunk aims at: the progress line is redrawn about twice
#: a second, well inside the 2 s it promises, at any step size and speed
CHUNK_WALL_S = 0.5
#: the wall clock the chunks are sized by (a test replaces it)
_clock = time.perf_counter


@dataclass
class Waveforms:
    """The recorded steps kept for ``waveforms.parquet``: every ``every``-th step.

    ``t``: times (s, rows); ``v``: every node's instantaneous voltage (per unit,
    rows x nodes); ``i``: the currents of the recorded branches (per unit, rows x
    ``record_branches``). Views into the run's recorder, not copies.
    """

    every: int
    t: np.ndarray
    v: np.ndarray
    i: np.ndarray


@dataclass
class StudyResult:
    grid: Grid
    pf: PowerFlowResult
    study: StudyNetwork
    sim: Simulation
    verdict: Verdict
    applied: list[tuple[float, str]]
    waveforms: Waveforms | None = None


def chunk_blocks(steps_per_wall_s: float | None, block_steps: int | None = None,
                 target_wall_s: float = CHUNK_WALL_S) -> int:
    """Kernel blocks (``block_steps`` steps each) in the next progress chunk: as many
    whole blocks as the measured rate (steps per wall second) runs in
    ``target_wall_s``, at least one. Unknown rate (no chunk measured yet): one.

    Whole blocks, so that a chunk ends on the simulation's block grid and the result
    does not depend on where the progress display stopped the run (BLOCK_STEPS).
    """
    block_steps = block_steps or SIM.BLOCK_STEPS
    if steps_per_wall_s is None or not math.isfinite(steps_per_wall_s) or steps_per_wall_s <= 0:
        return 1
    return max(1, int(target_wall_s * steps_per_wall_s // block_steps))


def prepare_study(
    grid: Grid,
    params: dict[str, UnitParams],
    kinds: dict[str, str],
    events: Sequence[Any],
    *,
    t_end: float,
    dt: float,
    record_every: int = 1,
    record_branches: Sequence[str] = (),
    protection: Any = None,
    fold_units: bool = True,
    injections: Sequence[int] = (),
    substep: tuple[int, Sequence[str]] | None = None,
) -> tuple[PowerFlowResult, StudyNetwork, Simulation]:
    """Everything a run does before its first step, in order: the power flow, the
    network with the devices the events need, its assembly and steady state, every
    unit's initialisation and limits. ``zigrid validate`` calls it too, so that what
    a run would refuse at its start is refused there (an
    :class:`~zigrid_cli.errors.InputError` naming the unit's field). A grid that
    cannot start at all (its power flow does not converge, its network is singular)
    is bad input too: an InputError on the scenario's ``grid``. ``fold_units``:
    Simulation's (False keeps every machine's bus in the network matrix, where an
    impedance scan injects); ``injections``: the buses of an impedance scan's
    current injections (components/injection.py); ``substep``: ``(k, units)``, the
    inverter units that run in a substep of ``dt / k`` (solver/substep.py)."""
    try:
        links = {}
        if substep is not None:  # the power flow with the interfaces the run has (powerflow/ybus.py)
            from zigrid_cli.components.substep_interface import interface_transformer

            for u in substep[1]:
                tr = interface_transformer(grid, u)
                if isinstance(tr, str):
                    raise InputError(tr, field="simulation.substep.units")
                links[tr.label] = dt
        pf = solve_power_flow(grid, interfaces=links)
        req = NetworkNeeds()
        for ev in [*events, *([protection] if protection is not None else [])]:
            ev.needs(grid, req)
        study = build_study_network(
            grid, pf, params, kinds,
            line_breakers=tuple(sorted(req.line_breakers)), faults=tuple(req.faults), load_steps=tuple(req.load_steps),
            load_sheds=tuple(req.load_sheds), motor_starts=tuple(req.motor_starts),
            injections=tuple(sorted(set(injections) | req.injections)),
            substep={u: dt for u in substep[1]} if substep is not None else None,
        )
        sim = Simulation(study.net, dt, t_max=t_end, record_every=record_every, units=study.units,
                         inverters=study.inverters, s_base_mva=grid.s_base_mva, record_branches=record_branches,
                         fold_units=fold_units, substep=substep)
    except SimulationError as exc:
        raise InputError(f"grid {grid.name} cannot start: {exc}", field="grid") from None
    return pf, study, sim


def run_study(
    grid: Grid,
    params: dict[str, UnitParams],
    kinds: dict[str, str],
    events: Sequence[Any],  # timed events (zigrid_cli/events/: each has needs() and actions())
    *,
    t_end: float,
    dt: float,
    output_dt: float = 1e-3,
    record_every: int | None = None,
    record_branches: Sequence[str] = (),
    waveform_every: int = 0,
    progress: Callable[[float], None] | None = None,
    capture_cycles: int = HARMONIC_CYCLES,
    protection: Any = None,
    substep: tuple[int, Sequence[str]] | None = None,
    substep_waveforms: bool = False,
) -> StudyResult:
    """``t_end``, ``dt``, ``output_dt`` in s. ``sim``'s recorder holds every
    ``record_every``-th step (default: ``output_dt / dt``) at the end, whatever
    else is recorded.

    ``waveform_every`` > 0: also keep every ``waveform_every``-th step (node
    voltages and the ``record_branches`` currents) as ``result.waveforms``. The run
    records every gcd(record_every, waveform_every)-th step, not every step, and
    the rows the outputs need are taken from it afterwards, so ``sim``'s recorder
    and the verdict see exactly the rows of a run without waveforms. (A run that
    diverges is the exception: divergence is looked for at every recorded step, so
    a finer recording stops it sooner.)

    ``substep``: ``(k, units)`` (prepare_study); ``substep_waveforms``: capture the
    substep units' bus voltages and bridge currents at every substep of the run
    (``sim.substep_waveforms()``).

    ``protection`` (zigrid_cli/protection/relays.Protection): the relays, which add
    their devices to the network and sample every recorded row; the run then advances
    row by row (a run is the same bit for bit with the same relays, not bit for bit
    with a run without them, whose steps are taken in longer calls).

    ``progress(t)`` is called as the run goes, after chunks of about CHUNK_WALL_S
    of wall time each (from the measured rate), and at every event; the chunks end
    on the simulation's block grid, so the result is the same bit for bit with or
    without progress and whatever the rate. A KeyboardInterrupt stops the run
    between two blocks and ``sim.status`` says so.

    The inverters' bus voltages, bridge currents and bridge EMFs are captured at
    every step over the last ``capture_cycles`` fundamental cycles (for their
    harmonic metrics)."""
    every = record_every or max(1, int(round(output_dt / dt)))
    rec_every = math.gcd(every, waveform_every) if waveform_every > 0 else every
    pf, study, sim = prepare_study(grid, params, kinds, events, t_end=t_end, dt=dt, record_every=rec_every,
                                   record_branches=record_branches, protection=protection, substep=substep)
    if protection is not None:
        if rec_every != every:
            raise InputError("protection samples the recorded rows: it cannot run with waveforms at another rate "
                             "than the output's yet", field="simulation.waveforms")
        protection.start(sim)
        protection.sample(sim)  # the start's row
    if study.inverters and (capture_cycles > 0 or substep_waveforms):
        t_cap = max(0.0, t_end - capture_cycles / grid.frequency_hz) if capture_cycles > 0 else t_end
        sim.capture_inverters(t_cap, 0.0 if substep_waveforms else None)
    actions = sorted((a for ev in events for a in ev.actions(grid)), key=lambda a: a[0])
    applied: list[tuple[float, str]] = []
    n_blocks = 1  # the first chunk's rate is unknown (and may include compiling)

    def relayed(t: float) -> None:
        # with relays: row by row (they sample every recorded row and act at its time); the
        # recorder writes a row every rec.every steps (a shortened step counts as one), so
        # the next row is that many steps on, whatever shortened steps came before
        last = sim.time
        g = sim.rec.every
        while sim.status == "running" and sim.time < t - SIM.ON_GRID * dt:
            n = g - sim.k_total % g
            sim.advance_to(min(t, sim.time + n * dt))
            protection.sample(sim)
            if progress is not None and sim.time - last >= 0.5:
                progress(sim.time)
                last = sim.time

    def go(t: float) -> None:
        nonlocal n_blocks
        if protection is not None:
            relayed(t)
            return
        while progress is not None and sim.status == "running":
            t_next = sim.block_time(n_blocks)
            if t_next >= t - SIM.ON_GRID * dt:
                break
            k0, w0 = sim.k_total, _clock()
            sim.advance_to(t_next)
            wall = _clock() - w0
            progress(sim.time)
            n_blocks = chunk_blocks((sim.k_total - k0) / wall if wall > 0 else None)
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
    waves = None
    if rec_every != every or waveform_every > 0:
        waves = _split_recording(sim, every, waveform_every)
    t_last = max((t for t, _ in applied), default=0.0)
    return StudyResult(grid, pf, study, sim, judge(sim, grid, t_last), applied, waves)


def _split_recording(sim: Simulation, every: int, waveform_every: int) -> Waveforms | None:
    """Take the waveform rows (every ``waveform_every``-th step) out of ``sim``'s
    recorder, which holds every g-th step (g = gcd), and leave in it the rows of
    every ``every``-th step: those a run recording at ``every`` has.

    Row r of the recorder is step r g (the kernel records when the step count, a
    shortened step counting as one, is a multiple of g), except a last row written
    because the run diverged between two recorded steps; that row stays in the
    outputs (a run recording at ``every`` ends on such a row too) and is left out
    of the waveforms (their spacing stays exactly ``waveform_every`` steps).
    """
    rec, g = sim.rec, sim.rec.every
    n = sim.n_rows
    n_reg = n - 1 if sim.status == "diverged" and sim.k_total % g != 0 else n
    waves = None
    if waveform_every > 0:
        sw = slice(0, n_reg, waveform_every // g)
        waves = Waveforms(waveform_every, rec.t[sw], rec.v[sw], rec.i[sw])
    keep = np.arange(0, n_reg, every // g)
    if n_reg < n or (sim.status == "diverged" and keep[-1] != n - 1):
        keep = np.append(keep, n - 1)
    sim.rec = rec._replace(every=every, t=rec.t[keep], v=rec.v[keep], i=rec.i[keep], ux=rec.ux[keep],
                           ua=rec.ua[keep], ix=rec.ix[keep], ia=rec.ia[keep], fz=rec.fz[keep], vi=rec.vi[keep],
                           row=np.array([keep.size], np.int64))
    return waves


def coi_frequency_hz(sim: Simulation, grid: Grid) -> np.ndarray:
    """Inertia-weighted mean of the in-service units' speeds, Hz (see verdict)."""
    from zigrid_cli.solver.verdict import coi

    return coi(sim, grid)[0]
