"""Grids from PSS/E files: a RAW case (v32 to v35) as a :class:`Grid`, and the DYR's
machine, exciter and governor records as zigrid unit parameter sets.

A scenario's ``grid:`` names either a RAW file (``grid: case.raw``; a DYR with the
same stem beside it, ``case.dyr``, is read when it exists) or a grid YAML holding
a ``psse:`` block::

    psse:
      raw: case.raw                 # relative to this YAML
      dyr: case.dyr                 # optional
      dyr_substitute: {EXDC2: ieeet1, IEEEG1: tgov1, IEEEST: none}   # optional opt-in

What each record becomes, what is skipped and what is refused: docs/grids.md.
"""

from __future__ import annotations

import math
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from pydantic import ValidationError

from zigrid_cli.errors import Collector, InputError, SimulationError
from zigrid_cli.grid import switched_shunts as SW
from zigrid_cli.grid.model import Bus, Grid, Line, Load, Transformer, UnitSetpoint
from zigrid_cli.io.psse import DyrRecord, RawCase, Record, read_dyr, read_raw

def _tables() -> tuple[dict[str, tuple[str, Any]], dict[str, tuple[str, tuple[str, ...]]], dict[str, int]]:
    """The DYR tables, from the model registries (each model module's ``DYR`` and
    ``SUBSTITUTES``): the records read as they are (record -> axis, module), the
    records that an opt-in ``dyr_substitute`` entry may replace and by what, and the
    number of values each record must carry."""
    from zigrid_cli.machines import COMPENSATORS, EXCITERS, GOVERNORS, MACHINES, STABILIZERS

    native: dict[str, tuple[str, Any]] = {}
    subst: dict[str, tuple[str, tuple[str, ...]]] = {}
    n_values: dict[str, int] = dict(DROPPABLE_VALUES)
    for reg in (MACHINES, EXCITERS, GOVERNORS, STABILIZERS, COMPENSATORS):
        for mod in reg.modules:
            for rec, n in getattr(mod, "DYR", {}).items():
                native[rec] = (reg.axis, mod)
                n_values[rec] = n
    for reg in (EXCITERS, GOVERNORS, STABILIZERS):  # a machine is never replaced
        for mod in reg.modules:
            name = mod.PARAMS[0].model_fields["model"].default
            for rec, n in getattr(mod, "SUBSTITUTES", {}).items():
                subst[rec] = (reg.axis, subst.get(rec, (reg.axis, ()))[1] + (name,))
                n_values.setdefault(rec, n)
        for rec, (axis, _) in native.items():
            if axis == reg.axis:
                subst[rec] = (axis, subst.get(rec, (axis, ()))[1])
    for rec, (axis, _) in DROPPABLE.items():
        subst[rec] = (axis, ())
    subst = {rec: (axis, opts + ("none",)) for rec, (axis, opts) in subst.items()}
    return native, subst, n_values


#: records of models zigrid does not have that a grid may drop (``dyr_substitute: {REC: none}``)
DROPPABLE = {"ST2CUT": ("stabilizer", None)}
DROPPABLE_VALUES = {"ST2CUT": 20}


@dataclass
class GenInfo:
    """What the DYR conversion needs of each RAW generator."""

    unit: str
    bus: int
    id: str
    mbase: float
    zr: float  # ZSORCE on MBASE
    zx: float
    line: int


@dataclass
class PsseGrid:
    grid: Grid
    raw: RawCase
    gens: dict[tuple[int, str], GenInfo]
    shunts: dict[int, complex] = field(default_factory=dict)  # bus -> G + jB, pu on the system base


# ---------------------------------------------------------------------------- RAW


def _fail(rec: Record, path: Path, name: str, msg: str) -> None:
    raise InputError(f"{rec.kind.replace('_', ' ')} record: {msg}", file=path, line=rec.line_of(name), field=name)


