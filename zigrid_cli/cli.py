"""The ``zigrid`` command: thin. Parse, call the library, render errors in one place.

Exit codes: 0 success; 1 a comparison regression or a run that diverged;
2 bad input (one line naming the file, the line and the field); 130 interrupted.
"""

from __future__ import annotations

import os

import json
import sys
import time
from pathlib import Path
from typing import Optional

import numpy as np
import typer

from zigrid_cli.errors import InputError, SimulationError, ZigridError

app = typer.Typer(
    add_completion=False, no_args_is_help=True, pretty_exceptions_enable=False,
    help="zigrid: EMT studies of low- and zero-inertia grids.",
)


def _warn(msg: str) -> None:
    typer.echo(f"zigrid: warning: {msg}", err=True)


def _model_option(value: str | None) -> str | None:
    """``--inverter-model``: one of the converter registry's models (imported only when
    the option is given: the registry brings the compiled code with it)."""
    if value is None:
        return None
    from zigrid_cli.inverters import CONVERTERS

    if value not in CONVERTERS.names:
        raise InputError(f"unknown inverter model {value!r} (one of {', '.join(CONVERTERS.names)})",
                         field="--inverter-model")
    return value


@app.command("run")
def run(
    scenario: Path = typer.Argument(..., help="scenario YAML, or a built-in name (zigrid scenarios)"),
    out: Optional[Path] = typer.Option(None, "--out", help="output folder (default results/<scenario name>/)"),
    t_end: Optional[float] = typer.Option(None, "--t-end", help="simulated time, s (overrides the file)"),
    dt: Optional[float] = typer.Option(None, "--dt", help="network step, s (overrides the file)"),
    inverter_model: Optional[str] = typer.Option(None, "--inverter-model", help="converter model of every inverter, e.g. switching (the models: docs/models.md)"),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="no progress bar"),
    no_plots: bool = typer.Option(False, "--no-plots", help="skip the PNG figures (zigrid plot DIR draws them later)"),
) -> None:
    """Run one scenario and write its results.

    Example: zigrid run scenarios/paper/sg3-loadstep.yaml --out results/loadstep
    """
    from zigrid_cli.configs import scenario_path
    from zigrid_cli.schema.load import load_scenario

    scenario = scenario_path(scenario)
    rs = load_scenario(scenario, t_end=t_end, dt=dt, inverter_model=_model_option(inverter_model))
    for w in rs.warnings:
        _warn(w)
    out_dir = out or Path("results") / rs.name
    if out_dir.exists() and not out_dir.is_dir():
        raise InputError("exists and is not a folder", file=out_dir, field="--out")
    from zigrid_cli.api import run_scenario

    from zigrid_cli import compiling

    # said when numba compiles (any kind of run, not only a first run of an empty cache)
    compiling.install(None if quiet else (lambda m: typer.echo(f"zigrid: {m}", err=True)))
    try:
        outcome = run_scenario(rs, out_dir, quiet=quiet, plot=not no_plots)
    except InputError as exc:  # refused at its start (a unit's limits): at the scenario's line
        raise rs.locate(exc) from None
    typer.echo(run_line(rs.name, outcome.metrics, outcome.wall_s, out_dir))
    raise typer.Exit(outcome.exit_code)


def _freq_text(s: dict) -> str:
    fmt = lambda x, f: "n/a" if x is None else format(x, f)  # noqa: E731
    return (f"nadir {fmt(s['freq_nadir_hz'], '.3f')} Hz at {fmt(s['t_nadir_s'], '.2f')} s, "
            f"RoCoF {fmt(s['rocof_max_hz_s'], '.2f')} Hz/s, final {fmt(s['freq_final_hz'], '.3f')} Hz")


