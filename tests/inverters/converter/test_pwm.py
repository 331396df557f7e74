"""The leg on-time over an interval (pwm.on_time) against a brute-force reference:
the carrier comparison evaluated on a grid 10^5 times finer than the interval,
with the dead time applied edge by edge (each turn-on, or each turn-off, late by
t_d), written here from the definitions only."""

from __future__ import annotations

import numpy as np
import pytest

from zigrid_cli.inverters.converter.pwm import carrier, on_time, on_time_at_end

F_SW = 5000.0


def carrier_np(t):
    x = t * F_SW - np.floor(t * F_SW)
    return np.where(x < 0.5, -1.0 + 4.0 * x, 3.0 - 4.0 * x)


def brute(m, ta, tb, d_on=0.0, d_off=0.0, n=200_001):
    t = np.linspace(ta, tb, n)
    gate = m > carrier_np(t)
    if d_on or d_off:
        # delay the edges: the leg is on where the gate was on d_on ago (turn-on late)
        # and, for d_off, where it was on up to d_off ago (turn-off late)
        if d_on:
            gate = gate & (m > carrier_np(t - d_on))
        if d_off:
            gate = gate | (m > carrier_np(t - d_off))
    return np.trapezoid(gate.astype(float), t)


@pytest.mark.parametrize("m", [-0.95, -0.4, 0.0, 0.3, 0.77, 0.99])
@pytest.mark.parametrize("ta, h", [(0.0, 2e-6), (97e-6, 5e-6), (1.23456e-3, 7e-6), (0.0, 200e-6), (3e-5, 730e-6)])
def test_on_time_matches_the_comparison(m, ta, h):
    exact = on_time(m, ta, ta + h, F_SW, 0.0, 0.0)
    assert exact == pytest.approx(brute(m, ta, ta + h), abs=h * 2e-5)


@pytest.mark.parametrize("m", [-0.6, 0.1, 0.8])
@pytest.mark.parametrize("which", ["on", "off"])
def test_dead_time_delays_one_edge(m, which):
    td = 3e-6
    ta, h = 11e-6, 400e-6  # two carrier periods, edges inside
    d_on, d_off = (td, 0.0) if which == "on" else (0.0, td)
    exact = on_time(m, ta, ta + h, F_SW, d_on, d_off)
    assert exact == pytest.approx(brute(m, ta, ta + h, d_on, d_off), abs=h * 2e-5)
    # over whole periods: one edge per period moved, the on-time changes by t_d per period
    base = on_time(m, 0.0, 2.0 / F_SW, F_SW, 0.0, 0.0)
    moved = on_time(m, 0.0, 2.0 / F_SW, F_SW, d_on, d_off)
    assert moved - base == pytest.approx(-2 * td if which == "on" else 2 * td, rel=1e-9)


def test_saturated_signal_stays_on_or_off():
    assert on_time(1.2, 0.0, 1e-4, F_SW, 0.0, 0.0) == pytest.approx(1e-4)
    assert on_time(-1.2, 0.0, 1e-4, F_SW, 0.0, 0.0) == 0.0


def test_average_over_a_half_period_is_the_reference():
    # regular sampling: over each half carrier period the leg is on (m + 1)/2 of the time
    for m in (-0.7, 0.2, 0.9):
        for k in range(4):
            d = on_time(m, k * 1e-4, (k + 1) * 1e-4, F_SW, 0.0, 0.0) / 1e-4
            assert d == pytest.approx((m + 1) / 2, abs=1e-12)


def test_step_grid_comparison_is_held_over_the_step():
    t = 60e-6
    assert carrier(t, F_SW) == pytest.approx(carrier_np(np.array(t)))
    h = 5e-6
    assert on_time_at_end(0.3, t - h, t, F_SW) == pytest.approx(h if 0.3 > carrier(t, F_SW) else 0.0)
