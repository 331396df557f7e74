"""Power flow of the IEEE 9-bus system against pandapower and the published solution."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

REF = json.loads((Path(__file__).parent / "reference" / "ieee9_pandapower.json").read_text())


def test_against_pandapower(ieee9, ieee9_pf):
    for k, bus in enumerate(ieee9.buses):
        ref = REF["buses"][str(bus.id)]
        assert abs(ieee9_pf.vm()[k] - ref["vm_pu"]) < 1e-6, bus.id
        assert abs(ieee9_pf.va_deg()[k] - ref["va_degree"]) < 1e-4, bus.id
    for name, ref in REF["units"].items():
        s = ieee9_pf.unit_s[name] * ieee9.s_base_mva
        assert abs(s.real - ref["p_mw"]) < 1e-4 and abs(s.imag - ref["q_mvar"]) < 1e-4, name


def test_against_published_solution(ieee9, ieee9_pf):
    """Sauer & Pai / Anderson & Fouad, rounded to the digits printed."""
    vm = dict(zip([b.id for b in ieee9.buses], ieee9_pf.vm()))
    published = {4: 1.026, 5: 0.996, 6: 1.013, 7: 1.026, 8: 1.016, 9: 1.032}
    for bus, v in published.items():
        assert abs(vm[bus] - v) <= 0.0005 + 1e-12, bus
    units = {"G1": (71.6, 27.0), "G2": (163.0, 6.7), "G3": (85.0, -10.9)}
    for name, (p, q) in units.items():
        s = ieee9_pf.unit_s[name] * ieee9.s_base_mva
        assert abs(s.real - p) <= 0.05 + 1e-9 and abs(s.imag - q) <= 0.05 + 1e-9, name


def test_power_balance(ieee9, ieee9_pf):
    """Generation = load + losses, losses = sum of I^2 R over the series branches."""
    idx = ieee9.bus_index()
    v = ieee9_pf.v
    losses = 0.0
    for ln in ieee9.lines:
        i = (v[idx[ln.from_bus]] - v[idx[ln.to_bus]]) / complex(ln.r_pu, ln.x_pu)
        losses += abs(i) ** 2 * ln.r_pu
    gen = sum(s.real for s in ieee9_pf.unit_s.values())
    load = sum(ld.p_mw for ld in ieee9.loads) / ieee9.s_base_mva
    assert gen - load == pytest.approx(losses, abs=1e-10)
    assert losses * ieee9.s_base_mva == pytest.approx(REF["branch_losses_mw"], abs=1e-6)


def test_converges_quadratically(ieee9_pf):
    """Newton's method with an exact Jacobian: e_{k+1} <= C e_k^2 once close."""
    h = ieee9_pf.mismatch_history
    assert len(h) >= 3
    for e0, e1 in zip(h[1:], h[2:]):
        if e1 < 1e-13:  # round-off floor
            break
        assert e1 <= 10 * e0**2, h