def run_line(name: str, m: dict, wall_s: float, out_dir: Path) -> str:
    """The line ``zigrid run`` prints: outcome, verdict (beside it, each PRC-024
    frequency bound the COI frequency passed: no protection is modelled, so nothing
    tripped on it), headline frequencies (per island when the grid has split), rating
    warnings (and the units that passed their current rating with no current limit)."""
    from zigrid_cli.report.metrics import frequency_bound_text

    word = {"survived": "survived", "lost": "did NOT survive", "undetermined": "undetermined"}[m.get("verdict", "lost")]
    bounds = "".join(f"; {frequency_bound_text(p)}" for p in (m.get("frequency_bounds") or {}).get("passed") or [])
    if "protection" in m:
        # relays modelled: what they did, in place of the bounds' "no protection modelled"
        note = m["protection"].get("note")
        bounds = f"; {note}" if note else "; no relay operated"
    if m.get("islands"):
        freq = "; ".join(f"island of {', '.join(i['units'])}: {_freq_text(i)}" for i in m["islands"])
    else:
        freq = _freq_text(m["system"])
    warn = m.get("rating_warnings") or []
    over = f"; {len(warn)} rating warning{'s' if len(warn) > 1 else ''} ({', '.join(sorted({w['unit'] for w in warn}))})" if warn else ""
    units = m.get("units") or {}
    free = sorted({w["unit"] for w in warn if w["quantity"] == "i_pu"
                   and (units.get(w["unit"]) or {}).get("current_limit") == "none"})
    if free:
        over += (f"; {', '.join(free)} passed {'its' if len(free) == 1 else 'their'} current rating with no current "
                 "limit (current_limit: none)")
    q = (m.get("power_flow") or {}).get("q_outside_limits") or []
    if q:
        names = [u for w in q for u in w["units"]]
        over += f"; {len(names)} unit{'s' if len(names) > 1 else ''} outside Q limits in the power flow ({', '.join(names)})"
    return (f"{name}: {m['status']}, {word} ({m['reason']}){bounds}; {freq}{over}; "
            f"{m['run']['simulated_s']:g} s in {wall_s:.2f} s wall -> {out_dir}")


def check_start(rs) -> None:
    """What a run of ``rs`` does before its first step (power flow, network, every
    unit's initialisation and limits), without running it: its refusals as
    :class:`InputError` at the scenario's file and line."""
    from zigrid_cli.solver.study import prepare_study

    sim = rs.scenario.simulation
    try:
        # the recorder sized for a few rows: its size refuses nothing
        prepare_study(rs.grid, rs.params, rs.kinds, rs.events, t_end=sim.t_end, dt=sim.dt,
                      record_every=max(1, int(sim.t_end / sim.dt)), protection=rs.protection, substep=rs.substep)
    except InputError as exc:
        raise rs.locate(exc) from None


@app.command("validate")
def validate_cmd(
    scenario: Path = typer.Argument(..., help="scenario YAML, or a built-in name (zigrid scenarios)"),
    t_end: Optional[float] = typer.Option(None, "--t-end", help="simulated time, s"),
) -> None:
    """Check a scenario (or a sweep: each of its cases) without running it.

    Example: zigrid validate scenarios/paper/sg3-fault300ms.yaml
    """
    from zigrid_cli.schema.load import load_scenario

    from zigrid_cli.configs import scenario_path
    from zigrid_cli.io.yaml_loader import load_yaml

    scenario = scenario_path(scenario)
    data, _ = load_yaml(scenario)
    if isinstance(data, dict) and "base" in data and "axes" in data:  # a sweep file
        from zigrid_cli.sweep import load_sweep

        # each case as its run would start, refusals at the patch's (or the base's) line
        loaded = load_sweep(scenario, check=check_start)
        for name, rs in loaded.resolved.items():
            for w in rs.warnings:
                _warn(f"{name}: {w}")
        typer.echo(f"{scenario}: ok (sweep {loaded.sweep.name}: {len(loaded.cases)} cases, base "
                   f"{loaded.base_path.name}, axes {', '.join(loaded.sweep.axes)})")
        return
    rs = load_scenario(scenario, t_end=t_end)
    for w in rs.warnings:
        _warn(w)
    check_start(rs)
    on = [n for n, k in rs.kinds.items() if k != "off"]
    typer.echo(f"{scenario}: ok ({rs.name}: grid {rs.grid.name}, units {', '.join(f'{n}={rs.kinds[n]}' for n in on)}, "
               f"{len(rs.events)} events, t_end {rs.scenario.simulation.t_end:g} s, dt {rs.scenario.simulation.dt:g} s)")


