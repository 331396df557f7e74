"""zigrid from Python: run a scenario, load a run or a sweep, as pandas tables.

The face of zigrid for notebooks and scripts (docs/python-api.md), the same runs as
the ``zigrid`` command's:

- :func:`run`: a scenario (a file, a built-in name or a dict) -> :class:`Run`,
  computed in memory; files only when ``out`` is given (then the same folder as
  ``zigrid run --out``, bit for bit);
- :func:`load_run`: a finished run's folder -> :class:`Run`, the same tables as
  :func:`run` gave;
- :func:`run_sweep`: ``zigrid sweep`` -> the summary as a DataFrame;
- :func:`load_sweep`: a sweep's folder -> its summary as a DataFrame.

Errors in a scenario are :class:`~zigrid_cli.errors.InputError` (``.field`` names
the field, ``.line`` its line in a file), as the command reports them.
pandas is needed for the tables (``pip install 'zigrid[pandas]'``) and imported
when the API is first called (a missing pandas is said before anything runs),
so ``import zigrid_cli`` stays cheap.
"""

from __future__ import annotations

import json
import os
import sys
import warnings
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from zigrid_cli.errors import InputError

if TYPE_CHECKING:  # pandas is optional: imported when a table is made (_pandas)
    import pandas as pd

__all__ = ["Run", "run", "load_run", "run_sweep", "load_sweep", "modes", "scan"]

#: the file name a scenario given as a dict stands under (in the current folder,
#: where its relative grid path starts); its errors name no file
_DICT_NAME = "<scenario dict>"


def _pandas():
    """pandas, or an ImportError that says how to get it."""
    try:
        import pandas
    except ImportError:
        raise ImportError("zigrid's Python API returns pandas DataFrames and pandas is not installed: "
                          "pip install 'zigrid[pandas]' (or pip install pandas)") from None
    return pandas


def _frame(cols: Mapping[str, np.ndarray]) -> pd.DataFrame:
    """A DataFrame of ``cols`` (the columns of a zigrid Parquet file, in its order),
    its own copy of the values: a run's in memory and the same run's read back from
    its file give equal frames."""
    pd = _pandas()
    return pd.DataFrame({k: np.asarray(v) for k, v in cols.items()}, copy=True)


def _events(log: list[str]) -> pd.DataFrame:
    """``events.log``'s lines as a table ``t_s`` (s, as the file has it: to the ns),
    ``event``; the last line (the run's end: status and reason, in ``metrics``)
    left out."""
    pd = _pandas()
    rows = [line.split("\t", 1) for line in log[:-1] if line]
    return pd.DataFrame({"t_s": np.array([float(t) for t, _ in rows], dtype=np.float64),
                         "event": [what for _, what in rows]})


