"""Draw a run's figures in a process forked before the run, so that importing
matplotlib (a third of a short ``zigrid run``'s wall time) happens while the run
computes instead of after it.

``PlotWorker()`` forks at once; the console script forks it before anything else is
imported (``start_early``, for a ``zigrid run`` that draws figures), and ``zigrid
run`` takes that one (``take_early``). The child ignores Ctrl-C (the parent decides what an
interrupted run writes), imports matplotlib, renders one small figure to load the
fonts, and waits on a pipe. ``layout(...)`` (optional, as soon as the scenario is
read) sends the units, buses and title: the child builds and lays out those figures
once with placeholder data (``plots.prebuild``), so that the real ones reuse them
(about a third less time per figure, the same bytes) while the run computes. Given
the scenario's name or path, the child does not wait for that message: it reads the
layout from the scenario and its grid file itself (``guess_layout``) and prebuilds at
once, and the message then only corrects a wrong guess. Why: the parent reads the
scenario only after importing numba and the models (0.75 s into a cached run), the
child is ready at 0.65 s, and its prebuild then ran while the data arrived, holding
the first figure up by 0.1 s.
``submit(...)`` sends the figures' data (pickled arrays); the child draws them
with :func:`zigrid_cli.report.plots.draw` in two processes (it forks once more: the
grandchild inherits the imported matplotlib; after a ``layout`` message it forks at
once, and the two prebuild and draw a part each, see ``plots.parts``) and exits with
0 when every file is written. ``wait()`` says whether it did; the
caller draws the figures itself when it did not. ``close()`` without a submit
writes nothing: before a layout it ends the child at once with SIGTERM (it may still
be importing matplotlib; the signal unwinds it as an exception, so that matplotlib's
font-cache lock is released), after one it closes the pipe and the child, at end-of-file,
ends its second drawer and exits. Each figure
is written under a temporary name and renamed (plots._save), so a figure is either
absent or whole. Where ``os.fork`` is missing or fails, or another Python thread runs
(a fork could copy a lock it holds: ``forking.py``), ``ok`` is False and the caller
draws as before.
"""

from __future__ import annotations

import os
import pickle
import signal
from pathlib import Path
from typing import Any

from zigrid_cli.report.forking import fork_is_safe


class PlotWorker:
    def __init__(self, args: list[str] | None = None) -> None:
        """Fork the worker; ``args``: the command line after ``run``, the first of them
        that names a scenario file taken for the run's, whose layout the worker
        guesses while it waits (``guess_layout``; looked for in the child, off the
        parent's path)."""
        self.pid = 0
        self._w: int | None = None
        self._laid_out = False
        #: the child's wait status once reaped (os.waitpid's)
        self.status: int | None = None
        self._sender = None
        if not fork_is_safe():  # another Python thread runs (forking.py): the caller draws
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
                # ended by close() with SIGTERM: raised as SystemExit, so that what is in
                # progress unwinds (matplotlib's font-cache lock and file, on a first run)
                signal.signal(signal.SIGTERM, _exit_on_term)
                code = _serve(r, args)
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
        _write_all(self._w, data)  # a child gone is what wait() says
        if last:
            os.close(self._w)
            self._w = None

    def layout(self, *args: Any) -> None:
        """Send the arguments of :func:`plots.prebuild` to the child: the figures to
        expect (a wrong guess costs nothing but the reuse)."""
        self._laid_out = True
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
        """No figures after all (the run failed before its outputs, or the command
        line was wrong). Before a layout the child is ended at once rather than left
        to finish its imports (up to a second on the way out of a bad-input exit);
        after one it has forked its second drawer, so it is told by end-of-file and
        ends that one before it exits (within the layout it is building)."""
        self._join()
        if self._w is not None:
            ending = self.pid > 0 and not self._laid_out
            if ending:
                try:  # before the pipe closes: the child cannot take end-of-file for its cue first
                    os.kill(self.pid, signal.SIGTERM)
                except OSError:
                    ending = False
            os.close(self._w)
            self._w = None
            if ending:
                self._reap_or_kill(2.0)
        self.wait()

    def _reap_or_kill(self, grace_s: float) -> None:
        """Reap the child if it ends within ``grace_s``; else SIGKILL it (a child stuck
        where SIGTERM's handler cannot run, e.g. on a lock a thread of a threaded parent
        held at the fork, must not hold the caller up)."""
        import time

        end = time.monotonic() + grace_s
        while time.monotonic() < end:
            try:
                pid, status = os.waitpid(self.pid, os.WNOHANG)
            except ChildProcessError:
                self.pid, self.status = -1, 1
                return
            if pid:
                self.pid, self.status = -1, status
                return
            time.sleep(0.005)
        try:
            os.kill(self.pid, signal.SIGKILL)
        except OSError:
            pass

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
        self.status = status
        return status == 0


_EARLY: PlotWorker | None = None


def start_early(args: list[str] | None = None) -> None:
    """Fork the worker now: the console script calls this first thing for a ``zigrid
    run`` with figures, so that matplotlib loads in the child while the parent imports
    numpy, typer, numba and pydantic (0.2-0.5 s earlier than forking in ``run``).
    ``args``: the command line after ``run``, where the child looks for the scenario."""
    global _EARLY
    if _EARLY is None:
        _EARLY = PlotWorker(args)


def _scenario_argument(args: list[str]) -> str | None:
    """The first argument that names an existing scenario file (a guess: an option's
    value is not one)."""
    from zigrid_cli.configs import scenario_path

    try:
        return next((a for a in args if not a.startswith("-") and scenario_path(a).is_file()), None)
    except (OSError, ValueError):
        return None


