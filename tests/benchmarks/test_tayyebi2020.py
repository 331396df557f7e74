"""The Tayyebi et al. 2020 benchmark's sweeps (scenarios/benchmarks/tayyebi2020/) load
and resolve every case as the runs will, the 2.25 pu grid variant is what
scripts/tayyebi2020_constz.py makes, and the report's metrics (scripts/tayyebi2020_report.py)
give the nadir and the 250 ms RoCoF of a closed-form frequency trace. No simulation."""

from __future__ import annotations

import importlib.util
import math
from pathlib import Path

import numpy as np
import pytest

from zigrid_cli.configs import scenarios_dir
from zigrid_cli.sweep import load_sweep

ROOT = Path(__file__).resolve().parents[2]
BENCH = scenarios_dir() / "benchmarks" / "tayyebi2020"


def _script(name: str):
    spec = importlib.util.spec_from_file_location(name, ROOT / "scripts" / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="module")
def report():
    return _script("tayyebi2020_report")


def test_the_sweep_resolves_every_case(report):
    loaded = load_sweep(BENCH / "sweep.yaml")
    controls = {**report.CONTROLS, **report.EXTRA}
    assert [c[0] for c in loaded.cases] == [f"tayyebi2020-{c}-{s}" for c in controls for s in report.STEPS]
    for name, rs in loaded.resolved.items():
        control, step = name[len("tayyebi2020-"):].rsplit("-", 1)
        assert rs.grid.name == "tayyebi2020" and rs.kinds["G1"] == "sg", name
        (ev,) = rs.scenario.events
        assert ev.bus == 7 and ev.at == report.T_STEP and ev.p_mw == pytest.approx(100 * report.STEPS[step]), name
        assert rs.scenario.simulation.t_end == 10.0 and rs.scenario.simulation.inverter_model == "averaged"
        for u in ("G2", "G3"):
            if control == "sg":
                assert rs.kinds[u] == "sg"
                continue
            ibr = rs.params[u].ibr
            assert rs.kinds[u] == "ibr" and ibr.control.control == control.split("-")[0], name
            if control == "vsm":
                assert (ibr.control.h_s, ibr.control.d_pu) == (1.0, 100.0)  # the unit file's _vsm set
            if control == "droop-vsmeq":  # the VSM's equivalent droop: m_p = 1/D, tau_pf = 2H/D
                assert (ibr.control.m_p, ibr.control.tau_pf_s) == (0.01, 0.02)
            if control == "matching":
                assert (ibr.dc_link.kind, ibr.dc_link.k_ff, ibr.dc_link.k_dc) == ("capacitor", 0.0, 100.0)
            else:
                assert ibr.dc_link.kind == "ideal"


def test_the_dc_limit_and_half_step_sweeps_resolve(report):
    loaded = load_sweep(BENCH / "sweep-dclimit.yaml")
    assert len(loaded.cases) == len(report.DC_CONTROLS) * len(report.GOVERNORS)
    for name, rs in loaded.resolved.items():
        assert {u.name: u.p_mw for u in rs.grid.units if not u.slack} == {"G2": 75.0, "G3": 75.0}  # ps = 2.25/3
        assert rs.scenario.events[0].p_mw == 90.0
        for u in ("G2", "G3"):
            dc = rs.params[u].ibr.dc_link
            assert (dc.kind, dc.i_max_pu, dc.i_min_pu, dc.k_dc) == ("capacitor", 1.2, -1.2, 100.0), name
            assert dc.k_ff == (0.0 if "matching" in name else 1.0), name
        assert rs.params["G1"].sg.governor.t1_s == (1.0 if name.endswith("tau1s") else 5.0), name
    half = load_sweep(BENCH / "sweep-halfstep.yaml")
    assert len(half.cases) == 4
    assert all(rs.scenario.simulation.dt == 5e-5 for rs in half.resolved.values())


def test_the_grid_variant_is_the_scripts(tmp_path):
    out = tmp_path / "grid.yaml"
    _script("tayyebi2020_constz").write_variant(2.25, out)
    assert out.read_text() == (BENCH / "grid-base2.25.yaml").read_text()


@pytest.mark.parametrize("a,tau", [(0.5, 0.4), (1.2, 0.1), (0.3, 2.0)])
def test_nadir_and_rocof_of_a_closed_form_trace(report, a, tau):
    """f = 50 - a (1 - exp(-(t - t_s)/tau)) after the step at t_s: the nadir (at t_end)
    a (1 - exp(-(t_end - t_s)/tau)); the steepest 250 ms window starts at the step:
    RoCoF = (a/tau) (tau/0.25) (1 - exp(-0.25/tau))."""
    t_s, t_end = 1.0, 30.0
    t = np.arange(0.0, t_end + 1e-9, 1e-3)
    f = np.where(t < t_s, 50.0, 50.0 - a * (1.0 - np.exp(-(t - t_s) / tau)))
    assert report.nadir_hz(t, f, t_s) == pytest.approx(a * (1 - math.exp(-(t_end - t_s) / tau)), rel=1e-12)
    want = (a / tau) * (tau / 0.25) * (1 - math.exp(-0.25 / tau))
    assert report.rocof_hz_s(t, f, t_s) == pytest.approx(want, rel=1e-9)
    # the window never starts before the step: a ramp that ended before it does not count
    g = np.where(t < 0.5, 50.0 - 10.0 * t, 45.0)
    assert report.rocof_hz_s(t, g, t_s) == 0.0
    # a rise counts as much as a fall (|f* - f|, |df/dt|)
    assert report.nadir_hz(t, 100.0 - f, t_s) == pytest.approx(report.nadir_hz(t, f, t_s))
    assert report.rocof_hz_s(t, 100.0 - f, t_s) == pytest.approx(want, rel=1e-9)
