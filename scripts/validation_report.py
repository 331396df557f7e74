"""Write docs/validation.md: zigrid's results against independent references.

Every figure on the page is computed by this script from zigrid and compared with
a reference that is not zigrid: stored outputs of other tools (pandapower, ANDES;
``tests/*/reference/``, each with the script that made it), closed-form solutions,
or phasor calculations written independently of zigrid's EMT solver. The checks
and tolerances are those of the test suite (the test each row comes from is
named); rows the tests do not have say so and give their own reason.

    python scripts/validation_report.py        # or: make validate

Deterministic: the kernels are bit-for-bit reproducible, no random input; only
the header changes from run to run: the commit and zigrid's code hash the page is
made from (its first line after the title), the date and the run time.
"""

from __future__ import annotations

import datetime as _dt
import json
import math
import os
import platform
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))  # the tests' helpers (tests/ is a package)

import numpy as np  # noqa: E402

import zigrid_cli  # noqa: E402
from zigrid_cli.grid import load_grid  # noqa: E402
from zigrid_cli.grid.units import SourceParams, load_unit_params  # noqa: E402
from zigrid_cli.powerflow.newton import solve_power_flow  # noqa: E402
from zigrid_cli.solver import Simulation  # noqa: E402
from zigrid_cli.events import FaultEvent, LineOpenEvent, LoadStepEvent  # noqa: E402
from zigrid_cli.solver.grid_network import build_grid_network  # noqa: E402
from zigrid_cli.solver.measure import fundamental  # noqa: E402
from zigrid_cli.solver.study import run_study  # noqa: E402
from zigrid_cli.solver.verdict import coi, islands  # noqa: E402

OUT = ROOT / "docs" / "validation.md"
SECTIONS_DIR = ROOT / "scripts" / "validation_sections"
PF_REF = ROOT / "tests" / "powerflow" / "reference"
SG_REF = ROOT / "tests" / "machines" / "reference"


# ---------------------------------------------------------------------------
# Rows and their checks
# ---------------------------------------------------------------------------
@dataclass
class Row:
    quantity: str
    reference: str  # the tool / formula, named
    ref: str  # the reference value, formatted ("" when the row has none)
    value: str  # zigrid's value, formatted
    diff: str  # the difference, formatted
    tol: str  # the tolerance, formatted
    ok: bool | None  # None: no tolerance (reported only, or no reference yet)
    expected: str = ""  # for a row outside its tolerance that the tests expect to be (strict xfail): why
    see: str = ""  # for a row outside its tolerance that no test expects: where it is discussed
    group: str = ""  # how the summary line counts such a row


@dataclass
class Section:
    title: str
    intro: str
    rows: list[Row] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    seconds: float = 0.0


def fmt(x: float, nd: int) -> str:
    return f"{x:.{nd}f}"


def sci(x: float, nd: int = 2) -> str:
    return f"{x:.{nd}e}"


def pct(x: float) -> str:
    """A fraction as per cent with three significant digits (1e-6 and below in exponent form)."""
    return f"{100 * x:.3g} %" if abs(x) >= 1e-6 or x == 0 else f"{100 * x:.1e} %"


def abs_row(q, reference, ref, val, tol, nd, unit="", expected="", dnd=None):
    """|zigrid − reference| ≤ tol."""
    d = val - ref
    dnd = nd if dnd is None else dnd
    u = f" {unit}" if unit else ""
    ok = abs(d) <= tol
    if d == 0:
        ds = f"0{u}"
    elif abs(d) >= 10 ** -dnd:
        ds = f"{d:+.{dnd}f}{u}"
    else:
        ds = f"{d:+.1e}{u}"
    return Row(q, reference, fmt(ref, nd) + u, fmt(val, nd) + u, ds, f"± {tol:g}{u}", ok, expected if not ok else "")


def rel_row(q, reference, ref, val, tol, nd, unit="", expected=""):
    """|zigrid − reference| ≤ tol · |reference|."""
    d = (val - ref) / abs(ref)
    u = f" {unit}" if unit else ""
    ok = abs(d) <= tol
    return Row(q, reference, fmt(ref, nd) + u, fmt(val, nd) + u, f"{100 * d:+.3g} %", f"± {100 * tol:g} %", ok,
               expected if not ok else "")


def bound_row(q, reference, val, tol, text=None, ref="", diff=None):
    """A figure that is itself a difference or an error: ≤ tol."""
    ok = val <= tol
    return Row(q, reference, ref, text if text is not None else sci(val), diff if diff is not None else "—",
               f"≤ {tol:g}", ok)


def info_row(q, reference, ref, value, diff="—", tol="— (reported only)"):
    return Row(q, reference, ref, value, diff, tol, None)


