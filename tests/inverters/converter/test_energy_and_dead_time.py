"""Energy and dead time of the switching bridge (issue 9).

- Energy: over whole carrier periods, the energy the bridge draws from its DC side
  (the kernel's running integral of v_dc i_dc, with i_dc = Σ s_k i_k) equals the
  energy it delivers into its bus (∫ v i, from the full-rate waveforms), plus the
  filter resistor's losses (∫ R i²) and the change of the filter inductor's
  energy (½ L i²): within 0.1 %. A model with virtual losses (the L/C switch of
  RTDS-style models loses 20-40 % at 1 µs) fails this.
- Dead time: each leg's average voltage moves by −sign(i) t_d f_sw V_dc, a square
  wave in phase with the current; against the floating neutral its fundamental is
  (4/π) t_d f_sw V_dc opposite to the current, and it brings the 5th and 7th
  harmonics at 1/5 and 1/7 of that (the triplens are common-mode). The
  difference between the bridge voltages of runs with and without dead time is
  held against those closed forms, within 5 %.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from tests.inverters.converter import circuit as C
from zigrid_cli.inverters import layout as L
from zigrid_cli.report.harmonics import fundamental, whole_cycles


def energy_audit(dt: float = 2e-6, r_pu: float = 0.01, x_pu: float = 0.15):
    """(DC energy drawn, AC energy into the bus + filter losses + change of the
    inductor's energy, whether the window is on recorded rows, carrier periods in it)
    over whole carrier periods of the last three cycles, pu s."""
    res = C.run(dt, 0.1 + 3 / C.F1, C.params(b_pu=0.05, r_pu=r_pu, x_pu=x_pu), capture_cycles=3)
    sim = res.sim
    t, x = sim.captured()
    v, i_out = x[:, 0:3], -x[:, 3:6]
    # a window of whole carrier periods that starts and ends on recorded rows
    tr = sim.t()
    e_dc = sim.inverter_alg("G1", L.E_DC)  # pu s on the unit's rating (= the system base here)
    period = 1.0 / 5000.0
    t1 = math.ceil((t[0] + 1e-9) / period) * period
    t2 = t1 + 10 * round(((t[-1] - t1) / period) // 10) * period
    r1, r2 = (int(np.argmin(np.abs(tr - tt))) for tt in (t1, t2))
    aligned = abs(tr[r1] - t1) < 1e-9 and abs(tr[r2] - t2) < 1e-9
    k1, k2 = (int(np.argmin(np.abs(t - tt))) for tt in (t1, t2))
    sl = slice(k1, k2 + 1)
    p_bus = (2.0 / 3.0) * np.sum(v[sl] * i_out[sl], axis=1)
    loss = (2.0 / 3.0) * r_pu * np.sum(i_out[sl] ** 2, axis=1)
    l_sys = x_pu / C.W
    stored = (1.0 / 3.0) * l_sys * (np.sum(i_out[k2] ** 2) - np.sum(i_out[k1] ** 2))
    ac = np.trapezoid(p_bus, t[sl]) + np.trapezoid(loss, t[sl]) + stored
    dc = e_dc[r2] - e_dc[r1]
    return float(dc), float(ac), aligned, round((t2 - t1) / period)


def test_dc_energy_in_is_ac_energy_out_plus_losses():
    dc, ac, aligned, _ = energy_audit()
    assert aligned
    assert dc > 0
    assert abs(dc - ac) < 1e-3 * dc, (dc, ac)


def _bridge_voltage(t_dead):
    # a large filter reactance for a small ripple (it blurs the square wave near the current's zeros);
    # R_f large enough that the DC offset of the start is gone (L/R = 27 ms)
    res = C.run(2e-6, 0.25 + 3 / C.F1, C.params(x_pu=0.5, r_pu=0.05, b_pu=0.05, t_dead_s=t_dead), capture_cycles=3)
    t, x = res.sim.captured()
    return t, x[:, 6:9], -x[:, 3:6]  # EMFs (as each step saw them), leg currents


def test_dead_time_voltage_error_and_its_harmonics():
    td, f_sw, vdc = 2e-6, 5000.0, 3.0
    a = td * f_sw * vdc  # amplitude of the square wave of the leg voltage error
    t, e0, _ = _bridge_voltage(0.0)
    t1, e1, i1 = _bridge_voltage(td)
    assert np.allclose(t, t1)
    de = e1 - e0
    ph_de, _ = fundamental(t, de, C.W)
    ph_i, _ = fundamental(t, i1, C.W)  # the current with the dead time (it moves the current by 7 degrees)
    # the fundamental: (4/π) a, opposite to the current
    assert np.abs(ph_de) == pytest.approx(np.full(3, 4 / math.pi * a), rel=0.05)
    ang = np.degrees(np.angle(ph_de / -ph_i))
    assert np.max(np.abs(ang)) < 5.0
    # the 5th and 7th harmonics at 1/5 and 1/7 of it (a DFT over the three whole cycles)
    tw, dw = whole_cycles(t, de, C.W)
    spec = np.abs(np.fft.rfft(dw, axis=0)) * 2 / dw.shape[0]
    for h in (5, 7):
        assert spec[3 * h] == pytest.approx(np.full(3, 4 / (h * math.pi) * a), rel=0.05), h
    # the third is common-mode: none of it in the phase voltages
    assert np.max(spec[9]) < 0.05 * 4 / (3 * math.pi) * a
