"""The PSS/E readers: field splitting, and every refusal names the file, line and field
(exit 2 in the CLI)."""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.scenario_helpers import write, zigrid
from zigrid_cli.configs import configs_dir
from zigrid_cli.errors import InputError
from zigrid_cli.grid.psse import load_psse
from zigrid_cli.io.psse import read_dyr, read_raw, split_fields

GRIDS = configs_dir() / "grids"


def test_split_fields():
    assert split_fields("     1,'BUS 1 ',  69.0,3") == ["1", "BUS 1 ", "69.0", "3"]
    assert split_fields("1 2 'a b' ,, 3") == ["1", "2", "a b", None, "3"]


def test_reads_v32_and_v33():
    c14 = read_raw(GRIDS / "ieee14.raw")
    c39 = read_raw(GRIDS / "ieee39.raw")
    assert (c14.version, c39.version) == (32, 33)
    assert len(c14.records["bus"]) == 14 and len(c14.records["transformer"]) == 4
    assert len(c39.records["generator"]) == 14 and c39.skipped["zone"] == 4
    assert read_dyr(GRIDS / "kundur.dyr")[0].model == "GENROU"


def _copy(tmp: Path, name: str, edit=None) -> Path:
    text = (GRIDS / f"{name}.raw").read_text()
    if edit:
        text = edit(text)
    p = tmp / f"{name}.raw"
    p.write_text(text)
    return p


def test_unsupported_version_exit_2(tmp_path):
    raw = _copy(tmp_path, "kundur", lambda s: s.replace("100.00,  32,", "100.00,  34,", 1))
    with pytest.raises(InputError) as e:
        read_raw(raw)
    assert e.value.line == 1 and e.value.field == "REV" and "34" in e.value.message
    scen = write(tmp_path, {"name": "x", "grid": "kundur.raw"})
    r = zigrid("run", scen, "--out", tmp_path / "o")
    assert r.returncode == 2 and f"{raw}:1: REV:" in r.stderr, r.stderr


def test_bad_branch_names_line_and_field(tmp_path):
    raw = _copy(tmp_path, "kundur", lambda s: s.replace("5.00000E-3, 5.00000E-2", "5.00000E-3, 0.00000E+0", 1))
    with pytest.raises(InputError) as e:
        load_psse(raw)
    assert e.value.line == 24 and e.value.field == "X"


def test_unknown_dyr_record_exit_2(tmp_path):
    _copy(tmp_path, "kundur")
    lines = (GRIDS / "kundur.dyr").read_text().splitlines(keepends=True)
    esac1a = "1 'ESAC1A' 1 " + " ".join(["0"] * 8) + " /\n"  # an exciter zigrid does not have
    (tmp_path / "kundur.dyr").write_text("".join(lines[:3]) + esac1a + "".join(lines[3:]))
    scen = write(tmp_path, {"name": "x", "grid": "kundur.raw", "simulation": {"t_end": 0.01}})
    r = zigrid("run", scen, "--out", tmp_path / "o")
    assert r.returncode == 2
    assert f"{tmp_path / 'kundur.dyr'}:4: ESAC1A:" in r.stderr and "is not supported" in r.stderr, r.stderr


def test_opt_in_substitution(tmp_path):
    _copy(tmp_path, "kundur")
    (tmp_path / "kundur.dyr").write_text((GRIDS / "kundur.dyr").read_text())
    (tmp_path / "mine.yaml").write_text("psse:\n  raw: kundur.raw\n  dyr: kundur.dyr\n  dyr_substitute: {EXDC2: ieeet1}\n")
    grid, params = load_psse(tmp_path / "mine.yaml")
    assert grid.name == "mine" and params["G2"].sg.exciter.model == "ieeet1"
    (tmp_path / "bad.yaml").write_text("psse:\n  raw: kundur.raw\n  dyr: kundur.dyr\n  dyr_substitute: {EXDC2: tgov1}\n")
    with pytest.raises(InputError) as e:
        load_psse(tmp_path / "bad.yaml")
    assert e.value.line == 4 and e.value.field == "dyr_substitute.EXDC2"


def test_unknown_model_and_generator(tmp_path):
    _copy(tmp_path, "kundur")
    (tmp_path / "kundur.dyr").write_text("1 'GENROU' 1 8 0.03 0.4 0.05 6.5 0 1.8 1.7 0.3 0.55 0.25 0.06 0 0 /\n"
                                         "1 'FOO' 1 1 2 3 /\n")
    with pytest.raises(InputError) as e:
        load_psse(tmp_path / "kundur.raw")
    assert e.value.line == 2 and e.value.field == "FOO"
    (tmp_path / "kundur.dyr").write_text("7 'GENCLS' 1 6.5 0 /\n")
    with pytest.raises(InputError) as e:
        load_psse(tmp_path / "kundur.raw")
    assert e.value.line == 1 and "bus 7" in e.value.message