# ---------------------------------------------------------------------------
# 1. Power flow against pandapower
# ---------------------------------------------------------------------------
def sec_powerflow(grid, pf) -> Section:
    ref = json.loads((PF_REF / "ieee9_pandapower.json").read_text())
    name = f"pandapower {ref['pandapower_version']}"
    s = Section(
        "1. Power flow of the IEEE 9-bus system",
        "zigrid's Newton-Raphson power flow (`zigrid_cli.powerflow.newton.solve_power_flow`, mismatch "
        "tolerance 1e-12 pu) against pandapower's Newton-Raphson on the same data, built element by element "
        "in `tests/powerflow/reference/make_ieee9_pandapower.py` (stored output `ieee9_pandapower.json`, "
        "pandapower tolerance 1e-10 MVA). Both solve the same equations to far below the tolerances, which "
        "(from `tests/powerflow/test_newton.py`) are 1e-6 pu, 1e-4 degree and 1e-4 MW/Mvar: what is left "
        "is round-off and the reference's own convergence tolerance, so any modelling difference (a "
        "transformer or charging convention, a bus numbering slip) would exceed them by orders of magnitude.",
    )
    for k, bus in enumerate(grid.buses):
        r = ref["buses"][str(bus.id)]
        s.rows.append(abs_row(f"bus {bus.id} voltage magnitude", name, r["vm_pu"], float(pf.vm()[k]), 1e-6, 6,
                              "pu", dnd=6))
    for k, bus in enumerate(grid.buses):
        r = ref["buses"][str(bus.id)]
        s.rows.append(abs_row(f"bus {bus.id} voltage angle", name, r["va_degree"], float(pf.va_deg()[k]), 1e-4, 4,
                              "deg", dnd=4))
    for unit, r in ref["units"].items():
        sv = pf.unit_s[unit] * grid.s_base_mva
        s.rows.append(abs_row(f"{unit} active power", name, r["p_mw"], sv.real, 1e-4, 4, "MW"))
        s.rows.append(abs_row(f"{unit} reactive power", name, r["q_mvar"], sv.imag, 1e-4, 4, "Mvar"))
    idx = grid.bus_index()
    losses = 0.0
    for ln in grid.lines:
        i = (pf.v[idx[ln.from_bus]] - pf.v[idx[ln.to_bus]]) / complex(ln.r_pu, ln.x_pu)
        losses += abs(i) ** 2 * ln.r_pu
    s.rows.append(abs_row("total branch losses (Σ I² R over the series branches)", name, ref["branch_losses_mw"],
                          losses * grid.s_base_mva, 1e-6, 6, "MW"))
    # The published solution (test_against_published_solution): the printed digits.
    pub = "Sauer & Pai / Anderson & Fouad (printed)"
    vm = dict(zip([b.id for b in grid.buses], pf.vm()))
    for bus, v in {4: 1.026, 5: 0.996, 6: 1.013, 7: 1.026, 8: 1.016, 9: 1.032}.items():
        s.rows.append(abs_row(f"bus {bus} voltage magnitude", pub, v, float(vm[bus]), 0.0005 + 1e-12, 3, "pu",
                              dnd=4))
        s.rows[-1].tol = "± 0.0005 pu"
    for unit, (p, q) in {"G1": (71.6, 27.0), "G2": (163.0, 6.7), "G3": (85.0, -10.9)}.items():
        sv = pf.unit_s[unit] * grid.s_base_mva
        for lab, r, v in (("active power", p, sv.real), ("reactive power", q, sv.imag)):
            s.rows.append(abs_row(f"{unit} {lab}", pub, r, v, 0.05 + 1e-9, 1, "MW" if lab[0] == "a" else "Mvar",
                                  dnd=2))
            s.rows[-1].tol = f"± 0.05 {'MW' if lab[0] == 'a' else 'Mvar'}"
    s.notes.append(
        "The last nine rows compare with the solution printed in the textbooks, to the digits printed "
        "(tolerance: half a unit of the last printed digit). The operating point of the ANDES cases of "
        "section 3 (their own power flow) is the same to 1e-6 pu and 1e-4 degree "
        "(`test_reference_power_flow_is_ours`).")
    return s


# ---------------------------------------------------------------------------
# 2. Bolted fault at bus 7
# ---------------------------------------------------------------------------
def sec_fault(grid, pf, params) -> Section:
    from tests.solver.test_fault import R_FAULT, bolted_fault_run, phasor_fault_current

    s = Section(
        "2. Bolted three-phase fault at bus 7",
        "The fault current at bus 7 (R_f = 1e-4 pu to ground on each phase) from the EMT run against a "
        "positive-sequence phasor short-circuit calculation written with numpy in `tests/solver/test_fault.py` "
        "(bus admittance matrix of the lines and transformers, loads as constant admittances at their "
        "power-flow voltage, each unit as its pre-fault EMF behind a reactance, solved directly): the "
        "Z-bus method. With a unit modelled as an ideal EMF behind X'd (or X''d) the EMT network and the "
        "phasor calculation describe the same linear circuit, and the fundamental of the EMT current 0.2-0.4 s "
        "after inception must equal the phasor value. The 1 % of the test is loose: the trapezoidal rule's "
        "frequency warping at 20 µs is of order (ω Δt)²/12 ≈ 5e-6; the differences seen, a few 1e-4 and "
        "different from phase to phase, are probably the fit (a fundamental plus a constant) meeting each "
        "phase's slowly decaying DC offset. With the sixth-order GENROU machines the "
        "phasor values with X''d and X'd bracket the current of the first cycle: the subtransient current "
        "I''k (E'' behind X''d) flows at inception and decays with T''d ≈ 25-30 ms towards I'k (E' behind X'd).",
    )
    sources = {k: v.source for k, v in params.items()}
    dt = 20e-6

    def source_run(src):
        sim = bolted_fault_run(grid, pf, src, dt)
        t = sim.t()
        late = t >= 0.3
        return [abs(fundamental(sim.branch_i(f"F7.{ph}")[late], t[late], sim.omega)) for ph in "abc"], \
            float(np.max(np.abs(sim.branch_i("F7.a")[t < 0.1])))

    xd2 = {k: SourceParams(r_pu=0.0, x_pu=v.sg.machine.xd2_pu) for k, v in params.items()}
    i1 = abs(phasor_fault_current(grid, pf, sources, 7, R_FAULT))
    i2 = abs(phasor_fault_current(grid, pf, xd2, 7, R_FAULT))
    for label, src, ref in (("X'd", sources, i1), ("X''d", xd2, i2)):
        got, before = source_run(src)
        for ph, g in zip("abc", got):
            s.rows.append(rel_row(f"units as EMF behind {label}: phase {ph} fault current (fundamental, peak)",
                                  f"Z-bus phasor, EMF behind {label}", ref, g, 0.01, 4, "pu"))
        s.rows.append(Row(f"units as EMF behind {label}: fault branch current before the fault (phase a)",
                          "open fault switch", "0", "0" if before == 0 else sci(before), "—", "exactly 0",
                          before == 0.0))
    s.notes.append("The X'd rows reproduce `test_bolted_fault_bus7`, the only fault-current test. The X''d rows are "
                   "not in the tests: the same run and calculation with X''d in place of X'd. In these rows the "
                   "phasor calculation and zigrid share the stand-in source (an ideal EMF behind a reactance) and "
                   "the loads as constant admittances, so they check the EMT network solution, not a machine "
                   "model or the load model.")

    # GENROU: the subtransient current of the first cycle, between I'k and I''k.
    t_f = 0.2
    r = run_study(grid, params, {}, [FaultEvent(at=t_f, duration=1.0, r_pu=R_FAULT, bus=7, name="F7")],
                  t_end=t_f + 0.25, dt=dt, record_every=1, record_branches=["F7.a", "F7.b", "F7.c"])
    sim, t = r.sim, r.sim.t()
    period = 1.0 / grid.frequency_hz

    def fund(a, b):
        m = (t > t_f + a * period + 1e-9) & (t <= t_f + b * period + 1e-9)
        return float(np.mean([abs(fundamental(sim.branch_i(f"F7.{ph}")[m], t[m], sim.omega)) for ph in "abc"]))

    c1 = fund(0, 1)
    bracket = f"[{i1:.3f}, {i2:.3f}] pu"
    s.rows.append(Row("GENROU machines: fault current, fundamental over the first cycle (mean of the phases)",
                      "Z-bus phasor: between I'k (X'd) and I''k (X''d)", bracket, f"{c1:.3f} pu",
                      f"{100 * (c1 - i1) / (i2 - i1):.0f} % of the way from I'k to I''k", "inside the bracket",
                      i1 <= c1 <= i2))
    c6 = fund(5, 6)
    xd = {k: SourceParams(r_pu=0.0, x_pu=v.sg.machine.xd_pu) for k, v in params.items()}
    i_sync = abs(phasor_fault_current(grid, pf, xd, 7, R_FAULT))
    s.rows.append(info_row("GENROU machines: fault current, fundamental over the sixth cycle",
                           "Z-bus phasor, EMF behind X'd (I'k)", f"{i1:.3f} pu", f"{c6:.3f} pu",
                           f"{100 * (c6 - i1) / i1:+.1f} %"))
    s.notes.append(
        "The GENROU rows are not in the test suite. The first-cycle bracket is the textbook property of the "
        "subtransient and transient currents, not a tolerance fitted to the result. The sixth-cycle row is "
        "reported only: by then the subtransient part has decayed (5 T''d ≈ 0.13 s). The current is below "
        "I'k, which is consistent with I'k being the classical value (E' behind X'd in both axes) while G2 "
        "and G3 have X'q = 0.197 and 0.250 pu > X'd and q-axis transient time constants "
        "T'q0 (X'q + X_e)/(Xq + X_e) of about 0.15 s in this fault (not analysed further); it stays above "
        f"the sustained current with the pre-fault EMF behind Xd ({i_sync:.2f} pu, "
        "no exciter action).")
    return s


