"""The turned frame (network/frames.py) against the angle it stands for."""

from __future__ import annotations

import math

import numpy as np
import pytest

from zigrid_cli._numba import jit
from zigrid_cli.network.frames import EXACT_EVERY, turned_frame

WB = 2.0 * math.pi * 60.0


@jit
def _walk(t, h, ang, off, R, out):
    # one row of R; columns 0..4: cos, sin, angle, time, steps to the next exact one
    for k in range(t.size):
        c, s = turned_frame(t[k], h[k], WB, ang[k], off, R, 0, 0, 1, 2, 3, 4)
        out[k, 0] = c
        out[k, 1] = s
        out[k, 2] = R[0, 4]
    return 0


def _run(t, h, ang, off=0.0):
    R = np.zeros((1, 5))
    out = np.zeros((t.size, 3))
    _walk(t, h, ang, off, R, out)
    return out


def test_turns_follow_the_exact_angle_over_seconds():
    # 50 us steps over 10 s on the kernel's time grid (t = k h, rounded), the angle
    # wandering as a rotor's does (a 1 Hz swing of 0.5 rad): every turned (cos, sin)
    # within 2e-12 of cos and sin of the angle; what differs is mostly the rounding
    # of t itself in w_b t (up to 1e-15 s at 10 s), not that of the turns
    h = np.full(200_000, 50e-6)
    t = np.arange(1, h.size + 1) * 50e-6
    ang = 0.5 * np.sin(2 * np.pi * 1.0 * t)
    out = _run(t, h, ang, off=0.5 * np.pi)
    th = WB * t + ang - 0.5 * np.pi
    assert np.max(np.abs(out[:, 0] - np.cos(th))) < 2e-12
    assert np.max(np.abs(out[:, 1] - np.sin(th))) < 2e-12
    # exact once every EXACT_EVERY + 1 steps, turned in between
    exact = np.flatnonzero(out[:, 2] == EXACT_EVERY)
    assert exact[0] == 0 and np.all(np.diff(exact) == EXACT_EVERY + 1)


@pytest.mark.parametrize("what", ["gap", "jump"])
def test_a_step_that_is_not_the_next_or_a_large_turn_is_taken_exactly(what):
    h = np.full(20, 20e-6)
    t = np.cumsum(h)
    ang = np.full(20, 0.3)
    if what == "gap":
        t[10:] += 1e-3  # the frame was not advanced for a millisecond (a unit out of service)
    else:
        ang[10:] += 0.2  # a phase jump
    out = _run(t, h, ang)
    assert out[10, 2] == EXACT_EVERY and out[9, 2] < EXACT_EVERY
    th = WB * t + ang
    assert np.max(np.abs(out[:, 0] - np.cos(th))) < 1e-14
    assert np.max(np.abs(out[:, 1] - np.sin(th))) < 1e-14