def raw_grid(path: str | Path, name: str | None = None, q_limits: bool = False,
             switched_shunts: str = "binit") -> PsseGrid:
    """A RAW case as a zigrid grid; shunts become constant-impedance loads at the
    voltage of the power flow (solved here, with the units' QT/QB limits when
    ``q_limits``). Switched shunts at BINIT, or with ``switched_shunts="control"``
    at the B their voltage control settles at (grid/switched_shunts.py)."""
    path = Path(path)
    case = read_raw(path, collect=True)
    problems = Collector()  # every record is checked; their errors are reported together
    for exc in case.errors:  # the reader's first, then these checks'
        problems.add(exc)
    sb = case.s_base_mva
    R = case.records
    buses: list[Bus] = []
    lines: list[Line] = []
    transformers: list[Transformer] = []
    loads: list[Load] = []
    units: list[UnitSetpoint] = []
    # the RAW line of each element made (grid field -> line), for the errors of the whole grid's checks
    origin: dict[tuple[str, int], int] = {}
    made = {"buses": buses, "lines": lines, "transformers": transformers, "loads": loads, "units": units}

    @contextmanager
    def placed(rec: Record):
        n0 = {k: len(v) for k, v in made.items()}
        try:
            yield
        except ValidationError as exc:  # a value the element refuses (after conversion): at the record
            err = exc.errors()[0]
            name = ".".join(str(p) for p in err["loc"])
            raise InputError(f"{rec.kind.replace('_', ' ')} record: {err['msg']} ({exc.title}.{name}, after "
                             "conversion to zigrid's per unit)", file=path, line=rec.line, field=rec.kind) from None
        finally:
            for k, v in made.items():
                origin.update({(k, i): rec.line for i in range(n0[k], len(v))})

    kv: dict[int, float] = {}
    vm0: dict[int, float] = {}
    ide: dict[int, int] = {}
    va0: dict[int, float] = {}
    for rec in R["bus"]:
        with problems.collect(), placed(rec):
            v = rec.values
            if v["I"] in kv:
                _fail(rec, path, "I", f"duplicate bus {v['I']}")
            if v["IDE"] not in (1, 2, 3, 4):
                _fail(rec, path, "IDE", f"bus type {v['IDE']} (1 PQ, 2 PV, 3 swing, 4 isolated)")
            if v["IDE"] == 4:
                continue
            if v["BASKV"] <= 0:
                _fail(rec, path, "BASKV", f"bus {v['I']} needs a base voltage > 0 kV")
            kv[v["I"]], vm0[v["I"]], va0[v["I"]], ide[v["I"]] = v["BASKV"], v["VM"], v["VA"], v["IDE"]
            buses.append(Bus(id=v["I"], v_base_kv=v["BASKV"], name=v["NAME"].strip() or None))

    def bus_of(rec: Record, key: str) -> int | None:
        b = abs(rec.values[key])
        if b not in kv:
            if b in case.bad_buses or any(r.values["I"] == b for r in R["bus"]):
                return None  # isolated bus (IDE 4): the element is out of service; or a bad bus record
            _fail(rec, path, key, f"unknown bus {b}")
        return into.get(b, b)

    # zero-impedance branches (jumpers, as PSS/E's THRSHZ: R = 0, |X| <= THRSHZ) merge their buses
    into: dict[int, int] = {}
    notes: list[str] = []
    jumpers: set[int] = set()
    with problems.collect():
        jumpers = _jumpers(R["branch"], path, kv, ide, into, notes)
    if into:
        buses = [b for b in buses if b.id not in into]

    shunts: dict[int, complex] = {}

    def add_shunt(bus: int, y: complex) -> None:
        if y != 0:
            shunts[bus] = shunts.get(bus, 0j) + y

    for rec in R["load"]:
        with problems.collect(), placed(rec):
            v = rec.values
            b = bus_of(rec, "I")
            if b is None or v["STATUS"] == 0:
                continue
            # constant current: as constant power at the case's bus voltage (as ANDES does);
            # constant admittance: an exact shunt (YQ > 0 is capacitive)
            p = v["PL"] + v["IP"] * vm0[b]
            q = v["QL"] + v["IQ"] * vm0[b]
            add_shunt(b, complex(v["YP"], v["YQ"]) / sb)
            if p == 0 and q == 0:
                continue
            ob = abs(v["I"])  # named by its own bus (merged or not)
            loads.append(Load(bus=b, p_mw=p, q_mvar=q, name=f"L{ob}" + ("" if v["ID"] in ("1", "") else f"_{v['ID']}")))
    for rec in R["fixed_shunt"]:
        with problems.collect(), placed(rec):
            v = rec.values
            b = bus_of(rec, "I")
            if b is not None and v["STATUS"] != 0:
                add_shunt(b, complex(v["GL"], v["BL"]) / sb)
    controlled: list[SW.SwitchedShunt] = []
    for rec in R["switched_shunt"]:
        with problems.collect(), placed(rec):
            v = rec.values
            b = bus_of(rec, "I")
            if b is None or v["STAT"] == 0:
                continue
            if switched_shunts != "control" or v["MODSW"] == 0:
                add_shunt(b, complex(0.0, v["BINIT"]) / sb)  # fixed at its initial value
                continue
            if v["MODSW"] not in (1, 2):
                add_shunt(b, complex(0.0, v["BINIT"]) / sb)
                notes.append(f"switched shunt at bus {abs(v['I'])} (line {rec.line}): MODSW {v['MODSW']} (reactive "
                             "power of a plant, a VSC or a FACTS device) is not controlled: held at BINIT")
                continue
            reg = v.get("SWREM", v.get("SWREG", 0)) or abs(v["I"])
            if reg not in kv:
                field_ = "SWREM" if "SWREM" in v else "SWREG"
                _fail(rec, path, field_, f"switched shunt at bus {abs(v['I'])}: regulated bus {reg} is not in the case")
            if not 0 < v["VSWLO"] <= v["VSWHI"]:
                _fail(rec, path, "VSWLO", f"switched shunt at bus {abs(v['I'])}: band VSWLO {v['VSWLO']:g} to "
                      f"VSWHI {v['VSWHI']:g} pu: needs 0 < VSWLO <= VSWHI")
            caps, reactors = SW.blocks(v, "S1" in v)
            sid = f"{abs(v['I'])}" + (f"_{v['ID'].strip()}" if v.get("ID", "1").strip() not in ("", "1") else "")
            controlled.append(SW.SwitchedShunt(sid, b, into.get(reg, reg), v["MODSW"], v["VSWLO"], v["VSWHI"],
                                               v["BINIT"], caps, reactors))

    for n_rec, rec in enumerate(R["branch"]):
        with problems.collect(), placed(rec):
            v = rec.values
            f, t = bus_of(rec, "I"), bus_of(rec, "J")
            if f is None or t is None or v["ST"] == 0:
                continue
            if n_rec in jumpers or f == t:
                # a jumper, or a branch beside one (both ends merged: it carries no current):
                # its charging and end shunts stay, at the merged bus
                add_shunt(f, complex(v["GI"], v["BI"] + v["B"] / 2))
                add_shunt(t, complex(v["GJ"], v["BJ"] + v["B"] / 2))
                if n_rec not in jumpers:
                    notes.append(f"branch {abs(v['I'])}-{abs(v['J'])} ({v['CKT'].strip() or '1'}): both ends in bus {f} "
                                 "once the zero-impedance branches are merged: kept as its shunts only")
                continue
            if v["X"] == 0:
                _fail(rec, path, "X", f"branch {f}-{t}: X = 0 pu; zigrid needs X != 0 (no zero-impedance "
                      "jumpers: merge the buses)")
            if v["R"] < 0:
                _fail(rec, path, "R", f"branch {f}-{t}: R = {v['R']:g} pu < 0")
            if v["B"] < 0:
                _fail(rec, path, "B", f"branch {f}-{t}: B = {v['B']:g} pu < 0")
            add_shunt(f, complex(v["GI"], v["BI"]))
            add_shunt(t, complex(v["GJ"], v["BJ"]))
            ckt = v["CKT"].strip() or "1"
            label = f"{f}-{t}" if ckt == "1" else f"{f}-{t}-{ckt}"
            if kv[f] != kv[t] and v["X"] < 0:
                _fail(rec, path, "X", f"branch {f}-{t}: a series capacitor (X = {v['X']:g} pu) between two voltage "
                      f"levels ({kv[f]:g} and {kv[t]:g} kV) is not read")
            if kv[f] != kv[t]:
                # a per-unit branch between two voltage levels (cases converted from other
                # formats, e.g. NPCC from PST): an ideal 1:1 transformer with the series
                # impedance, its charging B/2 at each end as constant-admittance shunts
                # (the same pi circuit in per unit)
                add_shunt(f, complex(0.0, v["B"] / 2))
                add_shunt(t, complex(0.0, v["B"] / 2))
                transformers.append(Transformer(**{"from": f, "to": t}, r_pu=abs(v["R"]), x_pu=v["X"], ratio=1.0, name=f"T{label}"))
                continue
            lines.append(Line(**{"from": f, "to": t}, r_pu=abs(v["R"]), x_pu=v["X"], b_pu=v["B"], name=label if ckt != "1" else None,
                              **({"model": "series_capacitor"} if v["X"] < 0 else {})))

    if not kv:
        problems.check()
        raise InputError("no bus in service", file=path, line=1, field="bus")
    star_id = max(kv) + 1  # star buses of three-winding transformers: numbers after the case's
    for rec in R["transformer"]:
        with problems.collect(), placed(rec):
            v = rec.values
            if v.get("K", 0) != 0:
                star_id = _three_winding(rec, path, v, bus_of, kv, sb, add_shunt, buses, transformers, star_id)
                continue
            f, t = bus_of(rec, "I"), bus_of(rec, "J")
            if f is None or t is None or v["STAT"] == 0:
                continue
            _no_phase_shift(rec, path, v, 1, f"transformer {f}-{t}", allowed=True)
            nom1 = v["NOMV1"] or kv[f]
            nom2 = v["NOMV2"] or kv[t]
            t1 = _winding_ratio(rec, path, v, 1, kv[f], nom1, f"transformer {f}-{t}")
            t2 = _winding_ratio(rec, path, v, 2, kv[t], nom2, f"transformer {f}-{t}")
            r, x = _pair_impedance(rec, path, v, "1-2", sb, (nom1, kv[f]), (nom2, kv[t]), f"transformer {f}-{t}")
            if x <= 0:
                _fail(rec, path, "X1-2", f"transformer {f}-{t}: X = {x:g} pu; zigrid needs X > 0")
            if r < 0:
                _fail(rec, path, "R1-2", f"transformer {f}-{t}: R = {r:g} pu < 0")
            add_shunt(f, _magnetising(rec, path, v, sb))
            # PSS/E: t1:1 at bus I, Z, 1:t2 at bus J; zigrid's tap is on the from side only
            ckt = v["CKT"].strip() or "1"
            transformers.append(Transformer(**{"from": f, "to": t}, r_pu=r * t2 * t2, x_pu=x * t2 * t2, ratio=t1 / t2,
                                            name=f"T{f}-{t}" + ("" if ckt == "1" else f"-{ckt}"), phase_deg=v["ANG1"]))

    gens: dict[tuple[int, str], GenInfo] = {}
    count: dict[int, int] = {}
    for rec in R["generator"]:
        b = rec.values["I"]
        count[b] = count.get(b, 0) + (rec.values["STAT"] != 0)
    slack_done: set[int] = set()
    for rec in R["generator"]:
        with problems.collect(), placed(rec):
            v = rec.values
            b = bus_of(rec, "I")
            if b is None or v["STAT"] == 0:
                continue
            gid = v["ID"].strip() or "1"
            ob = abs(v["I"])  # the record's own bus names the unit and keys its DYR records (merged or not)
            if (ob, gid) in gens:
                _fail(rec, path, "ID", f"duplicate generator {gid!r} at bus {ob}")
            if v["MBASE"] <= 0:
                _fail(rec, path, "MBASE", f"generator at bus {b}: MBASE must be > 0")
            reg = None  # remote regulation (PSS/E's IREG): the bus whose voltage the unit holds at VS
            if v["IREG"] not in (0, ob) and into.get(v["IREG"], v["IREG"]) != b:
                if v["IREG"] not in kv:
                    _fail(rec, path, "IREG", f"generator at bus {ob}: regulated bus {v['IREG']} is not in the case")
                reg = into.get(v["IREG"], v["IREG"])
                if ide[b] == 3:
                    _fail(rec, path, "IREG", f"generator at swing bus {ob}: a swing bus holds its own voltage")
            if not 0.5 < v["VS"] < 1.5:
                _fail(rec, path, "VS", f"generator at bus {b}: voltage set-point {v['VS']:g} pu outside (0.5, 1.5)")
            uname = f"G{ob}" if gid == "1" and count[ob] == 1 else f"G{ob}_{''.join(c if c.isalnum() else '_' for c in gid)}"
            slack = ide[b] == 3 and b not in slack_done
            if v["XT"] != 0 or v["RT"] != 0:
                # the record's step-up transformer (on MBASE; GTAP on the machine side) as its own
                # transformer to a terminal bus; the unit there holds bus I (or IREG's) at VS, so the
                # network's solution is PSS/E's, which leaves the transformer out of the power flow
                if slack:
                    _fail(rec, path, "XT", f"generator at swing bus {ob}: a step-up transformer in the swing unit's "
                          "record is not supported (the swing holds its own bus; model the transformer as a branch)")
                if v["XT"] <= 0 or v["RT"] < 0 or v["GTAP"] <= 0:
                    _fail(rec, path, "XT", f"generator at bus {ob}: step-up transformer RT = {v['RT']:g}, XT = {v['XT']:g}, "
                          f"GTAP = {v['GTAP']:g}: needs XT > 0, RT >= 0, GTAP > 0")
                k = sb / v["MBASE"]
                term = star_id
                star_id += 1
                buses.append(Bus(id=term, v_base_kv=kv[b], name=f"terminal {uname}"))
                kv[term] = kv[b]
                transformers.append(Transformer(**{"from": term, "to": b}, r_pu=v["RT"] * k, x_pu=v["XT"] * k,
                                                ratio=v["GTAP"], name=f"T{uname}"))
                notes.append(f"generator {uname} (bus {ob}): its step-up transformer (RT {v['RT']:g}, XT {v['XT']:g} pu on "
                             f"{v['MBASE']:g} MVA, GTAP {v['GTAP']:g}) is transformer T{uname} from its terminal bus {term}")
                reg = reg if reg is not None else b
                b = term
            if slack:
                slack_done.add(b)
                units.append(UnitSetpoint(name=uname, bus=b, v_set_pu=v["VS"], slack=True, angle_deg=va0[b], rating_mva=v["MBASE"]))
            else:
                qlim = {"q_max_mvar": v["QT"], "q_min_mvar": v["QB"]}
                if v["QB"] > v["QT"]:
                    if q_limits:
                        _fail(rec, path, "QB", f"generator at bus {b}: QB = {v['QB']:g} Mvar above QT = {v['QT']:g} Mvar")
                    qlim = {}  # unused without q_limits: kept out rather than refused
                units.append(UnitSetpoint(name=uname, bus=b, v_set_pu=v["VS"], p_mw=v["PG"], rating_mva=v["MBASE"],
                                          **qlim, **({"regulated_bus": reg} if reg is not None else {})))
            gens[(ob, gid)] = GenInfo(uname, b, gid, v["MBASE"], v["ZR"], v["ZX"], rec.line)
    problems.check()
    if not units:
        raise InputError("no generator in service", file=path, line=1, field="generator")

    for b, y in sorted(shunts.items()):
        if y.real < 0:
            # a negative conductance (line-end shunts of reduced or equivalenced cases, Nordic44's
            # GJ at bus 5501): exact in the power flow; in the EMT the shunt load draws negative
            # power, which components/load.py models as an injection, not as a negative resistance
            notes.append(f"bus {b}: the shunts' conductance is negative ({y.real * sb:g} MW at 1 pu): exact in the "
                         "power flow, in the EMT an injection of that power at the power-flow voltage (docs/grids.md)")
    grid = Grid(name=name_of(path) if name is None else name, description=case.title, notes=notes,
                frequency_hz=case.frequency_hz,
                s_base_mva=sb, buses=buses, lines=lines, transformers=transformers, loads=loads, units=units,
                q_limits=q_limits)
    from zigrid_cli.grid.load import check_grid
    from zigrid_cli.io.yaml_loader import LineMap

    try:
        check_grid(grid, LineMap(origin), path)
    except InputError as exc:  # at the RAW line of the record that made the element, named by its record
        kind = {"buses": "bus", "lines": "branch", "transformers": "transformer", "loads": "load",
                "units": "generator"}.get((exc.field or "").split("[")[0], exc.field)
        raise InputError(f"{kind} record: {exc.message}", file=path, line=exc.line, field=kind) from None
    try:
        if controlled:
            grid, shunts = _controlled(grid, shunts, controlled)
        else:
            grid = _with_shunts(grid, shunts)
    except SimulationError as exc:  # the case does not solve: at the record of the bus it fails at
        bus = getattr(exc, "bus", None)
        i = next((i for i, b in enumerate(buses) if b.id == bus), None)
        raise InputError(f"the case's power flow: {exc}", file=path, line=origin.get(("buses", i)),
                         field="bus") from None
    return PsseGrid(grid, case, gens, shunts)