@app.command("sweep")
def sweep_cmd(
    sweep: Path = typer.Argument(..., help="sweep YAML, or a built-in name (paper/matrix, ci/sweep)"),
    out: Optional[str] = typer.Option(None, "--out", help="output folder or fsspec URL (default results/<sweep name>/)"),
    workers: Optional[int] = typer.Option(None, "--workers", min=1, help="processes (default: all cores)"),
    scheduler: Optional[str] = typer.Option(None, "--scheduler", help="address of a Dask distributed scheduler (tcp://host:8786)"),
    scheduler_timeout: float = typer.Option(10.0, "--scheduler-timeout", min=0.1, help="seconds to wait for the scheduler"),
    force: bool = typer.Option(False, "--force", help="re-run finished cases"),
    inverter_model: Optional[str] = typer.Option(None, "--inverter-model", help="converter model of every inverter of every case, e.g. switching"),
    plots: bool = typer.Option(False, "--plots/--no-plots", help="each case's figures too (the summary's are always "
                               "drawn; zigrid plot DIR draws the cases' later)"),
    quiet: bool = typer.Option(False, "--quiet", "-q"),
) -> None:
    """Run every combination of a sweep's variations; write summary.parquet.

    Example: zigrid sweep scenarios/paper/matrix.yaml --workers 2
    """
    from zigrid_cli.sweep import load_sweep, run_sweep

    from zigrid_cli.configs import scenario_path

    sweep = scenario_path(sweep)
    # every case is loaded here, as its run will: a bad patch exits 2 before anything runs
    loaded = load_sweep(sweep, inverter_model=_model_option(inverter_model))
    sw = loaded.sweep
    from zigrid_cli.io.store import is_url

    out_dir: Path | str = out if out and is_url(out) else Path(out or Path("results") / sw.name)
    t0 = time.perf_counter()
    log = (lambda m: None) if quiet else (lambda m: typer.echo(m, err=True))
    if not scheduler:  # on a cluster the workers compile, not this process
        _compile_notice(quiet)
    rows = run_sweep(sweep, out_dir, workers, force, scheduler, log, inverter_model=_model_option(inverter_model),
                     scheduler_timeout=scheduler_timeout, loaded=loaded, plots=plots)
    ok = sum(r["status"] == "completed" for r in rows)
    verdicts = [r.get("verdict", "") for r in rows if r["status"] == "completed"]
    typer.echo(f"{sw.name}: {len(rows)} cases: {verdicts.count('survived')} survived, {verdicts.count('lost')} lost, "
               f"{verdicts.count('undetermined')} undetermined, {len(rows) - ok} failed or invalid; "
               f"{time.perf_counter() - t0:.1f} s wall -> {out_dir}/summary.parquet")
    # a case that did not complete (invalid, failed, diverged) fails the sweep
    raise typer.Exit(0 if ok == len(rows) else 1)


@app.command("compare")
def compare_cmd(
    new: Path = typer.Argument(..., help="run folder, metrics.json, sweep folder or summary.parquet"),
    baseline: Path = typer.Argument(..., help="the stored baseline (metrics.json or summary.parquet)"),
    tol_hz: Optional[float] = typer.Option(None, "--tol-hz", min=0.0,
                                           help="tolerance of the nadir, zenith and final frequency, Hz (either direction)"),
    tol: Optional[list[str]] = typer.Option(None, "--tol", help="NAME=X: tolerance of a metric (its name or its ending; repeatable)"),
    metric: Optional[list[str]] = typer.Option(None, "--metric", help="metrics to gate (repeatable; default: system nadir, zenith, RoCoF, final)"),
    update: bool = typer.Option(False, "--update", help="write NEW as the new baseline"),
) -> None:
    """Compare metrics with a baseline, both ways; exit 1 on a change or a regression.

    A change: a gated metric moved beyond its tolerance (either way). A regression:
    a case stopped surviving, or is missing.

    Example: zigrid compare results/ci scenarios/ci/baseline.parquet
    """
    from zigrid_cli import compare as C

    if update:
        C.update_baseline(new, baseline)
        typer.echo(f"baseline updated: {baseline}")
        return
    tols: dict[str, float] = {}
    if tol_hz is not None:
        tols.update({k: tol_hz for k in ("freq_nadir_hz", "freq_zenith_hz", "freq_final_hz")})
    for item in tol or []:
        name, eq, val = item.partition("=")
        try:
            x = float(val)
            if not eq or not name or x < 0:
                raise ValueError
        except ValueError:
            raise InputError(f"expected NAME=X with X >= 0, got {item!r}", field="--tol") from None
        tols[name.strip()] = x
    lines, bad = C.compare(new, baseline, tuple(metric) if metric else C.DEFAULT_METRICS, tols)
    typer.echo(C.render(lines))
    n_changed = sum(x.verdict.startswith("CHANGED") for x in lines)
    n_reg = sum(x.verdict.startswith(("REGRESSION", "MISSING")) for x in lines)
    typer.echo(f"{n_reg} regression(s), {n_changed} change(s) beyond tolerance" if bad else "no change beyond tolerance")
    raise typer.Exit(1 if bad else 0)


