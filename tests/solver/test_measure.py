"""Measurements against closed forms."""

from __future__ import annotations

import numpy as np

from zigrid_cli.solver.measure import positive_sequence, positive_sequence_rms

W = 2 * np.pi * 60


def three_phase(t, pos, neg, phi=0.3):
    k = np.arange(3)[None, :] * 2 * np.pi / 3
    wt = W * t[:, None]
    return pos * np.cos(wt + phi - k) + neg * np.cos(wt - 0.7 + k)


def test_positive_sequence_rms_rejects_the_negative_sequence():
    t = np.arange(0, 0.2, 1e-3)  # 1 kHz: 16.7 samples a cycle, not a whole number
    abc = three_phase(t, 1.0, 0.3)
    inst = np.abs(positive_sequence(abc, t, W))
    assert inst.max() - inst.min() > 0.5  # the instantaneous magnitude ripples at 2f
    rms = positive_sequence_rms(abc, t, W)
    # after the first cycle (before it, the window reaches back before the signal,
    # taken as balanced as a run's steady state is); trapezoidal integration at 1 kHz
    after = t > 1 / 60 + 1e-3
    assert np.max(np.abs(rms[after] - 1.0)) < 2e-3


def test_positive_sequence_rms_follows_a_step_after_one_cycle():
    t = np.arange(0, 0.2, 1e-4)
    mag = np.where(t < 0.1, 1.0, 0.5)
    abc = three_phase(t, mag[:, None], 0.0)
    rms = positive_sequence_rms(abc, t, W)
    assert abs(rms[np.searchsorted(t, 0.099)] - 1.0) < 1e-3
    assert abs(rms[np.searchsorted(t, 0.1 + 1 / 60 + 1e-3)] - 0.5) < 1e-3
    # halfway through the window, halfway between
    assert abs(rms[np.searchsorted(t, 0.1 + 0.5 / 60)] - 0.75) < 1e-2