@dataclass(eq=False)
class Run:
    """One run's results, as :func:`run` computed them or :func:`load_run` read them.

    - ``timeseries``: the columns of ``timeseries.parquet`` (``time_s`` first, one
      row per output sample; names with their unit: docs/outputs.md, README
      "A run writes"), float64;
    - ``metrics``: the dict of ``metrics.json`` (``zigrid schema --outputs``);
    - ``events``: every switching action at its exact time, ``t_s`` (s) and
      ``event`` (the lines of ``events.log`` but its last, the run's end);
    - ``waveforms``: the columns of ``waveforms.parquet`` (``simulation:
      {waveforms: true}``), else None;
    - ``scenario``: the resolved scenario (``scenario.resolved.yaml``: every
      default, the grid and unit data, the version, the hash);
    - ``folder``: where its files are, None for a run held in memory only;
    - ``units``: each ``timeseries`` column's unit (the Parquet's ``zigrid.units``).
    """

    timeseries: pd.DataFrame
    metrics: dict[str, Any]
    events: pd.DataFrame
    waveforms: pd.DataFrame | None
    scenario: dict[str, Any]
    folder: Path | None
    units: dict[str, str]

    @property
    def name(self) -> str:
        """The scenario's name."""
        return self.metrics["scenario"]

    @property
    def status(self) -> str:
        """How the run ended: ``completed``, ``diverged`` or ``interrupted``."""
        return self.metrics["status"]

    @property
    def verdict(self) -> str:
        """``survived``, ``lost`` or ``undetermined`` (the run too short to judge)."""
        return self.metrics["verdict"]

    @property
    def survived(self) -> bool | None:
        """True if the grid survived, False if it was lost, None if undetermined."""
        return self.metrics["survived"]

    def series(self, column: str) -> pd.Series:
        """One column of ``timeseries`` against time (index ``time_s``, s)."""
        if column not in self.timeseries.columns:
            raise KeyError(f"no column {column!r} in the time series (columns: {', '.join(self.timeseries.columns)})")
        return self.timeseries.set_index("time_s")[column]

    @property
    def coi_frequency_hz(self) -> pd.Series:
        """The centre-of-inertia frequency of the whole grid (Hz; ``system_freq_hz``)
        against time (s). After a split, each island's is ``island<k>_freq_hz``."""
        return self.series("system_freq_hz")

    @property
    def unit_frequencies_hz(self) -> pd.DataFrame:
        """Each unit's frequency (Hz; ``<U>_freq_hz``, NaN once tripped), a column
        per unit named by it, against time (s)."""
        names = list(self.metrics["units"])
        df = self.timeseries.set_index("time_s")[[f"{u}_freq_hz" for u in names]]
        return df.set_axis(names, axis=1)

    @property
    def bus_voltages_pu(self) -> pd.DataFrame:
        """Each bus's positive-sequence RMS voltage (pu of its nominal;
        ``bus<k>_v_pu``), a column per bus named by its number, against time (s)."""
        buses = [int(b) for b in self.metrics["buses"]]
        df = self.timeseries.set_index("time_s")[[f"bus{b}_v_pu" for b in buses]]
        return df.set_axis(buses, axis=1)

    def __repr__(self) -> str:
        where = f", folder={str(self.folder)!r}" if self.folder is not None else ""
        return (f"Run({self.name!r}: {self.status}, {self.verdict}; {len(self.timeseries)} samples to "
                f"{self.metrics['run']['simulated_s']:g} s{where})")


def _check_model(inverter_model: str | None) -> None:
    if inverter_model is None:
        return
    from zigrid_cli.inverters import CONVERTERS

    if inverter_model not in CONVERTERS.names:
        raise InputError(f"unknown inverter model {inverter_model!r} (one of {', '.join(CONVERTERS.names)})",
                         field="inverter_model")


def _resolve(scenario: str | os.PathLike | Mapping, t_end: float | None, dt: float | None,
             inverter_model: str | None):
    """The scenario loaded and checked as ``zigrid run`` loads it."""
    from zigrid_cli.schema.load import load_scenario

    _check_model(inverter_model)
    if isinstance(scenario, Mapping):
        data = dict(scenario)
        if isinstance(data.get("grid"), os.PathLike):
            data["grid"] = os.fspath(data["grid"])
        where = Path.cwd() / _DICT_NAME  # a relative grid path starts in the current folder
        try:
            return load_scenario(where, t_end=t_end, dt=dt, inverter_model=inverter_model, data=data)
        except InputError as exc:
            if exc.file != str(where):
                raise  # an error of another file (a grid's)
            raise InputError(exc.message, field=exc.field) from None
    if not isinstance(scenario, (str, os.PathLike)):
        raise TypeError(f"scenario: a path, a built-in name or a dict, not {type(scenario).__name__}")
    from zigrid_cli.configs import scenario_path

    path = scenario_path(Path(scenario))
    if not path.is_file():
        raise InputError("no such scenario file (nor a built-in name: zigrid scenarios lists them)", file=path)
    return load_scenario(path, t_end=t_end, dt=dt, inverter_model=inverter_model)


