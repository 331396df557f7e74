"""PWM edges inside the step (issue 9): with each leg's exact on-time per step the
switching bridge at 2 and 5 µs reproduces a 0.1 µs reference run (fundamental
and ripple within 0.5 %); with the edges rounded to the step grid (the carrier
compared once per step, ``pwm_edges: step_grid``) it does not; halving the step
converges.

The circuit is one open-loop inverter against a stiff source (circuit.py), with
its LC filter, over the same two cycles in every run; the comparison is at the
coarse run's steps (every 10 µs, common to all). ``ripple`` is the current minus
its fundamental, so its error is the waveform's error at the step boundaries.
"""

from __future__ import annotations

import numpy as np
import pytest

from tests.inverters.converter import circuit as C
from zigrid_cli.report.harmonics import fundamental

T_END = 0.05 + 2 / C.F1


def _run(dt, edges="exact"):
    res = C.run(dt, T_END, C.params(b_pu=0.05, edges=edges), capture_cycles=2)
    t, i = C.bridge_current(res)
    return t, i


@pytest.fixture(scope="module")
def reference():
    return _run(1e-7)


def _errors(run, ref):
    t, i = run
    tr, ir = ref
    grid = np.arange(np.ceil(max(t[0], tr[0]) / 1e-5 - 1e-6), np.floor(min(t[-1], tr[-1]) / 1e-5 + 1e-6) + 1) * 1e-5

    def pick(tt, x):
        k = np.clip(np.searchsorted(tt, grid - 1e-9), 0, tt.size - 1)
        assert np.max(np.abs(tt[k] - grid)) < 1e-9
        return x[k]

    a, b = pick(t, i), pick(tr, ir)
    pa, ra = fundamental(grid, a, C.W)
    pb, rb = fundamental(grid, b, C.W)
    fund = float(np.max(np.abs(pa - pb) / np.abs(pb)))
    ripple = float(np.sqrt(np.mean((ra - rb) ** 2)) / np.sqrt(np.mean(rb**2)))
    return fund, ripple


@pytest.mark.parametrize("dt", [2e-6, 5e-6])
def test_exact_edges_match_the_fine_reference(reference, dt):
    fund, ripple = _errors(_run(dt), reference)
    assert fund < 0.005, fund
    assert ripple < 0.005, ripple


@pytest.mark.parametrize("dt", [2e-6, 5e-6])
def test_edges_on_the_step_grid_do_not(reference, dt):
    fund, ripple = _errors(_run(dt, "step_grid"), reference)
    assert max(fund, ripple) > 0.005, (fund, ripple)


def test_halving_the_step_converges(reference):
    errs = [_errors(_run(dt), reference)[1] for dt in (10e-6, 5e-6, 2.5e-6)]
    assert errs[0] > errs[1] > errs[2], errs
