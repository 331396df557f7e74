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


ROOT = Path(__file__).resolve().parents[2]


def test_the_guessed_layout_is_the_runs():
    """The layout the worker reads from a scenario and its grid file is the one the
    run sends once it has resolved the scenario, for every shipped scenario on a
    grid YAML (the others are not guessed)."""
    from zigrid_cli.api import _layout
    from zigrid_cli.errors import ZigridError
    from zigrid_cli.report.plot_worker import guess_layout
    from zigrid_cli.schema.load import load_scenario

    guessed = 0
    for path in sorted((ROOT / "scenarios").rglob("*.yaml")):
        try:
            rs = load_scenario(path)
        except ZigridError:  # a sweep file, not a scenario
            continue
        g = guess_layout(str(path))
        assert g is None or g == _layout(rs), path
        guessed += g is not None
        if "paper" in path.parts:
            assert g is not None, path
    assert guessed > 30


def test_the_scenario_is_found_among_the_options():
    from zigrid_cli.report.plot_worker import _scenario_argument

    assert _scenario_argument(["--t-end", "1.5", "paper/sg3-loadstep", "--out", "x"]) == "paper/sg3-loadstep"
    assert _scenario_argument(["--t-end", "1.5", "no-such-scenario"]) is None


def test_a_wrong_guess_draws_the_same_figures(fresh, tmp_path):
    fresh(_a_wrong_guess_draws_the_same_figures, tmp_path)


def _a_wrong_guess_draws_the_same_figures(tmp_path):
    """A worker that guessed another layout (the 9-bus's three units, from a paper
    scenario), then is told this one, and one that guessed it (from a scenario on a
    grid of these two units): the same files as a worker told it alone."""
    from zigrid_cli.report.plot_worker import guess_layout

    (tmp_path / "grid.yaml").write_text("buses: [{id: 1}, {id: 2}]\nunits: [{name: G1, bus: 1}, {name: G2, bus: 2}]\n")
    (tmp_path / "two.yaml").write_text("name: t\ngrid: grid.yaml\n")
    right = [str(tmp_path / "two.yaml")]
    assert guess_layout(right[0]) == (["G1", "G2"], {"G1": 1, "G2": 2}, [1, 2], "t")
    for name, args in (("a", [str(ROOT / "scenarios" / "paper" / "3ibr-loadstep.yaml")]), ("c", right), ("b", None)):
        w = PlotWorker(args)
        w.layout(["G1", "G2"], {"G1": 1, "G2": 2}, [1, 2], "t")
        w.submit(_cols(), ["G1", "G2"], {"G1": 1, "G2": 2}, [1, 2], "t", tmp_path / name)
        assert w.wait()
    names = sorted(p.name for p in (tmp_path / "b").iterdir())
    assert len(names) == 4
    for other in ("a", "c"):
        assert sorted(p.name for p in (tmp_path / other).iterdir()) == names
        for n in names:
            assert (tmp_path / other / n).read_bytes() == (tmp_path / "b" / n).read_bytes(), (other, n)