def run(scenario: str | os.PathLike | Mapping, *, out: str | os.PathLike | None = None,
        t_end: float | None = None, dt: float | None = None, inverter_model: str | None = None,
        plots: bool = False, progress: bool = False) -> Run:
    """Run one scenario and return its results (``zigrid run``, from Python).

    ``scenario``: a scenario YAML, a built-in name (``"paper/sg3-loadstep"``) or
    a dict of the same fields (a relative ``grid`` path then starts in the
    current folder). ``t_end``, ``dt`` (s) and ``inverter_model`` override the
    scenario's, as the command's options do. Nothing is written unless ``out``
    (a folder) is given: then it gets the files ``zigrid run --out`` writes, the
    figures only with ``plots``. ``progress``: the progress line on stderr (on
    a terminal only) and the notice of a first run's compiling.

    Scenario warnings (an event after ``t_end``, ...) are Python warnings
    (``UserWarning``). Raises :class:`~zigrid_cli.errors.InputError` on a bad
    scenario, naming the field, before anything runs.
    """
    from zigrid_cli.api import compute_run, write_run

    _pandas()  # before the run, not after it
    rs = _resolve(scenario, t_end, dt, inverter_model)
    folder = None if out is None else Path(out)
    if folder is not None and folder.exists() and not folder.is_dir():
        raise InputError("exists and is not a folder", file=folder, field="out")
    if plots and folder is None:
        raise InputError("the figures are drawn into the run's folder: give out as well", field="plots")
    for w in rs.warnings:
        warnings.warn(f"zigrid: {w}", UserWarning, stacklevel=2)
    from zigrid_cli import compiling

    # said when numba compiles (zigrid_cli/compiling.py), and left out of the progress ETA
    compiling.install((lambda m: print(f"zigrid: {m}", file=sys.stderr)) if progress else None)
    try:
        result = compute_run(rs, quiet=not progress)
    except InputError as exc:  # refused at its start: at the scenario file's line when there is one
        raise rs.locate(exc) from None
    if folder is not None:
        write_run(result, folder, plot=plots)
    return _from_result(result, folder)


def modes(scenario: str | os.PathLike | Mapping, *, at: float | None = None, fmax: float | None = None,
          dt: float | None = None, out: str | os.PathLike | None = None, plots: bool = False):
    """The modes of a scenario's EMT model (``zigrid modes``, from Python): a
    :class:`~zigrid_cli.analysis.modes.ModeSet`, least damped first, with numpy arrays
    (``freq_hz``, ``damping_ratio``, ``exponent``, ``participation``) and ``frame()``
    (a pandas DataFrame). ``at`` (s): linearise at that time of the run (it must be
    steady there), default the power-flow start; ``fmax`` (Hz): the modes up to it
    (default 0.1/dt); ``dt`` overrides the scenario's step. Nothing is written
    unless ``out`` (a folder) is given: then ``modes.json`` and ``modes.parquet``,
    and with ``plots`` the figures (docs/small-signal.md)."""
    from zigrid_cli import small_signal

    rs = _resolve(scenario, None, dt, None)
    folder = None if out is None else Path(out)
    if plots and folder is None:
        raise InputError("the figures are drawn into the analysis' folder: give out as well", field="plots")
    for w in rs.warnings:
        warnings.warn(f"zigrid: {w}", UserWarning, stacklevel=2)
    f_top = small_signal.default_fmax(rs.scenario.simulation.dt) if fmax is None else fmax
    ms = small_signal.modes(rs, at=at, fmax=f_top)
    if folder is not None:
        small_signal.write_modes(ms, folder, rs.name, at=at, fmax=f_top, plot=plots)
    return ms


def scan(scenario: str | os.PathLike | Mapping, bus: int, *, unit: str | None = None, freq_hz=None,
         fmin: float = 1.0, fmax: float = 2000.0, points: int = 60, method: str = "linear", dt: float | None = None,
         out: str | os.PathLike | None = None, plots: bool = False):
    """An impedance scan of a scenario's EMT model (``zigrid scan``, from Python): a
    :class:`~zigrid_cli.analysis.scan.Scan` with ``freq_hz`` and the (F, 2, 2) complex
    dq matrices ``z_bus`` and, with ``unit``, ``y_unit`` and ``z_grid``;
    ``frame()``-like columns by ``small_signal.scan_columns``. ``method``: ``linear``
    (the linear model of the step map) or ``injection`` (the time domain). Nothing is
    written unless ``out`` is given (``scan.parquet``; the figures with ``plots``)."""
    from zigrid_cli import small_signal

    rs = _resolve(scenario, None, dt, None)
    if plots and out is None:
        raise InputError("the figures are drawn into the scan's folder: give out as well", field="plots")
    sc = small_signal.scan(rs, bus, unit=unit, freq_hz=freq_hz, fmin=fmin, fmax=fmax, points=points, method=method)
    if out is not None:
        small_signal.write_scan(sc, Path(out), rs.name, plot=plots)
    return sc


def _from_result(result, folder: Path | None) -> Run:
    from zigrid_cli.api import clean_metrics

    # the metrics as the file holds them (its JSON round trip: keys as text, null for NaN)
    metrics = json.loads(json.dumps(clean_metrics(result.metrics), allow_nan=False))
    waves = None if result.waveforms is None else _frame(result.waveforms)
    return Run(_frame(result.cols), metrics, _events(result.log), waves, result.resolved, folder,
               dict(result.units))


