"""The plot worker of ``zigrid run`` (report/plot_worker.py): forked before the run,
it draws the figures it is sent, reports a failure so that the caller can draw them,
and writes nothing when it is closed without data.

Each case runs in a fresh process of its own thread only (``fresh``): the worker
does not fork where another Python thread runs (report/forking.py), as in a
pytest-xdist worker."""

from __future__ import annotations

import multiprocessing
import os
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
import pytest

from zigrid_cli.report.plot_worker import PlotWorker

pytestmark = pytest.mark.skipif(not hasattr(os, "fork"), reason="no os.fork")


@pytest.fixture(scope="module")
def fresh():
    """Run a case of this module in a spawned process (one thread: the worker forks)."""
    with ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn")) as ex:
        yield lambda case, tmp_path: ex.submit(case, Path(tmp_path)).result()


def _cols():
    t = np.linspace(0.0, 1.0, 101)
    cols = {"time_s": t, "system_freq_hz": 60 - 0.1 * t}
    for u, b in (("G1", 1), ("G2", 2)):
        cols |= {f"{u}_freq_hz": 60 - 0.1 * t, f"bus{b}_v_kv": 16.5 + 0 * t, f"{u}_p_mw": 100 + t, f"{u}_q_mvar": 10 + t}
    for b in (1, 2):
        cols[f"bus{b}_v_pu"] = 1.0 + 0 * t
    return cols


def test_draws_every_figure(fresh, tmp_path):
    fresh(_draws_every_figure, tmp_path)


def _draws_every_figure(tmp_path):
    w = PlotWorker()
    assert w.ok
    w.submit(_cols(), ["G1", "G2"], {"G1": 1, "G2": 2}, [1, 2], "t", tmp_path / "plots")
    assert w.wait()
    names = sorted(p.name for p in (tmp_path / "plots").iterdir())
    assert names == ["bus_voltages.png", "frequencies.png", "unit_G1.png", "unit_G2.png"]
    for n in names:
        assert (tmp_path / "plots" / n).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_layout_then_data(fresh, tmp_path):
    fresh(_layout_then_data, tmp_path)


def _layout_then_data(tmp_path):
    """The layout message first (the worker prebuilds), then the data: the same files
    as without it."""
    w = PlotWorker()
    w.layout(["G1", "G2"], {"G1": 1, "G2": 2}, [1, 2], "t")
    w.submit(_cols(), ["G1", "G2"], {"G1": 1, "G2": 2}, [1, 2], "t", tmp_path / "a")
    assert w.wait()
    w = PlotWorker()
    w.submit(_cols(), ["G1", "G2"], {"G1": 1, "G2": 2}, [1, 2], "t", tmp_path / "b")
    assert w.wait()
    names = sorted(p.name for p in (tmp_path / "b").iterdir())
    assert sorted(p.name for p in (tmp_path / "a").iterdir()) == names and len(names) == 4
    for n in names:
        assert (tmp_path / "a" / n).read_bytes() == (tmp_path / "b" / n).read_bytes(), n


def test_failure_is_reported(fresh, tmp_path):
    fresh(_failure_is_reported, tmp_path)


def _failure_is_reported(tmp_path):
    w = PlotWorker()
    cols = _cols()
    del cols["G2_p_mw"]  # unit G2's figure cannot be drawn
    w.submit(cols, ["G1", "G2"], {"G1": 1, "G2": 2}, [1, 2], "t", tmp_path / "plots")
    assert not w.wait()


def test_failure_after_layout_is_reported(fresh, tmp_path):
    fresh(_failure_after_layout_is_reported, tmp_path)


def _failure_after_layout_is_reported(tmp_path):
    """With a layout the worker and a second process draw a part each: a figure of
    either part that cannot be drawn is reported."""
    for missing in ("G1_p_mw", "G2_p_mw", "system_freq_hz"):
        w = PlotWorker()
        w.layout(["G1", "G2"], {"G1": 1, "G2": 2}, [1, 2], "t")
        cols = _cols()
        del cols[missing]
        w.submit(cols, ["G1", "G2"], {"G1": 1, "G2": 2}, [1, 2], "t", tmp_path / missing)
        assert not w.wait(), missing


def test_closed_without_data_writes_nothing(fresh, tmp_path):
    fresh(_closed_without_data_writes_nothing, tmp_path)


def _closed_without_data_writes_nothing(tmp_path):
    w = PlotWorker()
    w.close()
    assert not (tmp_path / "plots").exists()
    assert not w.wait()  # already reaped
    w = PlotWorker()
    w.layout(["G1", "G2"], {"G1": 1, "G2": 2}, [1, 2], "t")
    w.close()
    assert not (tmp_path / "plots").exists()