def _controlled(grid: Grid, fixed: dict[int, complex], shunts: list) -> tuple[Grid, dict[int, complex]]:
    """The grid with its switched shunts at the B their voltage control settles at
    (grid/switched_shunts.py), the control's notes added to its own, and all its shunts (pu)."""
    from zigrid_cli.powerflow import solve_power_flow

    sb = grid.s_base_mva

    def total(b: list[float]) -> dict[int, complex]:
        out = dict(fixed)
        for s, bi in zip(shunts, b):
            out[s.bus] = out.get(s.bus, 0j) + 1j * bi / sb
        return {k: y for k, y in out.items() if y != 0}

    def solve(b: list[float]) -> dict[int, float]:
        pf = solve_power_flow(_with_shunts(grid, total(b)))
        return {s.regulated: abs(pf.bus_v(s.regulated)) for s in shunts}

    b, more, _ = SW.control(shunts, solve)
    y = total(b)
    g = _with_shunts(grid, y)
    return g.model_copy(update={"notes": list(g.notes) + more}), y


#: PSS/E's zero-impedance line threshold THRSHZ (its default, pu): a branch with R = 0 and
#: |X| <= THRSHZ is a jumper
THRSHZ = 1e-4


def _jumpers(branches: list[Record], path: Path, kv: dict, ide: dict, into: dict, notes: list) -> set[int]:
    """The branch records (by index) that are jumpers, R = 0 and |X| <= THRSHZ, and the
    merges they make (``into``: bus -> the bus it is merged into; the swing bus, else a
    generator (PV) bus, else the lower number, stands for each group); each merge is
    noted in ``notes``."""
    parent: dict[int, int] = {}

    def find(b: int) -> int:
        while parent.get(b, b) != b:
            b = parent[b]
        return b

    def rank(b: int) -> tuple:
        return (-(ide.get(b) == 3), -(ide.get(b) == 2), b)

    out: set[int] = set()
    for n, rec in enumerate(branches):
        v = rec.values
        f, t = abs(v["I"]), abs(v["J"])
        if v["ST"] == 0 or f not in kv or t not in kv or v["R"] != 0 or abs(v["X"]) > THRSHZ:
            continue
        if kv[f] != kv[t]:
            _fail(rec, path, "X", f"branch {f}-{t}: a zero-impedance branch (|X| <= {THRSHZ:g} pu) between two voltage "
                  f"levels ({kv[f]:g} and {kv[t]:g} kV)")
        out.add(n)
        a, b = find(f), find(t)
        if a != b:
            keep, gone = sorted((a, b), key=rank)
            parent[gone] = keep
            notes.append(f"branch {f}-{t} (R = 0, X = {v['X']:g} pu, at most THRSHZ = {THRSHZ:g}): a zero-impedance "
                         f"branch, bus {gone} merged into bus {keep} (its loads, shunts and units are at bus {keep})")
    for b in list(parent):
        if find(b) != b:
            into[b] = find(b)
    return out