def test_scenario_unit_or_bus_not_in_grid_exit_2(tmp_path):
    scen = write(tmp_path, {"name": "x", "grid": "kundur", "units": {"G9": {"kind": "sg"}}})
    r = zigrid("run", scen, "--out", tmp_path / "o")
    assert r.returncode == 2 and f"{scen}:" in r.stderr and "units.G9" in r.stderr and "unknown unit G9" in r.stderr, r.stderr
    scen = write(tmp_path, {"name": "x", "grid": "ieee14", "simulation": {"t_end": 1.0},
                            "events": [{"type": "fault", "bus": 99, "at": 0.1, "duration": 0.1}]}, "b.yaml")
    r = zigrid("run", scen, "--out", tmp_path / "o2")
    assert r.returncode == 2 and "events[0].bus" in r.stderr and "unknown bus 99" in r.stderr, r.stderr


def test_genrou_out_of_order_names_the_dyr_line(tmp_path):
    """X''d below Xl (as in ANDES's ieee39 sheet) cannot be a GENROU: refused at its line."""
    _copy(tmp_path, "kundur")
    good = "'GENROU' 1 8 0.03 0.4 0.05 6.5 0 1.8 1.7 0.3 0.55 0.25 0.06 0 0 /\n"
    bad = "'GENROU' 1 8 0.03 0.4 0.05 6.5 0 1.8 1.7 0.3 0.55 0.05 0.06 0 0 /\n"
    (tmp_path / "kundur.dyr").write_text(f"1 {good}2 {good}3 {bad}4 {good}")
    with pytest.raises(InputError) as e:
        load_psse(tmp_path / "kundur.raw")
    assert e.value.line == 3 and e.value.field == "GENROU" and "Xl" in e.value.message


def test_genrou_saturation_read_and_bad_curve_names_the_line(tmp_path):
    """S(1.0), S(1.2) (the 13th and 14th GENROU values) become the machine's saturation;
    S(1.0) = 0 is none (PSS/E, ANDES); a curve that does not rise through both points
    (1.2 S(1.2) <= S(1.0)) is refused at its line."""
    _copy(tmp_path, "kundur")
    rec = "'GENROU' 1 8 0.03 0.4 0.05 6.5 0 1.8 1.7 0.3 0.55 0.25 0.06 {} {} /\n"
    (tmp_path / "kundur.dyr").write_text(f"1 {rec.format(0.09, 0.38)}2 {rec.format(0, 0.38)}3 {rec.format(0, 0)}"
                                         f"4 {rec.format(0.09, 0.38)}")
    _, p = load_psse(tmp_path / "kundur.raw")
    sat = p["G1"].sg.machine.saturation
    assert (sat.s10, sat.s12) == (0.09, 0.38)
    assert p["G2"].sg.machine.saturation is None and p["G3"].sg.machine.saturation is None
    (tmp_path / "kundur.dyr").write_text(f"1 {rec.format(0.09, 0.38)}2 {rec.format(0.5, 0.4)}")
    with pytest.raises(InputError) as e:
        load_psse(tmp_path / "kundur.raw")
    assert e.value.line == 2 and e.value.field == "GENROU" and "S(1.2)" in e.value.message


@pytest.mark.parametrize("value", ["inf", "-inf", "nan", "1e999"])
def test_a_non_finite_raw_value_names_its_line_and_field(tmp_path, value):
    # the first bus record's voltage (VM) and, for a whole-number field, its IDE
    raw = _copy(tmp_path, "kundur")
    lines = raw.read_text().splitlines(keepends=True)
    k = 3  # the first bus record, after the three header lines
    f = lines[k].split(",")
    f[7] = f" {value}"
    lines[k] = ",".join(f)
    raw.write_text("".join(lines))
    with pytest.raises(InputError) as e:
        read_raw(raw)
    assert (e.value.line, e.value.field) == (4, "VM") and "finite" in e.value.message
    f[7], f[3] = " 1.0", f" {value}"
    lines[k] = ",".join(f)
    raw.write_text("".join(lines))
    with pytest.raises(InputError) as e:
        read_raw(raw)
    assert (e.value.line, e.value.field) == (4, "IDE") and "finite" in e.value.message


def test_a_non_finite_dyr_value_names_its_line(tmp_path):
    text = (GRIDS / "kundur.dyr").read_text().replace("0.20000E-01", "inf", 1)
    (tmp_path / "k.dyr").write_text(text)
    with pytest.raises(InputError) as e:
        read_dyr(tmp_path / "k.dyr")
    assert "finite" in e.value.message and e.value.line == next(
        i for i, ln in enumerate(text.splitlines(), start=1) if "inf" in ln)


def test_andes_own_records_in_a_dyr_are_skipped(tmp_path):
    """ANDES's DYR files carry its own idx-keyed records (a Toggle of a line): not
    PSS/E data, skipped; the PSS/E records around them are read as before."""
    text = (GRIDS / "kundur.dyr").read_text()
    (tmp_path / "k.dyr").write_text(text + "  Line 'Toggle'  Line_1  1.0 /\n   Line 'Toggle' Line_8     2.0  /\n")
    assert [(r.bus, r.model, r.values) for r in read_dyr(tmp_path / "k.dyr")] == \
        [(r.bus, r.model, r.values) for r in read_dyr(GRIDS / "kundur.dyr")]
