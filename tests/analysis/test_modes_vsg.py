"""Grid-forming inverters: the modes of the EMT model against closed forms, the
phasor linearisation of docs/vsg-tuning.md, and the time domain.

- 3 dynamic VSGs on the 9-bus, inside their limits (α = α_min, the paper's swing
  law with 2H = τ_ω/α and D = 1/α on each rating). Every unit has the same
  D/(2H) = 1/τ_ω, so the linearised swing equations M θ'' + D θ' + K θ = 0
  (M, D proportional) have the common mode θ' = ω_c with λ = −1/τ_ω exactly,
  whatever the network, the free angle λ = 0, and for every oscillatory pair
  Re λ = −1/(2τ_ω). The network and voltage loops perturb the last slightly.
- One VSG against an infinite bus: the eigenvalue of analysis/vsg_smib.py (the
  paper's equations with a phasor network and the voltage loop, the model of
  docs/vsg-tuning.md) at the operating point after a 5 MW load step, which zigrid
  linearises at t = 30 s of the run (``at``): frequency within 2 %, ζ within 0.01.
- The voltage PI's c_P = 0.5 (docs/vsg-tuning.md item 6): the analysis finds an
  unstable mode near 1.4 kHz in the filters of the units, G3's most; the time
  domain shows that mode growing at the same rate and frequency; with c_P = 0.2 it
  is stable.
"""

from __future__ import annotations

import copy

import numpy as np
import pytest
from scipy.signal import hilbert

from tests.inverters.test_smib_small_signal import GRID, STEP_MW, STEP_T, XINF, ibr_params, linear_mode
from zigrid_cli.analysis.modes import analyse
from zigrid_cli.events import LoadStepEvent
from zigrid_cli.grid.units import SourceParams, UnitParams
from zigrid_cli.inverters import layout as L
from zigrid_cli.solver.study import prepare_study, run_study

IBR3 = {g: "ibr" for g in ("G1", "G2", "G3")}


def vsg_modes(ieee9, params, dt=50e-6, fmax=5.0):
    _, _, sim = prepare_study(ieee9, params, IBR3, [], t_end=1.0, dt=dt, record_every=10**9)
    return analyse(sim, fmax=fmax)


def test_three_vsms_swing_law(ieee9, ieee9_params):
    tau = {ieee9_params[g].ibr.control.tau_omega for g in IBR3}
    assert len(tau) == 1
    tau = tau.pop()
    ms = vsg_modes(ieee9, ieee9_params)
    kinds = [ms.kind(k) for k in range(len(ms))]
    assert kinds.count("zero") == 1  # the free angle
    # the common mode: all three frequencies together, λ = -1/τ_ω
    common = [k for k in range(len(ms)) if kinds[k] == "real"
              and {n.split()[1] for n, _ in ms.participation_by(k, "state")[:3]} == {"W"}]
    assert len(common) == 1
    assert ms.sigma[common[0]] == pytest.approx(-1 / tau, rel=0.005)
    # the electromechanical pairs: Re λ = -1/(2 τ_ω), within the network's and voltage loops' 10 %
    em = [k for k in range(len(ms)) if kinds[k] == "oscillatory" and ms.freq_hz[k] < 2.0 and ms.sigma[k] > -10]
    assert len(em) == 2
    for k in em:
        assert ms.sigma[k] == pytest.approx(-0.5 / tau, rel=0.1)
        states = {n.split()[1] for n, _ in ms.participation_by(k, "state")[:4]}
        assert states <= {"W", "THETA"}


