"""Draw a run's figures in a process forked before the run, so that importing
matplotlib (a third of a short ``zigrid run``'s wall time) happens while the run
computes instead of after it.

``PlotWorker()`` forks at once. The child ignores Ctrl-C (the parent decides what an
interrupted run writes), imports matplotlib, renders one small figure to load the
fonts, and waits on a pipe. ``layout(...)`` (optional, as soon as the scenario is
read) sends the units, buses and title: the child builds and draws those figures
once with placeholder data (``plots.prebuild``), so that the real ones reuse them
(about a third less time per figure, the same bytes) while the run computes.
``submit(...)`` sends the figures' data (pickled arrays); the child draws them
with :func:`zigrid_cli.report.plots.draw` in two processes (it forks once more: the grandchild inherits the imported matplotlib)
and exits with 0 when every file is written. ``wait()`` says whether it did; the
caller draws the figures itself when it did not. ``close()`` without a submit
sends nothing: the child reads end-of-file and exits, writing nothing. Each figure
is written under a temporary name and renamed (plots._save), so a figure is either
absent or whole. Where ``os.fork`` is missing or fails, ``ok`` is False and the
caller draws as before.
"""

from __future__ import annotations

import os
import pickle
import signal
from typing import Any


class PlotWorker:
    def __init__(self) -> None:
        self.pid = 0
        self._w: int | None = None
        self._sender = None
        if not hasattr(os, "fork"):
            return
        r, w = os.pipe()
        try:
            pid = os.fork()
        except OSError:
            os.close(r)
            os.close(w)
            return
        if pid == 0:  # the child: never returns
            os.close(w)
            code = 1
            try:
                signal.signal(signal.SIGINT, signal.SIG_IGN)
                code = _serve(r)
            except BaseException:  # noqa: BLE001 - the parent draws what is missing
                code = 1
            os._exit(code)
        os.close(r)
        self.pid, self._w = pid, w

    @property
    def ok(self) -> bool:
        return self.pid > 0

    def _send(self, data: bytes, last: bool) -> None:
        """One pickled message down the pipe (the child reads them one by one);
        ``last``: then close it."""
        if self._w is None:
            return
        data = memoryview(data)
        try:
            while data:
                data = data[os.write(self._w, data):]
        except OSError:  # the child is gone: wait() says so
            pass
        if last:
            os.close(self._w)
            self._w = None

    def layout(self, *args: Any) -> None:
        """Send the arguments of :func:`plots.prebuild` to the child: the figures to
        expect (a wrong guess costs nothing but the reuse)."""
        self._send(_pickled(("layout", args, {})), last=False)

    def submit(self, *args: Any, **kw: Any) -> None:
        """Send the arguments of :func:`plots.draw` (not ``jobs``) to the child:
        pickled here (a copy, whatever the caller does with its arrays next), written
        from a thread (the child may still be prebuilding, and the pipe holds 64 kB:
        a write here would hold the caller's files up until the child reads)."""
        import threading

        if self._w is None:
            return
        data = _pickled(("draw", args, kw))
        self._sender = threading.Thread(target=self._send, args=(data, True), daemon=True)
        self._sender.start()

    def _join(self) -> None:
        if self._sender is not None:
            self._sender.join()
            self._sender = None

    def close(self) -> None:
        """No figures after all (the run failed before its outputs)."""
        self._join()
        if self._w is not None:
            os.close(self._w)
            self._w = None
        self.wait()

    def wait(self) -> bool:
        """True when the child drew and wrote every figure."""
        if self.pid <= 0:
            return False
        self._join()
        if self._w is not None:
            os.close(self._w)
            self._w = None
        try:
            _, status = os.waitpid(self.pid, 0)
        except ChildProcessError:
            status = 1
        self.pid = -1
        return status == 0


def _pickled(msg: tuple) -> bytes:
    return pickle.dumps(msg, protocol=pickle.HIGHEST_PROTOCOL)


def _serve(r: int) -> int:
    from zigrid_cli.report import plots

    plots.warm_up()
    with os.fdopen(r, "rb") as f:
        while True:
            try:
                kind, args, kw = pickle.load(f)
            except EOFError:  # closed without a submit
                return 0
            if kind == "layout":
                plots.prebuild(*args)
            else:
                plots.draw(*args, **kw, jobs=2)
                return 0
