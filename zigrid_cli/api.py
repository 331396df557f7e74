"""The library entry points behind the commands: run a scenario, write its results."""

from __future__ import annotations

import json
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from zigrid_cli import compiling
from zigrid_cli._numba import SOURCE_HASH
from zigrid_cli.io import results as R
from zigrid_cli.report import metrics as M
from zigrid_cli.report import timeseries as TS
from zigrid_cli.schema.load import ResolvedScenario, waveform_every
from zigrid_cli.solver.study import run_study

EXIT_OK, EXIT_FAILED, EXIT_INPUT, EXIT_INTERRUPTED = 0, 1, 2, 130


@dataclass
class RunOutcome:
    out_dir: Path
    metrics: dict
    wall_s: float

    @property
    def exit_code(self) -> int:
        st = self.metrics["status"]
        return EXIT_OK if st == "completed" else (EXIT_INTERRUPTED if st == "interrupted" else EXIT_FAILED)


class Progress:
    """One line on stderr, redrawn at each call: simulated time / ``t_end`` (s), wall
    time (s), the rate (real-time factor: simulated s per wall s) and the time left
    at that rate. ``run_study`` calls it after each chunk of about 0.5 s of wall
    (``study.CHUNK_WALL_S``) and at every event, so the line moves at least every
    2 s (as long as a kernel block, 20 000 steps, takes less than that: up to
    100 us a step, some 30 times the slowest model's cost). The rate is measured from the first call on, so the compiling and set-up
    before it do not spoil the estimate. Silent when asked or when stderr is not a
    terminal."""

    def __init__(self, t_end: float, label: str, quiet: bool, stream=None,
                 clock: Callable[[], float] = time.perf_counter) -> None:
        self.t_end, self.label = t_end, label
        self.stream = stream if stream is not None else sys.stderr
        self.on = not quiet and self.stream.isatty()
        self.clock = clock
        self.t0 = clock()
        self._first: tuple[float, float] | None = None  # (simulated s, wall s) at the first call
        self._width = 0

    def __call__(self, t: float) -> None:
        if not self.on:
            return
        wall = self.clock() - self.t0
        if self._first is None:
            self._first = (t, wall)
        t1, w1 = self._first
        # the first chunk's rate without the seconds numba spent compiling it (compiling.py)
        run = wall - compiling.seconds()
        rate = (t - t1) / (wall - w1) if wall > w1 and t > t1 else (t / run if run > 0 else 0.0)
        line = progress_text(self.label, t, self.t_end, wall, rate)
        self._width = max(self._width, len(line))
        self.stream.write("\r" + line.ljust(self._width))  # padded: a shorter line leaves nothing behind
        self.stream.flush()

    def done(self) -> None:
        if self.on:
            self.stream.write("\n")


def progress_text(label: str, t: float, t_end: float, wall: float, rate: float) -> str:
    """The progress line: simulated ``t`` of ``t_end`` (s), ``wall`` (s), ``rate``
    (simulated s per wall s) and the time left at that rate."""
    frac = min(1.0, max(0.0, t / t_end))
    bar = "#" * int(30 * frac)
    eta = _duration((t_end - t) / rate) if rate > 0 else "?"
    return (f"{label} [{bar:<30}] {t:7.3f}/{t_end:g} s  wall {_duration(wall)}  RTF {rate:.3g}  "
            f"ETA {eta}")


def _duration(s: float) -> str:
    """A wall duration for a person: 4.2 s, 3 min 05 s, 2 h 07 min."""
    s = max(0.0, s)
    if s < 60:
        return f"{s:.1f} s"
    if s < 3600:
        return f"{int(s // 60)} min {int(s % 60):02d} s"
    return f"{int(s // 3600)} h {int(s % 3600 // 60):02d} min"


