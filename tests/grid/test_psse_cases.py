"""PSS/E cases with what two-winding RAW files do not have: series capacitors and
three-winding transformers (tests/grid/reference/andes_cases/: ANDES's copies).

- WECC 179-bus (45 series capacitors, branches with X < 0): the power flow against
  ANDES 2.0.0's (reference/make_andes_pf.py): within 3e-6 pu and 1e-3 deg at every
  bus (measured 1.8e-6 pu, 5.1e-4 deg); that remainder is ANDES's regularisation of
  its power-flow branches (1e-8 pu added to every R and X): with the same added here,
  within the issue's 1e-6 pu / 1e-4 deg (2.9e-7 pu, 1.7e-5 deg). Both tools are 6-7e-6
  pu and 1e-3 deg from the solution the file carries (its VM, VA: rounded to 5 and 4
  decimals).
- The 9-bus system's three-winding transformer 4-5-6 (wscc9_3wxfr.raw): with its
  winding-3-to-1 impedance changed so that no star branch is zero, the power flow
  equals, to 1e-9, that of the same grid with the transformer written as its delta
  equivalent (three branches between 4, 5 and 6 from the Y-delta transform of the
  star, computed here from the record's pair impedances); and with the record as
  it is (star branch 2 of zero impedance: the star is bus 5) likewise against
  two branches 4-5 and 5-6. An EMT run of the first with every unit an ideal source
  starts flat (bus voltages within 1e-6 pu over 0.1 s).
- A star branch of negative reactance, or a zero one with an off-nominal tap, is
  refused at the record's field.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from zigrid_cli.errors import InputError
from zigrid_cli.grid.model import Transformer
from zigrid_cli.grid.psse import load_psse
from zigrid_cli.grid.units import SourceParams, UnitParams
from zigrid_cli.powerflow.newton import solve_power_flow
from zigrid_cli.report.timeseries import build
from zigrid_cli.solver.study import run_study

REF = Path(__file__).parent / "reference"
CASES = REF / "andes_cases"


def _wecc_gaps():
    ref = json.loads((REF / "andes_pf.json").read_text())["cases"]["wecc"]
    g, _ = load_psse(CASES / "wecc.raw")
    assert sum(ln.model == "series_capacitor" for ln in g.lines) == 45
    pf = solve_power_flow(g)
    dv = max(abs(abs(pf.bus_v(b)) - vm) for b, vm in zip(ref["buses"], ref["v_pu"]))
    da = max(abs(np.degrees(np.angle(pf.bus_v(b))) - va) for b, va in zip(ref["buses"], ref["angle_deg"]))
    return dv, da


def test_wecc_power_flow_against_andes():
    dv, da = _wecc_gaps()
    assert dv < 3e-6 and da < 1e-3, (dv, da)


def test_wecc_power_flow_within_the_issue_s_tolerance_of_andes_s_own_equations():
    """The 1.8e-6 pu and 5.1e-4 deg that remain above are ANDES's, not the data's: its power-flow
    line equations take every branch as y = 1/((r + 1e-8) + j (x + 1e-8))
    (andes/models/line/line.py, ``yhk``: a regularisation against zero impedances), where its
    own admittance matrix (``Line.build_y``, which zigrid's matches within 1e-13) and the file
    have r + j x. On WECC's low-impedance branches (68-71: x = 3e-4) and heavily loaded
    transformers (79-78: 98.5 pu) that moves the flows by a few 1e-6 relative; ANDES's solution
    leaves a 5.8e-4 pu mismatch in its own Y-bus. With the same 1e-8 added to zigrid's branches
    the two solutions agree within the issue's 1e-6 pu and 1e-4 deg (measured: 2.9e-7 pu,
    1.7e-5 deg)."""
    ref = json.loads((REF / "andes_pf.json").read_text())["cases"]["wecc"]
    g, _ = load_psse(CASES / "wecc.raw")
    lines = [ln.model_copy(update={"r_pu": ln.r_pu + 1e-8, "x_pu": ln.x_pu + 1e-8}) for ln in g.lines]
    trs = [t.model_copy(update={"r_pu": t.r_pu + 1e-8, "x_pu": t.x_pu + 1e-8}) for t in g.transformers]
    pf = solve_power_flow(g.model_copy(update={"lines": lines, "transformers": trs}))
    dv = max(abs(abs(pf.bus_v(b)) - vm) for b, vm in zip(ref["buses"], ref["v_pu"]))
    da = max(abs(np.degrees(np.angle(pf.bus_v(b))) - va) for b, va in zip(ref["buses"], ref["angle_deg"]))
    assert dv < 1e-6 and da < 1e-4, (dv, da)


def _edited(tmp_path: Path, x31: str | None) -> Path:
    text = (CASES / "wscc9_3wxfr.raw").read_text()
    if x31 is not None:
        text = text.replace(" 0.03000, 0.30000, 100.00, 1.00000", f" 0.03000, {x31}, 100.00, 1.00000", 1)
    p = tmp_path / "w.raw"
    p.write_text(text)
    return p


def _delta(g, z12: complex, z23: complex, z31: complex):
    """The grid with T4-5-6 as the star's delta equivalent (taps 1 in this record)."""
    z1, z2, z3 = (z12 + z31 - z23) / 2, (z12 + z23 - z31) / 2, (z23 + z31 - z12) / 2
    s = z1 * z2 + z2 * z3 + z3 * z1
    branches = []
    for a, b, zo in ((4, 5, z3), (5, 6, z1), (6, 4, z2)):
        if abs(zo) > 1e-12:
            zd = s / zo
            branches.append(Transformer(**{"from": a, "to": b}, r_pu=zd.real, x_pu=zd.imag, name=f"D{a}-{b}"))
    keep = [t for t in g.transformers if not t.label.startswith("T4-5-6")]
    buses = [b for b in g.buses if not (b.name or "").startswith("star")]
    return g.model_copy(update={"transformers": keep + branches, "buses": buses})


