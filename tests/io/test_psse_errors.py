"""A PSS/E case's problems all at once, and no traceback on any damaged file.

A user fixes a case in one round: every record of a RAW and of a DYR file is read
and checked, and the problems are reported together (up to
``zigrid_cli.errors.MAX_REPORTED``), one line each with its file, line and field.
The second half damages the shipped cases with seeded mutations (a field replaced
by ``inf``, ``nan``, garbage, ``1e300`` or its negative; a record cut short; a line
deleted or duplicated; the file truncated) and requires an :class:`InputError` that
names the damaged file and a line, or a case that still loads: never another
exception.
"""

from __future__ import annotations

import random
import re
import shutil
from pathlib import Path

import pytest

from tests.scenario_helpers import write, zigrid
from zigrid_cli.configs import configs_dir
from zigrid_cli.errors import MAX_REPORTED, InputError, InputErrors
from zigrid_cli.grid.psse import dyr_params, load_psse, raw_grid

GRIDS = configs_dir() / "grids"
VERSIONS = Path(__file__).parent / "reference" / "psse_versions"


def _lines(path: Path) -> list[str]:
    return path.read_text(encoding="latin-1").splitlines()


def _line_no(lines: list[str], needle: str) -> int:
    return next(i for i, ln in enumerate(lines, start=1) if needle in ln)


def test_raw_errors_of_several_sections_are_reported_together(tmp_path):
    lines = _lines(GRIDS / "kundur.raw")
    bus = _line_no(lines, "'101 ")  # a bus with a bad type
    branch = _line_no(lines, "5.00000E-3, 5.00000E-2")  # a branch whose X is garbage
    gen = _line_no(lines, "Begin Generator data") + 2  # the second generator: a bad MBASE
    f = lines[bus - 1].split(",")
    f[3] = " 7"
    lines[bus - 1] = ",".join(f)
    lines[branch - 1] = lines[branch - 1].replace("5.00000E-2", "x5", 1)
    f = lines[gen - 1].split(",")
    f[8] = " -900"  # MBASE
    lines[gen - 1] = ",".join(f)
    raw = tmp_path / "kundur.raw"
    raw.write_text("\n".join(lines) + "\n")
    with pytest.raises(InputErrors) as e:
        raw_grid(raw)
    got = [(x.line, x.field) for x in e.value.errors]
    assert got == [(branch, "X"), (bus, "IDE"), (gen, "MBASE")], got  # the reader's, then the grid's checks
    text = str(e.value).splitlines()
    assert len(text) == 3 and all(t.startswith(f"{raw}:") for t in text)


def test_dyr_errors_are_reported_together_and_andes_records_skipped(tmp_path):
    """As ieee14 from ANDES took a user three rounds (its Toggle records, then ST2CUT,
    then IEEEG1): one round now, each problem at its line."""
    shutil.copy(GRIDS / "kundur.raw", tmp_path / "kundur.raw")
    text = (GRIDS / "kundur.dyr").read_text()
    extra = ["  Line 'Toggle'  Line_1  1.0 /",  # ANDES's own: skipped
             "1 'FOOBAR' 1  1.0 2.0 /",  # a model zigrid does not have
             "77 'TGOV1' 1  0.05 0.5 1.2 0.3 2.1 7.0 0.0 /",  # no generator at bus 77
             "2 'SEXS' 1  0.1 10 abc 0.05 -5 5 /"]  # garbage in a value
    dyr = tmp_path / "kundur.dyr"
    dyr.write_text(text.rstrip("\n") + "\n" + "\n".join(extra) + "\n")
    n = len(text.rstrip("\n").splitlines())
    with pytest.raises(InputErrors) as e:
        load_psse(_grid_file(tmp_path))
    got = [(x.line, x.field) for x in e.value.errors]
    assert got == [(n + 4, "SEXS"), (n + 2, "FOOBAR"), (n + 3, "IBUS")], got  # syntax first, then the models
    assert all(x.file == str(dyr) for x in e.value.errors)


def _grid_file(tmp: Path) -> Path:
    p = tmp / "grid.yaml"
    p.write_text("psse:\n  raw: kundur.raw\n  dyr: kundur.dyr\n")
    return p


