"""Figures in the style of the paper's: frequencies; per unit V, P, Q; bus voltages.

Drawn with matplotlib's object interface (``Figure`` on an Agg canvas), not
``pyplot``: no figure manager and no backend selection, so drawing works the same in
a sweep's worker processes, on a Dask worker and in a program that uses pyplot
itself. Each file is written under a temporary name and renamed
(:func:`zigrid_cli.io.results._atomic`): a figure is whole or absent. The same data
give the same PNG bytes.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from zigrid_cli.io.results import _atomic

#: dots per inch of the PNG files
DPI = 110


def subplots(nrows: int = 1, ncols: int = 1, **kw):
    """``pyplot.subplots`` without pyplot: a Figure on an Agg canvas and its axes."""
    fig_kw = {k: kw.pop(k) for k in ("figsize",) if k in kw}
    fig = Figure(**fig_kw)
    FigureCanvasAgg(fig)
    return fig, fig.subplots(nrows, ncols, **kw)


def save(fig: Figure, path: Path) -> None:
    """``fig`` as a PNG file at :data:`DPI`, written atomically."""
    _atomic(path, lambda tmp: fig.savefig(tmp, format="png", dpi=DPI))


def draw(cols: dict[str, np.ndarray], unit_names: list[str], unit_buses: dict[str, int], buses: list[int],
         title: str, out: Path) -> list[Path]:
    """The run's figures into ``out``: frequencies, one per unit (its bus voltage, P,
    Q), bus voltages. Returns their paths."""
    out.mkdir(parents=True, exist_ok=True)
    t = cols["time_s"]
    figures = [(out / "frequencies.png", lambda: _frequencies(t, cols, unit_names, title))]
    figures += [(out / f"unit_{u}.png", lambda u=u: _unit(t, cols, u, unit_buses[u], title)) for u in unit_names]
    figures.append((out / "bus_voltages.png", lambda: _bus_voltages(t, cols, buses, title)))
    for path, make in figures:
        save(make(), path)
    return [p for p, _ in figures]


def envelope(t: np.ndarray, y: np.ndarray, bins: int) -> tuple[np.ndarray, np.ndarray]:
    """The points of ``(t, y)`` a line plot ``bins`` pixels wide can show: the M4
    aggregation (Jugel et al., "M4: A Visualization-Oriented Time Series Data
    Aggregation", PVLDB 7(10), 2014). The samples are cut into ``bins`` runs of
    equal length (the last few left whole) and each run keeps its first, last,
    smallest and largest sample, in their order. Where a run is no wider than a
    pixel column the line drawn through them covers the same pixels as the line
    through every sample (the extremes of each column, and the segments joining
    columns, which join neighbouring samples, are the originals), so the figure
    shows the nadir and every peak as drawn from all the data. A 10 s run at 2 kHz
    draws 3 500 points per line instead of 20 001. Series with NaN or inf (a
    diverged run) and short ones are returned whole. The samples are taken to be
    evenly spaced in time (the output rate), so that runs of equal length are equally
    wide."""
    n = len(t)
    if n <= 4 * bins or not np.isfinite(y).all():
        return t, y
    k = n // bins
    m = k * bins
    runs = y[:m].reshape(bins, k)
    first = np.arange(0, m, k)
    lo = first + runs.argmin(axis=1)
    hi = first + runs.argmax(axis=1)
    # per run first <= min(lo, hi) <= max(lo, hi) <= last: in time order run after run,
    # so a sample kept twice is kept twice in a row (no sort needed to drop it)
    keep = np.empty((bins, 4), np.int64)
    keep[:, 0] = first
    keep[:, 1] = np.minimum(lo, hi)
    keep[:, 2] = np.maximum(lo, hi)
    keep[:, 3] = first + k - 1
    keep = np.concatenate((keep.ravel(), np.arange(m, n)))
    keep = keep[np.concatenate(([True], keep[1:] != keep[:-1]))]
    return t[keep], y[keep]


#: Figures drawn before in this process, by their layout (the panels, each line's
#: style and label): a figure of the same layout gets the new data and texts
#: (``Line2D.set_data``, ``Axes.relim``, ``autoscale_view``, ``set_title``) instead of
#: being built again, which skips building the axes, ticks, lines and legend. A unit's
#: figure reuses the previous unit's, and a sweep's worker draws the same few layouts
#: case after case: the 60 figures of 12 cases of the 9-bus took 0.63 of the CPU time
#: without it (a whole process, imports included: 7.4 s against 11.0 s, paired
#: medians), 0.3 s less per case of ``zigrid sweep --plots``. The PNG is the same byte
#: for byte as a new figure's (tests/report/test_plots.py).
_FIGURES: dict[tuple, Figure] = {}
_MAX_FIGURES = 16


def _panels_figure(figsize: tuple[float, float], t: np.ndarray, panels: list[dict], sharex: bool = False,
                   right: float | None = None) -> Figure:
    """A figure of stacked panels; each panel ``{"lines": [(y, style)], "title",
    "xlabel", "ylabel", "legend": legend keywords or None}``, the lines against ``t``;
    ``right``: the axes' right edge (a fraction of the width), room for a legend beside
    them. A figure of the same layout drawn before is reused (:data:`_FIGURES`)."""
    key = (figsize, sharex, right, tuple(
        (tuple(tuple(sorted(kw.items())) for _, kw in p["lines"]), tuple(sorted((p.get("legend") or {}).items())))
        for p in panels))
    bins = int(figsize[0] * DPI)  # the figure's width in pixels: no run wider than a pixel column
    fig = _FIGURES.get(key)
    if fig is None:
        fig, axs = subplots(len(panels), 1, figsize=figsize, sharex=sharex, squeeze=False)
        if right is not None:
            fig.subplots_adjust(right=right)
        for ax, p in zip(axs[:, 0], panels):
            for y, kw in p["lines"]:
                ax.plot(*envelope(t, y, bins), **kw)
            ax.grid(alpha=0.3)
            if p.get("legend") is not None:
                ax.legend(**p["legend"])
        if len(_FIGURES) >= _MAX_FIGURES:
            _FIGURES.pop(next(iter(_FIGURES)))
        _FIGURES[key] = fig
    else:
        for ax, p in zip(fig.axes, panels):
            for line, (y, _) in zip(ax.lines, p["lines"], strict=True):
                line.set_data(*envelope(t, y, bins))
            ax.relim()
            ax.autoscale_view()
    for ax, p in zip(fig.axes, panels):
        ax.set_title(p.get("title", ""))
        ax.set_xlabel(p.get("xlabel", ""))
        ax.set_ylabel(p.get("ylabel", ""))
    return fig


#: up to this many lines, each is named in the legend; beyond it (the 39- and 140-bus
#: grids) the extreme ones are drawn in colour and named, the rest in grey under one
#: entry: a legend of 39 names covered half the axes, one of 140 more than all of it
MAX_NAMED = 10


def _extremes(series: dict[str, np.ndarray], lowest: int, highest: int) -> list[str]:
    """The names of the ``lowest`` series with the lowest minimum, then of the
    ``highest`` with the highest maximum (not already chosen); NaN samples ignored."""
    lo = {k: np.nanmin(y) if np.isfinite(y).any() else np.inf for k, y in series.items()}
    hi = {k: np.nanmax(y) if np.isfinite(y).any() else -np.inf for k, y in series.items()}
    out = sorted(series, key=lambda k: lo[k])[:lowest]
    return out + [k for k in sorted(series, key=lambda k: -hi[k]) if k not in out][:highest]


def _named_lines(series: dict[str, np.ndarray], named: list[str], what: str) -> list[tuple]:
    """Every series: those in ``named`` in colour and named, in that order; the rest
    in thin grey under one legend entry, drawn first (underneath)."""
    others = [k for k in series if k not in named]
    lines = [(series[k], {"color": "0.72", "lw": 0.7, "label": f"{len(others)} other {what}" if j == 0 else "_"})
             for j, k in enumerate(others)]
    return lines + [(series[k], {"color": f"C{j}", "label": k}) for j, k in enumerate(named)]


def _frequencies(t, cols, unit_names, title):
    if len(unit_names) <= MAX_NAMED:
        lines = [(cols[f"{u}_freq_hz"], {"label": u}) for u in unit_names]
    else:  # the six deepest dips named, deepest first
        series = {u: cols[f"{u}_freq_hz"] for u in unit_names}
        lines = _named_lines(series, _extremes(series, 6, 0), "units")
    isl = sorted((c for c in cols if c.startswith("island") and c.endswith("_freq_hz")), key=lambda c: int(c[6:-8]))
    if isl:
        # a split grid: each island's COI, not one figure across islands that run apart
        lines += [(cols[c], {"ls": "--", "lw": 1.2, "color": ("k", "0.3", "0.5")[k % 3], "label": f"island {c[6:-8]} (COI)"})
                  for k, c in enumerate(isl)]
    else:
        lines.append((cols["system_freq_hz"], {"ls": "--", "color": "k", "lw": 1, "label": "system (COI)"}))
    # legend at "best" (where it hides the fewest points): its search looks at every
    # point drawn, at most four per pixel column since the envelope (no measurable cost)
    return _panels_figure((8, 4.5), t, [{"lines": lines, "xlabel": "time (s)", "ylabel": "frequency (Hz)",
                                         "title": f"{title}: unit frequencies", "legend": {"loc": "best"}}])


def _unit(t, cols, u, b, title):
    return _panels_figure((8, 7), t, [
        {"lines": [(cols[f"bus{b}_v_kv"], {})], "ylabel": f"bus {b} V (kV, LL RMS)", "title": f"{title}: unit {u}"},
        {"lines": [(cols[f"{u}_p_mw"], {"color": "C1"})], "ylabel": "P (MW)"},
        {"lines": [(cols[f"{u}_q_mvar"], {"color": "C2"})], "ylabel": "Q (Mvar)", "xlabel": "time (s)"},
    ], sharex=True)


def _bus_voltages(t, cols, buses, title):
    if len(buses) <= MAX_NAMED:
        lines = [(cols[f"bus{b}_v_pu"], {"label": f"bus {b}"}) for b in buses]
    else:  # the four lowest (lowest first) and the two highest named
        series = {f"bus {b}": cols[f"bus{b}_v_pu"] for b in buses}
        lines = _named_lines(series, _extremes(series, 4, 2), "buses")
    # the legend beside the axes: inside, every corner held a trace
    return _panels_figure((9.4, 4.5), t, [{"lines": lines, "xlabel": "time (s)",
                                           "ylabel": "voltage (pu, positive sequence RMS)",
                                           "title": f"{title}: bus voltages",
                                           "legend": {"loc": "upper left", "bbox_to_anchor": (1.01, 1.0),
                                                      "fontsize": 8, "frameon": False}}], right=0.82)


def overlay(series: dict[str, tuple[np.ndarray, np.ndarray]], column: str, unit: str, title: str, path: Path) -> Path:
    """One figure: ``column`` of every case against time, labelled with the whole
    case names (a legend beside the axes, in columns when there are many cases).
    Colours cycle with line styles so that up to 40 cases stay distinguishable."""
    path.parent.mkdir(parents=True, exist_ok=True)
    n = len(series)
    ncol = max(1, -(-n // 24))  # at most 24 names per legend column
    fig, ax = subplots(figsize=(8 + 2.8 * ncol, 4.5 + 0.06 * min(n, 24)))
    styles = ("-", "--", ":", "-.")
    bins = int((8 + 2.8 * ncol) * DPI)
    for k, (case, (t, y)) in enumerate(series.items()):
        ax.plot(*envelope(t, y, bins), lw=1, color=f"C{k % 10}", ls=styles[(k // 10) % 4], label=case)
    ax.set(xlabel="time (s)", ylabel=f"{column} ({unit})" if unit else column, title=f"{title}: {column}, {n} cases")
    ax.grid(alpha=0.3)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7, ncol=ncol, frameon=False)
    fig.tight_layout()
    save(fig, path)
    return path


def overlay_sweep(sweep_dir: Path, column: str, warn=lambda msg: None) -> Path:
    """``zigrid plot SWEEP --overlay COLUMN``: ``column`` of each case's
    ``timeseries.parquet`` (the cases in the order of ``summary.parquet``) in one
    figure, written to ``SWEEP/plots/overlay_<COLUMN>.png``. Cases without the
    column or without results are named in a warning and left out; a column no
    case has is an InputError with the closest names."""
    import json
    import re

    import pyarrow.parquet as pq

    from zigrid_cli.errors import InputError
    from zigrid_cli.report.timeseries import column_unit
    from zigrid_cli.schema.load import _did_you_mean

    summary = sweep_dir / "summary.parquet"
    if not summary.exists():
        raise InputError("no summary.parquet here (--overlay needs a sweep folder)", file=sweep_dir, field="--overlay")
    try:
        cases = [str(c) for c in pq.read_table(summary, columns=["case"]).column("case").to_pylist()]
    except (OSError, ValueError, KeyError) as exc:  # pyarrow's errors derive from these
        raise InputError(f"not a readable sweep summary: {exc}", file=summary) from None
    files = {c: sweep_dir / c / "timeseries.parquet" for c in cases}
    missing = [c for c, f in files.items() if not f.exists()]
    files = {c: f for c, f in files.items() if f.exists()}
    if not files:
        raise InputError("no case of this sweep has a timeseries.parquet", file=sweep_dir)
    names = {c: pq.read_schema(f).names for c, f in files.items()}
    known = {n for ns in names.values() for n in ns} - {"time_s"}
    if column not in known:
        raise InputError(f"no column {column!r} in the cases' timeseries.parquet" + _did_you_mean(column, known),
                         file=sweep_dir, field="--overlay")
    lacking = [c for c in files if column not in names[c]]
    if missing or lacking:
        warn(f"left out: {', '.join(missing + lacking)} ({'no results' if missing else ''}"
             f"{'; ' if missing and lacking else ''}{'no ' + column if lacking else ''})")
    series = {}
    unit = column_unit(column)
    for c, f in files.items():
        if column in names[c]:
            t = pq.read_table(f, columns=["time_s", column])
            series[c] = (t.column("time_s").to_numpy(), t.column(column).to_numpy())
            meta = (t.schema.metadata or {}).get(b"zigrid.units")
            if meta:
                unit = json.loads(meta).get(column, unit)
    safe = re.sub(r"[^A-Za-z0-9_.-]", "_", column)
    return overlay(series, column, unit, sweep_dir.name, sweep_dir / "plots" / f"overlay_{safe}.png")