# ---------------------------------------------------------------------------
# 3. SG-only dynamics against ANDES
# ---------------------------------------------------------------------------
def phasor_stator(params):
    """The parameter sets with the stator speed voltage off (ANDES's GENROU convention), as the test makes them."""
    from tests.machines.test_against_andes import phasor_stator as from_test

    return from_test(params)


ISLAND_LINES = ("5-7", "6-9")


def sec_andes(grid, params) -> Section:
    from tests.machines.test_against_andes import CASES

    summary = json.loads((SG_REF / "andes_summary.json").read_text())
    name = f"ANDES {summary['andes_version']}"
    s = Section(
        "3a. All-SG load step and unit trip against ANDES",
        "The centre-of-inertia frequency of the three-machine system (GENROU + IEEET1 + TGOV1, constant-"
        "impedance loads) after (a) a 3 × 30 MW load step at buses 5, 6, 8 and (b) the trip of G3, both at "
        f"1.0 s, against {name} run on the same data (`tests/machines/reference/make_andes_ieee9.py`; implicit "
        "trapezoidal rule at 1/600 s; stored in `andes_summary.json` and `andes_*.csv`). zigrid: `run_study`, "
        "Δt = 50 µs, `coi()`. The criteria are those of `tests/machines/test_against_andes.py`: nadir within "
        "0.05 Hz, time of the nadir within 10 %, frequency at 10 s within 0.05 Hz, whole 15-s trajectory within "
        "0.05 Hz (0.25 Hz for the EMT stator), frequency 0.2 s after the step within 0.01 Hz (the swing "
        "equation alone, before the governors act). The nadirs lie 1.0-1.3 Hz below 60 Hz, so 0.05 Hz is "
        "4-5 % of the excursion: a wrong inertia, governor or load conversion shows, while an EMT network "
        "against a phasor one may differ by a few hundredths of a hertz. Two zigrid runs per case: the "
        "stator speed voltage off (`stator_speed_voltage = False`, ANDES's GENROU convention), which must "
        "meet every criterion, and on (zigrid's EMT default), where the test expects three misses.",
    )
    runs = {}
    for conv, prm in (("phasor stator (speed voltage off)", phasor_stator(params)),
                      ("EMT stator (speed voltage on, the default)", params)):
        for case, events in CASES.items():
            r = run_study(grid, prm, {}, events, t_end=15.0, dt=50e-6, output_dt=1e-3)
            f, _ = coi(r.sim, grid)
            t = r.sim.t()
            k = int(np.argmin(f))
            runs[conv, case] = dict(nadir=float(f[k]), t_nadir=float(t[k]), f10=float(np.interp(10.0, t, f)),
                                    t=t, f=f)
    label = {"loadstep": "load step +90 MW", "trip_g3": "trip of G3"}
    # the test's strict xfails: which criteria the EMT stator is expected to miss
    expected = {("trip_g3", "nadir"), ("loadstep", "t_nadir"), ("trip_g3", "t_nadir")}
    why = "expected by the test: strict xfail, see below"
    for (conv, case), r in runs.items():
        ref = summary["cases"][case]
        emt = conv.startswith("EMT")
        ex = lambda q: why if emt and (case, q) in expected else ""  # noqa: E731
        lab = f"{label[case]}, {conv}"
        s.rows.append(abs_row(f"{lab}: COI nadir", name, ref["coi_nadir_hz"], r["nadir"], 0.05, 3, "Hz",
                              expected=ex("nadir")))
        s.rows.append(rel_row(f"{lab}: time of the nadir", name, ref["t_nadir_s"], r["t_nadir"], 0.10, 3, "s",
                              expected=ex("t_nadir")))
        s.rows.append(abs_row(f"{lab}: COI frequency at 10 s", name, ref["coi_freq_at_10s_hz"], r["f10"], 0.05, 3,
                              "Hz"))
        data = np.loadtxt(SG_REF / f"andes_{case}.csv", delimiter=",", skiprows=1)
        err = float(np.max(np.abs(np.interp(data[:, 0], r["t"], r["f"]) - data[:, 4])))
        s.rows.append(bound_row(f"{lab}: largest COI frequency difference over 0-15 s (0.01-s samples)",
                                f"{name} (andes_{case}.csv)", err, 0.25 if emt else 0.05, text=f"{err:.3f} Hz"))
        s.rows[-1].tol += " Hz"
        if case == "loadstep":
            f12 = float(np.interp(1.2, r["t"], r["f"]))
            s.rows.append(abs_row(f"{lab}: COI frequency at 1.2 s (before the governors act)", name,
                                  float(np.interp(1.2, data[:, 0], data[:, 4])), f12, 0.01, 4, "Hz"))
    lag = {c: runs["EMT stator (speed voltage on, the default)", c]["t_nadir"] - summary["cases"][c]["t_nadir_s"]
           for c in CASES}
    s.notes.append(
        "Why the three EMT-stator rows miss (from the docstring of `tests/machines/test_against_andes.py`, "
        "where they are strict xfails): ANDES's GENROU uses v_q = ψ_d, v_d = −ψ_q, so its electrical torque "
        "equals the electrical power. zigrid's EMT stator has the speed voltage with the rotor speed, so "
        "T_e = P_e / ω: at 58.7 Hz the same electrical load costs the rotors 2.2 % more torque, the frequency "
        "sinks longer and the governor-driven recovery (T3 = 7 s) lags (here the nadir comes "
        f"{lag['loadstep']:.2f} s later after the load step and {lag['trip_g3']:.2f} s later after the trip). "
        "That is physics the phasor model leaves out, not an error; with the speed voltage off the two tools "
        "solve the same model and every criterion holds. How large the lag is also depends on a convention "
        "zigrid shares with ANDES, the governor's output taken as torque; the test's docstring reports that "
        "with it taken as power (T_m = P_m / ω) the nadir times come within 10 % but the trip nadir misses by "
        "0.07 Hz the other way (not recomputed here).")
    return s