def _no_phase_shift(rec: Record, path: Path, v: dict, k: int, what: str, allowed: bool = False) -> None:
    """Refuse a winding's phase shift (unless ``allowed``: a two-winding transformer's,
    in the power flow) and its impedance correction table."""
    if v[f"ANG{k}"] != 0 and not (allowed and -90 <= v[f"ANG{k}"] <= 90):
        _fail(rec, path, f"ANG{k}", f"{what}: phase shift {v[f'ANG{k}']:g} deg is not supported"
              + (" (at most 90 deg)" if allowed else " (three-winding transformers)"))
    if v[f"TAB{k}"] != 0:
        _fail(rec, path, f"TAB{k}", f"{what}: impedance correction tables are not supported")


def _winding_ratio(rec: Record, path: Path, v: dict, k: int, kv_bus: float, nom: float, what: str) -> float:
    """Winding k's off-nominal ratio (pu of its bus's base voltage) by the CW code."""
    cw, w = v["CW"], v[f"WINDV{k}"]
    if cw == 1:
        t = w
    elif cw == 2:
        t = w / kv_bus
    elif cw == 3:
        t = w * nom / kv_bus
    else:
        _fail(rec, path, "CW", f"winding data code {cw} (1, 2 or 3)")
    t = t or 1.0
    if t <= 0:
        _fail(rec, path, f"WINDV{k}", f"{what}: winding ratio must be > 0")
    return t