@pytest.mark.parametrize("x31", ["0.25000", None])
def test_a_three_winding_transformer_is_its_star(tmp_path, x31):
    g, _ = load_psse(_edited(tmp_path, x31))
    x = 0.3 if x31 is None else float(x31)
    stars = [b for b in g.buses if (b.name or "").startswith("star")]
    assert len(stars) == (1 if x31 else 0)  # a zero star branch: the star is bus 5
    pf = solve_power_flow(g)
    gd = _delta(g, complex(0.01, 0.1), complex(0.02, 0.2), complex(0.03, x))
    pd = solve_power_flow(gd)
    for b in gd.buses:
        assert abs(pf.bus_v(b.id) - pd.bus_v(b.id)) < 1e-9, b.id


def test_a_three_winding_case_starts_flat(tmp_path):
    g, _ = load_psse(_edited(tmp_path, "0.25000"))
    params = {u.name: UnitParams(rating_mva=u.rating_mva or 100.0, source=SourceParams(x_pu=0.05)) for u in g.units}
    r = run_study(g, params, {u.name: "source" for u in g.units}, [], t_end=0.1, dt=50e-6, output_dt=1e-3)
    c = build(r)
    t = c["time_s"]
    for b in g.buses:
        x = c[f"bus{b.id}_v_pu"][t > 0.02]
        assert np.ptp(x) < 1e-6 and abs(x[-1] - abs(r.pf.bus_v(b.id))) < 1e-5, b.id