def sec_islanding(grid, params) -> Section:
    from zigrid_cli.machines import layout as ML
    from zigrid_cli.solver.measure import positive_sequence

    s = Section(
        "3b. All-SG islanding against ANDES",
        "Lines 5-7 and 6-9 opened at 1.0 s split the system into the island of G1 (buses 1, 4, 5, 6; the "
        "loads at buses 5 and 6: a 143 MW deficit, the frequency falls) and the island of G2 and G3 (buses 2, "
        "3, 7, 8, 9; the load at bus 8: a 148 MW surplus, the frequency rises). Each island's COI frequency "
        "(over its own machines) against ANDES on the same data and settings as 3a. No test covers this case "
        "yet: the rows take the tolerances of 3a (0.05 Hz, 10 %, 0.05 Hz; whole trajectory 0.05 Hz with the "
        "phasor stator, 0.25 Hz with the EMT stator), which were set for excursions of about 1 Hz; these are "
        "3-6 Hz.",
    )
    isl_path = SG_REF / "andes_islanding_summary.json"
    if not isl_path.exists():
        for conv in ("phasor stator", "EMT stator"):
            for part in ("island of G1", "island of G2, G3"):
                for q in ("COI frequency extreme", "time of the extreme", "COI frequency at 10 s"):
                    s.rows.append(Row(f"{conv}, {part}: {q}", "none: no reference yet", "—", "—", "—", "—",
                                      None))
        s.notes.append("There is no ANDES islanding reference (`tests/machines/reference/"
                       "andes_islanding_summary.json`), so these rows have no values.")
        return s
    isl = json.loads(isl_path.read_text())
    iname = f"ANDES {isl['andes_version']}"
    data = np.loadtxt(SG_REF / isl["csv"], delimiter=",", skiprows=1)
    events = [LineOpenEvent(1.0, ln) for ln in ISLAND_LINES]
    diag, ext = {}, {}
    for conv, prm in (("phasor stator", phasor_stator(params)), ("EMT stator", params)):
        emt = conv.startswith("EMT")
        r = run_study(grid, prm, {}, events, t_end=15.0, dt=50e-6, output_dt=1e-3)
        sim, t = r.sim, r.sim.t()
        names = [u.name for u in list(sim.units) + list(sim.inverters)]
        for members in sorted(islands(sim), key=lambda m: sorted(names[i] for i in m)):
            key = "+".join(sorted(names[m] for m in members))
            ref = isl["islands"][key]
            f, _ = coi(sim, grid, members)
            sign = ref["direction"]  # -1: the frequency falls (deficit), +1: it rises (surplus)
            k = int(np.argmax(np.where(t >= 1.0, sign * f, -np.inf)))
            lab = f"{conv}, island of {', '.join(sorted(names[m] for m in members))}"
            word = "nadir" if sign < 0 else "peak"
            see = "no test yet; see the notes below the table"
            group = ("islanding rows with the EMT stator (the cause of 3a's expected misses, larger excursions)"
                     if emt else "islanding rows with the phasor stator, island of G2 and G3")
            s.rows.append(abs_row(f"{lab}: COI {word}", iname, ref["coi_extreme_hz"], float(f[k]), 0.05, 3, "Hz"))
            s.rows.append(rel_row(f"{lab}: time of the {word}", iname, ref["t_extreme_s"], float(t[k]), 0.10, 3,
                                  "s"))
            s.rows.append(abs_row(f"{lab}: COI frequency at 10 s", iname, ref["coi_freq_at_10s_hz"],
                                  float(np.interp(10.0, t, f)), 0.05, 3, "Hz"))
            err = float(np.max(np.abs(np.interp(data[:, 0], t, f) - data[:, ref["csv_column"]])))
            s.rows.append(bound_row(f"{lab}: largest COI frequency difference over 0-15 s (0.01-s samples)",
                                    f"{iname} ({isl['csv']})", err, 0.25 if emt else 0.05, text=f"{err:.3f} Hz"))
            s.rows[-1].tol += " Hz"
            for row in s.rows[-4:]:
                if row.ok is False:
                    row.see, row.group = see, group
            ext[conv, key] = float(f[k])
        if not emt:
            # bus 8 voltage (the island of G2, G3) against ANDES's, and that island's frequency
            vm = np.abs(positive_sequence(sim.bus_v(8), t, sim.omega))
            sel = (data[:, 0] >= 1.5) & (data[:, 0] <= 10.0)
            dv = np.interp(data[sel, 0], t, vm) / data[sel, 7] - 1.0
            j = int(np.argmax(np.abs(dv)))
            diag = dict(dv_max=float(dv[j]), t_dv=float(data[sel, 0][j]), f_at=float(data[sel, 5][j]),
                        dv_10=float(np.interp(10.0, data[sel, 0], dv)))
            # when the governor valves (GX1, system base) sit on their limits
            for m, u in enumerate(sim.units):
                gx = sim.unit_state(u.name, ML.GX1)
                for which, col in (("min", ML.GVMIN), ("max", ML.GVMAX)):
                    on = np.flatnonzero(np.abs(gx - sim.un.P[m, col]) < 1e-9)
                    if on.size:
                        diag.setdefault("valves", []).append((u.name, which, float(t[on[0]]), float(t[on[-1]])))
    sens = isl["sensitivity_bus8_load"]
    base, more = isl["islands"]["G2+G3"], sens["islands"]["G2+G3"]
    valves = "; ".join(f"{n} at its {'lower limit (0)' if w == 'min' else 'upper limit (1.2 pu of its rating)'} "
                       f"from {a:.1f} s to {b:.1f} s" for n, w, a, b in diag.get("valves", []))
    s.notes.append(
        "Phasor stator, island of G1 (down to 56.7 Hz): within every tolerance. Phasor stator, island of G2 and "
        "G3 (up to 66.3 Hz): zigrid's peak and its frequency at 10 s are lower than ANDES's by more than "
        "0.05 Hz. zigrid's bus 8 voltage is above ANDES's while that island runs fast "
        f"(largest difference {100 * diag['dv_max']:+.2f} % at {diag['t_dv']:.2f} s, ANDES at "
        f"{diag['f_at']:.1f} Hz; {100 * diag['dv_10']:+.2f} % at 10 s), so its constant-impedance load draws "
        f"up to {200 * diag['dv_max']:.1f} % more power. The likely cause is that the EMT network's reactances "
        "and line charging follow the frequency (10 % higher at 66 Hz), while ANDES's network stays at "
        "60 Hz: section 7 isolates it with classical machines (the frequency-following reference gives zigrid's "
        "fast island within 1.5 mHz where ANDES is 72 mHz away) and estimates it for these full models at "
        "about -0.10 Hz on the peak and -0.21 Hz at 10 s. How much such a load difference matters: the ANDES "
        f"case with {100 * sens['extra_p_pu']:g} % more load at bus 8 from the event on (the sensitivity run "
        "stored in `andes_islanding_summary.json`) moves the peak by "
        f"{more['coi_extreme_hz'] - base['coi_extreme_hz']:+.3f} Hz and the frequency at 10 s by "
        f"{more['coi_freq_at_10s_hz'] - base['coi_freq_at_10s_hz']:+.3f} Hz, the size and sign of zigrid's "
        f"differences. Governor valves in zigrid's run: {valves}; while a valve sits on its limit its droop "
        "does not act on such a difference. These rows stay counted as outside tolerance; a test of this "
        "case would need a criterion of its own.")
    w1 = ext["EMT stator", "G1"] / grid.frequency_hz
    w2 = ext["EMT stator", "G2+G3"] / grid.frequency_hz
    s.notes.append(
        "EMT stator (the default): far outside, for the cause explained in 3a, and more so because the "
        "excursions are 3-5 times larger. With T_e = P_e / ω the rotors of the G1 island (down to "
        f"ω = {w1:.3f} pu) see {100 * (1 / w1 - 1):.0f} % more braking torque for the same electrical power "
        f"than ANDES's, and those of the G2-G3 island (up to ω = {w2:.3f} pu) {100 * (1 - 1 / w2):.0f} % less, "
        "while the governors are on their limits: the deficit island falls lower and the surplus island stays "
        "fast longer. zigrid's breakers open each pole at its current zero (up to half a cycle after 1.0 s), "
        "ANDES's at 1.0 s: in the classical case of section 7 that moves the fast island by 16 mHz, small "
        "beside these differences.")
    return s