@dataclass
class RunResult:
    """A finished run held in memory, before anything is written: what
    :func:`write_run` puts into the run folder and the Python API
    (``zigrid_cli.library``) hands out as tables. ``metrics`` is the dict of
    ``metrics.json`` before its cleaning (numpy scalars, NaN: :func:`clean_metrics`
    gives the file's values)."""

    rs: ResolvedScenario
    cols: dict[str, np.ndarray]        # timeseries.parquet's columns, in its order
    metrics: dict
    units: dict[str, str]              # each column's unit (zigrid.units)
    resolved: dict                     # the resolved scenario (scenario.resolved.yaml)
    resolved_text: str                 # ... as the YAML text of the file and the Parquet metadata
    log: list[str]                     # events.log's lines: every switching action, then the run's end
    applied: list[tuple[float, str]]   # the scenario's events as applied: (t_s, action)
    waveforms: dict[str, np.ndarray] | None  # waveforms.parquet's columns (simulation.waveforms), else None
    waveform_meta: dict[str, str] | None     # its metadata besides the scenario
    unit_names: list[str]
    buses: list[int]
    wall_s: float
    #: waveforms_substep.parquet's columns (simulation.substep.waveforms), else None
    substep_waveforms: dict[str, np.ndarray] | None = None
    substep_waveform_meta: dict[str, str] | None = None


