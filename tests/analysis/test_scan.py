"""Impedance scans (analysis/scan.py) against closed forms, the linear model against
injection in the time domain, and the Nyquist criterion against the time domain.

Closed form: a source behind R + jX, a line and a load at bus 2 (R ∥ L, or R ∥ C).
The trapezoidal rule is the bilinear transform, so at a phase frequency ω a branch
of the discrete model has exactly the impedance R + j(2L/h) tan(ωh/2) (an
inductor) or 1/(j(2C/h) tan(ωh/2)) (a capacitor). A balanced three-phase impedance
Z(ω) is, in the dq frame at Ω, [[(Z_p + Z_n)/2, j(Z_p − Z_n)/2], [−j(Z_p − Z_n)/2,
(Z_p + Z_n)/2]] with Z_p = Z(ω_n + Ω), Z_n = Z(Ω − ω_n).
"""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest
from scipy.signal import hilbert

from zigrid_cli.analysis.scan import injection_scan, linear_scan
from zigrid_cli.events import LoadStepEvent
from zigrid_cli.grid.model import Grid
from zigrid_cli.grid.units import SourceParams, UnitParams
from zigrid_cli.inverters import layout as L
from zigrid_cli.solver.study import prepare_study, run_study

XS, RL, XL = 0.01, 0.01, 0.1


def two_bus(q_mvar: float) -> Grid:
    return Grid.model_validate({
        "name": "scan", "frequency_hz": 60.0, "s_base_mva": 100.0,
        "buses": [{"id": 1, "v_base_kv": 230.0}, {"id": 2, "v_base_kv": 230.0}],
        "lines": [{"from": 1, "to": 2, "r_pu": RL, "x_pu": XL, "b_pu": 0.0}],
        "loads": [{"bus": 2, "p_mw": 50.0, "q_mvar": q_mvar}],
        "units": [{"name": "INF", "bus": 1, "slack": True, "v_set_pu": 1.0, "rating_mva": 1e4}],
    })


def closed_form(pf, q_pu, dt, f_hz):
    wb = 2 * math.pi * 60.0
    v2 = abs(pf.bus_v(2)) ** 2
    R = v2 / 0.5

    def z(w):
        jt = 1j * (2 / dt) * np.tan(w * dt / 2)  # the rule's jω
        y_load = 1 / R + (1 / (jt * v2 / (q_pu * wb)) if q_pu > 0 else jt * (-q_pu / (v2 * wb)))
        z_th = RL + jt * (XL / wb) + jt * (XS / wb)
        return 1 / (y_load + 1 / z_th)

    out = []
    for f in f_hz:
        om = 2 * math.pi * f
        zp, zn = z(wb + om), z(om - wb)
        out.append([[(zp + zn) / 2, 1j * (zp - zn) / 2], [-1j * (zp - zn) / 2, (zp + zn) / 2]])
    return np.array(out)


@pytest.mark.parametrize("q_mvar", [20.0, -20.0], ids=["RL-load", "RC-load"])
def test_passive_grid_against_closed_form(q_mvar):
    grid = two_bus(q_mvar)
    params = {"INF": UnitParams(rating_mva=1e4, source=SourceParams(x_pu=XS))}
    dt = 50e-6
    pf, _, sim = prepare_study(grid, params, {"INF": "source"}, [], t_end=1.0, dt=dt, record_every=10**9,
                               injections=[2])
    f = np.array([1.0, 30.0, 300.0, 1500.0])
    want = closed_form(pf, q_mvar / 100.0, dt, f)
    lin = linear_scan(sim, 2, None, f)
    assert np.max(np.abs(lin.z_bus - want) / np.abs(want).max(axis=(1, 2))[:, None, None]) < 1e-5
    inj = injection_scan(sim, 2, None, f[1:])
    assert np.max(np.abs(inj.z_bus - want[1:]) / np.abs(want[1:]).max(axis=(1, 2))[:, None, None]) < 2e-3


IBR3 = {g: "ibr" for g in ("G1", "G2", "G3")}


def ibr_sim(ieee9, params, c_p=None):
    params = copy.deepcopy(params)
    if c_p is not None:
        for g in IBR3:
            params[g].ibr.c_p = c_p
    return prepare_study(ieee9, params, IBR3, [], t_end=1.0, dt=50e-6, record_every=10**9, injections=[3])[2]