def _pair_impedance(rec: Record, path: Path, v: dict, pair: str, sb: float, nv_a: tuple[float, float],
                    nv_b: tuple[float, float], what: str) -> tuple[float, float]:
    """The winding pair's R, X on the system base by the CZ code (``nv_*``: each
    winding's nominal and its bus's base voltage, kV)."""
    cz = v["CZ"]
    r, x, sw = v[f"R{pair}"], v[f"X{pair}"], v[f"SBASE{pair}"]
    if cz in (2, 3):
        if sw <= 0:
            _fail(rec, path, f"SBASE{pair}", "winding base MVA must be > 0 with CZ = 2 or 3")
        for nom, kv_bus in (nv_a, nv_b):
            if abs(nom - kv_bus) > 1e-9 * kv_bus:
                _fail(rec, path, "NOMV1", f"{what}: CZ = {cz} with winding voltages other than the bus base voltages "
                      "is not supported (give the impedance on the system base, CZ = 1)")
        if cz == 3:  # load loss in W, |Z| in pu on the winding base
            r = r / 1e6 / sw
            x = math.sqrt(max(x * x - r * r, 0.0))
        r, x = r * sb / sw, x * sb / sw
    elif cz != 1:
        _fail(rec, path, "CZ", f"impedance data code {cz} (1, 2 or 3)")
    return r, x


def _magnetising(rec: Record, path: Path, v: dict, sb: float) -> complex:
    """The magnetising admittance at winding 1's bus (a constant-admittance shunt), by CM."""
    cm = v["CM"]
    if cm == 1:
        return complex(v["MAG1"], v["MAG2"])
    if cm == 2:
        g = v["MAG1"] / 1e6 / sb
        y = v["MAG2"] * v["SBASE1-2"] / sb
        return complex(g, -math.sqrt(max(y * y - g * g, 0.0)))
    _fail(rec, path, "CM", f"magnetising data code {cm} (1 or 2)")
    return 0j


#: a star branch of a three-winding transformer smaller than this (|Z|, pu) is none: its
#: winding's bus is the star point
STAR_ZERO = 1e-9