@pytest.mark.parametrize("edit, field, words", [
    ((" 0.03000, 0.30000, 100.00, 1.00000", " 0.03000, 0.35000, 100.00, 1.00000"), "X2-3", "star branch"),
    (("1.00000,  230.00,   0.000,  100.00,  100.00,  100.00, 0,     5,",
      "1.05000,  230.00,   0.000,  100.00,  100.00,  100.00, 0,     5,"), "WINDV2", "ideal transformer"),
])
def test_a_star_zigrid_cannot_hold_is_refused(tmp_path, edit, field, words):
    p = tmp_path / "w.raw"
    p.write_text((CASES / "wscc9_3wxfr.raw").read_text().replace(*edit, 1))
    with pytest.raises(InputError) as e:
        load_psse(p)
    assert e.value.field == field and words in e.value.message, (e.value.field, e.value.message)


def _jumper_case(tmp_path: Path, x: str) -> Path:
    """Kundur with its first branch (5-6, circuit 1) made a jumper of R = 0 and X = ``x``."""
    from zigrid_cli.configs import configs_dir

    lines = (configs_dir() / "grids" / "kundur.raw").read_text().splitlines(keepends=True)
    k = next(i for i, ln in enumerate(lines) if "End of Generator data" in ln) + 1
    f = lines[k].split(",")
    f[3], f[4] = " 0.0", f" {x}"
    lines[k] = ",".join(f)
    p = tmp_path / f"k{x}.raw"
    p.write_text("".join(lines))
    return p


def test_a_zero_impedance_branch_merges_its_buses(tmp_path, monkeypatch):
    """R = 0, |X| <= THRSHZ (1e-4 pu): buses 5 and 6 become one (6 into 5), the parallel
    circuit 5-6-2 keeps only its charging; the power flow is the one of the same case with
    the jumper as a line of X = 1e-7 pu (THRSHZ set to 0 for that run) within 1e-6 pu."""
    import zigrid_cli.grid.psse as P

    g, _ = load_psse(_jumper_case(tmp_path, "5.0E-5"))
    assert 6 not in {b.id for b in g.buses} and any("bus 6 merged into bus 5" in n for n in g.notes)
    assert all(6 not in (ln.from_bus, ln.to_bus) for ln in g.lines)
    pf = solve_power_flow(g)
    monkeypatch.setattr(P, "THRSHZ", 0.0)
    g0, _ = load_psse(_jumper_case(tmp_path, "1.0E-7"))
    assert not g0.notes and 6 in {b.id for b in g0.buses}
    p0 = solve_power_flow(g0)
    for b in g.buses:
        assert abs(pf.bus_v(b.id) - p0.bus_v(b.id)) < 1e-6, b.id
    assert abs(p0.bus_v(6) - p0.bus_v(5)) < 1e-6


def test_the_merge_is_in_the_run_s_warnings(tmp_path):
    from tests.scenario_helpers import write, zigrid

    raw = _jumper_case(tmp_path, "5.0E-5")
    (tmp_path / "kundur.dyr").write_text((Path(__file__).parents[2] / "zigrid_cli/data/configs/grids/kundur.dyr")
                                         .read_text())
    raw.rename(tmp_path / "kundur.raw")
    scen = write(tmp_path, {"name": "x", "grid": "kundur.raw", "simulation": {"t_end": 0.01}})
    r = zigrid("validate", scen)
    assert r.returncode == 0 and "bus 6 merged into bus 5" in (r.stdout + r.stderr), r.stdout + r.stderr


def test_a_generator_s_ireg_is_its_regulated_bus(tmp_path):
    """Kundur's G2 (bus 2) with IREG = 6, its step-up transformer's high side: the power
    flow holds bus 6 at G2's VS (tests/powerflow/test_remote_regulation.py: the method)."""
    from zigrid_cli.configs import configs_dir

    lines = (configs_dir() / "grids" / "kundur.raw").read_text().splitlines(keepends=True)
    k = next(i for i, ln in enumerate(lines) if ln.split(",")[0].strip() == "2" and "'1 '" in ln and "700.000" in ln)
    f = lines[k].split(",")
    f[7] = "     6"  # IREG
    lines[k] = ",".join(f)
    (tmp_path / "k.raw").write_text("".join(lines))
    g, _ = load_psse(tmp_path / "k.raw")
    u = next(u for u in g.units if u.name == "G2")
    assert u.regulated_bus == 6
    pf = solve_power_flow(g)
    assert abs(abs(pf.bus_v(6)) - u.v_set_pu) < 1e-10 and abs(abs(pf.bus_v(2)) - u.v_set_pu) > 1e-3