def test_linear_model_against_injection(ieee9, ieee9_params):
    """G3's bus in the 3-IBR 9-bus, away from the filter resonance (1.37 and 1.49 kHz
    in the dq frame): every entry of Z_bus, Y_G3 and Z_grid within 5 % of the
    matrix's largest and 5 deg (1 Hz with a longer settling: the 0.4 Hz swings the
    injection's start excites decay at 0.47 /s)."""
    sim = ibr_sim(ieee9, ieee9_params)
    f = np.array([10.0, 100.0, 500.0, 2000.0])
    lin = linear_scan(sim, 3, "G3", np.concatenate([[1.0], f]))
    inj = [injection_scan(sim, 3, "G3", np.array([1.0]), settle_s=12.0, window_s=2.0), injection_scan(sim, 3, "G3", f)]
    for name in ("z_bus", "y_unit", "z_grid"):
        a = getattr(lin, name)
        b = np.concatenate([getattr(x, name) for x in inj])
        for k in range(a.shape[0]):
            scale = np.abs(a[k]).max()
            assert np.abs(a[k] - b[k]).max() < 0.05 * scale, (name, lin.freq_hz[k], a[k], b[k])
            big = np.abs(a[k]) > 0.2 * scale
            dphi = np.degrees(np.angle(b[k][big] / a[k][big]))
            assert np.abs(dphi).max() < 5.0, (name, lin.freq_hz[k], dphi)


def winding_across_resonance(sim, f_lo, f_hi):
    """The phase change of det(1 + Z_grid Y_G3) across the sharpest resonance in
    [f_lo, f_hi]: found on a 1 Hz grid, then followed on a 0.1 Hz grid over ±2 Hz
    (the resonance's half-width is |σ|/2π, about 0.13 Hz here: ±2 Hz sees all but
    0.2 rad of the π)."""
    coarse = linear_scan(sim, 3, "G3", np.arange(f_lo, f_hi + 0.5, 1.0))
    f0 = coarse.freq_hz[int(np.argmin(np.abs(coarse.return_difference())))]
    fine = linear_scan(sim, 3, "G3", np.arange(f0 - 2.0, f0 + 2.0001, 0.1))
    ph = np.unwrap(np.angle(fine.return_difference()))
    return ph[-1] - ph[0]


def td_growth(ieee9, params, c_p, f_dq):
    """G3's power in ±30 Hz of the mode after a 1 MW load step: its envelope's rate (1/s)."""
    p = copy.deepcopy(params)
    for g in IBR3:
        p[g].ibr.c_p = c_p
    r = run_study(ieee9, p, IBR3, [LoadStepEvent(0.1, 5, 0.01, 0.0, "k")], t_end=2.0, dt=50e-6, output_dt=50e-6,
                  capture_cycles=0)
    t, y = r.sim.t(), r.sim.inverter_alg("G3", L.P)
    m = (t >= 0.5) & (t <= 1.9)
    y, t = y[m] - y[m].mean(), t[m]
    fr = np.fft.rfftfreq(y.size, 50e-6)
    band = np.fft.irfft(np.where(np.abs(fr - f_dq) < 30.0, np.fft.rfft(y), 0.0), y.size)
    inner = (t > t[0] + 0.1) & (t < t[-1] - 0.1)
    return np.polyfit(t[inner], np.log(np.abs(hilbert(band))[inner]), 1)[0]


@pytest.mark.parametrize("c_p,stable", [(0.2, True), (0.3, False)])
def test_nyquist_predicts_the_time_domain(ieee9, ieee9_params, c_p, stable):
    """Near the limit (c_P = 0.25, docs/vsg-tuning.md item 6): the generalized Nyquist
    criterion on G3's admittance and the rest of the grid's impedance, at the filter
    resonance's positive-sequence member (about 1367.5 Hz in the dq frame), against
    the time domain's growth of that oscillation, and against the closed loop's own
    modes. The criterion's premise, that the unit against a stiff bus and the rest
    of the grid are each stable on their own, is assumed here, not checked."""
    from zigrid_cli.analysis.modes import analyse

    sim = ibr_sim(ieee9, ieee9_params, c_p)
    dphi = winding_across_resonance(sim, 1355.0, 1380.0)
    assert abs(abs(dphi) - math.pi) < 0.6, dphi
    predicted_stable = dphi > 0
    sigma_td = td_growth(ieee9, ieee9_params, c_p, 1367.5)
    assert (sigma_td < 0) == stable
    assert predicted_stable == stable
    # the closed loop's own modes say the same
    assert (not analyse(sim, fmax=2000.0).unstable()) == stable