def _three_winding(rec: Record, path: Path, v: dict, bus_of, kv: dict, sb: float, add_shunt, buses: list,
                   transformers: list, star_id: int) -> int:
    """A three-winding transformer as PSS/E's star equivalent: a star bus and, per
    winding k in service, a two-winding transformer from its bus (tap t_k) to the
    star with Z_k = (Z_kl + Z_mk − Z_lm) / 2 of the pair impedances; the magnetising
    admittance at winding 1's bus. A star branch of zero impedance puts the star at
    its winding's bus (ratio 1 only). Returns the next free star bus number."""
    ends = [bus_of(rec, "I"), bus_of(rec, "J"), bus_of(rec, "K")]
    stat = v["STAT"]
    if stat == 0 or None in ends:
        return star_id
    if stat not in (1, 2, 3, 4):
        _fail(rec, path, "STAT", f"status {stat} (0 to 4)")
    off = {2: 1, 3: 2, 4: 0}.get(stat)  # the winding out of service (STAT 2, 3, 4: windings 2, 3, 1)
    i, j, k = ends
    what = f"three-winding transformer {i}-{j}-{k}"
    noms = [v[f"NOMV{n}"] or kv[b] for n, b in zip((1, 2, 3), ends)]
    taps = []
    for n, b in enumerate(ends, start=1):
        _no_phase_shift(rec, path, v, n, what)
        taps.append(_winding_ratio(rec, path, v, n, kv[b], noms[n - 1], what))
    nv = [(noms[n], kv[ends[n]]) for n in range(3)]
    z12 = complex(*_pair_impedance(rec, path, v, "1-2", sb, nv[0], nv[1], what))
    z23 = complex(*_pair_impedance(rec, path, v, "2-3", sb, nv[1], nv[2], what))
    z31 = complex(*_pair_impedance(rec, path, v, "3-1", sb, nv[2], nv[0], what))
    star = [(z12 + z31 - z23) / 2, (z12 + z23 - z31) / 2, (z23 + z31 - z12) / 2]
    add_shunt(i, _magnetising(rec, path, v, sb))
    ckt = v["CKT"].strip() or "1"
    label = f"T{i}-{j}-{k}" + ("" if ckt == "1" else f"-{ckt}")
    live = [n for n in range(3) if n != off]
    zero = [n for n in live if abs(star[n]) < STAR_ZERO]
    for n in live:
        if abs(star[n]) >= STAR_ZERO and (star[n].imag <= 0 or star[n].real < 0):
            fld = ("X1-2", "X2-3", "X3-1")[n]
            _fail(rec, path, fld, f"{what}: winding {n + 1}'s star branch is {star[n].real:.4g} + j{star[n].imag:.4g} pu "
                  "(R < 0 or X <= 0): zigrid's EMT needs a positive leakage in every branch of the star")
    if len(zero) > 1:
        _fail(rec, path, "X1-2", f"{what}: two star branches of zero impedance")
    if zero:
        n0 = zero[0]
        if abs(taps[n0] - 1.0) > 1e-12:
            _fail(rec, path, f"WINDV{n0 + 1}", f"{what}: winding {n0 + 1} has no star impedance and a tap of "
                  f"{taps[n0]:g}: an ideal transformer zigrid's EMT cannot hold")
        centre = ends[n0]
    else:
        centre = star_id
        buses.append(Bus(id=star_id, v_base_kv=kv[i], name=f"star {label}"))
        kv[star_id] = kv[i]
        star_id += 1
    for n in live:
        if zero and n == zero[0]:
            continue
        transformers.append(Transformer(**{"from": ends[n], "to": centre}, r_pu=star[n].real, x_pu=star[n].imag,
                                        ratio=taps[n], name=f"{label}.w{n + 1}"))
    return star_id


def name_of(path: Path) -> str:
    return path.stem


def _with_shunts(grid: Grid, shunts: dict[int, complex], tol: float = 1e-13, max_iter: int = 60) -> Grid:
    """Shunts as loads S = conj(Y) |V|^2 at the power flow's own voltage (zigrid's power
    flow takes loads as constant power, its EMT as the impedance at that voltage,
    which is then exactly Y): solved by fixed-point iteration on |V|."""
    if not shunts:
        return grid
    from zigrid_cli.powerflow import solve_power_flow

    sb = grid.s_base_mva
    base = list(grid.loads)
    vm = {b: 1.0 for b in shunts}
    for _ in range(max_iter):
        extra = []
        for b, y in shunts.items():
            p, q = y.real * vm[b] ** 2 * sb, -y.imag * vm[b] ** 2 * sb
            if p != 0 or q != 0:
                extra.append(Load(bus=b, p_mw=p, q_mvar=q, name=f"shunt{b}"))
        g = grid.model_copy(update={"loads": base + extra})
        pf = solve_power_flow(g)
        new = {b: abs(pf.bus_v(b)) for b in shunts}
        if max(abs(new[b] - vm[b]) for b in shunts) < tol:
            return g
        vm = new
    raise InputError(f"grid {grid.name}: the shunts' power-flow iteration did not settle")


# ---------------------------------------------------------------------------- DYR


