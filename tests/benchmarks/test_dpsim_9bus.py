"""benchmarks/dpsim_9bus.py builds the 3-SG 9-bus in DPsim and holds its power-flow
operating point for 0.2 s. Skipped unless dpsim is installed (the optional extra
``.[dpsim]``); the main suite does not need it."""

from __future__ import annotations

import importlib.util
import shutil
from pathlib import Path

import pytest

pytest.importorskip("dpsim")
pytest.importorskip("yaml")

ROOT = Path(__file__).resolve().parents[2]


def _bench():
    spec = importlib.util.spec_from_file_location("dpsim_9bus", ROOT / "benchmarks" / "dpsim_9bus.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_dpsim_9bus_power_flow_and_flat_start():
    d = _bench()
    sim, info = d.build(load_step=False, t_sim=0.2)
    # DPsim's power flow of the same grid: the set-points hold
    assert abs(abs(info["vpf"][1]) - 1.04) < 1e-6
    assert abs(info["spf"]["G2"].real - 1.63) < 1e-6
    _, loop_s, _ = d.timed_loop(sim, 0.2)
    shutil.rmtree(info["logdir"], ignore_errors=True)
    assert loop_s > 0
    chk = d.check_run(load_step=False, t_sim=0.2)
    assert chk["max_abs_freq_dev_hz"] < 0.01
    assert chk["max_abs_terminal_v_dev_pu"] < 1e-3
