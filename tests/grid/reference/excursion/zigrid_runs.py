"""zigrid runs of the classical-machine cases of ``cases.py`` (the project's Python,
not ANDES's): every unit ``kind: sg`` with the two-axis machine as the classical
model (Xd = Xq = X'd = X'q = the case's X'd on the system base, no exciter, governor
or stabiliser: E' constant in both axes, docs/grids.md GENCLS row), constant
mechanical torque, the grid's constant-impedance loads, Delta t = 50 us.

``stator_speed_voltage`` False: the phasor-like stator (EMF j psi'', T_e = P_e);
True: zigrid's default EMT stator (EMF j w psi'', T_e = P_e / w).
"""

from __future__ import annotations

import numpy as np

from tests.grid.reference.excursion.cases import CASES, S_BASE, T_EVENT
from dataclasses import dataclass

from zigrid_cli.events import LineOpenEvent, UnitTripEvent
from zigrid_cli.events.line_switching import line_devices
from zigrid_cli.grid import load_grid
from zigrid_cli.grid.units import load_unit_params
from zigrid_cli.machines.models.two_axis import TwoAxisParams
from zigrid_cli.machines.unit import SgParams
from zigrid_cli.solver.measure import positive_sequence
from zigrid_cli.solver.study import run_study
from zigrid_cli.solver.verdict import coi, unit_series


def classical_params(case: str, grid, speed_voltage: bool = False):
    c = CASES[case]
    base = load_unit_params(grid)
    out = {}
    for name, p in base.items():
        g = int(name[1:])
        x = c['xd1'][g] * S_BASE / c['sn']
        m = TwoAxisParams(h_s=c['units'][g] * c['sn'] / S_BASE, d_pu=0.0, ra_pu=0.0,
                          stator_speed_voltage=speed_voltage, xd_pu=x, xq_pu=x, xd1_pu=x, xq1_pu=x,
                          td10_s=1.0, tq10_s=1.0)
        out[name] = p.model_copy(update={"sg": SgParams(machine=m)})
    return out


@dataclass(frozen=True)
class LineOpenNow(LineOpenEvent):
    """Both breakers of the line open, every pole at once at ``at`` (as a phasor tool
    switches), not each at its current zero."""

    def actions(self, grid):
        devs = line_devices(grid, self.line)

        def act(sim) -> None:
            for d in devs:
                sim.open(d, immediate=True)

        return [(self.at, f"line {self.line} open (all poles)", act)]


@dataclass(frozen=True)
class UnitTripNow(UnitTripEvent):
    """The unit's breaker open, every pole at once at ``at``."""

    def actions(self, grid):
        return [(self.at, f"unit {self.unit} trip (all poles)", lambda sim: sim.open(f"UNIT {self.unit}", immediate=True))]


def events(case: str, at_current_zero: bool = False):
    """The case's event at T_EVENT: every pole at once (default, as ANDES and the phasor
    reference switch) or, ``at_current_zero``, zigrid's default (each pole at its next
    current zero, up to half a cycle later)."""
    c = CASES[case]
    if c['trip']:
        cls = UnitTripEvent if at_current_zero else UnitTripNow
        return [cls(T_EVENT, f"G{c['trip']}")]
    cls = LineOpenEvent if at_current_zero else LineOpenNow
    return [cls(T_EVENT, f"{a}-{b}") for a, b in c['open_lines']]


def run(case: str, speed_voltage: bool = False, t_end: float | None = None, dt: float = 50e-6,
        at_current_zero: bool = False):
    """time (s), {island key: COI frequency (Hz)}, {bus: |V| positive sequence (pu)}."""
    c = CASES[case]
    grid = load_grid(c['grid'])
    r = run_study(grid, classical_params(case, grid, speed_voltage), {}, events(case, at_current_zero),
                  t_end=t_end or c['t_end'], dt=dt, output_dt=1e-3)
    assert r.sim.status not in ("diverged", "interrupted"), r.sim.status
    sim, t = r.sim, r.sim.t()
    names = unit_series(sim, grid)[0]
    f = {}
    for key, members in c['islands'].items():
        idx = [names.index(f"G{g}") for g in members]
        f[key] = coi(sim, grid, idx)[0]
        f[key] = np.where(t <= T_EVENT, coi(sim, grid)[0], f[key])  # before the event: the whole grid
    v = {b: np.abs(positive_sequence(sim.bus_v(b), t, sim.omega)) for b in c['csv_buses']}
    return t, f, v