@app.command("summary")
def summary_cmd(
    sweep_dir: Path = typer.Argument(..., help="a sweep's output folder (its summary.parquet) or the file"),
    fmt: str = typer.Option("table", "--format", help="table | markdown | csv"),
) -> None:
    """A sweep's summary as a table: case, axes, verdict, nadir, RoCoF, final, peaks.

    Example: zigrid summary results/matrix --format markdown > matrix.md
    """
    from zigrid_cli.sweep import summary_table

    src = sweep_dir / "summary.parquet" if sweep_dir.is_dir() else sweep_dir
    if not src.exists():
        raise InputError("no summary.parquet here (not a sweep folder)", file=sweep_dir)
    if fmt not in ("table", "markdown", "csv"):
        raise InputError(f"unknown format {fmt!r} (table, markdown or csv)", field="--format")
    typer.echo(summary_table(src, fmt))


@app.command("plot")
def plot_cmd(
    run_dir: Path = typer.Argument(..., help="a finished run's folder, or a sweep's (every case's figures)"),
    overlay: Optional[str] = typer.Option(None, "--overlay", help="COLUMN: that timeseries column of every case of a sweep, in one figure"),
) -> None:
    """Draw the figures of a finished run or of every case of a sweep, or overlay one column across a sweep's cases.

    Example: zigrid plot results/sg3-loadstep; zigrid plot results/ci; zigrid plot results/ci --overlay system_freq_hz
    """
    from zigrid_cli.api import redraw, redraw_sweep

    if overlay is not None:
        from zigrid_cli.report.plots import overlay_sweep

        typer.echo(str(overlay_sweep(run_dir, overlay, warn=_warn)))
        return
    sweep = (run_dir / "summary.parquet").is_file() and not (run_dir / "timeseries.parquet").exists()
    if not sweep and not (run_dir / "timeseries.parquet").exists():
        raise InputError("no timeseries.parquet or summary.parquet here (not a run or a sweep folder)", file=run_dir)
    try:
        paths = redraw_sweep(run_dir, warn=_warn) if sweep else redraw(run_dir)
    except (OSError, ValueError, KeyError) as exc:  # pyarrow's errors derive from these
        raise InputError(f"cannot read the results: {exc}", file=run_dir) from None
    for p in paths:
        typer.echo(str(p))


@app.command("export")
def export_cmd(
    run_dir: Path = typer.Argument(..., help="a finished run's folder"),
    fmt: str = typer.Option("comtrade", "--format", help="comtrade | csv"),
    rate: Optional[float] = typer.Option(None, "--rate", help="samples per second, Hz (default and maximum: the stored rate)"),
    standard: int = typer.Option(1999, "--standard", help="COMTRADE revision: 1999 | 2013"),
    binary: bool = typer.Option(False, "--binary", help="COMTRADE .dat as 16-bit binary (default ASCII)"),
    out: Optional[Path] = typer.Option(None, "--out", help="file name without extension, or a folder (default <run>/<scenario name>)"),
) -> None:
    """Export a run's waveforms and breaker/fault states as COMTRADE (.cfg + .dat) or CSV.

    Example: zigrid export results/sg3-fault300ms --format comtrade --standard 2013 --binary
    """
    from zigrid_cli.report.export import export

    for p in export(run_dir, fmt, rate_hz=rate, standard=standard, binary=binary, out=out, warn=_warn):
        typer.echo(str(p))


@app.command("scenarios")
def scenarios_cmd() -> None:
    """List the built-in scenarios and sweeps (run them by name).

    Example: zigrid run paper/3ibr-fault300ms
    """
    from zigrid_cli.configs import builtin_scenarios, scenarios_dir

    for name in builtin_scenarios():
        first = (scenarios_dir() / f"{name}.yaml").read_text().splitlines()[:1]
        about = first[0].lstrip("# ").strip() if first and first[0].startswith("#") else ""
        typer.echo(f"{name:<36} {about}")