def dyr_params(pg: PsseGrid, dyr_path: str | Path, substitute: dict[str, str] | None = None,
               where: tuple[str | Path, int | None] | None = None) -> dict[str, Any]:
    """Unit parameter sets (``UnitParams``) from a DYR file. A record zigrid does not
    have is an InputError unless ``substitute`` maps its model to a zigrid one. Every
    record is checked and the errors are raised together (:class:`~zigrid_cli.errors.InputErrors`)."""
    NATIVE, SUBSTITUTABLE, N_VALUES = _tables()
    dyr_path = Path(dyr_path)
    substitute = {k.upper(): v for k, v in (substitute or {}).items()}
    for k, v in substitute.items():
        if k not in SUBSTITUTABLE or v not in SUBSTITUTABLE[k][1]:
            allowed = ", ".join(f"{m}: {'|'.join(t[1])}" for m, t in SUBSTITUTABLE.items())
            raise InputError(f"dyr_substitute {k}: {v!r} is not a known substitution ({allowed})",
                             file=where[0] if where else None, line=where[1] if where else None,
                             field=f"dyr_substitute.{k}")
    sb = pg.grid.s_base_mva
    blocks: dict[str, dict[str, tuple[dict | None, DyrRecord]]] = {g.unit: {} for g in pg.gens.values()}
    from zigrid_cli.grid import psse_renewables as REN

    renew: dict[str, dict[str, DyrRecord]] = {}  # unit -> REGCA1/REECA1/REPCA1 records (psse_renewables.py)
    problems = Collector()  # every record is checked; their errors are reported together
    failed: set[str] = set()  # units with a bad record: not assembled (no follow-on errors)
    syntax: list[InputError] = []
    records = read_dyr(dyr_path, syntax)
    for exc in syntax:  # the reader's first, then the models'
        problems.add(exc)
        failed.update(g.unit for (bus, _), g in pg.gens.items() if bus == getattr(exc, "bus", None))
    for rec in records:
        n_before = len(problems)
        with problems.collect():
            def fail(msg: str, field: str | None = None, rec: DyrRecord = rec) -> None:
                raise InputError(f"{rec.model} at bus {rec.bus} id {rec.id}: {msg}", file=dyr_path, line=rec.line,
                                 field=field or rec.model)

            if rec.model in REN.RECORDS:
                gen = pg.gens.get((rec.bus, rec.id or "1"))
                if gen is None:
                    fail(f"no generator {rec.id!r} in service at bus {rec.bus} in the RAW", field="IBUS")
                if len(rec.values) < REN.N_VALUES[rec.model]:
                    fail(f"expected {REN.N_VALUES[rec.model]} values, got {len(rec.values)}")
                if rec.model in renew.setdefault(gen.unit, {}):
                    fail(f"a second {rec.model} record for this generator (first at line {renew[gen.unit][rec.model].line})")
                renew[gen.unit][rec.model] = rec
                continue
            if rec.model in substitute:
                kind, target = SUBSTITUTABLE[rec.model][0], substitute[rec.model]
            elif rec.model in NATIVE:
                kind, target = NATIVE[rec.model][0], "native"
            elif rec.model in SUBSTITUTABLE:
                kind, opts = SUBSTITUTABLE[rec.model]
                fail(f"model {rec.model} ({kind}) is not in zigrid; opt in to a substitution with "
                     f"dyr_substitute: {{{rec.model}: {opts[0]}}} (docs/grids.md states the mapping)")
            else:
                only_sub = [k for k in SUBSTITUTABLE if k not in NATIVE]
                fail(f"model {rec.model} is not supported (zigrid reads {', '.join(NATIVE)}"
                     + (f"; substitutions for {', '.join(only_sub)})" if only_sub else ")"))
            gen = pg.gens.get((rec.bus, rec.id or "1"))
            if gen is None:
                fail(f"no generator {rec.id!r} in service at bus {rec.bus} in the RAW", field="IBUS")
            need = N_VALUES[rec.model]
            if len(rec.values) < need:
                fail(f"expected {need} values, got {len(rec.values)}")
            if target == "none":
                blocks[gen.unit].setdefault(kind, (None, rec))
                continue
            if kind in blocks[gen.unit] and blocks[gen.unit][kind][0] is not None:
                fail(f"a second {kind} record for this generator (first at line {blocks[gen.unit][kind][1].line})")
            c = rec.values
            if target == "native":
                module = NATIVE[rec.model][1]
            else:
                module = next(e.module for e in _registry(kind).entries() if e.name == target)
            # k: impedance, machine base -> system base; the RAW's ZSORCE on the machine base
            data = module.from_dyr(rec.model, c, fail, k=sb / gen.mbase, r_pu=gen.zr, x_pu=gen.zx)
            blocks[gen.unit][kind] = (data, rec)
        if len(problems) > n_before:
            g = pg.gens.get((rec.bus, rec.id or "1"))
            if g is not None:
                failed.add(g.unit)
    problems.check()

    out: dict[str, Any] = {}
    for gen in pg.gens.values():
        if gen.unit in failed:
            continue
        with problems.collect():
            _unit_params(gen, blocks[gen.unit], renew, pg, dyr_path, sb, out)
    problems.check()
    return out


def _unit_params(gen: GenInfo, b: dict, renew: dict, pg: PsseGrid, dyr_path: Path, sb: float, out: dict) -> None:
    """One generator's parameter set, from its DYR blocks ``b`` (axis -> (data, record)),
    into ``out``."""
    from zigrid_cli.grid import psse_renewables as REN
    from zigrid_cli.grid.units import UnitParams
    from zigrid_cli.machines.unit import MODEL_TAGS

    if gen.unit in renew:  # a converter (REGCA1 + REECA1 [+ REPCA1]): the grid-following unit
        out[gen.unit] = UnitParams.model_validate(REN.ibr_unit(
            gen, renew[gen.unit], dyr_path, pg.grid.frequency_hz, sb, b.get("machine", (None,))[0] is not None))
        return
    if b.get("machine", (None,))[0] is None:
        raise InputError(f"generator {gen.id!r} at bus {gen.bus} (unit {gen.unit}) has no machine record "
                         f"({', '.join(_machine_records())}) in {dyr_path}", file=pg.raw.path, line=gen.line,
                         field=gen.unit)
    m, mrec = b["machine"]
    sg = {"machine": m, "exciter": b.get("exciter", (None,))[0], "governor": b.get("governor", (None,))[0],
          "stabilizer": b.get("stabilizer", (None,))[0], "compensator": b.get("compensator", (None,))[0]}
    x_src = gen.zx * sb / gen.mbase if gen.zx > 0 else m.get("xd2_pu", m["xd1_pu"])
    doc = {"rating_mva": gen.mbase, "source": {"r_pu": gen.zr * sb / gen.mbase, "x_pu": x_src}, "sg": sg}
    try:
        out[gen.unit] = UnitParams.model_validate(doc)
    except ValidationError as exc:
        err = exc.errors()[0]
        loc = [p for p in err["loc"] if isinstance(p, str) and p not in MODEL_TAGS]
        blk = loc[1] if len(loc) > 1 else "machine"
        rec = b[blk][1] if blk in b else mrec
        raise InputError(f"unit {gen.unit}: {err['msg']} (after conversion to the system base)", file=dyr_path,
                         line=rec.line, field=rec.model) from None


def _machine_records() -> list[str]:
    from zigrid_cli.machines import MACHINES

    return [rec for mod in MACHINES.modules for rec in getattr(mod, "DYR", {})]


def _registry(axis: str):
    from zigrid_cli.machines import COMPENSATORS, EXCITERS, GOVERNORS, MACHINES, STABILIZERS

    return {"machine": MACHINES, "exciter": EXCITERS, "governor": GOVERNORS, "stabilizer": STABILIZERS,
            "compensator": COMPENSATORS}[axis]


# ---------------------------------------------------------------------------- entry