def _gen_record_edit(tmp_path: Path, fields: dict[int, str]) -> Path:
    from zigrid_cli.configs import configs_dir

    lines = (configs_dir() / "grids" / "kundur.raw").read_text().splitlines(keepends=True)
    k = next(i for i, ln in enumerate(lines) if ln.split(",")[0].strip() == "2" and "'1 '" in ln and "700.000" in ln)
    f = lines[k].split(",")
    for col, val in fields.items():
        f[col] = f" {val}"
    lines[k] = ",".join(f)
    p = tmp_path / "kundur.raw"
    p.write_text("".join(lines))
    return p


def test_a_generator_record_s_step_up_is_its_own_transformer(tmp_path):
    """Kundur's G2 with RT = 0, XT = 0.15 pu on its 900 MVA and GTAP = 1.02 in its record:
    a terminal bus and transformer TG2 to bus 2; G2 holds bus 2 at VS, so every bus of
    the case has the voltage it had without the transformer (1e-9: PSS/E leaves the
    transformer out of the power flow), and the terminal's is the closed form
    V_t = GTAP (V_2 + jX_T conj(S_2 / V_2)) with S_2 what G2 delivered before."""
    from zigrid_cli.configs import configs_dir

    base, _ = load_psse(configs_dir() / "grids" / "kundur.raw")
    pb = solve_power_flow(base)
    g, _ = load_psse(_gen_record_edit(tmp_path, {11: "0.0", 12: "0.15", 13: "1.02"}))  # RT, XT, GTAP
    u = next(u for u in g.units if u.name == "G2")
    tr = next(t for t in g.transformers if t.label == "TG2")
    assert (tr.from_bus, tr.to_bus, tr.ratio) == (u.bus, 2, 1.02) and abs(tr.x_pu - 0.15 * 100 / 900) < 1e-15
    assert u.regulated_bus == 2 and any("step-up transformer" in n for n in g.notes)
    pf = solve_power_flow(g)
    for b in base.buses:
        assert abs(pf.bus_v(b.id) - pb.bus_v(b.id)) < 1e-9, b.id
    v2, s2 = pb.bus_v(2), pb.unit_s["G2"]
    vt = 1.02 * (v2 + 1j * tr.x_pu * (s2 / v2).conjugate())
    assert abs(pf.bus_v(u.bus) - vt) < 1e-9
    assert abs(pf.unit_s["G2"].real - s2.real) < 1e-9  # lossless (RT = 0): the same P


def test_a_step_up_on_the_swing_unit_is_refused(tmp_path):
    from zigrid_cli.configs import configs_dir

    lines = (configs_dir() / "grids" / "kundur.raw").read_text().splitlines(keepends=True)
    k = next(i for i, ln in enumerate(lines) if ln.split(",")[0].strip() == "1" and "745.861" in ln)
    f = lines[k].split(",")
    f[12] = " 0.15"
    lines[k] = ",".join(f)
    (tmp_path / "k.raw").write_text("".join(lines))
    with pytest.raises(InputError) as e:
        load_psse(tmp_path / "k.raw")
    assert e.value.field == "XT" and "swing" in e.value.message