@app.command("grids")
def grids_cmd() -> None:
    """List the built-in grids (a scenario's grid: NAME): buses, units, frequency, source.

    Example: zigrid grids
    """
    from zigrid_cli.configs import builtin_grids
    from zigrid_cli.grid import load_grid

    for name in builtin_grids():
        g = load_grid(name)
        typer.echo(f"{name:<12} {len(g.buses):>4} buses {len(g.units):>3} units {g.frequency_hz:g} Hz  {g.description}")


@app.command("schema")
def schema_cmd(sweep: bool = typer.Option(False, "--sweep", help="the sweep file's schema instead"),
               outputs: bool = typer.Option(False, "--outputs", help="the schema of metrics.json, every metric described")) -> None:
    """Print the JSON Schema of scenario (or sweep) files, for editors.

    A unit's params are typed by its kind and control (the names of zigrid params).

    Example: zigrid schema > scenario.schema.json
    """
    from zigrid_cli.schema.sweep import Sweep

    if outputs:
        from zigrid_cli.report.metrics import output_schema

        typer.echo(json.dumps(output_schema(), indent=2))
        return
    if sweep:
        typer.echo(json.dumps(Sweep.model_json_schema(), indent=2))
        return
    from zigrid_cli.schema.params import scenario_schema

    # units.<name>.params typed per kind and control (zigrid params lists the same)
    typer.echo(json.dumps(scenario_schema(), indent=2))


@app.command("params")
def params_cmd(
    kind: Optional[str] = typer.Argument(None, help="unit kind: sg or ibr (none: list the kinds)"),
    variant: Optional[str] = typer.Argument(None, metavar="[CONTROL_OR_MODEL]",
                                            help="ibr: the control, sg: the machine model (zigrid params KIND lists them)"),
    fmt: str = typer.Option("table", "--format", help="table | markdown | json"),
    grid: str = typer.Option("ieee9", "--grid", help="the grid whose unit data (its unit_data: or DYR) give the defaults"),
) -> None:
    """The parameters a scenario's units.<name>.params accepts: block, unit, range, default.

    Example: zigrid params ibr dynamic_vsg
    """
    from zigrid_cli.schema import params as P

    if fmt not in ("table", "markdown", "json"):
        raise InputError(f"unknown format {fmt!r} (table, markdown or json)", field="--format")
    if kind is None:
        listing = {k: {"variants": list(P.variants(k)), "description": d} for k, d in P.KINDS.items()}
        if fmt == "json":
            typer.echo(json.dumps(listing, indent=2))
            return
        body = [[k, ", ".join(v["variants"]), v["description"]] for k, v in listing.items()]
        typer.echo(P.render(["kind", "controls / machine models", "description"], body, fmt))
        typer.echo("\nzigrid params KIND CONTROL_OR_MODEL: the parameters (e.g. zigrid params ibr dynamic_vsg)")
        return
    names = P.variants(kind)  # raises on an unknown kind
    if variant is None:
        what = "control" if kind == "ibr" else "machine model"
        if fmt == "json":
            typer.echo(json.dumps({"kind": kind, "default": P.DEFAULT_VARIANT[kind], "variants": names}, indent=2))
            return
        body = [[n + (" (default)" if n == P.DEFAULT_VARIANT[kind] else ""), d] for n, d in names.items()]
        typer.echo(P.render([what, "description"], body, fmt))
        typer.echo(f"\nzigrid params {kind} {what.upper().replace(' ', '_')}: its parameters")
        return
    cat = P.catalogue(kind, variant, grid)
    if fmt == "json":
        typer.echo(json.dumps({"kind": kind, "variant": variant, "grid": grid, "parameters": [p.as_dict() for p in cat]}, indent=2))
        return
    typer.echo(P.render(P.COLUMNS, P.rows(cat), fmt))
    typer.echo(f"\nunits.<name>.params of kind {kind}{' with control ' + variant if kind == 'ibr' else ' (' + variant + ')'}; "
               f"a dotted name is given nested (dc_link: {{k_ff: 0.5}}); defaults: grid {grid}'s unit data "
               "where it sets them, else the model's")