def compute_run(rs: ResolvedScenario, *, quiet: bool = True) -> RunResult:
    """Run a resolved scenario and compute everything its folder holds, in memory:
    the time series, the metrics, the events, the waveforms (``quiet``: no progress
    line on stderr). Nothing is written."""
    sc = rs.scenario
    sim_cfg = sc.simulation
    dt = sim_cfg.dt
    every_out = max(1, int(round(1.0 / sim_cfg.output_rate_hz / dt)))
    prog = Progress(sim_cfg.t_end, sc.name, quiet)
    # the waveforms: only the chosen channels' unit currents are recorded, at the
    # chosen rate (run_study records at the gcd of it and the output rate)
    channels: list[str] = []
    if sim_cfg.waveforms:
        channels = TS.select_waveform_channels(TS.waveform_channels(rs.grid), sim_cfg.waveform_channels)[0]
    # every unit's phase currents, recorded at the output rate for the rating warnings'
    # worst-phase RMS (timeseries.phase_current_columns); the waveforms take the
    # chosen channels' from them by name
    unit_branches = [f"{u.name}.{p}" for u in rs.grid.units for p in "abc"]
    t0 = time.perf_counter()
    res = run_study(rs.grid, rs.params, rs.kinds, rs.events, t_end=sim_cfg.t_end, dt=dt, record_every=every_out,
                    record_branches=unit_branches, waveform_every=waveform_every(sim_cfg) if sim_cfg.waveforms else 0,
                    progress=prog, protection=rs.protection, substep=rs.substep,
                    substep_waveforms=bool(sim_cfg.substep is not None and sim_cfg.substep.waveforms))
    wall = time.perf_counter() - t0
    prog.done()
    sim = res.sim
    status = {"running": "completed"}.get(sim.status, sim.status)
    cols = TS.build(res)
    unit_names = [u.name for u in sim.units] + [u.name for u in sim.inverters]
    buses = [b.id for b in rs.grid.buses]
    t_first = min((a[0] for a in res.applied), default=0.0)
    v = res.verdict
    # survived: null when undetermined (not judged), not false: a script counting
    # the cases that did not survive must not count those
    survived = None if v.outcome == "undetermined" else v.outcome == "survived"
    metrics = M.compute(cols, unit_names, buses, t_first, status, survived, v.reason, v.outcome)
    if v.islands:
        # a COI across islands that run apart means nothing: each island, and the
        # system figures from the worst island
        metrics["islands"] = [{"island": k, "units": names,
                               **M.frequency_metrics(cols["time_s"], cols[f"island{k}_freq_hz"], t_first)}
                              for k, names in enumerate(v.islands, start=1)]
        metrics["system"] = M.worst_island(metrics["islands"], rs.grid.frequency_hz)
    metrics["modes"] = {u: (None if md is None else {"freq_hz": md[0], "damping_ratio": md[1], "amplitude_pu": md[2]})
                        for u, md in v.modes.items()}
    if v.first_slip:
        metrics["loss_of_synchronism"] = {"unit": v.first_slip[0], "t_s": v.first_slip[1]}
    metrics["rating_warnings"] = M.rating_warnings(cols, _ratings(rs, sim))
    metrics["frequency_bounds"] = M.frequency_bounds(cols, rs.grid.frequency_hz, v.islands)
    if rs.protection is not None:
        metrics["protection"] = rs.protection.summary(sim, rs.grid)
        metrics["frequency_bounds"]["protection_modelled"] = True
    for name, row in M.converter_metrics(sim, rs.grid.s_base_mva).items():
        metrics["units"][name].update(row)
    metrics["run"] = {"wall_s": wall, "simulated_s": float(cols["time_s"][-1]), "dt_s": dt,
                      "real_time_factor": float(cols["time_s"][-1]) / wall if wall > 0 else None}
    outside = res.pf.q_outside_limits()
    metrics["power_flow"] = {"iterations": res.pf.iterations, "q_limits": rs.grid.q_limits, "q_held": res.pf.q_held,
                             "q_outside_limits": outside}
    metrics["warnings"] = rs.warnings + [M.warning_text(w) for w in metrics["rating_warnings"]] + [
        M.q_limit_text(w) for w in outside]

    resolved = rs.resolved_dict()
    metrics["scenario_hash"] = resolved["hash"]
    metrics["code_hash"] = SOURCE_HASH
    metrics["scenario"] = sc.name
    # one text for the file and the Parquet's metadata: dumped once (docs/benchmarks.md)
    resolved_text = R.yaml_text(resolved)
    wcols = wmeta = None
    if sim_cfg.waveforms and res.waveforms is not None:
        wcols = TS.waveform_columns(res.waveforms, sim, rs.grid, channels, unit_branches, sim_cfg.waveform_dtype)
        wmeta = {"zigrid.units": json.dumps({c: TS.waveform_column_unit(c) for c in wcols}),
                 "zigrid.waveforms": json.dumps({"every_steps": res.waveforms.every, "dt_s": dt,
                                                 "rate_hz": 1.0 / (res.waveforms.every * dt),
                                                 "dtype": sim_cfg.waveform_dtype})}
    scols = smeta = None
    if sim_cfg.substep is not None and sim_cfg.substep.waveforms:
        scols = TS.substep_waveform_columns(sim, rs.grid, sim_cfg.waveform_dtype)
        smeta = {"zigrid.units": json.dumps({c: TS.waveform_column_unit(c) for c in scols}),
                 "zigrid.waveforms": json.dumps({"dt_s": sim_cfg.substep.dt, "rate_hz": 1.0 / sim_cfg.substep.dt,
                                                 "dtype": sim_cfg.waveform_dtype})}
    log = [f"{t:.9f}\t{what}" for t, what in sorted(res.applied + sim.events, key=lambda e: e[0])]
    log.append(f"{sim.time:.9f}\trun {status}: {res.verdict.reason}")
    metrics["events_applied"] = [{"t_s": t, "action": a} for t, a in res.applied]
    return RunResult(rs, cols, metrics, {c: TS.column_unit(c) for c in cols}, resolved, resolved_text, log,
                     list(res.applied), wcols, wmeta, unit_names, buses, wall, scols, smeta)


def clean_metrics(metrics: dict) -> dict:
    """The metrics as ``metrics.json`` holds them: plain floats, ints and bools,
    lists for tuples, null for a value that is not finite."""
    return _clean(metrics)


