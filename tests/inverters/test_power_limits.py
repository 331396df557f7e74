"""The dynamic VSG holds its power limits (issue 5): when the demand on the unit
exceeds P_max its output settles at P_max and γ returns towards 0; the same at
P_min; without the γ mechanism (c_α = c_θ = c_ω = 0) the limit is violated.

System: a 100 MW inverter (P_min 0) at bus 1 behind its transformer to bus 2, which
has 50 MW of load and, through a line, a 1000 MVA synchronous unit (GENROU, IEEE T1
exciter, TGOV1 with 5 % droop) at bus 4, and a second load bus 5. The synchronous
unit sets the frequency: after a load change it settles off 60 Hz (droop, no AGC),
which is the paper's setting (a power deficit or surplus, Section II).

- P_max: the inverter runs at 90 MW; 60 MW more load at bus 2.
- P_min: the inverter runs at 10 MW; the line to the 60 MW load at bus 5 opens.

Independent check of the settling point: the paper's stationary-point equations
with θ following the grid (dθ/dt = ω_b ω_g): ω − c_ω γ = ω_g and
ω = α (P_ref − P), α = clip(α_min + c_α |γ|, α_min, α_max), P = P_lim + γ, hence
c_ω γ − α(γ) (P_ref − P_lim − γ) = −ω_g.
"""

from __future__ import annotations

import copy

import numpy as np
import pytest

from zigrid_cli.grid.model import Grid
from zigrid_cli.grid.units import SourceParams, UnitParams
from zigrid_cli.inverters import layout as L
from zigrid_cli.inverters.controls.dynamic_vsg import DynamicVsgParams
from zigrid_cli.inverters.unit import IbrParams
from zigrid_cli.machines import layout as M
from zigrid_cli.machines.models.genrou import GenrouParams
from zigrid_cli.machines.unit import SgParams
from zigrid_cli.events import LineOpenEvent, LoadStepEvent
from zigrid_cli.solver.study import run_study

K = 1000.0 / 247.5  # the 9-bus G1 machine scaled to 1000 MVA (data on the 100 MVA base)


def grid(p_ibr: float) -> Grid:
    return Grid.model_validate({
        "name": "ibr-sg", "frequency_hz": 60.0, "s_base_mva": 100.0,
        "buses": [{"id": 1, "v_base_kv": 16.5}, {"id": 2, "v_base_kv": 230.0}, {"id": 3, "v_base_kv": 230.0},
                  {"id": 4, "v_base_kv": 18.0}, {"id": 5, "v_base_kv": 230.0}],
        "transformers": [{"from": 1, "to": 2, "x_pu": 0.0625}, {"from": 4, "to": 3, "x_pu": 0.0576 / K}],
        "lines": [{"from": 2, "to": 3, "r_pu": 0.01, "x_pu": 0.085, "b_pu": 0.176},
                  {"from": 2, "to": 5, "r_pu": 0.01, "x_pu": 0.085, "b_pu": 0.176}],
        "loads": [{"bus": 2, "p_mw": 50.0, "q_mvar": 10.0}, {"bus": 5, "p_mw": 60.0, "q_mvar": 10.0}],
        "units": [{"name": "G1", "bus": 1, "p_mw": p_ibr, "v_set_pu": 1.02, "rating_mva": 100.0},
                  {"name": "G2", "bus": 4, "slack": True, "v_set_pu": 1.02, "rating_mva": 1000.0}],
    })