@app.command("modes")
def modes_cmd(
    scenario: Path = typer.Argument(..., help="scenario YAML, or a built-in name (zigrid scenarios)"),
    out: Optional[Path] = typer.Option(None, "--out", help="output folder (default results/<scenario name>-modes/)"),
    at: Optional[float] = typer.Option(None, "--at", min=0.0, help="linearise at this time of the run, s (it must be steady there; default: the power-flow start)"),
    fmax: Optional[float] = typer.Option(None, "--fmax", min=0.0, help="report the modes up to this frequency, Hz (default 0.1/dt)"),
    dt: Optional[float] = typer.Option(None, "--dt", help="network step, s (overrides the file)"),
    show: int = typer.Option(10, "--show", min=0, help="modes printed, least damped first"),
    no_plots: bool = typer.Option(False, "--no-plots", help="skip the PNG figures"),
) -> None:
    """Modes of the scenario's EMT model: Floquet multipliers of its step map over
    whole cycles, their frequencies, damping ratios and participation factors.

    Example: zigrid modes scenarios/paper/3ibr-loadstep.yaml --out results/3ibr-modes
    """
    from zigrid_cli.configs import scenario_path
    from zigrid_cli.schema.load import load_scenario
    from zigrid_cli import compiling, small_signal

    scenario = scenario_path(scenario)
    rs = load_scenario(scenario, dt=dt)
    for w in rs.warnings:
        _warn(w)
    out_dir = out or Path("results") / f"{rs.name}-modes"
    if out_dir.exists() and not out_dir.is_dir():
        raise InputError("exists and is not a folder", file=out_dir, field="--out")
    compiling.install(lambda m: typer.echo(f"zigrid: {m}", err=True))
    f_top = small_signal.default_fmax(rs.scenario.simulation.dt) if fmax is None else fmax
    try:
        ms = small_signal.modes(rs, at=at, fmax=f_top)
    except SimulationError as exc:  # not steady, or not linearisable: the option or the grid is at fault
        raise InputError(str(exc), field="--at" if "steady" in str(exc) else "grid") from None
    small_signal.write_modes(ms, out_dir, rs.name, at=at, fmax=f_top, plot=not no_plots)
    m = ms.mono
    typer.echo(f"{rs.name}: {m.matrix.shape[0]} states, {m.cycles} cycle(s) of {m.steps} steps at "
               f"{m.dt * 1e6:g} us from t = {m.t0_s:g} s, linearised in {m.wall_s:.2f} s; "
               f"{len(ms)} modes up to {f_top:g} Hz -> {out_dir}")
    shown = [k for k in range(len(ms)) if ms.kind(k) != "numerical"][:show]
    if shown:
        typer.echo(f"{'f Hz':>10} {'zeta':>8} {'sigma 1/s':>10}  participation")
    for k in shown:
        top = ", ".join(f"{n} {p:.0%}" for n, p in ms.participation_by(k, "state")[:3])
        tag = {"zero": " (zero: free angle)"}.get(ms.kind(k), "")
        typer.echo(f"{ms.freq_hz[k]:>10.4g} {ms.damping_ratio[k]:>8.4f} {ms.sigma[k]:>10.4g}  {top}{tag}")
    unstable = ms.unstable()
    if unstable:
        typer.echo(f"zigrid: {len(unstable)} unstable mode(s): the operating point is not small-signal stable", err=True)