def guess_layout(scenario: str) -> tuple | None:
    """The arguments of :func:`plots.prebuild` for a run of ``scenario``, read from the
    scenario file and its grid YAML as the run will lay out its figures (api.py,
    ``_layout``): the units on (synchronous ones first, then the inverters, each in the
    grid's order), their buses, the grid's buses, the scenario's name. None where that
    takes more than reading two YAML files (a PSS/E grid, a recorded scenario's own
    data, anything unexpected): the run's layout message then comes as before."""
    from zigrid_cli.configs import grid_path, scenario_path
    from zigrid_cli.io.yaml_loader import load_yaml

    try:
        path = scenario_path(scenario)
        doc, _ = load_yaml(path)
        gp = doc.get("grid")
        if not isinstance(gp, str) or "grid_data" in doc:
            return None
        if gp.lower().endswith((".yaml", ".yml")) and not Path(gp).is_absolute():
            gp = str(path.parent / gp)
        grid, _ = load_yaml(grid_path(gp))
        if "psse" in grid:
            return None
        choice = doc.get("units") or {}
        kinds = {u["name"]: (choice.get(u["name"]) or {}).get("kind", "sg") for u in grid["units"]}
        on = [u for u in grid["units"] if kinds[u["name"]] != "off"]
        order = [u["name"] for u in on if kinds[u["name"]] == "sg"] + [u["name"] for u in on if kinds[u["name"]] == "ibr"]
        return order, {u["name"]: u["bus"] for u in on}, [b["id"] for b in grid["buses"]], doc["name"]
    except Exception:  # noqa: BLE001 - only a guess: the run's own layout follows
        return None


def take_early() -> PlotWorker | None:
    """The worker ``start_early`` forked, if any (once: the next call gets None)."""
    global _EARLY
    w, _EARLY = _EARLY, None
    return w if w is not None and w.ok else None


def discard_early() -> None:
    """End the early worker if no run took it (a usage error, ``--help``)."""
    w = take_early()
    if w is not None:
        w.close()


def _exit_on_term(signum: int, frame: Any) -> None:
    raise SystemExit(1)


def _write_all(fd: int, data: bytes) -> None:
    """All of ``data`` down the pipe ``fd``, or as much as a reader that has gone
    allowed."""
    view = memoryview(data)
    try:
        while view:
            view = view[os.write(fd, view):]
    except OSError:
        pass


def _pickled(msg: tuple) -> bytes:
    return pickle.dumps(msg, protocol=pickle.HIGHEST_PROTOCOL)


def _serve(r: int, argv: list[str] | None = None) -> int:
    from zigrid_cli.report import plots

    plots.warm_up()
    second = None  # (pid, pipe) of the second drawer, forked at the layout message
    scenario = _scenario_argument(argv or [])
    laid = guess_layout(scenario) if scenario is not None else None
    try:
        if laid is not None:
            second = _fork_second(laid, r)
            try:
                plots.prebuild(*laid, part=0 if second else None)
            except Exception:  # noqa: BLE001 - only a guess (a second drawer that failed is redrawn here)
                laid = None
        with os.fdopen(r, "rb") as f:
            while True:
                try:
                    kind, args, kw = pickle.load(f)
                except EOFError:  # closed without a submit
                    return 0
                if kind == "layout":
                    if tuple(args) == laid:  # guessed right: built already
                        continue
                    # guessed wrong (the second drawer, if forked, has built its guess:
                    # its figures are built when drawn)
                    if second is None:
                        second = _fork_second(args, r)
                    plots.prebuild(*args, part=0 if second else None)
                    laid = tuple(args)
                    continue
                if second is None:
                    plots.draw(*args, **kw, jobs=2)
                    return 0
                pid, w = second
                try:
                    _write_all(w, _pickled((args, kw)))  # its copy of the data (gone: waitpid says so)
                finally:
                    os.close(w)
                    second = pid, -1
                plots.draw(*args, **kw, part=0)
                _, status = os.waitpid(pid, 0)
                second = None
                if status != 0:  # it failed: its figures here, and any error shows
                    plots.draw(*args, **kw, part=1)
                return 0
    finally:
        if second is not None:  # no data came, or this part failed: nothing left running
            pid, w = second
            if w >= 0:
                try:  # no data for it: ended now, not after the layout it may be building
                    os.kill(pid, signal.SIGTERM)
                except OSError:
                    pass
                os.close(w)  # or it reads end-of-file and exits
            try:
                os.waitpid(pid, 0)
            except ChildProcessError:
                pass


def _fork_second(layout: tuple, parent_pipe: int) -> tuple[int, int] | None:
    """Fork the second drawing process as soon as the layout is known, so that the
    two build their figures' layouts side by side (:func:`plots.parts`: each its own
    figures); it reads the data from a pipe of its own, draws its part and exits
    with 0 when every file of it is written. None where the fork fails: the worker
    then prebuilds everything and forks when it draws, as without a layout."""
    try:
        r, w = os.pipe()
    except OSError:
        return None
    try:
        pid = os.fork()
    except OSError:
        os.close(r)
        os.close(w)
        return None
    if pid:
        os.close(r)
        return pid, w
    # the child: never returns. It keeps no end of the parent's pipe (the parent must
    # see the worker alone, should the worker die), only its own.
    os.close(w)
    os.close(parent_pipe)
    code = 1
    try:
        from zigrid_cli.report import plots

        plots.prebuild(*layout, part=1)
        with os.fdopen(r, "rb") as g:
            try:
                args, kw = pickle.load(g)
            except EOFError:  # no figures after all
                os._exit(0)
        plots.draw(*args, **kw, part=1)
        code = 0
    except BaseException:  # noqa: BLE001 - the worker draws this part instead
        code = 1
    os._exit(code)
