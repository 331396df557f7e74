"""No figure drawer is forked while another Python thread runs (report/forking.py):
a lock that thread holds would stay held in the child for good."""

from __future__ import annotations

import multiprocessing
import os
import threading
from concurrent.futures import ProcessPoolExecutor

import pytest

from zigrid_cli.report import plots
from zigrid_cli.report.forking import fork_is_safe
from zigrid_cli.report.plot_worker import PlotWorker
from tests.report.test_plot_worker import _cols

pytestmark = pytest.mark.skipif(not hasattr(os, "fork"), reason="no os.fork")


@pytest.fixture
def other_thread():
    stop = threading.Event()
    t = threading.Thread(target=stop.wait, daemon=True)
    t.start()
    yield
    stop.set()
    t.join()


def test_no_fork_beside_another_python_thread(other_thread, tmp_path, monkeypatch):
    def no_fork():
        raise AssertionError("forked beside another Python thread")

    monkeypatch.setattr(os, "fork", no_fork)
    assert not fork_is_safe()
    assert not PlotWorker().ok  # the caller draws
    files = plots.draw(_cols(), ["G1", "G2"], {"G1": 1, "G2": 2}, [1, 2], "t", tmp_path, jobs=2)
    assert sorted(p.name for p in files) == sorted(p.name for p in tmp_path.glob("*.png"))
    assert len(files) == 4  # all drawn here


def test_a_process_of_one_thread_forks():
    with ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn")) as ex:
        assert ex.submit(fork_is_safe).result()