@app.command("scan")
def scan_cmd(
    scenario: Path = typer.Argument(..., help="scenario YAML, or a built-in name (zigrid scenarios)"),
    bus: int = typer.Option(..., "--bus", help="the bus to scan from"),
    unit: Optional[str] = typer.Option(None, "--unit", help="a unit at that bus: its admittance and the rest of the grid's impedance too"),
    out: Optional[Path] = typer.Option(None, "--out", help="output folder (default results/<scenario name>-scan-<bus>/)"),
    fmin: float = typer.Option(1.0, "--fmin", min=0.0, help="lowest frequency, Hz (dq frame)"),
    fmax: float = typer.Option(2000.0, "--fmax", min=0.0, help="highest frequency, Hz (dq frame)"),
    points: int = typer.Option(60, "--points", min=1, help="frequencies, log-spaced"),
    method: str = typer.Option("linear", "--method", help="linear (the linear model of the step map) or injection (the time domain)"),
    settle: Optional[float] = typer.Option(None, "--settle", min=0.0, help="injection: each run's settling before its measurement, s (default 1)"),
    dt: Optional[float] = typer.Option(None, "--dt", help="network step, s (overrides the file)"),
    no_plots: bool = typer.Option(False, "--no-plots", help="skip the PNG figures"),
) -> None:
    """dq impedance of the grid seen from a bus, and a unit's admittance, over
    frequency: from the linear model of the EMT step map, or by injection.

    Example: zigrid scan scenarios/paper/3ibr-loadstep.yaml --bus 3 --unit G3
    """
    from zigrid_cli.configs import scenario_path
    from zigrid_cli.schema.load import load_scenario
    from zigrid_cli import compiling, small_signal

    scenario = scenario_path(scenario)
    rs = load_scenario(scenario, dt=dt)
    for w in rs.warnings:
        _warn(w)
    if not fmax > fmin > 0:
        raise InputError(f"needs 0 < --fmin < --fmax (got {fmin:g}, {fmax:g})", field="--fmin")
    out_dir = out or Path("results") / f"{rs.name}-scan-{bus}"
    if out_dir.exists() and not out_dir.is_dir():
        raise InputError("exists and is not a folder", file=out_dir, field="--out")
    compiling.install(lambda m: typer.echo(f"zigrid: {m}", err=True))
    t0 = time.perf_counter()
    try:
        sc = small_signal.scan(rs, bus, unit=unit, fmin=fmin, fmax=fmax, points=points, method=method,
                               settle_s=settle)
    except SimulationError as exc:
        raise InputError(str(exc), field="--at" if "steady" in str(exc) else "grid") from None
    small_signal.write_scan(sc, out_dir, rs.name, plot=not no_plots)
    what = f"bus {bus}" + (f", unit {unit}" if unit else "")
    typer.echo(f"{rs.name}: {what}, {points} frequencies {fmin:g}-{fmax:g} Hz ({sc.method}) in "
               f"{time.perf_counter() - t0:.2f} s -> {out_dir}")
    if sc.y_unit is not None:
        lam = sc.loop_eigenvalues()
        k = np.unravel_index(int(np.argmin(np.abs(lam + 1.0))), lam.shape)
        typer.echo(f"return ratio Z_grid Y_{unit}: nearest to -1 at {sc.freq_hz[k[0]]:.4g} Hz, "
                   f"distance {abs(lam[k] + 1.0):.3g}")


@app.command("steady-state")
def steady_state(
    grid: str = typer.Argument("ieee9", help="built-in grid name or path to a grid YAML"),
    t_end: float = typer.Option(1.0, "--t-end", min=0.0, help="simulated time, s"),
    dt: float = typer.Option(50e-6, "--dt", min=1e-9, help="network step, s"),
) -> None:
    """Power flow, then an EMT run of the network with ideal sources and no event.

    Example: zigrid steady-state ieee9 --t-end 1 --dt 50e-6
    """
    from zigrid_cli.grid import load_grid
    from zigrid_cli.grid.units import load_unit_params
    from zigrid_cli.powerflow import solve_power_flow
    from zigrid_cli.solver import Simulation
    from zigrid_cli.solver.grid_network import build_grid_network
    from zigrid_cli.solver.measure import positive_sequence

    from zigrid_cli.configs import grid_path
    from zigrid_cli.grid.psse import load_psse, psse_source

    src = psse_source(grid_path(grid))
    if src is not None and src.dyr is not None:  # a PSS/E case: its units' sources from its own DYR and RAW
        g, params = load_psse(grid_path(grid))
    else:
        g = load_grid(grid)
        params = load_unit_params(g)
    pf = solve_power_flow(g)
    sources = {k: v.source for k, v in params.items()}
    net = build_grid_network(g, pf, sources)
    sim = Simulation(net, dt, t_max=t_end, record_every=max(1, int(round(1e-3 / dt))))
    t0 = time.perf_counter()
    sim.advance_to(t_end)
    wall = time.perf_counter() - t0
    if sim.status == "diverged":
        raise SimulationError(f"the run diverged at t = {sim.time:.6f} s")
    t = sim.t()
    typer.echo(f"grid {g.name}: power flow in {pf.iterations} iterations (mismatch {pf.max_mismatch:.1e} pu)")
    if pf.q_held:
        typer.echo("held at their Q limits: " + ", ".join(f"{u} ({side})" for u, side in pf.q_held.items()))
    typer.echo(f"EMT: {net.n_nodes} nodes, {net.n_branches} branches, dt {dt * 1e6:g} us, {t_end:g} s in {wall:.3f} s wall")
    typer.echo(f"{'bus':>4} {'PF |V| pu':>10} {'PF ang deg':>11} {'EMT |V| pu':>11} {'EMT ang deg':>12} {'drift pu/s':>11}")
    for k, b in enumerate(g.buses):
        ph = positive_sequence(sim.bus_v(b.id), t, sim.omega)
        slope = np.polyfit(t, np.abs(ph), 1)[0] if t.size > 1 else 0.0
        typer.echo(f"{b.id:>4} {pf.vm()[k]:>10.5f} {pf.va_deg()[k]:>11.4f} {abs(ph[-1]):>11.5f} "
                   f"{np.degrees(np.angle(ph[-1])):>12.4f} {slope:>11.1e}")


