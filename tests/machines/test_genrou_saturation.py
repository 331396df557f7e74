"""GENROU saturation (machines/models/genrou.py): the curve through PSS/E's two data, and a
saturated grid that stays on its power flow. Its dynamics and its equilibrium field
voltage against ANDES: tests/grid/test_psse_dynamics.py (ieee14)."""

from __future__ import annotations

import copy

import numpy as np
import pytest
from pydantic import ValidationError

from zigrid_cli.machines import layout as L
from zigrid_cli.machines.models.genrou import GenrouSaturation
from zigrid_cli.solver.study import run_study


@pytest.mark.parametrize("s10,s12", [(0.09, 0.38), (0.03, 0.4), (0.1, 0.2)])
def test_curve_through_both_points(s10, s12):
    """PSS/E's definition: S_e(1.0) = S(1.0), S_e(1.2) = S(1.2), and S_e(psi) psi a
    parabola B (psi - A)^2, zero below A."""
    s = GenrouSaturation(s10=s10, s12=s12)
    assert s.factor(1.0) == pytest.approx(s10, rel=1e-12)
    assert s.factor(1.2) == pytest.approx(s12, rel=1e-12)
    a, b = s.ab()
    assert 0.0 < a < 1.0 and s.factor(0.5 * a) == 0.0
    psi = np.linspace(a, 2.0, 7)[1:]
    assert [s.factor(p) * p for p in psi] == pytest.approx(b * (psi - a) ** 2, rel=1e-12)


def test_no_saturation_and_bad_curves():
    assert GenrouSaturation(s10=0.0, s12=0.38).factor(1.5) == 0.0  # S(1.0) = 0: none
    for s10, s12 in ((0.5, 0.4), (0.12, 0.1), (0.1, 0.11), (0.1, 0.12), (-0.1, 0.3), (0.1, 0.0)):
        with pytest.raises(ValidationError):
            GenrouSaturation(s10=s10, s12=s12)


def test_saturated_nine_bus_flat_start(ieee9, ieee9_params):
    """The 9-bus units with a typical curve (S_e 0.09-0.2 at their fluxes) start in
    equilibrium: 5 s without an event, frequency, power and field voltage stay put
    (each part of the initialisation left out made a drift), the field voltage above
    the unsaturated one (by 0.08-0.10 pu here)."""
    sat = copy.deepcopy(ieee9_params)
    for p in sat.values():
        p.sg.machine.saturation = GenrouSaturation(s10=0.09, s12=0.38)
    r0 = run_study(ieee9, ieee9_params, {}, [], t_end=0.01, dt=50e-6, output_dt=5e-3)
    r = run_study(ieee9, sat, {}, [], t_end=5.0, dt=50e-6, output_dt=5e-3)
    for u in r.study.units:
        f = 60.0 * r.sim.unit_state(u.name, L.OMEGA)
        assert np.max(np.abs(f - 60.0)) < 1e-6, u.name
        p = r.sim.unit_alg(u.name, L.PE)
        assert abs(p[0] - r.pf.unit_s[u.name].real) < 1e-4, u.name  # the discretised network's steady state
        assert np.max(np.abs(p - p[0])) < 1e-9, u.name
        efd = r.sim.unit_alg(u.name, L.VF)
        assert np.max(np.abs(efd - efd[0])) < 1e-9, u.name
        assert efd[0] > r0.sim.unit_alg(u.name, L.VF)[0] + 0.05, u.name  # a saturated machine needs more field