# ---------------------------------------------------------------------------
# 4. Closed-form circuits and invariants
# ---------------------------------------------------------------------------
def sec_closed_form(grid, pf, params) -> Section:
    from tests.solver.test_closed_form import rl_energisation, rlc_ringing
    from tests.solver.test_invariants import kcl_residual, run_small

    s = Section(
        "4. Closed-form circuits and conservation",
        "The time loop on small circuits whose response is known in closed form "
        "(`tests/solver/test_closed_form.py`): an EMF switched onto R-L (R = 2 Ω, L = 50 mH; DC, and 60 Hz at "
        "four switching angles, −π/2 giving the full DC offset) and a charged capacitor ringing through R-L "
        "(1 Ω, 1 mH, 10 µF). The step is 1/100 of the shortest time scale, so the trapezoidal rule's error "
        "is of order 1e-4 of the peak: the tolerance 1e-3 (largest error over the run, relative to the peak of "
        "the exact response) leaves a factor of a few for the damped start. Halving the step four times "
        "from 1/25 of the time scale must show the rule's second order (1.8-2.2). Then the invariants of the "
        "9-bus network with stand-in sources (`tests/solver/test_invariants.py`): Kirchhoff's current law at "
        "every node and step through a fault (to round-off, 1e-9 of the largest current), the energy balance "
        "over three cycles of steady state, and reproducibility.",
    )
    tau, w = 0.05 / 2.0, 2 * math.pi * 60
    err = rl_energisation(tau / 100, 0.0, 0.0)
    s.rows.append(bound_row("R-L energised by a DC EMF, Δt = τ/100: largest error / peak",
                            "closed form E/R (1 − e^(−t/τ))", err, 1e-3))
    for phi, lab in ((0.0, "0"), (-math.pi / 2, "−π/2"), (0.3, "0.3"), (2.0, "2.0")):
        err = rl_energisation(min(tau, 1 / w) / 100, 60.0, phi)
        s.rows.append(bound_row(f"R-L energised at 60 Hz, φ = {lab}, Δt = (1/ω)/100: largest error / peak",
                                "closed form: steady state + decaying DC offset", err, 1e-3))
    _, alpha, wd = rlc_ringing(1e-6)
    err, _, _ = rlc_ringing(min(1 / alpha, 1 / wd) / 100)
    s.rows.append(bound_row("R-L-C ringing, Δt = min(1/α, 1/ω_d)/100: largest error / peak",
                            "closed form V0/(ω_d L) e^(−α t) sin ω_d t", err, 1e-3))
    for case in ("rl_ac", "rlc"):
        if case == "rl_ac":
            base = min(0.025, 1 / w) / 25
            errs = [rl_energisation(base / 2**k, 60.0, -math.pi / 2) for k in range(4)]
            lab = "R-L at 60 Hz, φ = −π/2"
        else:
            base = min(1 / alpha, 1 / wd) / 25
            errs = [rlc_ringing(base / 2**k)[0] for k in range(4)]
            lab = "R-L-C ringing"
        orders = [math.log2(a / b) for a, b in zip(errs, errs[1:])]
        ok = all(1.8 < p < 2.2 for p in orders)
        s.rows.append(Row(f"{lab}: observed order, Δt from 1/25 of the time scale halved 3 times",
                          "trapezoidal rule: order 2", "2", ", ".join(f"{p:.3f}" for p in orders),
                          f"errors {', '.join(sci(e) for e in errs)}", "1.8 < p < 2.2", ok))

    # Kirchhoff's current law through a fault (test_kcl_at_every_node_through_a_fault)
    sources = {k: v.source for k, v in params.items()}
    resid, scale = kcl_residual(grid, pf, sources)
    rel = resid / scale
    s.rows.append(bound_row("9-bus, b-c-ground fault at bus 5 on and off: largest KCL residual / largest current",
                            "Kirchhoff's current law (exactly 0)", rel, 1e-9,
                            diff=f"largest current {scale:.1f} pu"))

    # Energy balance over three cycles (test_energy_balance_over_a_cycle)
    net = build_grid_network(grid, pf, sources)
    dt = 20e-6
    sim = Simulation(net, dt, t_max=0.1, record_branches=list(net.branch_names))
    sim.advance_to(0.1)
    t = sim.t()
    i = sim.rec.i[: sim.n_rows]
    v = np.column_stack([sim.rec.v[: sim.n_rows], np.zeros(sim.n_rows)])
    p_src = np.zeros(sim.n_rows)
    p_loss = np.zeros(sim.n_rows)
    for k in range(net.n_branches):
        if net.src[k] >= 0:
            e = (net.emf[net.src[k]] * np.exp(1j * sim.omega * t)).real
            p_src -= e * i[:, k]
            p_loss += net.r[k] * i[:, k] ** 2
        elif net.kind[k] == 0:
            u = net.wf[k] * v[:, net.f[k]] + net.wt[k] * v[:, net.t[k]]
            p_loss += u * i[:, k]
        elif net.r[k] > 0:
            p_loss += net.r[k] * i[:, k] ** 2
    n = int(round(3 / 60 / dt))
    wt = np.ones(n + 1)
    wt[[0, -1]] = 0.5
    e_src = float(np.sum(wt * p_src[-n - 1:]) * dt)
    e_loss = float(np.sum(wt * p_loss[-n - 1:]) * dt)
    p_gen = sum(sv.real for sv in pf.unit_s.values())
    e_pf = 1.5 * 3 / 60 * p_gen
    s.rows.append(rel_row("9-bus steady state: ∫ Σ(−e i) dt over 3 cycles, the energy the EMFs deliver",
                          f"power flow: (3/2) × 3 cycles × {p_gen:.4f} pu", e_pf, e_src, 1e-3, 6))
    s.rows.append(rel_row("9-bus steady state: energy dissipated in the resistances over the same 3 cycles",
                          "energy from the EMFs (stored energy returns)", e_src, e_loss, 1e-4, 6))
    s.notes.append("The energy rows are in pu·s of the amplitude-invariant phase quantities: the three-phase "
                   "power is (2/3) Σ v i, hence the factor 3/2. The first energy row's reference is zigrid's own "
                   "power flow (itself checked against pandapower in section 1); the second is a conservation "
                   "check within the run.")

    # Reproducibility (test_same_input_same_output_bit_for_bit, test_compiled_kernel_matches_plain_python)
    a, b = run_small(False), run_small(False)
    same = a.size > 1000 and np.array_equal(a, b)
    s.rows.append(Row("9-bus fault and breaker sequence run twice: node voltages bit for bit equal",
                      "the first run", "", "equal" if same else "DIFFERENT", f"{a.size} values", "bit for bit",
                      same))
    py = run_small(True)
    d = float(np.max(np.abs(a - py)) / np.max(np.abs(py)))
    s.rows.append(bound_row("the same run, compiled kernel against the same code as plain Python "
                            "(ZIGRID_NO_JIT=1): largest difference / largest voltage",
                            "plain-Python run", d, 1e-9))
    s.notes.append("The last two rows are self-consistency, not an independent reference: they show the "
                   "figures do not depend on the run or on numba's compilation.")
    return s