def params(ieee9_params, ctrl: DynamicVsgParams) -> dict[str, UnitParams]:
    g1 = ieee9_params["G1"].sg
    m = g1.machine.model_dump()
    for k in ("xd_pu", "xq_pu", "xd1_pu", "xq1_pu", "xd2_pu", "xq2_pu", "xl_pu", "ra_pu"):
        m[k] /= K
    m["h_s"] *= K
    sg = SgParams(machine=GenrouParams(**{k: v for k, v in m.items() if k != "model"}),
                  exciter=copy.deepcopy(g1.exciter), governor=copy.deepcopy(g1.governor))
    return {
        "G1": UnitParams(rating_mva=100.0, source=SourceParams(x_pu=0.1),
                         ibr=IbrParams(p_max_mw=100.0, p_min_mw=0.0, q_max_mvar=100.0, control=ctrl)),
        "G2": UnitParams(rating_mva=1000.0, source=SourceParams(x_pu=0.0608 / K), sg=sg),
    }


def run(ieee9_params, ctrl, p_ibr, event):
    r = run_study(grid(p_ibr), params(ieee9_params, ctrl), {"G1": "ibr", "G2": "sg"}, [event],
                  t_end=12.0, dt=50e-6, output_dt=5e-3)
    sim = r.sim
    t = sim.t()
    p = sim.inverter_alg("G1", L.P)  # pu on the 100 MW rating
    g = sim.inverter_state("G1", L.GAMMA)
    w_g = sim.unit_state("G2", M.OMEGA) - 1.0
    return t, p, g, sim.inverter_alg("G1", L.ALPHA), w_g


CASES = {
    "p_max": (90.0, LoadStepEvent(1.0, 2, 0.6, 0.1, "step"), 1.0),
    "p_min": (10.0, LineOpenEvent(1.0, "2-5"), 0.0),
}


def settled_gamma(ctrl: DynamicVsgParams, w_g: float, p_ref: float, p_lim: float) -> float:
    """Solve c_ω γ − α(γ) (p_ref − p_lim − γ) = −w_g for γ (the stationary point above)."""
    from scipy.optimize import brentq

    def alpha(g):
        return min(max(ctrl.alpha_min + ctrl.c_alpha * abs(g), ctrl.alpha_min), ctrl.alpha_max)

    f = lambda g: ctrl.c_omega * g - alpha(g) * (p_ref - p_lim - g) + w_g  # noqa: E731
    return brentq(f, -0.5, 0.5)


@pytest.mark.parametrize("case", sorted(CASES))
def test_output_settles_at_the_limit(ieee9_params, case):
    p_ibr, ev, p_lim = CASES[case]
    ctrl = DynamicVsgParams()
    t, p, g, alpha, w_g = run(ieee9_params, ctrl, p_ibr, ev)
    end = t > t[-1] - 1.0
    assert abs(w_g[end].mean()) > 5e-4  # the grid really is off 60 Hz (> 0.03 Hz)
    assert np.all(np.abs(p[end] - p_lim) < 0.01)  # within 1 % of the rating
    assert np.abs(g).max() > 2 * np.abs(g[end]).max()  # γ rose, then went back towards 0 (not to 0: the grid is off 60 Hz)
    expected = settled_gamma(ctrl, w_g[end].mean(), p_ibr / 100.0, p_lim)
    print(case, "P end", p[end].mean(), "gamma end", g[end].mean(), "expected", expected, "peak", np.abs(g).max(), "w_g", w_g[end].mean())
    assert g[end].mean() == pytest.approx(expected, rel=0.1, abs=2e-4)
    assert alpha.max() <= ctrl.alpha_max + 1e-12


@pytest.mark.parametrize("case", sorted(CASES))
def test_without_the_gamma_mechanism_the_limit_is_violated(ieee9_params, case):
    p_ibr, ev, p_lim = CASES[case]
    ctrl = DynamicVsgParams(c_alpha=0.0, c_theta=0.0, c_omega=0.0)
    t, p, g, alpha, w_g = run(ieee9_params, ctrl, p_ibr, ev)
    end = t > t[-1] - 1.0
    # isochronous with a fixed angle: the grid's angle drifts away and the power follows it
    assert np.all(np.abs(p[end] - p_lim) > 0.05)
    assert np.all((p[end] - p_lim) * (1.0 if p_lim > 0.5 else -1.0) > 0)  # beyond the limit, not short of it
