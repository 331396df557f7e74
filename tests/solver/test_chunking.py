"""The time loop in chunks: the result does not depend on how a run is chunked for
its progress display, and the chunks are short enough in wall time.

Why chunks could matter at all: the compiled kernel takes its step times as
``t0 + s dt`` from the start ``t0`` of each call, which rounds differently from
another start (a few 1e-17 s, enough to change the last bits of the sources'
sin(omega t) and so of every result), and it looks for divergence at the end of
each call. Stopping a run at 1 % and at 7.3 % of t_end therefore gives results
that differ in their last bits (the first test shows it on the kernel's own
times). The simulation's calls end on a fixed grid of steps (``BLOCK_STEPS``) and
``run_study``'s progress chunks are whole blocks of that grid, so any chunking it
chooses gives the same result bit for bit as no chunking at all.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from zigrid_cli import events as E
from zigrid_cli.solver import simulation as SIM
from zigrid_cli.solver import study as ST
from zigrid_cli.solver.grid_network import build_grid_network
from zigrid_cli.solver.study import chunk_blocks, run_study

DT = 50e-6
T_END = 1.2
BLOCK = 1000  # 50 ms at 50 us: a 1.2 s run spans 24 blocks, so the chunkings differ a lot


def _events():
    # a load step off the step grid (a shortened step, a new time base), a fault whose
    # breaker poles open at their current zeros (kernel calls that end mid-block)
    return [E.LoadStepEvent(0.30001234, 5, 0.3, 0.0, name="s"),
            E.FaultEvent(0.5, 0.08, 0.01 / (230.0**2 / 100.0), "abcg", "5-7", None, 0.5, None, name="F1")]


def _fields(r):
    n = r.sim.n_rows
    rec = r.sim.rec
    return {f: getattr(rec, f)[:n] for f in ("t", "v", "i", "ux", "ua", "ix", "ia")} | {"cap_t": r.sim.captured()[0],
                                                                                         "cap_x": r.sim.captured()[1]}


def _run(ieee9, ieee9_params, kinds, progress):
    return run_study(ieee9, ieee9_params, kinds, _events(), t_end=T_END, dt=DT, progress=progress)


@pytest.fixture
def small_blocks(monkeypatch):
    monkeypatch.setattr(SIM, "BLOCK_STEPS", BLOCK)


def test_stopping_off_the_grid_changes_the_kernel_times(ieee9, ieee9_pf, ieee9_sources, small_blocks):
    """The reason for the grid: the same steps reached through calls that start at
    other steps have other times (t0 + s dt), so stopping anywhere is not neutral.
    Checked on the recorded times against the exact k dt they stand for."""
    net = build_grid_network(ieee9, ieee9_pf, ieee9_sources)
    times = {}
    for frac in (0.01, 0.073):
        sim = SIM.Simulation(net, DT, t_max=0.2, record_every=1)
        t = 0.0
        while t < 0.2 - 1e-12:
            t = min(0.2, t + frac * 0.2)
            sim.advance_to(t)
        times[frac] = sim.t()
    a, b = times[0.01], times[0.073]
    assert a.size == b.size
    # both are k dt to rounding, and they are not the same rounding
    k = np.arange(a.size)
    assert np.allclose(a, k * DT, rtol=0, atol=1e-15) and np.allclose(b, k * DT, rtol=0, atol=1e-15)
    assert not np.array_equal(a, b)


@pytest.mark.parametrize("kinds", [{}, {"G2": "ibr"}], ids=["sg", "ibr"])
def test_any_chunking_gives_the_same_result_bit_for_bit(ieee9, ieee9_params, kinds, small_blocks, monkeypatch):
    ref = _run(ieee9, ieee9_params, kinds, None)  # no progress: one advance_to per event
    assert ref.sim.status == "running" and len(ref.applied) >= 2
    calls: list[float] = []
    # chunks of 1 block, of 7 blocks, and of an irregular 1, 4, 2, 3, ... blocks: as
    # the measured rate would choose them on a machine whose speed varies
    for name, pattern in (("1", [1]), ("7", [7]), ("irregular", [1, 4, 2, 3, 9, 1])):
        cyc = itertools.cycle(pattern)
        monkeypatch.setattr(ST, "chunk_blocks", lambda rate, *a, _c=cyc, **k: next(_c))
        calls.clear()
        r = _run(ieee9, ieee9_params, kinds, calls.append)
        assert len(calls) > len(ref.applied) + 2, name  # it was chunked (24 blocks, 3 events)
        a, b = _fields(ref), _fields(r)
        for f in a:
            assert np.array_equal(a[f], b[f]), (name, f)
        assert r.applied == ref.applied and r.sim.events == ref.sim.events, name
        assert r.verdict.outcome == ref.verdict.outcome and r.verdict.reason == ref.verdict.reason, name
    monkeypatch.undo()
    monkeypatch.setattr(SIM, "BLOCK_STEPS", BLOCK)
    r = _run(ieee9, ieee9_params, kinds, lambda t: None)  # the adaptive chunks of the real clock
    a, b = _fields(ref), _fields(r)
    for f in a:
        assert np.array_equal(a[f], b[f]), ("adaptive", f)


def test_chunk_length_from_the_rate():
    """The next chunk's expected wall time, blocks x steps / rate, is at most 0.5 s
    whenever one block takes at most that, and never below one block."""
    for block in (1000, 20_000):
        for rate in (2 * block, 3.7e4, 1e5, 5.5e5, 1e6, 3e7):  # steps per wall second
            if rate < 2 * block:
                continue
            n = chunk_blocks(rate, block)
            assert n >= 1
            assert n * block / rate <= 0.5 + 1e-12
            assert (n + 1) * block / rate > 0.5  # and not needlessly short
        for rate in (None, 0.0, float("nan"), float("inf"), 10.0):
            assert chunk_blocks(rate, block) == 1


def test_progress_at_least_every_two_seconds_of_wall(ieee9, ieee9_params, small_blocks, monkeypatch):
    """A slow run on a simulated clock (no timing): each step costs ``cost`` s of
    wall, the first chunk also a 90 s compilation. The progress calls come at most
    2 s apart after the first (and about 0.5 s apart)."""
    for cost in (20e-6, 1e-6, 300e-6):  # s of wall per step; 300 us: one block is 0.3 s here
        wall = [0.0]
        real = SIM.Simulation.advance_to
        first = [True]

        def advance_to(self, t, _real=real, _cost=cost):
            k0 = self.k_total
            _real(self, t)
            wall[0] += (self.k_total - k0) * _cost + (90.0 if first[0] else 0.0)
            first[0] = False

        monkeypatch.setattr(SIM.Simulation, "advance_to", advance_to)
        monkeypatch.setattr(ST, "_clock", lambda: wall[0])
        seen: list[float] = []
        run_study(ieee9, ieee9_params, {}, [], t_end=T_END, dt=DT, progress=lambda t: seen.append(wall[0]))
        gaps = np.diff(seen)
        assert len(seen) >= 3
        assert gaps.max() <= 2.0, cost
        assert gaps.max() <= 0.5 + BLOCK * cost + 1e-9, cost


def test_progress_line_shows_rate_and_eta():
    from zigrid_cli.api import progress_text

    # 1 s of 3 s done at 0.5 simulated s per wall s: 2 s left take 4 s
    line = progress_text("case", 1.0, 3.0, 2.0, 0.5)
    assert "[##########                    ]" in line  # a third of 30
    assert "1.000/3 s" in line and "wall 2.0 s" in line and "RTF 0.5" in line and "ETA 4.0 s" in line
    assert "ETA 2 min 00 s" in progress_text("case", 1.0, 61.0, 2.0, 0.5)  # 60 s left at 0.5: 120 s


def test_progress_rate_is_measured_after_the_first_call():
    """The first call comes after the first chunk, which may include 100 s of
    compiling: the rate (and the ETA) are measured from that call on."""
    import io

    from zigrid_cli.api import Progress

    class Tty(io.StringIO):
        def isatty(self):
            return True

    now = [0.0]
    out = Tty()
    p = Progress(2.0, "case", quiet=False, stream=out, clock=lambda: now[0])
    now[0] = 100.0
    p(0.01)  # 0.01 s in 100 s of wall, most of it compiling
    now[0] = 101.0
    p(0.51)  # then 0.5 s in 1 s: 1.49 s left take 2.98 s
    p.done()
    last = out.getvalue().split("\r")[-1]
    assert "0.510/2 s" in last and "wall 1 min 41 s" in last and "RTF 0.5" in last and "ETA 3.0 s" in last
    assert out.getvalue().endswith("\n")
    # not a terminal, or quiet: nothing written
    for quiet, stream in ((False, io.StringIO()), (True, Tty())):
        p = Progress(2.0, "case", quiet=quiet, stream=stream)
        p(0.5)
        p.done()
        assert stream.getvalue() == ""