# ---------------------------------------------------------------------------
# 5. Step convergence
# ---------------------------------------------------------------------------
def sec_convergence(grid, params) -> Section:
    s = Section(
        "5. Step convergence: 3-SG load step at Δt = 100, 50, 25 µs",
        "The COI nadir of the +90 MW load step (section 3a, EMT stator, run to 6 s) with the step halved twice; "
        "each step's reference is the next finer one, so this measures convergence, not accuracy against "
        "another tool. The criterion is that of `tests/solver/test_sg_faults.py` "
        "(`test_step_convergence_of_the_load_step_nadir`): halving 50 → 25 µs moves the nadir by less than "
        "1e-3 of its deviation from 60 Hz, so that the 50-µs default is converged far below the 0.05 Hz of "
        "section 3a. The observed order p = log2(|N100 − N50| / |N50 − N25|) is reported, not checked; the "
        "network's trapezoidal rule and the machines' predictor-corrector are both second order (p = 2).",
    )
    evs = [LoadStepEvent(1.0, b, 0.3, 0.0001, f"ls{b}") for b in (5, 6, 8)]
    nad, tn = [], []
    for dt in (100e-6, 50e-6, 25e-6):
        r = run_study(grid, params, {}, evs, t_end=6.0, dt=dt, output_dt=1e-3)
        f, _ = coi(r.sim, grid)
        k = int(np.argmin(f))
        nad.append(float(f[k]))
        tn.append(float(r.sim.t()[k]))
    dev = 60.0 - nad[1]
    d1, d2 = nad[0] - nad[1], nad[1] - nad[2]
    s.rows.append(info_row("COI nadir, Δt = 100 µs", "—", "", f"{nad[0]:.6f} Hz (at {tn[0]:.3f} s)"))
    s.rows.append(info_row("COI nadir, Δt = 50 µs", "—", "", f"{nad[1]:.6f} Hz (at {tn[1]:.3f} s)"))
    s.rows.append(info_row("COI nadir, Δt = 25 µs", "—", "", f"{nad[2]:.6f} Hz (at {tn[2]:.3f} s)"))
    s.rows.append(info_row("change of the nadir, 100 → 50 µs", "the 50-µs run", f"{nad[1]:.6f} Hz",
                           f"{nad[0]:.6f} Hz", f"{d1:+.2e} Hz ({abs(d1) / dev:.1e} of the deviation)"))
    s.rows.append(Row("change of the nadir, 50 → 25 µs", "the 25-µs run", f"{nad[2]:.6f} Hz", f"{nad[1]:.6f} Hz",
                      f"{d2:+.2e} Hz ({abs(d2) / dev:.1e} of the deviation)",
                      f"< 1e-3 of {dev:.3f} Hz = {1e-3 * dev:.1e} Hz", abs(d2) < 1e-3 * dev and dev > 0.5))
    if d2 != 0 and d1 != 0:
        p = math.log2(abs(d1) / abs(d2))
        same_sign = (d1 > 0) == (d2 > 0)
        rich = d2 / (2**p - 1) if p > 0 else float("nan")
        s.rows.append(info_row("observed order of the nadir", "second-order schemes: 2", "2", f"{p:.2f}",
                               "differences of the same sign" if same_sign else "differences of opposite sign"))
        if p > 0 and same_sign:
            s.rows.append(info_row("estimated remaining error of the 50-µs nadir (Richardson, with p above)",
                                   "—", "", f"{d2 + rich:+.1e} Hz"))
    else:
        s.rows.append(info_row("observed order of the nadir", "second-order schemes: 2", "2",
                               "undefined (a difference is exactly zero)"))
    return s


