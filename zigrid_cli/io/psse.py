"""Readers of PSS/E text files: the power-flow case (RAW, versions 32 to 35) and
the dynamic data (DYR).

They only split the files into records with the line each came from and give every
field its PSS/E name; what the fields mean for zigrid is decided in
:mod:`zigrid_cli.grid.psse`. Every problem is an :class:`InputError` naming the
file, the line and the field.

RAW syntax handled: fields separated by commas and/or blanks, strings in single
quotes, ``/`` outside quotes starts a comment, a record whose first field is ``0``
(or a line ``Q``) ends a section; missing trailing fields take their PSS/E default.
DYR syntax: ``BUS 'MODEL' ID con con ... /``, a record may span lines and ends
at ``/`` (the rest of that line is a comment); lines starting with ``//`` or ``#``
are comments. A record whose first field is a name rather than a bus number,
``Line 'Toggle' Line_1 1.0 /``, is ANDES's own (its events and models keyed by
ANDES's device names, in the DYR files ANDES ships): not PSS/E data, skipped.
Numbers must be finite (``inf`` or ``nan`` is an error at its line).

RAW v34 and v35 (the layouts PSS/E 34 and 35 write, ``rawd34``/``rawd35``): ``@!``
column-header lines are skipped (in every section, and before the case
identification record); the system-wide data section (``GENERAL``, ``GAUSS``,
``NEWTON``, ``ADJUST``, ``TYSL``, ``SOLVER``, ``RATING`` lines) comes first, ended by
``0 / END OF SYSTEM-WIDE DATA``, and is skipped; a system switching device section
follows the branches (each device becomes a branch record of R = 0, its X, B = 0, as
PSS/E 33 writes it); the substation (node-breaker) section at the end is skipped, the bus
records being the bus-branch view. Per record: branches carry NAME after B and 12
ratings (RATE1..RATE12) before GI; transformer windings 12 ratings after ANG (v35:
NODk after CONTk); v35 generators NREG after IREG; v35 switched shunts an ID after
I and NREG after SWREG.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from zigrid_cli.errors import Collector, InputError

#: RAW versions read (the REV field of the case identification record)
RAW_VERSIONS = (32, 33, 34, 35)

# Sections of a v32/v33 RAW file, in file order. v33 files may end with induction machines.
SECTIONS = ("bus", "load", "fixed_shunt", "generator", "branch", "transformer", "area", "two_terminal_dc",
            "vsc_dc", "impedance_correction", "multi_terminal_dc", "multi_section_line", "zone",
            "inter_area_transfer", "owner", "facts", "switched_shunt", "gne", "induction_machine")

#: field names of the records zigrid reads, with their PSS/E defaults (None: required)
FIELDS: dict[str, list[tuple[str, Any]]] = {
    "bus": [("I", None), ("NAME", ""), ("BASKV", 0.0), ("IDE", 1), ("AREA", 1), ("ZONE", 1), ("OWNER", 1),
            ("VM", 1.0), ("VA", 0.0)],
    "load": [("I", None), ("ID", "1"), ("STATUS", 1), ("AREA", 1), ("ZONE", 1), ("PL", 0.0), ("QL", 0.0),
             ("IP", 0.0), ("IQ", 0.0), ("YP", 0.0), ("YQ", 0.0)],
    "fixed_shunt": [("I", None), ("ID", "1"), ("STATUS", 1), ("GL", 0.0), ("BL", 0.0)],
    "generator": [("I", None), ("ID", "1"), ("PG", 0.0), ("QG", 0.0), ("QT", 9999.0), ("QB", -9999.0),
                  ("VS", 1.0), ("IREG", 0), ("MBASE", None), ("ZR", 0.0), ("ZX", 1.0), ("RT", 0.0),
                  ("XT", 0.0), ("GTAP", 1.0), ("STAT", 1), ("RMPCT", 100.0), ("PT", 9999.0), ("PB", -9999.0)],
    "branch": [("I", None), ("J", None), ("CKT", "1"), ("R", 0.0), ("X", None), ("B", 0.0), ("RATEA", 0.0),
               ("RATEB", 0.0), ("RATEC", 0.0), ("GI", 0.0), ("BI", 0.0), ("GJ", 0.0), ("BJ", 0.0), ("ST", 1)],
    # ... BINIT, then up to eight blocks N1 B1 .. N8 B8 (Nk steps of Bk Mvar each)
    "switched_shunt": [("I", None), ("MODSW", 1), ("ADJM", 0), ("STAT", 1), ("VSWHI", 1.0), ("VSWLO", 1.0),
                       ("SWREM", 0), ("RMPCT", 100.0), ("RMIDNT", ""), ("BINIT", 0.0)]
                      + [f for k in range(1, 9) for f in ((f"N{k}", 0), (f"B{k}", 0.0))],
}
# two-winding transformer: four lines
TRANSFORMER_FIELDS: list[list[tuple[str, Any]]] = [
    [("I", None), ("J", None), ("K", 0), ("CKT", "1"), ("CW", 1), ("CZ", 1), ("CM", 1), ("MAG1", 0.0),
     ("MAG2", 0.0), ("NMETR", 2), ("NAME", ""), ("STAT", 1)],
    [("R1-2", 0.0), ("X1-2", None), ("SBASE1-2", None)],
    [("WINDV1", None), ("NOMV1", 0.0), ("ANG1", 0.0), ("RATA1", 0.0), ("RATB1", 0.0), ("RATC1", 0.0),
     ("COD1", 0), ("CONT1", 0), ("RMA1", 1.1), ("RMI1", 0.9), ("VMA1", 1.1), ("VMI1", 0.9), ("NTP1", 33),
     ("TAB1", 0)],
    [("WINDV2", None), ("NOMV2", 0.0)],
]
# three-winding transformer: five lines (the star's impedances on line 2, a winding a line after)
THREE_WINDING_FIELDS: list[list[tuple[str, Any]]] = [
    TRANSFORMER_FIELDS[0],
    [("R1-2", 0.0), ("X1-2", None), ("SBASE1-2", None), ("R2-3", 0.0), ("X2-3", None), ("SBASE2-3", None),
     ("R3-1", 0.0), ("X3-1", None), ("SBASE3-1", None), ("VMSTAR", 1.0), ("ANSTAR", 0.0)],
    TRANSFORMER_FIELDS[2],
    [(n[:-1] + "2", d) for n, d in TRANSFORMER_FIELDS[2]],
    [(n[:-1] + "3", d) for n, d in TRANSFORMER_FIELDS[2]],
]
#: sections whose records carry nothing the positive-sequence power flow needs: skipped
SKIPPED = ("area", "zone", "owner", "inter_area_transfer", "multi_section_line")

# ---------------------------------------------------------------- v34 and v35 layouts
# From the column headers (``@!`` lines) PSS/E 34 and 35 write (rawd34, rawd35), e.g. the
# IEEE 9-bus case PSS/E wrote in each version (tests/io/reference/psse_versions/README.md names the files); the record fields ahead of those
# zigrid reads are all named so that every later field lands where PSS/E puts it.

#: sections of a v34/v35 RAW file, in file order
SECTIONS_V34 = ("system_wide", "bus", "load", "fixed_shunt", "generator", "branch", "switching_device",
                "transformer", "area", "two_terminal_dc", "vsc_dc", "impedance_correction",
                "multi_terminal_dc", "multi_section_line", "zone", "inter_area_transfer", "owner", "facts",
                "switched_shunt", "gne", "induction_machine", "substation")
_RATES = [(f"RATE{k}", 0.0) for k in range(1, 13)]
_BRANCH_V34 = FIELDS["branch"][:6] + [("NAME", "")] + _RATES + FIELDS["branch"][9:]  # ... B NAME RATE1..12 GI ..
FIELDS_V34: dict[str, list[tuple[str, Any]]] = {
    **FIELDS,
    "branch": _BRANCH_V34,
    # v34: NREG at the end of the record (after WPF), the fields read are v33's
    "switched_shunt": [(n if n != "SWREM" else "SWREG", d) for n, d in FIELDS["switched_shunt"]],
    # I J CKT X RATE1..RATE12 STAT NSTAT MET STYPE NAME
    "switching_device": [("I", None), ("J", None), ("CKT", "1"), ("X", 0.0001)] + _RATES + [("STAT", 1)],
}
_gen = FIELDS["generator"]
_k = [n for n, _ in _gen].index("IREG") + 1
FIELDS_V35: dict[str, list[tuple[str, Any]]] = {
    **FIELDS_V34,
    "generator": _gen[:_k] + [("NREG", 0)] + _gen[_k:],  # NREG after IREG: MBASE onwards one later
    # I ID MODSW ADJM STAT VSWHI VSWLO SWREG NREG RMPCT RMIDNT BINIT S1 N1 B1 ...
    "switched_shunt": [("I", None), ("ID", "1"), ("MODSW", 1), ("ADJM", 0), ("STAT", 1), ("VSWHI", 1.0),
                       ("VSWLO", 1.0), ("SWREG", 0), ("NREG", 0), ("RMPCT", 100.0), ("RMIDNT", ""),
                       ("BINIT", 0.0)]
                      + [f for k in range(1, 9) for f in ((f"S{k}", 1), (f"N{k}", 0), (f"B{k}", 0.0))],
}


def _winding_v34(k: int, v35: bool) -> list[tuple[str, Any]]:
    """Winding k's line: WINDVk NOMVk ANGk RATEk-1..RATEk-12 CODk CONTk [NODk, v35] RMAk
    RMIk VMAk VMIk NTPk TABk (v34: NODk after CNXAk, not read)."""
    return ([(f"WINDV{k}", None), (f"NOMV{k}", 0.0), (f"ANG{k}", 0.0)]
            + [(f"RATE{k}-{r}", 0.0) for r in range(1, 13)]
            + [(f"COD{k}", 0), (f"CONT{k}", 0)] + ([(f"NOD{k}", 0)] if v35 else [])
            + [(f"RMA{k}", 1.1), (f"RMI{k}", 0.9), (f"VMA{k}", 1.1), (f"VMI{k}", 0.9), (f"NTP{k}", 33),
               (f"TAB{k}", 0)])


def _transformer_specs(v35: bool) -> tuple[list[list[tuple[str, Any]]], list[list[tuple[str, Any]]]]:
    # line 1 (... STAT O1 F1 .. O4 F4 VECGRP ZCOD) and line 2 start as in v33
    two = [TRANSFORMER_FIELDS[0], TRANSFORMER_FIELDS[1], _winding_v34(1, v35), TRANSFORMER_FIELDS[3]]
    three = [THREE_WINDING_FIELDS[0], THREE_WINDING_FIELDS[1]] + [_winding_v34(k, v35) for k in (1, 2, 3)]
    return two, three


TRANSFORMER_FIELDS_V34, THREE_WINDING_FIELDS_V34 = _transformer_specs(False)
TRANSFORMER_FIELDS_V35, THREE_WINDING_FIELDS_V35 = _transformer_specs(True)


@dataclass(frozen=True)
class _Layout:
    sections: tuple[str, ...]
    fields: dict[str, list[tuple[str, Any]]]
    transformer: list[list[tuple[str, Any]]]
    three_winding: list[list[tuple[str, Any]]]
    headers: bool  # ``@!`` lines, a system-wide section first, substations last


_LAYOUTS = {
    32: _Layout(SECTIONS, FIELDS, TRANSFORMER_FIELDS, THREE_WINDING_FIELDS, False),
    33: _Layout(SECTIONS, FIELDS, TRANSFORMER_FIELDS, THREE_WINDING_FIELDS, False),
    34: _Layout(SECTIONS_V34, FIELDS_V34, TRANSFORMER_FIELDS_V34, THREE_WINDING_FIELDS_V34, True),
    35: _Layout(SECTIONS_V34, FIELDS_V35, TRANSFORMER_FIELDS_V35, THREE_WINDING_FIELDS_V35, True),
}


#: v34/v35 sections with no records of their own (skipped; switching devices join the branches)
_NOT_READ = ("system_wide", "substation", "switching_device")


def _first_token(text: str) -> str:
    """The first field of a line, without tokenising the rest (system-wide lines carry
    double-quoted text)."""
    return re.split(r"[\s,/]", text.strip(), maxsplit=1)[0]


def _rev_of(line: str) -> int | None:
    try:
        head = split_fields(_strip_comment(line))
        return int(float(head[2])) if len(head) > 2 and head[2] else None
    except (ValueError, TypeError):
        return None


@dataclass
class Record:
    """One RAW record (a transformer: the fields of its four lines, merged)."""

    kind: str
    line: int
    values: dict[str, Any]
    lines: dict[str, int] = field(default_factory=dict)  # field -> line (multi-line records)

    def line_of(self, name: str) -> int:
        return self.lines.get(name, self.line)


@dataclass
class RawCase:
    path: Path
    version: int
    s_base_mva: float
    frequency_hz: float
    title: str
    records: dict[str, list[Record]]
    skipped: dict[str, int]  # section -> number of records skipped
    #: the records' errors, when read with ``collect`` (the records themselves left out)
    errors: list[InputError] = field(default_factory=list)
    #: bus numbers of bus records left out for their errors (their equipment is not checked again)
    bad_buses: set[int] = field(default_factory=set)


def _strip_comment(text: str) -> str:
    quoted = False
    for i, ch in enumerate(text):
        if ch == "'":
            quoted = not quoted
        elif ch == "/" and not quoted:
            return text[:i]
    return text


def split_fields(text: str) -> list[str | None]:
    """Fields of one RAW data line (comment removed): split at commas outside
    quotes, each piece further at blanks; ``None`` for an empty piece (the
    field's default). Quotes are removed, the text inside kept."""
    pieces: list[str] = []
    cur, quoted = "", False
    for ch in text:
        if ch == "'":
            quoted = not quoted
            cur += ch
        elif ch == "," and not quoted:
            pieces.append(cur)
            cur = ""
        else:
            cur += ch
    if quoted:
        raise ValueError("unterminated quoted string")
    pieces.append(cur)
    out: list[str | None] = []
    for piece in pieces:
        toks = re.findall(r"'[^']*'|[^\s']+", piece)
        if not toks:
            out.append(None)
        out.extend(t[1:-1] if t.startswith("'") else t for t in toks)
    while out and out[-1] is None:
        out.pop()
    return out


def _convert(raw: str | None, default: Any, fail) -> Any:
    if raw is None or raw == "":
        if default is None:
            fail("missing (no default)")
        return default
    if isinstance(default, str):
        return raw.strip()
    try:
        f = float(raw)
    except ValueError:
        f = None
    if f is not None and not isinstance(default, str) and not (abs(f) < float("inf")):
        fail(f"expected a finite number, got {raw!r}")
    try:
        if isinstance(default, int) and not isinstance(default, bool):
            f = float(raw)
            if f != int(f):
                fail(f"expected a whole number, got {raw!r}")
            return int(f)
        return float(raw)
    except ValueError:
        fail(f"expected a number, got {raw!r}")


def _record(kind: str, spec: list[tuple[str, Any]], toks: list[str | None], line: int, path: Path) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, (name, default) in enumerate(spec):
        raw = toks[k] if k < len(toks) else None

        def fail(msg: str, name: str = name) -> None:
            raise InputError(f"{kind.replace('_', ' ')} record: {msg}", file=path, line=line, field=name)

        if default is None:
            if raw is None or raw == "":
                fail("missing (no default)")
            default = 0 if name in ("I", "J") else 0.0
        out[name] = _convert(raw, default, fail)
    return out


def read_raw(path: str | Path, collect: bool = False) -> RawCase:
    """Split a PSS/E RAW file (v32 to v35) into records; unsupported version or
    equipment: InputError. Every record is read: their errors are raised together at
    the end, or with ``collect`` returned in ``RawCase.errors`` (the bad records left
    out) for the caller to report with its own checks."""
    path = Path(path)
    try:
        text = path.read_text(encoding="latin-1")
    except OSError as exc:
        raise InputError(f"cannot read the RAW file: {exc.strerror}", file=path) from None
    lines = text.splitlines()
    # v34/v35: an ``@!`` column-header line may come before the case identification
    top = 0
    while top < len(lines) and lines[top].lstrip().startswith("@!"):
        top += 1
    if top and (top >= len(lines) or _rev_of(lines[top]) not in (34, 35)):
        top = 0  # v32/v33 know no header lines: read as before
    if len(lines) < top + 3:
        raise InputError("a RAW file starts with three header lines", file=path, line=top + 1)
    try:
        head = split_fields(_strip_comment(lines[top]))
    except ValueError as exc:
        raise InputError(str(exc), file=path, line=top + 1) from None
    names = ("IC", "SBASE", "REV", "XFRRAT", "NXFRAT", "BASFRQ")
    vals: dict[str, str | None] = {n: (head[k] if k < len(head) else None) for k, n in enumerate(names)}
    try:
        ic = int(float(vals["IC"] or 0))
    except ValueError:
        raise InputError(f"expected a number, got {vals['IC']!r}", file=path, line=top + 1, field="IC") from None
    if ic != 0:
        raise InputError(f"IC = {ic}: only a base case (IC = 0) is read, not a change case", file=path,
                         line=top + 1, field="IC")
    try:
        rev = int(float(vals["REV"])) if vals["REV"] else None
    except ValueError:
        rev = None
    if rev not in RAW_VERSIONS:
        raise InputError(f"PSS/E RAW version {vals['REV']!r} is not supported (supported: "
                         f"{', '.join(map(str, RAW_VERSIONS))}; convert the case with PSS/E or ANDES)",
                         file=path, line=top + 1, field="REV")
    try:
        sbase = float(vals["SBASE"] or 100.0)
        freq = float(vals["BASFRQ"] or 60.0)
    except ValueError:
        raise InputError("SBASE and BASFRQ must be numbers", file=path, line=top + 1, field="SBASE") from None
    if sbase <= 0 or freq <= 0:
        raise InputError("SBASE and BASFRQ must be positive", file=path, line=top + 1, field="SBASE")
    title = " ".join(s.strip() for s in lines[top + 1:top + 3] if s.strip())

    lay = _LAYOUTS[rev]
    sections = lay.sections
    records: dict[str, list[Record]] = {s: [] for s in sections if s not in _NOT_READ}
    skipped: dict[str, int] = {}
    sec = 0
    i = top + 3
    n = len(lines)
    problems = Collector()  # every record is read; their errors are reported together
    refused: set[str] = set()
    bad_buses: set[int] = set()
    while i < n and sec < len(sections):
        ln = i + 1
        raw_line = lines[i]
        if raw_line.strip().upper() == "Q":
            break
        if lay.headers:
            if raw_line.lstrip().startswith("@!"):  # a column-header line
                i += 1
                continue
            kind = sections[sec]
            if kind in ("system_wide", "substation"):
                first = _first_token(raw_line)
                if kind == "system_wide" and first == "0":
                    sec += 1
                elif kind == "system_wide" and re.fullmatch(r"[+-]?\d+(\.\d*)?", first):
                    raise InputError(
                        f"REV = {rev}, but line {ln} is not system-wide data (GENERAL, GAUSS, NEWTON, ADJUST, TYSL, "
                        f"SOLVER, RATING): a v{rev} case starts with that section, ended by "
                        "'0 / END OF SYSTEM-WIDE DATA' (a v32/v33 case given the wrong REV?)",
                        file=path, line=top + 1, field="REV")
                elif first and first != "0":
                    # substation (node-breaker) data: its node, switching-device and terminal
                    # blocks end at their own 0 records, the section at the file's end
                    skipped[kind] = skipped.get(kind, 0) + 1
                i += 1
                continue
        kind = sections[sec]
        with problems.collect():
            try:
                toks = split_fields(_strip_comment(raw_line))
            except ValueError as exc:
                i += 1  # the line is unreadable: go on with the next
                raise InputError(str(exc), file=path, line=ln) from None
            if not toks:
                i += 1
                continue
            if toks[0] is not None and toks[0].strip() == "0":
                sec += 1
                i += 1
                continue
            if kind == "transformer":
                spec, i_next = _transformer_lines(lines, i, path, lay.transformer, lay.three_winding)
                try:
                    records[kind].append(_transformer(lines, i, path, spec))
                finally:
                    i = i_next  # a bad record: its lines are skipped, not read as records
                continue
            i += 1
            if kind == "switching_device":
                # a branch of impedance jX and no charging, as PSS/E 33 writes such a device (R = 0,
                # X = 1e-4 by default); kept with the branches, its own kind naming it in errors
                v = _record(kind, lay.fields[kind], toks, ln, path)
                v = {"I": v["I"], "J": v["J"], "CKT": v["CKT"], "R": 0.0, "X": v["X"], "B": 0.0,
                     **{f"RATE{k}": v[f"RATE{k}"] for k in range(1, 13)}, "GI": 0.0, "BI": 0.0, "GJ": 0.0,
                     "BJ": 0.0, "ST": v["STAT"]}
                records["branch"].append(Record(kind, ln, v))
            elif kind in lay.fields:
                try:
                    records[kind].append(Record(kind, ln, _record(kind, lay.fields[kind], toks, ln, path)))
                except InputError:
                    if kind == "bus" and toks[0] is not None and re.fullmatch(r"\s*[+-]?\d+\s*", toks[0]):
                        bad_buses.add(abs(int(toks[0])))
                    raise
            elif kind in SKIPPED:
                skipped[kind] = skipped.get(kind, 0) + 1
            elif kind not in refused:  # one error per unsupported section, at its first record
                refused.add(kind)
                raise InputError(f"{kind.replace('_', ' ')} data is not supported by zigrid (remove the record or "
                                 "model the device otherwise)", file=path, line=ln, field=kind)
    if not collect:
        problems.check()
    return RawCase(path, rev, sbase, freq, title, records, skipped, problems.errors, bad_buses)


def _transformer_lines(lines: list[str], i: int, path: Path, two: list | None = None,
                       three: list | None = None) -> tuple[list[list[tuple[str, Any]]], int]:
    """The field layout of the transformer record starting at line index ``i`` (four lines,
    five for three windings: K != 0) and the index of the line after it."""
    try:
        first = split_fields(_strip_comment(lines[i]))
    except ValueError:
        first = []
    k_raw = first[2] if len(first) > 2 else None
    try:
        k = int(float(k_raw)) if k_raw not in (None, "") else 0
    except ValueError:
        raise InputError(f"expected a bus number, got {k_raw!r}", file=path, line=i + 1, field="K") from None
    spec = (three or THREE_WINDING_FIELDS) if k != 0 else (two or TRANSFORMER_FIELDS)
    for part in range(1, len(spec)):  # a record cut short by the section's end: resume at the end
        if i + part >= len(lines) or _ends_section(lines[i + part]):
            return spec, i + part
    return spec, i + len(spec)


def _ends_section(text: str) -> bool:
    try:
        toks = split_fields(_strip_comment(text))
    except ValueError:
        return False
    return (len(toks) == 1 and toks[0] is not None and toks[0].strip() == "0") or text.strip().upper() == "Q"


def _transformer(lines: list[str], i: int, path: Path, spec_lines: list[list[tuple[str, Any]]]) -> Record:
    values: dict[str, Any] = {}
    where: dict[str, int] = {}
    for part, spec in enumerate(spec_lines):
        ln = i + part + 1
        if i + part >= len(lines):
            raise InputError(f"transformer record cut short ({len(spec_lines)} lines expected)", file=path, line=ln)
        try:
            toks = split_fields(_strip_comment(lines[i + part]))
        except ValueError as exc:
            raise InputError(str(exc), file=path, line=ln) from None
        if part > 0 and _ends_section(lines[i + part]):
            raise InputError(f"transformer record cut short ({len(spec_lines)} lines expected, line {ln} ends "
                             "the section)", file=path, line=ln)
        vals = _record("transformer", spec, toks, ln, path)
        values.update(vals)
        where.update({name: ln for name in vals})
    return Record("transformer", i + 1, values, where)


# ---------------------------------------------------------------------------- DYR


@dataclass
class DyrRecord:
    bus: int
    model: str
    id: str
    values: list[float]
    line: int


def _dyr_tokens(text: str):
    """(token, line, is_quoted) of a DYR file; ``/`` yields ('/', line, False)."""
    for ln, raw in enumerate(text.splitlines(), start=1):
        s = raw.strip()
        if s.startswith("//") or s.startswith("#"):
            continue
        cur, quoted, had, q = "", False, False, False
        for ch in raw:
            if quoted:
                if ch == "'":
                    quoted = False
                else:
                    cur += ch
                continue
            if ch == "'":
                quoted, had, q = True, True, True
            elif ch in " \t,":
                if had:
                    yield cur, ln, q
                cur, had, q = "", False, False
            elif ch == "/":
                if had:
                    yield cur, ln, q
                yield "/", ln, False
                cur, had, q = "", False, False
                break
            else:
                cur += ch
                had = True
        if quoted:
            raise InputError("unterminated quoted string", file=None, line=ln)
        if had:
            yield cur, ln, q


def read_dyr(path: str | Path, errors: list[InputError] | None = None) -> list[DyrRecord]:
    """Split a DYR file into records ``BUS 'MODEL' ID values... /``. Every record is
    read; their errors are raised together at the end, or, given a list ``errors``,
    appended to it (the bad records left out) for the caller to report with its own."""
    path = Path(path)
    try:
        text = path.read_text(encoding="latin-1")
    except OSError as exc:
        raise InputError(f"cannot read the DYR file: {exc.strerror}", file=path) from None
    out: list[DyrRecord] = []
    cur: list[tuple[str, int, bool]] = []
    problems = Collector()  # every record is read; their errors are reported together
    try:
        for tok in _dyr_tokens(text):
            if tok[0] == "/" and not tok[2]:
                if cur:
                    with problems.collect():
                        rec = _dyr_record(cur, path)
                        if rec is not None:
                            out.append(rec)
                cur = []
            else:
                cur.append(tok)
    except InputError as exc:
        if exc.file is not None:  # the bound of reported errors reached
            raise
        problems.add(InputError(exc.message, file=path, line=exc.line))
        cur = []
    if cur:
        problems.add(InputError("record not ended by '/'", file=path, line=cur[0][1],
                                field=cur[1][0] if len(cur) > 1 else None))
    if errors is None:
        problems.check()
    else:
        errors.extend(problems.errors)
    return out


def _andes_record(toks: list[tuple[str, int, bool]]) -> bool:
    """An ANDES-format record (a device name first, then a quoted model): not PSS/E's."""
    first = toks[0][0]
    return (len(toks) > 1 and toks[1][2] and not toks[0][2] and not re.fullmatch(r"[+-]?\d+(\.0*)?", first)
            and re.fullmatch(r"[A-Za-z_]\w*", first) is not None)


def _dyr_record(toks: list[tuple[str, int, bool]], path: Path) -> DyrRecord | None:
    line = toks[0][1]
    if _andes_record(toks):
        return None
    try:
        bus = int(toks[0][0])
    except ValueError:
        raise InputError(f"a dynamic record starts with a bus number, got {toks[0][0]!r} (only PSS/E records "
                         "BUS 'MODEL' ID ... / are read)", file=path, line=line, field="IBUS") from None
    if len(toks) < 3 or not toks[1][2]:
        raise InputError("expected BUS 'MODEL' ID ...", file=path, line=line, field="model")
    model = toks[1][0].strip().upper()
    ident = toks[2][0].strip()
    try:
        return DyrRecord(bus, model, ident, _dyr_values(toks[3:], model, bus, path), line)
    except InputError as exc:
        exc.bus = bus  # the generator whose record is bad (grid/psse.py: not assembled, no follow-on errors)
        raise


def _dyr_values(toks: list[tuple[str, int, bool]], model: str, bus: int, path: Path) -> list[float]:
    vals: list[float] = []
    for t, ln, q in toks:
        try:
            x = float(t)
        except ValueError:
            raise InputError(f"{model} record of bus {bus}: expected a number, got {t!r}", file=path, line=ln,
                             field=model) from None
        if not abs(x) < float("inf"):
            raise InputError(f"{model} record of bus {bus}: expected a finite number, got {t!r}", file=path,
                             line=ln, field=model)
        vals.append(x)
    return vals
