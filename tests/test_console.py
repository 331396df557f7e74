"""zigrid_cli/console.py: the console script forks the plot worker first only for a
``zigrid run`` that draws figures, and a run whose command line is wrong still exits
with 2 and one line, the early worker ended (its output pipe closed: ``run`` returns)."""

from __future__ import annotations

import os
import subprocess

import pytest

from tests.test_cli import ZIGRID
from zigrid_cli.console import _draws_figures


def test_which_command_lines_fork_early():
    many = (os.cpu_count() or 1) > 1 and hasattr(os, "fork")
    assert _draws_figures(["run", "s.yaml", "--out", "x"]) is many
    for argv in (["run", "s.yaml", "--no-plots"], ["run", "--help"], ["run", "-h"], ["sweep", "s.yaml"],
                 ["validate", "s.yaml"], []):
        assert not _draws_figures(argv), argv


def test_usage_error_after_an_early_fork(tmp_path):
    r = subprocess.run([ZIGRID, "run", "paper/sg3-loadstep", "--no-such-option", "--out", str(tmp_path / "o")],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 2
    assert "--no-such-option" in r.stderr
    assert not (tmp_path / "o").exists()


EARLY = r"""
import os
from zigrid_cli.report import plot_worker
plot_worker.start_early()
w = plot_worker._EARLY
assert w is not None and w.ok
plot_worker.discard_early()
assert plot_worker.take_early() is None
print(w.status)
"""


@pytest.mark.skipif(not hasattr(os, "fork"), reason="no os.fork")
def test_an_untaken_early_worker_is_ended():
    """No run took the early worker: it is ended by SIGTERM (exit 1 through the
    exception its handler raises, so matplotlib's font-cache lock is released; or the
    signal itself, when it comes before the handler is set, with nothing begun), not
    left to finish its imports and then exit 0 at end-of-file. In a fresh process, as
    the console script forks it (a test process may have SIGTERM ignored by then)."""
    import sys

    r = subprocess.run([sys.executable, "-c", EARLY], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    st = int(r.stdout.strip())
    assert (os.WIFEXITED(st) and os.WEXITSTATUS(st) == 1) or (os.WIFSIGNALED(st) and os.WTERMSIG(st) == 15), st