def write_run(result: RunResult, out_dir: Path, *, plot: bool = True) -> None:
    """Write a computed run's folder: the data files, ``metrics.json`` (written last
    of them: it marks a finished run), then, with ``plot``, the figures (``plots/``;
    :func:`redraw` draws them later)."""
    rs, cols, metrics, unit_names, buses = result.rs, result.cols, result.metrics, result.unit_names, result.buses
    sc = rs.scenario
    resolved_text = result.resolved_text
    meta = {"zigrid.units": json.dumps(result.units), "zigrid.scenario": resolved_text,
            "zigrid.version": result.resolved["zigrid_version"]}
    out_dir.mkdir(parents=True, exist_ok=True)
    R.write_parquet(out_dir / "timeseries.parquet", cols, meta)
    if result.waveforms is not None:
        R.write_parquet(out_dir / "waveforms.parquet", result.waveforms,
                        {**(result.waveform_meta or {}), "zigrid.scenario": resolved_text})
    if result.substep_waveforms is not None:
        R.write_parquet(out_dir / "waveforms_substep.parquet", result.substep_waveforms,
                        {**(result.substep_waveform_meta or {}), "zigrid.scenario": resolved_text})
    R.write_text(out_dir / "events.log", "\n".join(result.log) + "\n")
    R.write_text(out_dir / "scenario.resolved.yaml", resolved_text)
    R.write_json(out_dir / "metrics.json", _clean(metrics))
    if plot:
        from zigrid_cli.report import plots

        plots.draw(cols, unit_names, {u.name: u.bus for u in rs.grid.units}, buses, sc.name, out_dir / "plots",
                   events=result.applied, verdict=metrics["verdict"], reason=metrics["reason"])


def run_scenario(rs: ResolvedScenario, out_dir: Path, *, quiet: bool = True, plot: bool = True) -> RunOutcome:
    """Run a resolved scenario and write its folder (:func:`compute_run`, then
    :func:`write_run`): the data files, ``metrics.json`` (written last of them: it
    marks a finished run), then, with ``plot``, the figures (``plots/``, drawn here
    after the time loop; :func:`redraw` draws them later)."""
    result = compute_run(rs, quiet=quiet)
    write_run(result, out_dir, plot=plot)
    return RunOutcome(out_dir, result.metrics, result.wall_s)


def _ratings(rs: ResolvedScenario, sim) -> dict[str, dict[str, float]]:
    """Each unit's ratings for the rating warnings (metrics.rating_warnings)."""
    out = {}
    for u in sim.units:
        out[u.name] = {"s_mva": u.rating_mva, "i_pu": 1.0}
    for u in sim.inverters:
        pr = u.params
        out[u.name] = {"p_mw": pr.p_max_mw, "q_mvar": pr.q_max_mvar, "i_pu": 1.0}
    return out


def _clean(obj):
    if isinstance(obj, dict):
        return {k: _clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_clean(v) for v in obj]
    if isinstance(obj, float) and not np.isfinite(obj):
        return None
    if isinstance(obj, (np.floating,)):
        return _clean(float(obj))
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    return obj


def redraw(out_dir: Path) -> list[Path]:
    """``zigrid plot RUN``: a finished run's figures into ``RUN/plots/``, from its
    ``timeseries.parquet`` and the resolved scenario in its metadata; the same files
    as the run draws (units and buses in the order of their columns, which is the
    run's)."""
    cols, meta = R.read_parquet(out_dir / "timeseries.parquet")
    sc = yaml.safe_load(meta["zigrid.scenario"])
    ub = {u["name"]: u["bus"] for u in sc["grid_data"]["units"]}
    units = [c[: -len("_freq_hz")] for c in cols if c.endswith("_freq_hz") and c[: -len("_freq_hz")] in ub]
    buses = [int(c[3:-5]) for c in cols if c.startswith("bus") and c.endswith("_v_pu")]
    from zigrid_cli.report import plots

    return plots.draw(cols, units, ub, buses, sc["name"], out_dir / "plots", **plots.run_notes(out_dir / "metrics.json"))


def redraw_sweep(sweep_dir: Path, warn: Callable[[str], None] = lambda msg: None) -> list[Path]:
    """``zigrid plot SWEEP``: every case's figures into its own ``plots/``, the cases
    in the order of ``summary.parquet``; a case without a ``timeseries.parquet`` (it
    failed, or has not run yet) is named in one warning and left out."""
    cols, _ = R.read_parquet(sweep_dir / "summary.parquet")
    cases = [str(c) for c in cols["case"]]
    missing = [c for c in cases if not (sweep_dir / c / "timeseries.parquet").is_file()]
    if missing:
        warn(f"left out (no results): {', '.join(missing)}")
    return [p for c in cases if c not in missing for p in redraw(sweep_dir / c)]