def test_smib_vsg_against_the_phasor_linearisation():
    alpha = 0.005
    lam = linear_mode(alpha)  # after the step, at its equilibrium
    params = {
        "G1": UnitParams(rating_mva=100.0, source=SourceParams(x_pu=0.1), ibr=ibr_params(alpha)),
        "INF": UnitParams(rating_mva=1e4, source=SourceParams(x_pu=XINF)),
    }
    ev = [LoadStepEvent(STEP_T, 2, STEP_MW / 100.0, 0.0, "step")]
    r = run_study(GRID, params, {"G1": "ibr", "INF": "source"}, ev, t_end=30.0, dt=50e-6, record_every=10**9,
                  capture_cycles=0)
    ms = analyse(r.sim, fmax=5.0)
    k = min((k for k in range(len(ms)) if ms.kind(k) == "oscillatory"), key=lambda k: abs(ms.exponent[k] - lam))
    f_want = lam.imag / (2 * np.pi)
    z_want = -lam.real / abs(lam)
    assert abs(ms.freq_hz[k] - f_want) < 0.02 * f_want, (ms.exponent[k], lam)
    assert abs(ms.damping_ratio[k] - z_want) < 0.01, (ms.exponent[k], lam)


def with_cp(params, c_p):
    out = copy.deepcopy(params)
    for g in IBR3:
        out[g].ibr.c_p = c_p
    return out


def filter_mode(ms):
    """The least damped mode above 1 kHz."""
    return min((k for k in range(len(ms)) if ms.kind(k) == "oscillatory" and 1000 < ms.freq_hz[k]),
               key=lambda k: ms.damping_ratio[k])


@pytest.fixture(scope="module")
def cp_modes(ieee9, ieee9_params):
    return {c_p: vsg_modes(ieee9, with_cp(ieee9_params, c_p), fmax=2000.0) for c_p in (0.2, 0.5)}


def test_voltage_gain_instability_is_found(cp_modes):
    ms = cp_modes[0.5]
    k = filter_mode(ms)
    assert ms.sigma[k] > 1.0 and ms.stable(k) is False
    assert ms.unstable() and all(1000 < ms.freq_hz[j] < 2000 for j in ms.unstable())
    # its participants: G3's filter capacitor and bridge reactor and its transformer
    units = ms.participation_by(k, "unit")
    assert units[0][0] == "G3" and units[0][1] > 0.5
    elems = [n for n, _ in ms.participation_by(k, "element")[:2]]
    assert set(elems) == {"G3", "T3-9"}, elems
    # and with the default gain it decays
    ms2 = cp_modes[0.2]
    k2 = min(range(len(ms2)), key=lambda j: abs(ms2.freq_hz[j] - ms.freq_hz[k]))
    assert abs(ms2.freq_hz[k2] - ms.freq_hz[k]) < 1.0
    assert ms2.sigma[k2] < 0 and not ms2.unstable()


def test_voltage_gain_instability_in_the_time_domain(ieee9, ieee9_params, cp_modes):
    """A 1 MW load step with c_P = 0.5: G3's power in the band of the mode (±30 Hz)
    grows at the mode's rate (within 10 %) and oscillates at its frequency (within
    0.5 %; P is a quantity of the dq frame, in which the mode's frequency is given)."""
    ms = cp_modes[0.5]
    k = filter_mode(ms)
    f, sigma = ms.freq_hz[k], ms.sigma[k]
    r = run_study(ieee9, with_cp(ieee9_params, 0.5), IBR3, [LoadStepEvent(0.1, 5, 0.01, 0.0, "k")], t_end=2.0,
                  dt=50e-6, output_dt=50e-6, capture_cycles=0)
    t = r.sim.t()
    p = r.sim.inverter_alg("G3", L.P)
    m = (t >= 0.5) & (t <= 1.9)
    y, tt = p[m] - p[m].mean(), t[m]
    Y = np.fft.rfft(y)
    fr = np.fft.rfftfreq(y.size, 50e-6)
    band = np.fft.irfft(np.where(np.abs(fr - f) < 30.0, Y, 0.0), y.size)
    a = hilbert(band)
    inner = (tt > tt[0] + 0.1) & (tt < tt[-1] - 0.1)
    s_td = np.polyfit(tt[inner], np.log(np.abs(a[inner])), 1)[0]
    f_td = np.polyfit(tt[inner], np.unwrap(np.angle(a))[inner], 1)[0] / (2 * np.pi)
    assert abs(f_td - f) < 0.005 * f, (f_td, f)
    assert abs(s_td - sigma) < 0.1 * sigma, (s_td, sigma)
