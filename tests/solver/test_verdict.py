"""The verdict judges each island on its own (islanding = opening 5-7 and 6-9), and
its sustained-oscillation criterion on synthetic signals of known damping."""

from __future__ import annotations

import numpy as np
import pytest

from zigrid_cli.machines import layout as L
from zigrid_cli.events import LineOpenEvent
from zigrid_cli.solver.study import run_study
from zigrid_cli.analysis import ringdown
from zigrid_cli.solver.verdict import OSC_MIN_S, coi, damping, islands


def test_islanding_is_not_a_loss_of_synchronism(ieee9, ieee9_params):
    r = run_study(ieee9, ieee9_params, {}, [LineOpenEvent(1.0, "5-7"), LineOpenEvent(1.0, "6-9")],
                  t_end=4.0, dt=50e-6, output_dt=2e-3)
    sim = r.sim
    parts = sorted(sorted(sim.units[m].name for m in p) for p in islands(sim))
    assert parts == [["G1"], ["G2", "G3"]]
    assert r.verdict.islands and "loss of synchronism" not in r.verdict.reason
    assert r.verdict.first_slip is None
    assert r.verdict.max_angle_from_coi_deg < 90
    # G1 alone carries buses 5 and 6 (215 MW against its 72): its island sinks; the
    # other island, with only bus 8's load, rises.
    f1, _ = coi(sim, ieee9, [0])
    assert np.allclose(f1, 60 * sim.unit_state("G1", L.OMEGA))
    f23, _ = coi(sim, ieee9, [1, 2])
    assert f1[-1] < 59.0 and f23[-1] > 61.0
    # The two islands' angles part for good: one COI over both would have called it a slip.
    d = np.degrees(sim.unit_state("G2", L.DELTA) - sim.unit_state("G1", L.DELTA))
    assert d[-1] - d[0] > 360


# --- the damping criterion (synthetic signals of known damping: the criterion alone) ---


def _ring(zeta, f=1.0, t_end=10.0, amp=0.3, offset=0.8):
    t = np.arange(0.0, t_end, 1e-3)
    wn = 2 * np.pi * f
    return t, offset + amp * np.exp(-zeta * wn * t) * np.sin(wn * np.sqrt(1 - zeta**2) * t)


@pytest.mark.parametrize("zeta,f", [(0.01, 1.0), (0.02, 0.8), (0.05, 1.5), (0.0, 0.5), (-0.01, 1.2)])
def test_matrix_pencil_recovers_a_known_mode(zeta, f):
    t, p = _ring(zeta, f)
    p = p + 0.02 * np.sin(2 * np.pi * 60 * t) + 0.05 * np.exp(-t / 0.5)  # network ripple, a decaying offset
    m = ringdown.modes(t, p)[0]
    assert m.freq_hz == pytest.approx(f, rel=2e-3)
    assert m.zeta == pytest.approx(zeta, abs=1e-3)
    assert m.amplitude == pytest.approx(0.3, rel=0.05)


def test_lightly_damped_is_sustained_well_damped_is_not():
    t, p = _ring(0.015)
    assert damping(t, p, 1.0).sustained
    t, p = _ring(0.06)
    d = damping(t, p, 1.0)
    assert d.judged and not d.sustained


@pytest.mark.parametrize("t_end", [8.0, 15.0, 30.0])
def test_the_verdict_does_not_depend_on_where_the_run_stops(t_end):
    t, p = _ring(0.02, f=0.8, t_end=t_end)
    d = damping(t, p, 1.0)
    assert d.judged and d.sustained and d.mode.zeta == pytest.approx(0.02, abs=2e-3)


def test_too_short_to_judge_is_undetermined():
    # a 0.3 Hz swing needs 3 periods (10 s) after the settling: 7 s is not enough,
    # whatever its amplitude at the end looks like
    t, p = _ring(0.02, f=0.3, t_end=8.0)
    d = damping(t, p, 1.0)
    assert not d.judged and not d.sustained and d.needed_s == pytest.approx(3 / 0.3, rel=0.01)
    t, p = _ring(0.02, f=0.8, t_end=4.0)  # under OSC_MIN_S (5 s): no fit, but it moves
    d = damping(t, p, 1.0)
    assert not d.judged and d.needed_s == OSC_MIN_S


def test_a_ramp_or_a_small_ripple_is_not():
    t = np.arange(0.0, 10.0, 1e-3)
    assert not damping(t, 0.2 + 0.08 * t, 1.0).sustained  # a governor's recovery
    assert not damping(t, 0.8 + 0.005 * np.sin(2 * np.pi * 1.0 * t), 1.0).sustained  # 0.5 % of rating
    d = damping(t, 0.8 + 0.0 * t, 1.0)
    assert d.judged and d.mode is None
