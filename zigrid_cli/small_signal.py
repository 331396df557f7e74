"""Small-signal analysis of a scenario, from its own compiled EMT model: the Python
API of ``zigrid modes`` (and ``zigrid scan``), and the files they write.

    from zigrid_cli.schema.load import load_scenario
    from zigrid_cli import small_signal

    rs = load_scenario("scenarios/paper/3ibr-loadstep.yaml")
    ms = small_signal.modes(rs)            # about the power-flow start
    ms.frame()                             # a pandas DataFrame, least damped first
    ms.participation_by(0, "state")        # [(state, share)] of the least damped mode

The linearisation is of the same equations, step, sampling and integration rule
as the scenario's time-domain run (analysis/floquet.py, analysis/modes.py,
analysis/scan.py; docs/small-signal.md).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from zigrid_cli.analysis.modes import ModeSet, analyse
from zigrid_cli.api import _clean
from zigrid_cli.errors import InputError, SimulationError
from zigrid_cli.io import results as R
from zigrid_cli.schema.load import ResolvedScenario
from zigrid_cli.solver.simulation import Simulation
from zigrid_cli.solver.study import prepare_study, run_study

#: the default upper frequency of the reported modes, as a fraction of 1/h: the
#: trapezoidal rule's frequency warping, tan(πfh)/(πfh) − 1, is 3.4 % there
FMAX_STEP_FRACTION = 0.1


def steady_simulation(rs: ResolvedScenario, at: float | None = None) -> Simulation:
    """The scenario's simulation at its power-flow start, or at time ``at`` (s) of its
    run, its events up to then applied."""
    sc = rs.scenario.simulation
    _single_rate(rs)
    try:
        if at is None or at <= 0.0:
            _, _, sim = prepare_study(rs.grid, rs.params, rs.kinds, rs.events, t_end=sc.dt, dt=sc.dt,
                                      record_every=10**9, protection=rs.protection)
            return sim
        if at > sc.t_end:
            raise InputError(f"{at:g} s is past the scenario's end, {sc.t_end:g} s", field="--at")
        res = run_study(rs.grid, rs.params, rs.kinds, rs.events, t_end=at, dt=sc.dt, record_every=10**9,
                        capture_cycles=0, protection=rs.protection)
    except InputError as exc:
        raise rs.locate(exc) from None
    if res.sim.status != "running":
        raise SimulationError(f"the run {res.sim.status} before t = {at:g} s: no steady state to linearise about")
    return res.sim


def _single_rate(rs: ResolvedScenario) -> None:
    """The analyses linearise one step map: a substep run (two rates) is refused."""
    if rs.substep is not None:
        raise rs.locate(InputError("small-signal analysis of a run with a substep is not available: remove "
                                   "simulation.substep (the units' models are the same at one step)",
                                   field="simulation.substep"))


def default_fmax(dt: float) -> float:
    return FMAX_STEP_FRACTION / dt


def modes(rs: ResolvedScenario, *, at: float | None = None, fmax: float | None = None) -> ModeSet:
    """The modes of the scenario's EMT model about its power-flow start (or its state
    at ``at`` s), up to ``fmax`` Hz (default 0.1/h), least damped first."""
    sim = steady_simulation(rs, at)
    return analyse(sim, fmax=default_fmax(sim.dt) if fmax is None else fmax)


def modes_summary(ms: ModeSet, name: str, at: float | None, fmax: float) -> dict:
    """What ``modes.json`` holds."""
    m = ms.mono
    return {
        "scenario": name,
        "linearised_at_s": m.t0_s,
        "requested_at_s": at,
        "dt_s": m.dt,
        "cycles": m.cycles,
        "steps": m.steps,
        "period_s": m.period_s,
        "states": int(m.matrix.shape[0]),
        "states_removed": int(m.removed),
        "steady_residual": m.residual,
        "fmax_hz": fmax,
        "wall_s": m.wall_s,
        "frequency_frame": "synchronous dq0 (a mode at f shows at f_n ± f in the phase quantities)",
        "modes": ms.rows(top=5),
    }


def write_modes(ms: ModeSet, out_dir: Path, name: str, *, at: float | None, fmax: float, plot: bool = True) -> None:
    """``modes.parquet``, then ``modes.json`` (written last of the data: it marks a
    finished analysis), then the figures (``plots/modes.png``, ``plots/participation.png``)."""
    out_dir.mkdir(parents=True, exist_ok=True)
    table = ms.table()
    meta = {"zigrid.scenario": name, "zigrid.period_s": repr(ms.mono.period_s)}
    R.write_parquet(out_dir / "modes.parquet", {c: table[c].combine_chunks() for c in table.column_names}, meta)
    R.write_json(out_dir / "modes.json", _clean(modes_summary(ms, name, at, fmax)))  # NaN as null, numpy as Python
    if plot:
        from zigrid_cli.report import mode_plots

        title = f"{name}: modes of the EMT model at t = {ms.mono.t0_s:g} s"
        mode_plots.eigenvalue_map(ms, title, out_dir / "plots" / "modes.png")
        mode_plots.participation_bars(ms, title, out_dir / "plots" / "participation.png")


def scan_simulation(rs: ResolvedScenario, bus: int, at: float | None = None) -> Simulation:
    """The scenario's simulation with a current injection at ``bus`` and every bus in
    the network matrix (machines not folded with their transformers), at its
    power-flow start or at ``at`` s."""
    sc = rs.scenario.simulation
    _single_rate(rs)
    if bus not in {b.id for b in rs.grid.buses}:
        raise InputError(f"no bus {bus} in grid {rs.grid.name}", field="--bus")
    try:
        if at is None or at <= 0.0:
            _, _, sim = prepare_study(rs.grid, rs.params, rs.kinds, rs.events, t_end=sc.dt, dt=sc.dt,
                                      record_every=10**9, protection=rs.protection, fold_units=False,
                                      injections=[bus])
            return sim
        if at > sc.t_end:
            raise InputError(f"{at:g} s is past the scenario's end, {sc.t_end:g} s", field="--at")
        raise InputError("a scan at a time of the run is not available yet: scan the power-flow start", field="--at")
    except InputError as exc:
        raise rs.locate(exc) from None


def scan(rs: ResolvedScenario, bus: int, *, unit: str | None = None, freq_hz=None, fmin: float = 1.0,
         fmax: float = 2000.0, points: int = 60, method: str = "linear", settle_s: float | None = None):
    """The dq impedance seen from ``bus`` (and with ``unit`` its admittance and the
    rest of the grid's impedance) over ``freq_hz`` (default ``points`` log-spaced from
    ``fmin`` to ``fmax`` Hz), from the linear model (``method="linear"``) or by
    injection in the time domain (``"injection"``, each run settling ``settle_s``,
    default analysis/scan.SETTLE_S): analysis/scan.py."""
    from zigrid_cli.analysis import scan as S

    if unit is not None and unit not in {u.name for u in rs.grid.units}:
        raise rs.locate(InputError(f"no unit {unit!r} in grid {rs.grid.name}", field="--unit"))
    if unit is not None and next(u for u in rs.grid.units if u.name == unit).bus != bus:
        raise rs.locate(InputError(f"unit {unit} is not at bus {bus}", field="--unit"))
    f = np.geomspace(fmin, fmax, points) if freq_hz is None else np.asarray(freq_hz, dtype=float)
    if np.any(f <= 0) or np.any(f >= 0.5 / rs.scenario.simulation.dt):
        raise InputError(f"frequencies must be above 0 and below 1/(2 dt) = {0.5 / rs.scenario.simulation.dt:g} Hz",
                         field="--fmax")
    sim = scan_simulation(rs, bus)
    if method == "linear":
        return S.linear_scan(sim, bus, unit, f)
    if method == "injection":
        return S.injection_scan(sim, bus, unit, f, settle_s=S.SETTLE_S if settle_s is None else settle_s)
    raise InputError(f"method {method!r}: linear or injection", field="--method")


def scan_columns(sc) -> dict[str, np.ndarray]:
    """What ``scan.parquet`` holds: the frequency, then per matrix (z_bus, and with a
    unit y_unit, z_grid, and the return ratio's eigenvalues) each entry's real and
    imaginary parts (dq axes; pu on the system base)."""
    cols: dict[str, np.ndarray] = {"freq_hz": sc.freq_hz}
    for name in ("z_bus", "y_unit", "z_grid"):
        m = getattr(sc, name)
        if m is None:
            continue
        for i, a in enumerate("dq"):
            for j, b in enumerate("dq"):
                cols[f"{name}_{a}{b}_re"] = m[:, i, j].real
                cols[f"{name}_{a}{b}_im"] = m[:, i, j].imag
    if sc.y_unit is not None:
        lam = sc.loop_eigenvalues()
        for k in range(2):
            cols[f"loop_eig{k + 1}_re"] = lam[:, k].real
            cols[f"loop_eig{k + 1}_im"] = lam[:, k].imag
    return cols


def write_scan(sc, out_dir: Path, name: str, *, plot: bool = True) -> None:
    """``scan.parquet`` (written last of the data), then ``plots/bode.png`` and, with a
    unit, ``plots/nyquist.png``."""
    out_dir.mkdir(parents=True, exist_ok=True)
    meta = {"zigrid.scenario": name, "zigrid.bus": str(sc.bus), "zigrid.unit": sc.unit or "",
            "zigrid.method": sc.method, "zigrid.frame": "synchronous dq (Park, amplitude-invariant); pu on the system base"}
    R.write_parquet(out_dir / "scan.parquet", scan_columns(sc), meta)
    if plot:
        from zigrid_cli.report import scan_plots

        title = f"{name}: bus {sc.bus}" + (f", unit {sc.unit}" if sc.unit else "") + f" ({sc.method})"
        scan_plots.bode(sc, title, out_dir / "plots" / "bode.png")
        if sc.y_unit is not None:
            scan_plots.nyquist(sc, title, out_dir / "plots" / "nyquist.png")
