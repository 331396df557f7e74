"""The switching bridge's harmonics from first principles (issue 9).

- Sidebands: three-phase sine-triangle PWM with an odd carrier ratio m_f that is a
  multiple of 3 puts its first carrier group at (m_f ± 2) f_1 and its second at
  (2 m_f ± 1) f_1 in the phase current; the carrier harmonic m_f f_1 itself and its
  triplen sidebands are common-mode and reach no current of a three-wire bridge.
- Ripple: within each half carrier period the leg states are known in closed
  form (the crossings of the held modulating signal with the carrier), so the
  phase voltage against the floating neutral, ``v_an = V_dc (s_a − (s_a+s_b+s_c)/3)``, is
  piecewise constant and the filter inductor's ripple current
  ``r(t) = (1/L_f) ∫ (v_an − mean over the half period) dt`` piecewise linear (the
  filter capacitor takes the ripple: its voltage moves by about 1 % of the pulse
  voltage, which the closed form neglects). The simulated current, with the
  chord between its values at the half period's ends taken out, must show the
  same peak-to-peak ripple in every half period.
"""

from __future__ import annotations

import math

import numpy as np

from tests.inverters.converter import circuit as C

F_SW = 5000.0


def test_sidebands_of_three_phase_sine_triangle_pwm():
    mf = 81  # odd, a multiple of 3: the carrier is synchronous with the fundamental
    f_sw = mf * C.F1
    dt = 1.0 / (f_sw * 60)  # sixty steps per carrier period
    cycles = 6
    res = C.run(dt, 0.2 + cycles / C.F1, C.params(f_sw_hz=f_sw, b_pu=0.05), capture_cycles=cycles)
    t, i = C.bridge_current(res)
    n = int(round(cycles / C.F1 / dt))
    spec = np.abs(np.fft.rfft(i[-n:, 0])) / n * 2
    h = lambda k: spec[k * cycles]  # noqa: E731 - amplitude of harmonic k of f_1

    first = {k: h(k) for k in range(mf - 6, mf + 7)}
    second = {k: h(k) for k in range(2 * mf - 6, 2 * mf + 7)}
    assert sorted(first, key=first.get)[-2:] in ([mf - 2, mf + 2], [mf + 2, mf - 2])
    assert sorted(second, key=second.get)[-2:] in ([2 * mf - 1, 2 * mf + 1], [2 * mf + 1, 2 * mf - 1])
    # the carrier harmonic and the triplen sidebands cancel in a three-wire bridge
    assert h(mf) < 0.02 * h(mf + 2)
    assert h(mf + 3) < 0.05 * h(mf + 2) and h(2 * mf + 3) < 0.05 * h(2 * mf + 1)
    # and they are ripple on a clean fundamental: nothing between 2 and m_f - 10 comes near
    assert max(h(k) for k in range(2, mf - 10)) < 0.01 * h(1)


def analytic_ripple(t_samples, res, x_sys, vdc):
    """Peak-to-peak ripple per half carrier period at the given sample times, from
    the closed-form leg states of the held references (see the module docstring)."""
    half = 0.5 / F_SW
    k0 = int(math.ceil(t_samples[0] / half - 1e-9))
    k1 = int(math.floor(t_samples[-1] / half + 1e-9))
    L_sys = x_sys / C.W
    out = []
    for k in range(k0, k1):
        ta = k * half
        m = C.held_references(res, np.array([ta]))[0] / (0.5 * vdc)
        # on-intervals in this half period: rising carrier (k even) on first, falling on last
        if k % 2 == 0:
            on = [(ta, ta + 0.5 * (mk + 1) * half) for mk in m]
        else:
            on = [(ta + 0.5 * (1 - mk) * half, ta + half) for mk in m]
        edges = sorted({ta, ta + half, *[e for iv in on for e in iv]})

        def s_at(tt, j):
            return 1.0 if on[j][0] <= tt < on[j][1] else 0.0

        # v_an on each piece, then its integral at the sample times
        pieces = []
        for a, b in zip(edges[:-1], edges[1:]):
            mid = 0.5 * (a + b)
            s = [s_at(mid, j) for j in range(3)]
            pieces.append((a, b, vdc * (s[0] - sum(s) / 3.0)))
        mean = sum((b - a) * v for a, b, v in pieces) / half
        ts = t_samples[(t_samples >= ta - 1e-12) & (t_samples <= ta + half + 1e-12)]
        r = []
        for tt in ts:
            acc = sum((min(b, tt) - a) * (v - mean) for a, b, v in pieces if a < tt)
            r.append(acc / L_sys)
        out.append((ta, np.ptp(r)))
    return out


def ripple_errors(dt: float = 2e-6, x_pu: float = 0.15) -> tuple[np.ndarray, np.ndarray]:
    """(|simulated − closed-form| peak-to-peak ripple, closed-form ripple) per half
    carrier period of phase a (x_pu on the 100 MW rating = the system base here)."""
    res = C.run(dt, 0.1 + 2 / C.F1, C.params(f_sw_hz=F_SW, x_pu=x_pu, b_pu=0.1), capture_cycles=2)
    t, i = C.bridge_current(res)
    ana = analytic_ripple(t, res, x_pu, 3.0)
    half = 0.5 / F_SW
    errs, pps = [], []
    for ta, pp_ana in ana:
        sel = (t >= ta - 1e-12) & (t <= ta + half + 1e-12)
        ts, ia = t[sel], i[sel, 0]
        chord = ia[0] + (ia[-1] - ia[0]) * (ts - ts[0]) / (ts[-1] - ts[0])
        pp_sim = np.ptp(ia - chord)
        pps.append(pp_ana)
        errs.append(abs(pp_sim - pp_ana))
    return np.array(errs), np.array(pps)


def test_ripple_matches_the_closed_form_per_half_period():
    errs, pps = ripple_errors()
    assert len(pps) >= 60
    assert np.max(errs / np.max(pps)) < 0.05
    # RMS over the window of the per-half-period ripple, within 2 %
    assert np.sqrt(np.mean(errs**2)) < 0.02 * np.sqrt(np.mean(pps**2))
