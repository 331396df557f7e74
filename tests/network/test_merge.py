"""Folding a machine with its step-up transformer (network/merge.py): which pairs fold,
and that a folded run is the unfolded one to rounding.

The reference is the same network with every bus kept in the matrix
(``fold_units=False``): the two solve the same companion equations, the folded one
with two branches in series written as one (i = g u + h with g = 1/(r_T + r_M) and
each section's history kept), so their trajectories may differ only by rounding,
through a unit trip (the folded branch's breaker opening at current zero, or at
once), a fault and its clearing, a shortened step, and the critical-damping half
steps after each switching.

One exception, in the reference: the tripped unit's own exciter between its first
and last pole opening. A pole opens where its current crossed zero between two
steps, so the current it chops is small but not zero; unfolded, the transformer
keeps that current in its history and, the bus having nothing else on it, puts
L di/dt of it on the dead bus for the damped half step, which the exciter (still in
service until the last pole opens) measures. Folded, the open row has no current
and no voltage across its transformer section. That exciter's states are compared
loosely (1e-3 of their range; found 1e-5 to 1e-4), everything else to 1e-9.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from zigrid_cli.grid import load_grid
from zigrid_cli.grid.units import load_unit_params
from zigrid_cli.machines import layout as ML
from zigrid_cli.network import columns as C
from zigrid_cli.machines.unit import SgUnit
from zigrid_cli.network.builder import PHASES, NetworkBuilder
from zigrid_cli.network.companion import coefficients
from zigrid_cli.network.merge import plan_merge
from zigrid_cli.powerflow import solve_power_flow
from zigrid_cli.solver import Simulation
from zigrid_cli.solver.grid_network import FaultSpec, build_study_network

DT = 50e-6


def _study(name: str, faults=(), overrides=None):
    grid = load_grid(name)
    params = load_unit_params(grid)
    for unit, fn in (overrides or {}).items():
        fn(params[unit])
    pf = solve_power_flow(grid)
    return build_study_network(grid, pf, params, {}, faults=tuple(faults))


def _sim(st, fold: bool, t_max: float) -> Simulation:
    return Simulation(st.net, DT, t_max=t_max, record_every=20, units=st.units, fold_units=fold)


def _folded_units(sim: Simulation) -> set[str]:
    names = {k: u.name for u in sim.units for k in u.branches}
    return {names[int(k)] for k in sim.plan.fold_machine}


def test_the_9_bus_machines_fold_with_their_transformers():
    st = _study("ieee9")
    sim = _sim(st, True, 0.01)
    assert _folded_units(sim) == {"G1", "G2", "G3"}
    assert sim.plan.n_fold == 9  # three units, three phases
    # buses 1-3 leave the matrix: 6 nodes per phase instead of 9
    assert sorted(sim.factor.block_sizes()) == [6, 6, 6]
    net = st.net
    far = {net.node_names[int(sim.plan.f[c])].split(".")[0] for c in range(sim.plan.n_fold)}
    assert far == {"bus4", "bus7", "bus9"}
    assert np.all(sim.plan.wf[: sim.plan.n_fold] == 1.0)  # the 9-bus transformers have no tap


def test_a_faulted_bus_keeps_its_unit_apart():
    """A bus with a fault branch (or anything else) on it is not folded: the fault needs
    the node in the matrix."""
    sim = _sim(_study("ieee9", faults=[FaultSpec("F1", bus=1)]), True, 0.01)
    assert _folded_units(sim) == {"G2", "G3"}


def _g39_valve(p):
    # the RAW's slack produces less than the spreadsheet's valve minimum (docs/grids.md)
    p.sg.governor.v_min_pu = 0.0


def test_ieee39_folds_the_units_behind_a_transformer_only():
    """ieee39: G31's bus carries a load and G39's has lines, the four renewable plants
    sit on load buses; the other eight units are behind a transformer, most with an
    off-nominal tap on the network side, which becomes the folded row's weight."""
    st = _study("ieee39", overrides={"G39": _g39_valve})
    sim = _sim(st, True, 0.01)
    assert _folded_units(sim) == {"G30", "G32", "G33", "G34", "G35", "G36", "G37", "G38"}
    net = st.net
    for c in range(sim.plan.n_fold):
        j = int(sim.plan.fold_partner[c])
        assert sim.plan.wf[c] == net.wf[j]  # these transformers run from the network bus to the unit
    assert sorted(set(sim.plan.wf[: sim.plan.n_fold].round(4))) == [0.9346, 0.9756, 0.9911, 1.0]


def _run(st, fold: bool, fault: str | None, trip: str):
    sim = _sim(st, fold, 0.6)
    sim.advance_to(0.1)
    sim.open(f"UNIT {trip}")  # at its current zeros
    if fault is not None:
        sim.advance_to(0.2)
        sim.close(fault)
        sim.advance_to(0.3)
        sim.open(fault, immediate=True)
    sim.advance_to(0.6)
    assert sim.status == "running"
    return sim


