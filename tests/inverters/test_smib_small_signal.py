"""One dynamic-VSG inverter against an infinite bus: the simulated small-signal
response against the eigenvalues of the linearised equations (issue 5: decay rate
and oscillation frequency within 5 %).

System: a 100 MW inverter at a 16.5 kV bus, its step-up transformer (X 0.0625), a
line (0.01 + j0.085, B 0.176) to bus 3, where a source behind X = 1e-3 pu holds the
voltage at rated frequency; 20 MW + 5 Mvar at bus 2. The control runs with a
fixed α (α_min, inside its limits), so it has the electromechanical mode of a VSG
with 2H = τ_ω/α and D = 1/α; a 5 MW load step at bus 2 excites it.

Reference: ``zigrid_cli.analysis.vsg_smib``, the control's equations with an
algebraic (phasor) network, linearised by finite differences at the post-step
equilibrium — the paper's matrix A with the network and the voltage loop in it.
The EMT has the network's electromagnetic dynamics, which the linearisation
leaves out; their effect on a 0.3–0.9 Hz mode is well below 5 %. The decay rate is
close to −1/(2τ_ω) whatever the network; the frequency is the sharper check. The
parameters that act only on a limit (c_θ, c_ω, τ_γ) are not exercised here (that
needs a bus off its rated frequency); test_power_limits.py checks where they settle.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import curve_fit

from zigrid_cli.analysis.vsg_smib import SmibVsg
from zigrid_cli.grid.model import Grid
from zigrid_cli.grid.units import SourceParams, UnitParams
from zigrid_cli.inverters import layout as L
from zigrid_cli.inverters.controls.dynamic_vsg import DynamicVsgParams
from zigrid_cli.inverters.unit import IbrParams
from zigrid_cli.powerflow import solve_power_flow
from zigrid_cli.events import LoadStepEvent
from zigrid_cli.solver.study import run_study

GRID = Grid.model_validate({
    "name": "smib-ibr", "frequency_hz": 60.0, "s_base_mva": 100.0,
    "buses": [{"id": 1, "v_base_kv": 16.5}, {"id": 2, "v_base_kv": 230.0}, {"id": 3, "v_base_kv": 230.0}],
    "transformers": [{"from": 1, "to": 2, "x_pu": 0.0625}],
    "lines": [{"from": 2, "to": 3, "r_pu": 0.01, "x_pu": 0.085, "b_pu": 0.176}],
    "loads": [{"bus": 2, "p_mw": 20.0, "q_mvar": 5.0}],
    "units": [{"name": "G1", "bus": 1, "p_mw": 90.0, "v_set_pu": 1.02, "rating_mva": 100.0},
              {"name": "INF", "bus": 3, "slack": True, "v_set_pu": 1.0, "rating_mva": 1e4}],
})
XINF = 1e-3
STEP_T, STEP_MW = 0.2, 5.0


def ibr_params(alpha: float) -> IbrParams:
    return IbrParams(p_max_mw=100.0, q_max_mvar=100.0, control=DynamicVsgParams(alpha_min=alpha, alpha_max=max(alpha, 0.02)))


def emt_response(alpha: float) -> tuple[np.ndarray, np.ndarray]:
    params = {
        "G1": UnitParams(rating_mva=100.0, source=SourceParams(x_pu=0.1), ibr=ibr_params(alpha)),
        "INF": UnitParams(rating_mva=1e4, source=SourceParams(x_pu=XINF)),
    }
    ev = [LoadStepEvent(STEP_T, 2, STEP_MW / 100.0, 0.0, "step")]
    r = run_study(GRID, params, {"G1": "ibr", "INF": "source"}, ev, t_end=8.0, dt=50e-6, output_dt=2e-3)
    assert r.sim.status == "running" and r.sim.time >= 8.0 - 1e-9  # ran to the end
    return r.sim.t(), r.sim.inverter_state("G1", L.W)


def linear_mode(alpha: float) -> complex:
    """The least-damped eigenvalue, with every parameter taken from the same parameter
    objects the EMT run uses (so the two cannot silently describe different units)."""
    pf = solve_power_flow(GRID)
    v2 = abs(pf.bus_v(2))
    y_load = complex(0.20 + STEP_MW / 100.0, -0.05) / v2**2  # constant admittance at the power-flow voltage
    ib = ibr_params(alpha)
    c, fl = ib.control, ib.filter
    sr = ib.p_max_mw / GRID.s_base_mva
    sys = SmibVsg(sr=sr, z_f=complex(fl.r_pu, fl.x_pu) / sr, b_f=fl.b_pu * sr, z_tr=0.0625j, z_line=complex(0.01, 0.085),
                  b_line=0.176, z_inf=1j * XINF, y_load=y_load,
                  e_inf=pf.bus_v(3) + 1j * XINF * (pf.unit_s["INF"] / pf.bus_v(3)).conjugate(),
                  tau_m=ib.tau_m_s, c_p=ib.c_p, c_i=ib.c_i, tau_omega=c.tau_omega, alpha_min=c.alpha_min,
                  alpha_max=c.alpha_max, c_alpha=c.c_alpha, c_theta=c.c_theta, c_omega=c.c_omega, tau_gamma=c.tau_gamma)
    p0 = pf.unit_s["G1"].real
    sys, x0 = sys.equilibrium_inside(p0, abs(pf.bus_v(1)))
    ev = sys.eigenvalues(x0)
    osc = ev[ev.imag > 1e-3]
    return complex(osc[np.argmin(-osc.real / np.abs(osc))])  # the least damped pair


def fit_mode(t: np.ndarray, w: np.ndarray) -> tuple[float, float]:
    """σ and ω_d of ``c + A e^{σ t} cos(ω_d t + φ)`` fitted to w after the step's fast part."""
    m = t > STEP_T + 0.6
    t, w = t[m] - t[m][0], w[m]
    x = w - w[-len(w) // 10:].mean()
    zc = np.where(np.diff(np.sign(x)) != 0)[0]
    wd0 = np.pi / np.mean(np.diff(t[zc]))
    pk = [np.abs(x[a:b]).max() for a, b in zip(zc[:-1], zc[1:])]
    s0 = np.log(pk[-1] / pk[0]) / (t[zc[-1]] - t[zc[0]])
    f = lambda t, c, a, s, wd, ph: c + a * np.exp(s * t) * np.cos(wd * t + ph)  # noqa: E731
    p, _ = curve_fit(f, t, w, p0=[0.0, np.abs(x).max(), s0, wd0, 0.0], maxfev=20000)
    return p[2], abs(p[3])


@pytest.mark.parametrize("alpha", [0.005, 0.02])  # H = 100 / 25 s, D = 200 / 50 pu: the ends of the range
def test_decay_and_frequency_match_the_eigenvalues(alpha):
    lam = linear_mode(alpha)
    t, w = emt_response(alpha)
    sigma, wd = fit_mode(t, w)
    assert abs(sigma - lam.real) < 0.05 * abs(lam.real), (sigma, lam)
    assert abs(wd - lam.imag) < 0.05 * lam.imag, (wd, lam)
