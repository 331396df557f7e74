"""Sine-triangle PWM, in closed form: the on-time of a leg over any interval.

Carrier: a triangle of period ``T_c = 1/f_sw`` between −1 and +1, with its valleys at
``t = k T_c`` (the sampling instants of a regular-sampled modulator are its valleys
and peaks)::

    c(t) = −1 + 4 x       for x = frac(t / T_c) < 1/2    (rising half period)
    c(t) =  3 − 4 x       otherwise                      (falling half period)

A leg is on (upper switch, leg at the positive rail) while its modulating signal
``m`` (−1..1, held constant inside the interval) is above the carrier. In a rising
half period starting at ``t_0`` the leg turns off at ``t_0 + (m + 1)/2 · T_c/2``; in a
falling one it turns on at ``t_0 + (1 − m)/2 · T_c/2``. The on-time over an
interval is the sum over the half periods it touches of the overlap with the
on-part: exact, with no root search and no rounding of an edge to the step grid.

Dead time ``t_d`` (both switches off after each edge; the leg voltage follows the
diode that carries the current): with the current out of the leg ``i > 0`` the lower
diode conducts, so each turn-on comes ``t_d`` late; with ``i < 0`` each turn-off does.
The shifted edge stays inside its half period (a pulse narrower than ``t_d`` is
lost in that half period, not carried into the next): the average leg voltage
error is ``−sign(i) t_d f_sw V_dc`` wherever the pulses are wider than ``t_d``.

``on_time_at_end`` is the naive alternative: the comparison made once, at the
interval's end, and held over the whole interval (edges rounded to the step grid),
for validation only.
"""

from __future__ import annotations

import math

from zigrid_cli._numba import jit_inline_py


@jit_inline_py
def on_time(mk, t_a, t_b, f_sw, d_on, d_off):
    """Seconds the leg is on in ``[t_a, t_b]`` for modulating signal ``mk`` (clipped to
    [−1, 1]); ``d_on``, ``d_off``: delays of the turn-on and turn-off edges (dead time)."""
    m = min(max(mk, -1.0), 1.0)
    half = 0.5 / f_sw
    n = math.floor(t_a / half)
    total = 0.0
    ta = t_a
    while ta < t_b:
        s0 = n * half
        s1 = s0 + half
        tb = min(t_b, s1)
        if tb > ta:
            if (int(n) & 1) == 0:  # rising carrier: on until the crossing (turn-off edge); the integer's
                # parity, not float modulo (a library call, a good part of a switching step)
                tc = min(s0 + 0.5 * (m + 1.0) * half + d_off, s1) if m > -1.0 else s0
                if m >= 1.0:
                    tc = s1
                total += max(0.0, min(tb, tc) - ta)
            else:  # falling carrier: on from the crossing (turn-on edge)
                tc = min(s0 + 0.5 * (1.0 - m) * half + d_on, s1) if m < 1.0 else s0
                if m <= -1.0:
                    tc = s1
                total += max(0.0, tb - max(ta, tc))
        ta = max(ta, tb)
        n += 1
    return total


@jit_inline_py
def carrier(t, f_sw):
    x = t * f_sw - math.floor(t * f_sw)
    return -1.0 + 4.0 * x if x < 0.5 else 3.0 - 4.0 * x


@jit_inline_py
def on_time_at_end(mk, t_a, t_b, f_sw):
    """The leg state compared at ``t_b`` and held over ``[t_a, t_b]`` (edges on the step grid)."""
    return (t_b - t_a) if mk > carrier(t_b, f_sw) else 0.0