@pytest.mark.parametrize("grid, fault, trip", [
    ("ieee9", "F5", "G2"),
    ("ieee39", "F16", "G32"),  # G32: behind a 0.9346 tap
])
def test_a_folded_run_is_the_unfolded_one_to_rounding(grid, fault, trip):
    bus = int(fault[1:])
    st = _study(grid, faults=[FaultSpec(fault, bus=bus, r_pu=0.05)],
                overrides={"G39": _g39_valve} if grid == "ieee39" else None)
    a, b = _run(st, False, fault, trip), _run(st, True, fault, trip)
    assert b.plan.n_fold > 0 and a.plan.n_fold == 0
    assert a.n_rows == b.n_rows
    n = a.n_rows
    va, vb = a.rec.v[:n], b.rec.v[:n]
    # every node, the folded buses (recovered after each solve) among them
    assert np.max(np.abs(va - vb)) <= 1e-9 * np.max(np.abs(va))
    m = [u.name for u in a.units].index(trip)
    _same_states(a, b, tripped=m)
    # the tripped unit is out on both sides, its poles opened at the same steps
    assert a.un.A[m, ML.IN_SERVICE] == 0.0 and b.un.A[m, ML.IN_SERVICE] == 0.0
    assert a.events == b.events
    assert sum("pole open at current zero" in e[1] for e in b.events) == 3


EXCITER = [ML.VM, ML.VR, ML.RF, ML.EFD, ML.XLL, ML.XI, ML.EQ1]


def _same_states(a: Simulation, b: Simulation, tripped: int | None = None) -> None:
    """Every state of every unit within 1e-9 of its range, the tripped unit's exciter
    (and E'q, which its field voltage drives) within 1e-3 (module docstring)."""
    n = a.n_rows
    for m in range(len(a.units)):
        for col in range(ML.N_STATE):
            xa, xb = a.rec.ux[:n, m, col], b.rec.ux[:n, m, col]
            tol = 1e-3 if (m == tripped and col in EXCITER) else 1e-9
            assert np.max(np.abs(xa - xb)) <= tol * max(1.0, np.max(np.abs(xa))), (a.units[m].name, col)


def _pair_network(tap: float, partner_from_bus: bool):
    """An EMF behind R-L at bus node 0, a tapped R-L to node 1, a resistor there."""
    nb = NetworkBuilder(frequency_hz=60.0)
    n0 = nb.add_node("bus")
    n1 = nb.add_node("far")
    k = nb.series_rl(n0, -1, 0.01, 0.2 / 377.0, name="M", emf=1.0 + 0.2j, driven=True)
    if partner_from_bus:  # from the bus to the far node: u_j = v_bus - tap v_far
        j = nb.series_rl(n0, n1, 0.005, 0.1 / 377.0, name="T", wt=-tap)
    else:  # from the far node to the bus: u_j = tap v_far - v_bus
        j = nb.series_rl(n1, n0, 0.005, 0.1 / 377.0, name="T", wf=tap)
    nb.resistor(n1, -1, 2.0, name="R")
    return nb.build(), k, j


@pytest.mark.parametrize("partner_from_bus", [False, True])
def test_the_folded_row_is_the_two_sections_in_series(partner_from_bus):
    """Either orientation of the series branch: the folded row's element voltage is
    w v_far - e, its conductance the series one, its sections' voltages add up."""
    tap = 0.95
    net, k, j = _pair_network(tap, partner_from_bus)
    coef = coefficients(net.kind, net.r, net.l, net.c, DT)
    plan = plan_merge(net, coef, set(), ground=net.n_nodes, fold=[(k,)])
    assert plan.n_fold == 1 and plan.classes[0] == 1
    assert plan.fold_partner[0] == j and plan.fold_node[0] == 0 and plan.f[0] == 1
    assert plan.wf[0] == pytest.approx(tap)
    gm, gt = coef[k, 0], coef[j, 0]
    assert plan.coefficients(coef)[0, 0] == pytest.approx(1.0 / (1.0 / gm + 1.0 / gt), rel=1e-15)
    sc = plan.section_coefficients(coef)
    assert sc[0, C.S_RT] == pytest.approx(1.0 / gt) and sc[0, C.S_RM] == pytest.approx(1.0 / gm)
    # element voltages of the original branches from node voltages: the row's is w v_far - e
    v = np.array([0.7, -0.3])
    e = 0.4
    u = np.zeros(net.n_branches)
    u[k] = v[0] - e
    u[j] = (v[0] - tap * v[1]) if partner_from_bus else (tap * v[1] - v[0])
    assert plan.element_voltage(u)[0] == pytest.approx(tap * v[1] - e, rel=1e-14)
    assert plan.partner_voltage(u)[0] == pytest.approx(tap * v[1] - v[0], rel=1e-14)


# -- a small grid with resistance in both sections (in the 9-bus both are pure
# inductances, which split the voltage in proportion whatever the split's error)