def load_run(folder: str | os.PathLike) -> Run:
    """A finished run from its folder (written by ``zigrid run``, a sweep's case or
    :func:`run` with ``out``): the same :class:`Run` as :func:`run` returned.
    Raises :class:`~zigrid_cli.errors.InputError` if the folder holds no finished
    run (``metrics.json`` is written last of its data files)."""
    import yaml

    from zigrid_cli.io import results as R

    folder = Path(folder)
    if not (folder / "timeseries.parquet").is_file():
        raise InputError("no timeseries.parquet here (not a run folder)", file=folder)
    if not (folder / "metrics.json").is_file():
        raise InputError("no metrics.json here: the run did not finish", file=folder)
    cols, meta = R.read_parquet(folder / "timeseries.parquet")
    metrics = json.loads((folder / "metrics.json").read_text(encoding="utf-8"))
    log_file = folder / "events.log"
    log = log_file.read_text(encoding="utf-8").splitlines() if log_file.is_file() else [""]
    waves = None
    if (folder / "waveforms.parquet").is_file():
        waves = _frame(R.read_parquet(folder / "waveforms.parquet")[0])
    res_file = folder / "scenario.resolved.yaml"
    text = res_file.read_text(encoding="utf-8") if res_file.is_file() else meta.get("zigrid.scenario", "{}")
    units = json.loads(meta["zigrid.units"]) if "zigrid.units" in meta else {}
    return Run(_frame(cols), metrics, _events(log), waves, yaml.safe_load(text), folder, units)


def run_sweep(sweep_yaml: str | os.PathLike, out: str | os.PathLike, *, workers: int | None = None,
              force: bool = False, progress: bool = False) -> pd.DataFrame:
    """Run every case of a sweep (``zigrid sweep``, from Python) into ``out`` and
    return its summary, one row per case in the sweep's order: the table of
    ``summary.parquet`` (docs/sweeps.md), equal to :func:`load_sweep` of ``out``.

    ``sweep_yaml``: a sweep file or a built-in name (``"ci/sweep"``); ``out``: a
    folder (or an fsspec URL, as the command takes), each case in its own
    subfolder (:func:`load_run` reads one). ``workers``: processes (default all
    cores; 1 runs the cases in this process); on a platform that starts them by
    spawning, call it under ``if __name__ == "__main__":``. A case already done
    with the same scenario and code is reused unless ``force``. ``progress``: a
    line per case on stderr. Every case is loaded before any runs: a bad one
    raises :class:`~zigrid_cli.errors.InputError` with its line in the sweep file;
    a case that fails while it runs is a ``failed`` row."""
    from zigrid_cli import sweep as SW
    from zigrid_cli.configs import scenario_path
    from zigrid_cli.io.store import is_url

    _pandas()  # before the sweep, not after it
    path = scenario_path(Path(sweep_yaml))
    if not path.is_file():
        raise InputError("no such sweep file (nor a built-in name: zigrid scenarios lists them)", file=path)
    where: Path | str = str(out) if is_url(str(out)) else Path(out)
    log = (lambda msg: print(msg, file=sys.stderr)) if progress else (lambda msg: None)
    rows = SW.run_sweep(path, where, workers, force, None, log)
    return _frame(SW._summary_columns(rows))


def load_sweep(folder: str | os.PathLike) -> pd.DataFrame:
    """A sweep's summary (its ``summary.parquet``, or that file given itself) as a
    DataFrame: one row per case, columns ``case``, ``axis_<name>``, ``status``,
    ``survived``, ``verdict``, ``reason``, the system's and each unit's and bus's
    headline metrics (docs/sweeps.md); :func:`load_run` of ``folder / case``
    gives a case's own results."""
    from zigrid_cli.io import results as R

    folder = Path(folder)
    src = folder / "summary.parquet" if folder.is_dir() else folder
    if not src.is_file():
        raise InputError("no summary.parquet here (not a sweep folder)", file=folder)
    try:
        cols, _ = R.read_parquet(src)
    except Exception as exc:  # pyarrow's errors: not a Parquet file
        raise InputError(f"not a readable summary Parquet: {exc}", file=src) from None
    if "case" not in cols:
        raise InputError("not a sweep summary (no 'case' column)", file=src)
    return _frame(cols)