@app.command("powerflow")
def powerflow(grid: str = typer.Argument("ieee9", help="built-in grid name or path to a grid YAML")) -> None:
    """Solve and print the power flow of a grid.

    Example: zigrid powerflow ieee9
    """
    from zigrid_cli.grid import load_grid
    from zigrid_cli.powerflow import solve_power_flow

    g = load_grid(grid)
    pf = solve_power_flow(g)
    for k, b in enumerate(g.buses):
        typer.echo(f"bus {b.id:>3}: |V| {pf.vm()[k]:.6f} pu  angle {pf.va_deg()[k]:9.4f} deg")
    for u in g.units:
        s = pf.unit_s[u.name] * g.s_base_mva
        typer.echo(f"{u.name}: P {s.real:8.3f} MW  Q {s.imag:8.3f} Mvar")


def _compile_notice(quiet: bool) -> None:
    from zigrid_cli._numba import kernels_cached

    if not quiet and not kernels_cached():
        typer.echo("zigrid: compiling the kernels (first run of this version only, about 15 s; cached "
                   "under ~/.cache/zigrid)", err=True)


def _stop(signum, frame) -> None:
    """Ctrl-C or SIGTERM: stop the run or the sweep (KeyboardInterrupt), once. What it
    then writes (a run's partial results, a sweep's summary) is not cut short by a
    second signal: a double Ctrl-C, or GNU timeout, which signals the command and then
    its whole process group, killed an interrupted sweep in its cleanup."""
    import signal

    from zigrid_cli import interrupt

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    interrupt.request()  # in case the exception below is dropped (zigrid_cli/interrupt.py)
    raise KeyboardInterrupt


def main() -> None:
    import signal

    from zigrid_cli import interrupt

    interrupt.clear()

    signal.signal(signal.SIGTERM, _stop)
    if signal.getsignal(signal.SIGINT) is signal.default_int_handler:  # not where SIGINT is ignored (nohup, &)
        signal.signal(signal.SIGINT, _stop)
    try:
        code = app(standalone_mode=False)
        sys.exit(code or 0)
    except ZigridError as exc:
        for line in str(exc).splitlines():  # several input errors: one per line (errors.InputErrors)
            typer.echo(f"zigrid: {line}", err=True)
        sys.exit(exc.exit_code)
    except KeyboardInterrupt:
        typer.echo("zigrid: interrupted", err=True)
        sys.exit(130)
    except typer.Exit as exc:
        sys.exit(exc.exit_code)
    except Exception as exc:  # click's usage errors carry their exit code (2)
        code = getattr(exc, "exit_code", None)
        if code is None:
            raise
        if hasattr(exc, "show"):
            exc.show()
        sys.exit(code)


#: commands whose process holds nothing to release when it returns (no worker
#: processes, no cluster, every file written and closed): :func:`entry` ends them
#: without the interpreter's teardown
_FAST_EXIT = ("run",)


def entry() -> None:
    """The ``zigrid`` console script: :func:`main`, and for ``zigrid run`` an exit
    without the interpreter's teardown (freeing numba's and LLVM's modules and every
    imported module, after the last file was written, is a noticeable part of a short
    run: docs/benchmarks.md). :func:`main` itself exits normally (the tests call it
    in-process)."""
    if len(sys.argv) < 2 or sys.argv[1] not in _FAST_EXIT:
        main()
        return
    try:
        main()
        code = 0
    except SystemExit as exc:
        code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code)


if __name__ == "__main__":
    entry()