def test_a_phase_shifting_transformer_in_the_power_flow_against_andes():
    """Kundur with ANG1 = 5 deg on transformer 1-5 (andes_cases/kundur_ang5.raw): the
    power flow against ANDES's within 1e-6 pu and 1e-4 deg (measured 2.5e-7 pu, 4.7e-5
    deg, the level of the unshifted case); bus 5's angle moves by the 5 deg; the EMT
    refuses the shift, naming the transformer."""
    ref = json.loads((REF / "andes_pf.json").read_text())["cases"]["kundur_ang5"]
    g, params = load_psse(CASES / "kundur_ang5.raw")
    assert next(t for t in g.transformers if t.label == "T1-5").phase_deg == 5.0
    pf = solve_power_flow(g)
    for b, vm, va in zip(ref["buses"], ref["v_pu"], ref["angle_deg"]):
        assert abs(abs(pf.bus_v(b)) - vm) < 1e-6 and abs(np.degrees(np.angle(pf.bus_v(b))) - va) < 1e-4, b
    with pytest.raises(ValueError, match="phase shift of 5 deg is in the power flow only"):
        run_study(g, {u.name: UnitParams(rating_mva=900.0, source=SourceParams(x_pu=0.05)) for u in g.units},
                  {u.name: "source" for u in g.units}, [], t_end=0.01, dt=50e-6)


def test_a_phase_shift_is_refused_by_a_run_at_the_grid_field(tmp_path):
    from tests.scenario_helpers import write, zigrid

    (tmp_path / "kundur.raw").write_text((CASES / "kundur_ang5.raw").read_text())
    (tmp_path / "kundur.dyr").write_text((Path(__file__).parents[2] / "zigrid_cli/data/configs/grids/kundur.dyr")
                                         .read_text())
    scen = write(tmp_path, {"name": "x", "grid": "kundur.raw", "simulation": {"t_end": 0.01}})
    r = zigrid("run", scen, "--out", tmp_path / "o")
    assert r.returncode == 2 and "grid: grid kundur: transformer T1-5 shifts the phase by 5 deg" in r.stderr, r.stderr



def test_nordic44_reads_and_its_stored_solution_solves_zigrid_s_network():
    """Nordic44 (ANDES's nordic44/N44_BC.raw, a PSS/E 33 export): its line-end shunts of
    negative conductance (GJ < 0 at buses 5401, 5501, 5603) are read, each a warning of
    the run. ANDES's power flow of this case does not converge (andes_cases/README.md);
    the reference is the solution the file stores (VM, VA of every bus, PSS/E's): with
    those voltages zigrid's network must balance every load bus's P and Q. A branch, a
    transformer or a shunt read wrongly breaks that (the 21.6 MW of bus 5501's negative
    conductance alone would). The generator buses are not checked: the file's PG are not
    the dispatch of its stored solution (their P mismatch is 20-65 MW, the swing's 710 MW)."""
    from zigrid_cli.grid.psse import raw_grid
    from zigrid_cli.powerflow.ybus import build_ybus

    pg = raw_grid(CASES / "N44_BC.raw")
    g = pg.grid
    assert sum("conductance is negative" in n for n in g.notes) == 3
    assert len(g.buses) == 44 and len(g.units) == 80
    Y = build_ybus(g)
    Y = Y.toarray() if hasattr(Y, "toarray") else np.asarray(Y)
    stored = {r.values["I"]: r.values for r in pg.raw.records["bus"]}
    ids = [b.id for b in g.buses]
    v = np.array([stored[b]["VM"] * np.exp(1j * np.radians(stored[b]["VA"])) for b in ids])
    s = v * np.conj(Y @ v) * g.s_base_mva
    for ld in g.loads:
        s[ids.index(ld.bus)] += complex(ld.p_mw, ld.q_mvar)
    load_buses = [k for k, b in enumerate(ids) if stored[b]["IDE"] == 1]
    assert len(load_buses) == 26
    # measured: 0.17 MW and 3.0 Mvar (bus 5101, the only one above 1 Mvar; not explained), within
    # the stored values' rounding (5 digits of VM, 4 decimals of VA, on a 1000 MVA base)
    assert max(abs(s[load_buses].real)) < 0.5 and max(abs(s[load_buses].imag)) < 5.0, \
        (max(abs(s[load_buses].real)), max(abs(s[load_buses].imag)))
    pf = solve_power_flow(g)
    assert pf.max_mismatch < 1e-9
