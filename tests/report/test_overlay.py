"""``zigrid plot SWEEP`` (every case's figures, or with ``--overlay COLUMN`` one
column of every case in one figure) and the sweep's bar charts.

A tiny real sweep (three cases of a load step that differ in G1's inertia, one of
them then stripped of its results, as a failed case) is overlaid; the figure's lines are compared
with each case's ``timeseries.parquet`` and its legend with the whole case names
from ``summary.parquet``.
"""

from __future__ import annotations

import copy

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pyarrow.parquet as pq  # noqa: E402
import pytest  # noqa: E402

from tests.scenario_helpers import LOADSTEP, write, zigrid  # noqa: E402

CASES = ["ov-3sg-h24", "ov-3sg-h10"]


@pytest.fixture(scope="module")
def sweep_dir(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("overlay")
    base = copy.deepcopy(LOADSTEP)
    base["simulation"]["t_end"] = 0.8
    write(tmp, base, "base.yaml")
    sweep = {"name": "ov", "base": "base.yaml", "axes": {
        "mix": {"3sg": {"units": {"G1": {"kind": "sg"}}}},
        "h": {"h24": {}, "h10": {"units": {"G1": {"params": {"h_s": 10.0}}}},
              "h5": {"units": {"G1": {"params": {"h_s": 5.0}}}}},
    }}
    r = zigrid("sweep", write(tmp, sweep, "sweep.yaml"), "--out", tmp / "out", "--workers", "1", "-q")
    assert r.returncode == 0, r.stderr
    # a case that left no results (as a failed case does)
    (tmp / "out" / "ov-3sg-h5" / "timeseries.parquet").unlink()
    return tmp / "out"


def test_overlay_writes_one_figure_with_every_case(sweep_dir, monkeypatch):
    r = zigrid("plot", sweep_dir, "--overlay", "system_freq_hz")
    assert r.returncode == 0, r.stderr
    png = sweep_dir / "plots" / "overlay_system_freq_hz.png"
    assert r.stdout.strip() == str(png) and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # the case without results: named in a warning, left out
    assert "left out: ov-3sg-h5 (no results)" in r.stderr

    # the figure's content, drawn again in this process and caught before saving
    from zigrid_cli.report import plots

    figs = []
    monkeypatch.setattr(plots, "save", lambda fig, path: figs.append(fig))
    plots.overlay_sweep(sweep_dir, "G1_p_mw")
    ax = figs[0].axes[0]
    assert [t.get_text() for t in ax.get_legend().get_texts()] == CASES  # whole names, summary order
    for line, case in zip(ax.get_lines(), CASES):
        ts = pq.read_table(sweep_dir / case / "timeseries.parquet").to_pydict()
        assert np.array_equal(line.get_xdata(), ts["time_s"]) and np.array_equal(line.get_ydata(), ts["G1_p_mw"])
    assert ax.get_ylabel() == "G1_p_mw (MW)"
    plt.close("all")


def test_overlay_unknown_column_names_close_matches(sweep_dir):
    r = zigrid("plot", sweep_dir, "--overlay", "system_freq")
    assert r.returncode == 2 and r.stdout == ""
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "--overlay: no column 'system_freq'" in lines[0] and "did you mean system_freq_hz" in lines[0]


def test_overlay_needs_a_sweep_and_plot_of_a_run_still_works(sweep_dir):
    case = sweep_dir / CASES[0]
    r = zigrid("plot", case, "--overlay", "system_freq_hz")
    assert r.returncode == 2 and "no summary.parquet here" in r.stderr
    r = zigrid("plot", case)
    assert r.returncode == 0, r.stderr
    assert str(case / "plots" / "frequencies.png") in r.stdout.split()


def test_plot_of_a_sweep_draws_every_case(sweep_dir):
    """``zigrid plot SWEEP``: the figures of every case with results (a sweep draws
    none per case without --plots), each the bytes ``zigrid plot CASE`` draws; the
    case without results named in a warning."""
    assert not (sweep_dir / CASES[1] / "plots").exists()
    r = zigrid("plot", sweep_dir)
    assert r.returncode == 0, r.stderr
    names = ["frequencies.png", "unit_G1.png", "unit_G2.png", "unit_G3.png", "bus_voltages.png"]
    assert r.stdout.split() == [str(sweep_dir / c / "plots" / n) for c in CASES for n in names]
    assert "left out (no results): ov-3sg-h5" in r.stderr
    assert not (sweep_dir / "ov-3sg-h5" / "plots").exists()
    drawn = {n: (sweep_dir / CASES[1] / "plots" / n).read_bytes() for n in names}
    r = zigrid("plot", sweep_dir / CASES[1])
    assert r.returncode == 0, r.stderr
    assert {n: (sweep_dir / CASES[1] / "plots" / n).read_bytes() for n in names} == drawn


def test_bar_charts_keep_whole_case_names(tmp_path, monkeypatch):
    from zigrid_cli.sweep import plot_summary

    names = [f"matrix-{m}-{e}" for m in ("3sg", "1ibr2sg-switching", "3ibr-cascaded") for e in ("loadstep", "fault300ms")]
    rows = [{"case": n, "survived": k % 2 == 0, "system_freq_nadir_hz": 59.0 + 0.1 * k,
             "system_rocof_max_hz_s": 0.5 + 0.1 * k} for k, n in enumerate(names)]
    labels, sizes = [], []
    from zigrid_cli.report import plots

    real_save = plots.save

    def catch(fig, path):
        ax = fig.axes[0]
        labels.append([t.get_text() for t in ax.get_yticklabels()])
        sizes.append(tuple(fig.get_size_inches()))
        return real_save(fig, path)

    monkeypatch.setattr(plots, "save", catch)
    plot_summary(tmp_path, rows, ["mix", "event"])
    assert labels == [names, names]
    assert (tmp_path / "plots" / "system_freq_nadir_hz.png").exists()
    # more cases, a taller figure (each name keeps its line)
    plot_summary(tmp_path, rows * 4, ["mix", "event"])
    assert sizes[2][1] > sizes[0][1] + 0.25 * 17