@dataclass
class PsseSource:
    raw: Path
    dyr: Path | None
    substitute: dict[str, str]
    name: str
    where: tuple[Path, int | None]  # the file (and line) that named the DYR options
    q_limits: bool = False
    unit_data: Path | None = None  # a unit-data YAML the grid file names (psse: unit_data:)
    description: str | None = None  # the grid file's description: (else the RAW's title)
    switched_shunts: str = "binit"  # or "control" (psse: switched_shunts:)


def psse_source(path: str | Path) -> PsseSource | None:
    """The PSS/E files behind a grid path: a ``.raw`` file, or a grid YAML with a
    ``psse:`` block; None for a zigrid grid YAML."""
    path = Path(path)
    if path.suffix.lower() == ".raw":
        dyr = path.with_suffix(".dyr")
        return PsseSource(path, dyr if dyr.exists() else None, {}, path.stem, (path, None))
    if path.suffix.lower() not in (".yaml", ".yml") or not path.is_file():
        return None
    from zigrid_cli.io.yaml_loader import load_yaml

    with open(path, encoding="utf-8") as fh:
        if "psse:" not in fh.read():
            return None
    data, lines = load_yaml(path)
    if not isinstance(data, dict) or "psse" not in data:
        return None
    blk = data["psse"]
    extra = set(data) - {"psse", "name", "description"}
    if extra:
        k = sorted(extra)[0]
        raise InputError("a PSS/E grid file holds only psse: (and name:, description:)", file=path, line=lines.line_of((k,)), field=k)
    if not isinstance(blk, dict) or "raw" not in blk:
        raise InputError("psse: needs raw: (a path to the RAW file)", file=path, line=lines.line_of(("psse",)), field="psse")
    bad = set(blk) - {"raw", "dyr", "dyr_substitute", "q_limits", "unit_data", "switched_shunts"}
    if bad:
        k = sorted(bad)[0]
        raise InputError("unknown key (raw, dyr, dyr_substitute, q_limits, unit_data, switched_shunts)", file=path,
                         line=lines.line_of(("psse", k)), field=f"psse.{k}")
    switched = blk.get("switched_shunts", "binit")
    if switched not in ("binit", "control"):
        raise InputError(f"switched_shunts: binit (as the case gives them) or control (their voltage control in "
                         f"the power flow), got {switched!r}", file=path, line=lines.line_of(("psse", "switched_shunts")),
                         field="psse.switched_shunts")
    q_limits = blk.get("q_limits", False)
    if not isinstance(q_limits, bool):
        raise InputError("q_limits: true or false", file=path, line=lines.line_of(("psse", "q_limits")), field="psse.q_limits")
    raw = path.parent / str(blk["raw"])
    if not raw.exists():
        raise InputError(f"RAW file {raw} not found", file=path, line=lines.line_of(("psse", "raw")), field="psse.raw")
    dyr = None
    if blk.get("dyr"):
        dyr = path.parent / str(blk["dyr"])
        if not dyr.exists():
            raise InputError(f"DYR file {dyr} not found", file=path, line=lines.line_of(("psse", "dyr")), field="psse.dyr")
    sub = blk.get("dyr_substitute") or {}
    if not isinstance(sub, dict):
        raise InputError("dyr_substitute: a mapping MODEL: target", file=path,
                         line=lines.line_of(("psse", "dyr_substitute")), field="psse.dyr_substitute")
    unit_data = None
    if blk.get("unit_data"):
        from zigrid_cli.configs import configs_dir
        from zigrid_cli.grid.load import unit_data_path

        # one source of unit data: a run reads the DYR; only the built-in grids ship both (their
        # unit_data is generated from the DYR, and a test checks the two agree)
        if dyr is not None and path.resolve().parent != (configs_dir() / "grids").resolve():
            raise InputError("a grid with a DYR takes its unit data from it: give dyr: or unit_data:, not both",
                             file=path, line=lines.line_of(("psse", "unit_data")), field="psse.unit_data")
        unit_data = unit_data_path(path, str(blk["unit_data"]), lines, "psse.unit_data")
    return PsseSource(raw, dyr, {str(k): str(v).lower() if v is not None else "none" for k, v in sub.items()},
                      str(data.get("name") or path.stem), (path, lines.line_of(("psse", "dyr_substitute"))), q_limits,
                      unit_data, str(data["description"]) if data.get("description") else None, switched)


def load_psse_grid(src: PsseSource) -> PsseGrid:
    return raw_grid(src.raw, src.name, src.q_limits, src.switched_shunts)


def load_psse(path: str | Path) -> tuple[Grid, dict[str, Any] | None]:
    """Grid and (when a DYR is given) its unit parameter sets."""
    src = psse_source(path)
    if src is None:
        raise InputError("not a PSS/E grid (a .raw file or a YAML with psse:)", file=path)
    pg = load_psse_grid(src)
    params = dyr_params(pg, src.dyr, src.substitute, src.where) if src.dyr is not None else None
    return pg.grid, params


def units_yaml(params: dict[str, Any], header: str) -> str:
    """The parameter sets as a configs/units YAML (one flow mapping per block)."""
    import yaml

    out = [("# " + ln).rstrip() for ln in header.strip().splitlines()]
    for name, p in params.items():
        d = p.model_dump(mode="json", exclude_none=True)
        out.append(f"{name}:")
        out.append(f"  rating_mva: {d['rating_mva']!r}")
        out.append("  source: " + yaml.safe_dump(d["source"], default_flow_style=True, width=10_000).strip())
        out.append("  sg:")
        for blk in ("machine", "exciter", "stabilizer", "governor", "compensator"):
            if blk in d["sg"]:
                b = d["sg"][blk]
                b = {"model": b["model"], **b}  # the tag first
                out.append(f"    {blk}: " + yaml.safe_dump(b, default_flow_style=True, width=10_000, sort_keys=False).strip())
    return "\n".join(out) + "\n"