def _mini(variant: str, tap: float = 0.95, two_units: bool = False):
    """A unit at bus 1 behind a series branch T to bus 2 (a load, a line to a stiff
    source); ``variant``: T from the far node to the bus with the tap on the far side,
    from the bus to the far node, an inductor, a resistor. ``two_units``: a second
    unit on bus 2 and nothing else but T (two machine buses tied by one branch)."""
    grid = load_grid("ieee9")
    p = load_unit_params(grid)["G1"]
    p.sg.machine.ra_pu = 0.004
    wb = 2 * math.pi * 60.0
    nb = NetworkBuilder(frequency_hz=60.0)
    b1, b2 = nb.add_bus(1), nb.add_bus(2)
    b3 = nb.add_phase_nodes("stiff")
    for q, ph in enumerate(PHASES):
        if variant == "far_to_bus":
            nb.series_rl(b2[q], b1[q], 0.005, 0.1 / wb, name=f"T.{ph}", wf=tap)
        elif variant == "bus_to_far":
            nb.series_rl(b1[q], b2[q], 0.005, 0.1 / wb, name=f"T.{ph}", wt=-tap)
        elif variant == "L":
            nb.inductor(b2[q], b1[q], 0.1 / wb, name=f"T.{ph}")
        else:
            nb.resistor(b2[q], b1[q], 0.02, name=f"T.{ph}")
        if not two_units:
            nb.series_rl(b2[q], -1, 2.0, 0.5 / wb, name=f"LD.{ph}")
            nb.series_rl(b2[q], b3[q], 0.01, 0.2 / wb, name=f"LN.{ph}")
            nb.series_rl(b3[q], -1, 0.001, 0.05 / wb, name=f"S.{ph}", emf=np.exp(-2j * np.pi * q / 3))
        else:
            nb.resistor(b3[q], -1, 1.0, name=f"R.{ph}")
    units = [SgUnit.build(nb, "G1", 1, p.rating_mva, p.sg, 1.05 * np.exp(0.3j))]
    if two_units:
        units.append(SgUnit.build(nb, "G2", 2, p.rating_mva, p.sg.model_copy(update={"governor": None}),
                                  np.exp(-0.1j)))
    return nb.build(), units


def _mini_run(net, units, fold: bool, script) -> Simulation:
    sim = Simulation(net, DT, t_max=0.2, record_every=1, units=units, fold_units=fold, start="steady")
    script(sim)
    assert sim.status == "running"
    return sim


def _trip_at_zero(sim):
    sim.advance_to(0.03)
    sim.open("UNIT G1")
    sim.advance_to(0.2)


def _trip_at_once_off_grid(sim):
    sim.advance_to(0.03 + 0.37 * DT)  # a shortened step: its own factorisation and coefficients
    sim.open("UNIT G1", immediate=True)
    sim.advance_to(0.1 + 0.61 * DT)
    sim.advance_to(0.2)


@pytest.mark.parametrize("variant", ["far_to_bus", "bus_to_far", "L", "R"])
@pytest.mark.parametrize("script", [_trip_at_zero, _trip_at_once_off_grid])
def test_the_fold_on_a_small_grid_with_resistance(variant, script):
    net, units = _mini(variant)
    a, b = _mini_run(net, units, False, script), _mini_run(net, units, True, script)
    assert b.plan.n_fold == 3 and a.plan.n_fold == 0
    assert a.n_rows == b.n_rows and a.events == b.events
    n = a.n_rows
    assert np.max(np.abs(a.rec.v[:n] - b.rec.v[:n])) <= 1e-9 * np.max(np.abs(a.rec.v[:n]))
    _same_states(a, b, tripped=0)


def test_two_machine_buses_tied_by_one_branch_do_not_fold():
    """Each pair would drop the node the other stands on: neither folds. (With a tap on
    one side only the other unit could fold, and would: then it is valid.)"""
    net, units = _mini("L", two_units=True)
    sim = Simulation(net, DT, t_max=0.01, units=units)
    assert sim.plan.n_fold == 0
    assert sorted(sim.factor.block_sizes()) == [1, 1, 1, 2, 2, 2]  # buses 1 and 2; the resistor's node
    sim.advance_to(0.01)
    assert sim.status == "running"


def test_a_unit_folds_all_its_phases_or_none():
    """A recorded transformer phase keeps its branch apart, so none of the unit's three
    phases fold (the phases keep one matrix, one inverse)."""
    net, units = _mini("far_to_bus")
    sim = Simulation(net, DT, t_max=0.01, units=units, record_branches=["T.b"])
    assert sim.plan.n_fold == 0
    assert sim.factor.n_inverses == 1


def test_a_folded_machine_branch_reads_as_its_own():
    """The folded row's current is the machine's; its element voltage less the
    transformer's section is the machine branch's (against the unfolded run)."""
    net, units = _mini("bus_to_far")
    a, b = (Simulation(net, DT, t_max=0.01, units=units, fold_units=f) for f in (False, True))
    for s in (a, b):
        s.advance_to(0.01)
    k = units[0].branches[1]
    ia, ua = a.branch_state(k)
    ib, ub = b.branch_state(k)
    assert ib == pytest.approx(ia, rel=1e-9, abs=1e-12) and ub == pytest.approx(ua, rel=1e-9, abs=1e-12)
    with pytest.raises(ValueError, match="folded with a machine"):
        b.branch_state(net.branch("T.b"))
    with pytest.raises(ValueError, match="folded with its transformer"):
        b.set_branch_state(k, 0.0, 0.0)