def test_the_report_stops_at_its_bound_and_says_so(tmp_path):
    shutil.copy(GRIDS / "kundur.raw", tmp_path / "kundur.raw")
    bad = [f"{1 + k % 4} 'NOSUCH{k}' 1  1.0 /" for k in range(MAX_REPORTED + 7)]
    (tmp_path / "kundur.dyr").write_text((GRIDS / "kundur.dyr").read_text() + "\n".join(bad) + "\n")
    with pytest.raises(InputErrors) as e:
        load_psse(_grid_file(tmp_path))
    assert len(e.value.errors) == MAX_REPORTED and e.value.truncated
    assert str(e.value).splitlines()[-1].startswith(f"(stopped after {MAX_REPORTED} errors")


def test_the_cli_prints_one_line_per_error_and_exits_2(tmp_path):
    shutil.copy(GRIDS / "kundur.raw", tmp_path / "kundur.raw")
    (tmp_path / "kundur.dyr").write_text((GRIDS / "kundur.dyr").read_text()
                                         + "1 'FOOBAR' 1  1.0 /\n2 'BARFOO' 1  1.0 /\n")
    scen = write(tmp_path, {"name": "x", "grid": "grid.yaml"})
    _grid_file(tmp_path)
    r = zigrid("validate", scen)
    assert r.returncode == 2, r.stderr
    err = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert len(err) == 2 and all(re.match(rf"zigrid: {re.escape(str(tmp_path / 'kundur.dyr'))}:\d+: \w+: ", ln)
                                 for ln in err), r.stderr
    assert "FOOBAR" in err[0] and "BARFOO" in err[1]


# ------------------------------------------------------------------------- seeded mutations

CASES = [(GRIDS / "ieee14.raw", GRIDS / "ieee14.dyr"), (GRIDS / "kundur.raw", GRIDS / "kundur.dyr"),
         (VERSIONS / "ieee14_v35.raw", None), (VERSIONS / "ieee39_v34.raw", None)]
OPS = ("inf", "nan", "garbage", "huge", "negative", "zero", "cut", "delete", "duplicate", "truncate")
NUMBER = re.compile(r"[-+]?\d+\.?\d*(?:[eE][-+]?\d+)?")


def _mutate(lines: list[str], op: str, rng: random.Random) -> list[str]:
    k = rng.randrange(len(lines))
    if op == "truncate":
        return lines[:k]
    if op == "delete":
        return lines[:k] + lines[k + 1:]
    if op == "duplicate":
        return lines[:k + 1] + lines[k:]
    out = list(lines)
    line = out[k]
    if op == "cut":
        out[k] = line[: rng.randrange(len(line))] if line else line
        return out
    nums = list(NUMBER.finditer(line))
    if nums:
        m = rng.choice(nums)
        rep = {"inf": "inf", "nan": "nan", "garbage": "x#?", "huge": "1e300", "zero": "0",
               "negative": "-" + m.group(0).lstrip("+-")}[op]
        out[k] = line[: m.start()] + rep + line[m.end():]
    return out


@pytest.mark.parametrize("seed", range(6))
def test_damaged_files_give_an_input_error_at_a_line_never_a_traceback(tmp_path, seed):
    rng = random.Random(seed)
    failures = []
    for n in range(40):
        raw_src, dyr_src = CASES[n % len(CASES)]
        raw, dyr = tmp_path / raw_src.name, (tmp_path / dyr_src.name if dyr_src else None)
        shutil.copy(raw_src, raw)
        if dyr_src:
            shutil.copy(dyr_src, dyr)
        target = dyr if dyr is not None and rng.random() < 0.5 else raw
        op = rng.choice(OPS)
        target.write_text("\n".join(_mutate(_lines(target), op, rng)) + "\n", encoding="latin-1")
        try:
            pg = raw_grid(raw)
            if dyr is not None:
                dyr_params(pg, dyr)
        except InputError as exc:
            for one in (exc.errors if isinstance(exc, InputErrors) else [exc]):
                if one.file not in (str(raw), str(dyr)) or one.line is None:
                    failures.append(f"{target.name} {op}: no file or line: {one}")
        except Exception as exc:  # noqa: BLE001 - the point of the test
            failures.append(f"{target.name} {op}: {type(exc).__name__}: {exc}")
    assert not failures, "\n".join(failures)