# ---------------------------------------------------------------------------
# 6. The switching converter
# ---------------------------------------------------------------------------
def sec_converter() -> Section:
    from tests.inverters.converter.test_edges import _errors, _run
    from tests.inverters.converter.test_energy_and_dead_time import energy_audit
    from tests.inverters.converter.test_harmonics import ripple_errors

    s = Section(
        "6. The switching converter (two-level bridge, sine-triangle PWM at 5 kHz)",
        "One open-loop inverter (100 MW, LC filter) against a stiff source (`tests/inverters/converter/"
        "circuit.py`), so that what is compared comes from the converter model and the network alone. "
        "(a) The DC energy audit (`test_energy_and_dead_time.py`, Δt = 2 µs): over whole carrier periods the "
        "energy the bridge draws from its DC side equals the energy into its bus plus the filter resistor's "
        "losses and the change of the filter inductor's energy, within 0.1 % (the test's docstring: the L/C "
        "switch of RTDS-style models, with its virtual losses, loses 20-40 % at 1 µs). (b) The bridge current "
        "against a "
        "0.1-µs run of the same model (`test_edges.py`): fundamental and ripple (the current minus its "
        "fundamental, RMS) at the 10-µs grid common to all runs; within 0.5 % at 5 and 2 µs as in the test, and "
        "at 1 µs (not in the tests; a finer step must do at least as well). The 0.1-µs run is the same model, "
        "so (b) measures convergence in the step, not agreement with another tool. (c) The peak-to-peak "
        "ripple per half carrier period against its closed form from the leg states (`test_harmonics.py`, "
        "Δt = 2 µs): largest error within 5 % of the largest ripple, RMS within 2 % (the closed form neglects "
        "the filter capacitor's ~1 % voltage ripple).",
    )
    # (a) energy audit (test_dc_energy_in_is_ac_energy_out_plus_losses)
    dc, ac, aligned, n_periods = energy_audit()
    s.rows.append(rel_row(f"energy into the bus + filter losses + Δ(½ L i²) over {n_periods} "
                          "carrier periods (pu·s)", "energy drawn from the DC side (∫ v_dc i_dc)", dc, ac, 1e-3, 6))
    if not aligned:
        s.rows[-1].ok = False
        s.notes.append("The energy window did not start and end on recorded rows.")

    # (b) against the 0.1-µs run
    ref = _run(1e-7)
    errs = {}
    for dt in (10e-6, 5e-6, 2e-6, 1e-6):
        fund, rip = _errors(_run(dt), ref)
        errs[dt] = rip
        us = f"{dt * 1e6:g} µs"
        if dt == 10e-6:
            s.rows.append(info_row(f"Δt = {us}: fundamental of the bridge current, largest phase error",
                                   "the same model at 0.1 µs", "", pct(fund)))
            s.rows.append(info_row(f"Δt = {us}: ripple, RMS error / RMS ripple", "the same model at 0.1 µs", "",
                                   pct(rip)))
        else:
            s.rows.append(bound_row(f"Δt = {us}: fundamental of the bridge current, largest phase error",
                                    "the same model at 0.1 µs", fund, 0.005, text=pct(fund)))
            s.rows[-1].tol = "≤ 0.5 %"
            s.rows.append(bound_row(f"Δt = {us}: ripple, RMS error / RMS ripple", "the same model at 0.1 µs", rip,
                                    0.005, text=pct(rip)))
            s.rows[-1].tol = "≤ 0.5 %"
    seq = [errs[d] for d in (10e-6, 5e-6, 2e-6, 1e-6)]
    mono = all(a > b for a, b in zip(seq, seq[1:]))
    s.rows.append(Row("ripple error as the step is refined 10 → 5 → 2 → 1 µs", "the same model at 0.1 µs", "",
                      " → ".join(pct(e) for e in seq), "—", "decreasing at every step", mono))
    s.notes.append("`test_halving_the_step_converges` checks the decrease at 10, 5 and 2.5 µs; the row above "
                   "uses 10, 5, 2 and 1 µs.")

    # (c) ripple per half carrier period against the closed form (test_ripple_matches_the_closed_form_per_half_period)
    e, pp = ripple_errors()
    big = float(np.max(e / np.max(pp)))
    rms = float(np.sqrt(np.mean(e**2)) / np.sqrt(np.mean(pp**2)))
    s.rows.append(bound_row(f"peak-to-peak ripple per half carrier period ({len(pp)} of them): largest error / "
                            "largest ripple", "closed form from the leg states", big, 0.05, text=f"{100 * big:.2f} %"))
    s.rows[-1].tol = "≤ 5 %"
    s.rows.append(bound_row("the same: RMS error / RMS ripple", "closed form from the leg states", rms, 0.02,
                            text=f"{100 * rms:.2f} %"))
    s.rows[-1].tol = "≤ 2 %"
    return s


# ---------------------------------------------------------------------------
# The page
# ---------------------------------------------------------------------------
def esc(x: str) -> str:
    return x.replace("|", "\\|")


def status(r: Row) -> str:
    if r.ok is None:
        return "—"
    if r.ok:
        return "ok"
    if r.expected:
        return f"**not ok** ({r.expected})"
    return f"**NOT OK** ({r.see})" if r.see else "**NOT OK**"


def provenance(outputs: tuple[str, ...] = ("docs/validation.md",)) -> str:
    """The commit the page is made from (``git rev-parse HEAD``, ``+dirty`` when the work
    tree differs from it in anything but the page itself: a tracked file changed or an
    untracked one not ignored) and zigrid's code hash (``zigrid_cli._numba.SOURCE_HASH``,
    a hash of every source file of the package: the ``code_hash`` of a run's
    metrics.json)."""
    from zigrid_cli._numba import SOURCE_HASH

    from provenance import commit as _commit

    commit = _commit(outputs)
    return f"Made from commit `{commit}`, zigrid code hash `{SOURCE_HASH}`."


def render(sections: list[Section], seconds: float, made_from: str) -> str:
    import numba

    rows = [r for s in sections for r in s.rows]
    sec_of = {id(r): s.title.split(" ")[0].rstrip(".") for s in sections for r in s.rows}
    checked = [r for r in rows if r.ok is not None]
    good = [r for r in checked if r.ok]
    expected = [r for r in checked if not r.ok and r.expected]
    bad = [r for r in checked if not r.ok and not r.expected]
    unchecked = [r for r in rows if r.ok is None]
    no_ref = [r for r in unchecked if r.reference.startswith("none")]
    out = ["# Validation: zigrid against independent references", ""]
    out.append(made_from)
    out.append("")
    out.append(f"Generated by `make validate` (`{Path(sys.executable).name} scripts/validation_report.py`) "
               f"on {_dt.date.today().isoformat()}: zigrid {zigrid_cli.__version__}; "
               f"Python {platform.python_version()}, numpy {np.__version__}, numba {numba.__version__}; "
               f"{seconds:.0f} s. Do not edit by hand (the hand-written sections at the end: "
               f"scripts/validation_sections/).")
    out.append("")
    line = f"**{len(good)} of {len(checked)} rows within tolerance.**"
    outside = []
    if expected:
        outside.append(f"{len(expected)} EMT-stator rows of section 3a that the tests expect to miss the ANDES "
                       "criteria (strict xfail: the stator speed voltage, physics the phasor model leaves out)")
    groups: dict[str, int] = {}
    for r in bad:
        groups[r.group or "rows that no test expects"] = groups.get(r.group or "rows that no test expects", 0) + 1
    outside += [f"{n} {g}" for g, n in groups.items()]
    if outside:
        line += " Outside tolerance: " + "; ".join(outside) + "."
    extra = len(unchecked) - len(no_ref)
    tail = []
    if extra:
        tail.append(f"{extra} rows are reported without a tolerance")
    if no_ref:
        tail.append(f"{len(no_ref)} rows have no reference yet")
    if tail:
        t = "; ".join(tail)
        line += " " + t[0].upper() + t[1:] + "."
    out.append(line)
    out.append("")
    if bad:
        out.append("Outside tolerance and not expected by any test (each is discussed in its section):")
        out.append("")
        for r in bad:
            ref = f"{r.ref} ({r.reference})" if r.ref else r.reference
            diff = f", difference {r.diff}" if r.diff != "—" else ""
            out.append(f"- {sec_of[id(r)]}, {r.quantity}: {r.value} against {ref}{diff}, tolerance {r.tol}")
        out.append("")
    out.append(
        "Each row: the quantity, the reference it is compared with (tool or formula), the reference's value, "
        "zigrid's value, the difference, the tolerance and the result. The tolerances are those of the test "
        "suite (the test is named in each section); a row the tests do not have says so. `—` in the result "
        "column: reported without a tolerance. Per unit on 100 MVA unless stated; currents are peak values "
        "of the amplitude-invariant per-unit phase quantities (= RMS per unit).")
    out.append("")
    for s in sections:
        out.append(f"## {s.title}")
        out.append("")
        out.append(s.intro)
        out.append("")
        out.append("| quantity | reference | reference value | zigrid | difference | tolerance | result |")
        out.append("|---|---|---|---|---|---|---|")
        for r in s.rows:
            out.append("| " + " | ".join(esc(c) for c in (r.quantity, r.reference, r.ref, r.value, r.diff, r.tol,
                                                           status(r))) + " |")
        out.append("")
        for n in s.notes:
            out.append(n)
            out.append("")
    # studies whose figures come from their own stored references and tests (not rows computed
    # here): their text, kept in scripts/validation_sections/, follows as written
    for extra in sorted(SECTIONS_DIR.glob("*.md")):
        out.append(extra.read_text().rstrip())
        out.append("")
    return "\n".join(out).rstrip() + "\n"


def main() -> None:
    t0 = time.perf_counter()
    made_from = provenance()  # before the run: the tree as the results are computed from it
    grid = load_grid("ieee9")
    pf = solve_power_flow(grid)
    params = load_unit_params(grid)
    sections = []
    for fn, args in ((sec_powerflow, (grid, pf)), (sec_fault, (grid, pf, params)), (sec_andes, (grid, params)),
                     (sec_islanding, (grid, params)),
                     (sec_closed_form, (grid, pf, params)), (sec_convergence, (grid, params)), (sec_converter, ())):
        ts = time.perf_counter()
        sec = fn(*args)
        sec.seconds = time.perf_counter() - ts
        print(f"{sec.title}: {sec.seconds:.1f} s", file=sys.stderr, flush=True)
        sections.append(sec)
    text = render(sections, time.perf_counter() - t0, made_from)
    OUT.write_text(text)
    rows = [r for s in sections for r in s.rows if r.ok is not None]
    print(f"wrote {OUT.relative_to(ROOT)}: {sum(r.ok for r in rows)} of {len(rows)} rows within tolerance",
          file=sys.stderr)


if __name__ == "__main__":
    os.chdir(ROOT)
    main()
