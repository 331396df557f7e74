"""Read a scenario file, check it against the grid, and resolve every default.

Everything that can be wrong with a scenario is found here, before anything is
written: each problem is an :class:`InputError` naming the file, the line and the
field. The result carries the solver's objects (grid, unit parameters, events)
and the fully resolved scenario that goes into ``scenario.resolved.yaml``.
"""

from __future__ import annotations

import copy
import hashlib
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, get_origin

import numpy as np
from pydantic import ValidationError

from zigrid_cli import __version__
from zigrid_cli.components import LINE_MODELS
from zigrid_cli.configs import grid_path
from zigrid_cli.errors import InputError
from zigrid_cli.grid.load import check_grid, load_grid
from zigrid_cli.grid.model import Grid
from zigrid_cli.grid.units import UnitParams, default_ibr, load_unit_params
from zigrid_cli.io.validation import validate
from zigrid_cli.inverters.controls import CONTROLS, NEEDS_DC_CAPACITOR
from zigrid_cli.inverters.converter import CONVERTERS, MAX_STEP_PER_CARRIER
from zigrid_cli.inverters.inner import INNER
from zigrid_cli.io.yaml_loader import LineMap, format_path, load_yaml
from zigrid_cli.machines import MACHINES
from zigrid_cli.schema import scenario as S
from zigrid_cli.events import Context as EventContext


@dataclass
class ResolvedScenario:
    path: Path
    scenario: S.Scenario
    grid: Grid
    params: dict[str, UnitParams]
    kinds: dict[str, str]
    events: list[Any]
    event_labels: list[str]
    warnings: list[str] = field(default_factory=list)
    #: line numbers of the scenario document's values (None: a document without them)
    lines: LineMap | None = None
    #: the relays (zigrid_cli/protection/relays.Protection), None without a protection block
    protection: Any = None

    @property
    def name(self) -> str:
        return self.scenario.name

    @property
    def substep(self) -> tuple[int, tuple[str, ...]] | None:
        """``(k, units)``: the units that run in a substep of dt / k (simulation.substep), or None."""
        sub = self.scenario.simulation.substep
        if sub is None:
            return None
        return int(round(self.scenario.simulation.dt / sub.dt)), tuple(sub.units)

    def locate(self, exc: InputError) -> InputError:
        """``exc`` (raised where the scenario's file is not known, e.g. a unit's
        initialisation naming ``units.G1.params.p_max_mw``) as an error at this
        scenario's file and the line of that field (or of its nearest parent given)."""
        if exc.file is not None:
            return exc
        loc: tuple = ()
        if exc.field:  # units.G1.params.p_max_mw, events[0].bus
            for part in exc.field.split("."):
                name, _, rest = part.partition("[")
                loc += (name,) + tuple(int(i) for i in rest.rstrip("]").split("][") if i.isdigit())
        top = S.Scenario.model_fields.get(loc[0]) if loc else None
        keyed = top is not None and get_origin(top.annotation) is dict  # units:, lines: are keyed by name
        if top is None or (keyed and len(loc) > 1 and isinstance(loc[1], int)):
            return exc  # not a field of the scenario file (a grid file's lines[2].model, an option's)
        line = self.lines.line_of(loc) if self.lines is not None else None
        return InputError(exc.message, file=self.path, line=line, field=exc.field)

    def resolved_dict(self) -> dict[str, Any]:
        """The scenario with every default filled in, the version and a hash."""
        body = self.scenario.model_dump(mode="json")
        if body.get("protection") is None:
            body.pop("protection", None)  # no block: the hash of every scenario without one is unchanged
        if body.get("simulation", {}).get("substep", 0) is None:
            body["simulation"].pop("substep")  # likewise
        if not body.get("loads"):
            body.pop("loads", None)  # likewise
        body["units"] = {
            u.name: (self.scenario.units[u.name].model_dump(mode="json") if u.name in self.scenario.units else {"kind": "sg", "control": None, "params": {}})
            for u in self.grid.units
        }
        body["unit_parameters"] = {
            n: p.model_dump(mode="json") for n, p in self.params.items() if self.kinds.get(n) != "off"
        }
        body["grid_data"] = self.grid.model_dump(mode="json", by_alias=True)
        canon = json.dumps(body, sort_keys=True, separators=(",", ":"))
        return {"zigrid_version": __version__, "hash": "sha256:" + hashlib.sha256(canon.encode()).hexdigest(), **body}


def load_scenario(
    path: str | Path,
    *,
    t_end: float | None = None,
    dt: float | None = None,
    inverter_model: str | None = None,
    data: dict | None = None,
    lines: LineMap | None = None,
) -> ResolvedScenario:
    """``data``/``lines``: an already-parsed document (a sweep case, or a dict from
    Python; without ``lines`` its errors name the field but no line), else read
    ``path``. ``path`` is then where relative grid paths start (its folder) and the
    name errors give."""
    path = Path(path)
    if data is None:
        data, lines = load_yaml(path)
    if lines is None:
        lines = LineMap({})
    if not isinstance(data, dict):
        raise InputError("expected a mapping of scenario fields", file=path, line=1)
    data = copy.deepcopy(data)
    # a scenario.resolved.yaml: run it on the grid and unit data it recorded
    recorded = {k: data.pop(k) for k in RESOLVED_KEYS if k in data}
    sim = data.setdefault("simulation", {}) if isinstance(data.get("simulation", {}), dict) else data["simulation"]
    overrides = {"t_end": t_end, "dt": dt, "inverter_model": inverter_model}
    if isinstance(sim, dict):
        for k, v in overrides.items():
            if v is not None:
                sim[k] = v
    sc = validate(S.Scenario, data, lines, path)

    def fail(loc: tuple, msg: str) -> None:
        raise InputError(msg, file=path, line=lines.line_of(loc), field=format_path(loc))

    if recorded:
        grid, params = _recorded_data(recorded, lines, path)
    # The grid, relative to the scenario file when it is a path.
    gp = sc.grid
    if gp.lower().endswith((".yaml", ".yml", ".raw")) and not Path(gp).is_absolute():
        gp = str(path.parent / gp)
    if recorded:
        pass
    elif not grid_path(gp).exists():
        fail(("grid",), f"unknown grid {sc.grid!r} (a built-in name such as ieee9, or a path to a grid YAML or a PSS/E RAW file)")
    from zigrid_cli.grid.psse import load_psse, psse_source

    src = None if recorded else psse_source(grid_path(gp))
    if recorded:
        pass
    elif src is not None and src.dyr is not None:
        grid, params = load_psse(grid_path(gp))  # unit data from the DYR
    else:
        # unit data only from where the grid file says (unit_data:), never by the grid's name
        grid = load_grid(gp)
        if grid.unit_data is None:
            if src is not None:
                fail(("grid",), f"grid {sc.grid!r} has no dynamic data: put {src.raw.with_suffix('.dyr').name} beside "
                     "the RAW file, or name it in a grid YAML (psse: {raw: ..., dyr: ...}, or unit_data: for a YAML "
                     "of parameter sets); docs/grids.md")
            fail(("grid",), f"grid {sc.grid!r} names no unit data: add unit_data: (a YAML of parameter sets by unit "
                 "name, as configs/units/ieee9.yaml) to the grid file; docs/grids.md")
        params = load_unit_params(grid)
    names = [u.name for u in grid.units]
    grid = _line_models(grid, sc, sc.simulation.dt, path if recorded else grid_path(gp), fail)
    grid = _load_models(grid, sc, fail)

    kinds: dict[str, str] = {}
    for name, choice in sc.units.items():
        if name not in names:
            fail(("units", name), f"unknown unit {name} (grid {grid.name} has {', '.join(names)})")
        kinds[name] = choice.kind
        if choice.kind == "ibr":
            if params[name].ibr is None:
                # a generator bus without inverter data (the PSS/E grids): one sized to its machine
                setpoint = next(u for u in grid.units if u.name == name)
                params[name] = params[name].model_copy(
                    update={"ibr": default_ibr(setpoint, params[name].rating_mva)})
            # a unit whose grid data is an inverter only (a DYR's REGCA1): its own control by default
            own = params[name].ibr.control.control if params[name].sg is None else None
            control = choice.control or own or "dynamic_vsg"
            if control not in CONTROLS:
                fail(("units", name, "control"), f"unknown control {control!r} (one of {', '.join(CONTROLS)})")
            if params[name].ibr.control.control != control:
                params[name] = params[name].model_copy(update={"ibr": params[name].ibr.model_copy(update={"control": CONTROLS[control]()})})
            need = CONTROLS[control].REQUIRED_INNER
            if need is not None and params[name].ibr.inner != need:
                # before the overrides, which are checked against it (a K-factor needs a limited mode)
                params[name] = params[name].model_copy(update={"ibr": params[name].ibr.model_copy(update={"inner": need})})
        if choice.params:
            apply = _apply_ibr_params if choice.kind == "ibr" else _apply_params
            params[name] = apply(params[name], choice.params, lambda loc, m, n=name: fail(("units", n, "params") + loc, m))
    for n in names:
        # the grid data's kind when the scenario names none: an inverter-only parameter set is kind ibr
        kinds.setdefault(n, "ibr" if params[n].sg is None and params[n].ibr is not None else "sg")
    conv_warnings: list[str] = []
    fast = _check_substep(sc, grid, names, kinds, fail, conv_warnings)
    for n in names:
        if kinds[n] == "ibr":
            params[n] = _resolve_converter(n, params[n], sc, dt, fail, conv_warnings, n in fast)
            ctl = params[n].ibr.control.control
            if ctl in NEEDS_DC_CAPACITOR and params[n].ibr.dc_link.kind != "capacitor":
                fail(("units", n, "params", "dc_link", "kind"),
                     f"control {ctl} ties the frequency to the DC voltage: it needs dc_link: capacitor, not {params[n].ibr.dc_link.kind}")
            inner = params[n].ibr.inner
            law = params[n].ibr.control
            choice = sc.units.get(n)
            explicit = choice is not None and "inner" in (choice.params or {})
            if law.REQUIRED_INNER is not None:
                if explicit and inner != law.REQUIRED_INNER:
                    fail(("units", n, "params", "inner"), f"control {ctl} needs inner: {law.REQUIRED_INNER}, not {inner}")
                if inner != law.REQUIRED_INNER:
                    inner = law.REQUIRED_INNER
                    params[n] = params[n].model_copy(update={"ibr": params[n].ibr.model_copy(update={"inner": inner})})
            elif getattr(INNER.entry(inner).module, "NEEDS_CURRENT_REFERENCE", False):
                fail(("units", n, "params", "inner"), f"inner: {inner} follows a current reference, which control {ctl} "
                     f"does not give (a grid-following law does: control: grid_following)")
            why = law.UNSUPPORTED_INNER.get(inner)
            if why:
                # not validated (matching with cascaded swings itself unstable after a load step,
                # docs/models.md), so refuse rather than return a result nobody should trust
                fail(("units", n, "params", "inner"), f"control {ctl} with inner: {inner} is not supported yet "
                     f"({why}): use inner: direct")
    if all(kinds[n] == "off" for n in names):
        fail(("units",), "every unit is off: nothing generates")
    formers = [n for n in names if kinds[n] == "sg" or (kinds[n] == "ibr" and params[n].ibr.control.GRID_FORMING)]
    if not formers:
        fail(("units",), "every unit in service is grid-following: nothing forms the voltage they follow "
             "(make one a synchronous unit or a grid-forming inverter)")
    grid = _without_off_units(grid, kinds, lambda n, m: fail(("units", n, "kind"), m))

    for tr in grid.transformers:
        if tr.phase_deg != 0.0 and abs(abs(tr.phase_deg) - 30.0) > 1e-9:  # components/transformer.py
            fail(("grid",), f"grid {grid.name}: transformer {tr.label} shifts the phase by {tr.phase_deg:g} deg "
                 "(PSS/E's ANG1): the power flow reads it, zigrid's EMT has the +-30 deg of a delta winding but no "
                 "phase-shifting transformer (set ANG1 to 0 or +-30 to run the case)")
    warnings: list[str] = conv_warnings
    warnings.extend(f"grid {grid.name}: {n}" for n in grid.notes)  # what reading the grid changed in it
    events: list[Any] = []
    labels: list[str] = []
    on = {n for n in names if kinds[n] != "off"}
    lines_known = [ln.label for ln in grid.lines]
    buses = {b.id: b for b in grid.buses}
    counts: dict[str, int] = {}
    for i, ev in enumerate(sc.events):
        loc = ("events", i)
        end = ev.end()
        late = ev.overrun(sc.simulation.t_end) if t_end is None else None
        if late is not None:  # blamed on the field that runs past t_end (a fault's duration, ...)
            fail(loc + late[0], late[1])
        if t_end is not None and ev.at <= sc.simulation.t_end < end - 1e-12:
            warnings.append(f"events[{i}] ({ev.type} at {ev.at:g} s) ends at {end:g} s, after t_end = {sc.simulation.t_end:g} s: cut short")
        if ev.at > sc.simulation.t_end + 1e-12:
            warnings.append(f"events[{i}] ({ev.type} at {ev.at:g} s) is after t_end = {sc.simulation.t_end:g} s: skipped")
            continue
        if getattr(ev, "line", None) is not None and ev.line not in lines_known:
            fail(loc + ("line",), f"unknown line {ev.line!r} (lines: {', '.join(lines_known)})")
        if getattr(ev, "bus", None) is not None and ev.bus not in buses:
            fail(loc + ("bus",), f"unknown bus {ev.bus} (grid {grid.name} has buses {_listing(sorted(buses))})")
        ctx = EventContext(grid, names, on, i, lambda where, msg, loc=loc: fail(loc + where, msg), counts,
                           lambda where, msg, loc=loc: warnings.append(f"{format_path(loc + where)}: {msg}"),
                           kinds, params)
        events.append(ev.resolve(ctx))
        labels.append(f"events[{i}] {ev.type}")
    _check_output_rate(sc.simulation, fail, warnings, strict=not recorded and dt is None)
    _check_waveforms(sc.simulation, grid, fail, warnings)
    protection = None
    spec, spec_fail = sc.protection, fail
    if spec is None and grid.protection is not None:
        # the grid's relays (its file's block), when the scenario has none of its own
        spec = grid.protection
        grid_file = grid_path(gp)

        def spec_fail(loc, msg):
            raise InputError(msg, file=grid_file, field=format_path(loc))
    if spec is not None:
        from zigrid_cli.protection.relays import resolve as resolve_protection

        if sc.simulation.waveforms:
            fail(("simulation", "waveforms"), "waveforms cannot be recorded with a protection block yet (the relays "
                 "sample the output's rows)")
        protection, full = resolve_protection(spec, grid, path.parent, on, sc.simulation.dt,
                                              1.0 / sc.simulation.output_rate_hz, spec_fail)
        sc = sc.model_copy(update={"protection": full})  # recorded in full: the resolved file needs no scheme file
    rs = ResolvedScenario(path, sc, grid, params, {n: ("sg" if k == "sg" else k) for n, k in kinds.items()}, events, labels, warnings,
                          lines, protection)
    if recorded and not any(v is not None for v in overrides.values()):
        version, digest = recorded.get("zigrid_version"), recorded.get("hash")
        if digest is not None and rs.resolved_dict()["hash"] != digest:
            warnings.append(f"this zigrid ({__version__}) resolves the recorded scenario (zigrid {version}) differently: "
                            "its hash changed, the run may differ from the recorded one")
    return rs


#: The fields ``scenario.resolved.yaml`` adds to a scenario (ResolvedScenario.resolved_dict)
RESOLVED_KEYS = ("zigrid_version", "hash", "unit_parameters", "grid_data")


def _recorded_data(recorded: dict, lines: LineMap, path: Path) -> tuple[Grid, dict[str, UnitParams]]:
    """The grid and unit data a resolved scenario recorded (both are needed)."""
    for k in ("grid_data", "unit_parameters"):
        if not isinstance(recorded.get(k), dict):
            raise InputError("a resolved scenario (it has zigrid_version or hash) needs its grid_data and "
                             "unit_parameters", file=path, line=1, field=k)
    try:
        grid = Grid.model_validate(recorded["grid_data"])
    except ValidationError as exc:
        err = exc.errors()[0]
        loc = ("grid_data",) + tuple(err["loc"])
        raise InputError(err["msg"], file=path, line=lines.line_of(loc), field=format_path(loc)) from None
    params = {}
    for n, p in recorded["unit_parameters"].items():
        try:
            params[n] = UnitParams.model_validate(p)
        except ValidationError as exc:
            err = exc.errors()[0]
            loc = ("unit_parameters", n) + tuple(err["loc"])
            raise InputError(err["msg"], file=path, line=lines.line_of(loc), field=format_path(loc)) from None
    return grid, params


#: waveforms.parquet estimated larger than this (bytes, before compression): a warning
WAVEFORM_WARN_BYTES = 1e9
#: a waveform rate within this fraction of 1/(k dt) is taken as it (a rate printed
#: with 6 digits, 6666.67 Hz at 50 us, is the k = 3 one)
_RATE_TOL = 1e-6


def waveform_every(sim: S.Simulation) -> int:
    """Network steps per waveform sample (k of ``waveform_rate_hz`` = 1/(k dt));
    1 when the rate is not set. The rate is checked by load_scenario."""
    if sim.waveform_rate_hz is None:
        return 1
    return max(1, int(round(1.0 / (sim.waveform_rate_hz * sim.dt))))


def _check_output_rate(sim: S.Simulation, fail, warnings: list[str], strict: bool = True) -> None:
    """timeseries.parquet's rate must be 1/dt divided by a whole number: its rows are
    every k-th step (a rate between two k was rounded to one of them, and the last row
    fell short of t_end: 3000 Hz at 50 us wrote every 7th step, ending at 0.99995 s).
    A rate the file sets is refused; the default (1000 Hz) with a step it does not
    divide is a warning, and the rows are every round(k)-th step; so is any rate when
    the step is not the file's own (``--dt``) or the file is a recorded
    scenario.resolved.yaml (``strict`` False: it writes every default out)."""
    dt, rate = sim.dt, sim.output_rate_hz
    k = 1.0 / (rate * dt)
    if abs(k - round(k)) > _RATE_TOL * k:
        near = sorted((max(1, math.floor(k)), math.ceil(k)), key=lambda n: abs(1.0 / (n * dt) - rate))
        msg = (f"{rate:g} Hz is not 1/dt = {1.0 / dt:g} Hz divided by a whole number (rows are every k-th step): "
               "nearest " + " or ".join(f"{1.0 / (n * dt):g} Hz (k = {n})" for n in near))
        if strict and "output_rate_hz" in sim.model_fields_set:
            fail(("simulation", "output_rate_hz"), msg)
        k_used = max(1, int(round(k)))
        what = "the default " if "output_rate_hz" not in sim.model_fields_set else ""
        warnings.append(f"simulation.output_rate_hz: {what}{msg}; the rows are every {k_used}-th step "
                        f"({1.0 / (k_used * dt):g} Hz): set output_rate_hz to one of these")


def _check_waveforms(sim: S.Simulation, grid: Grid, fail, warnings: list[str]) -> None:
    """The waveform options against the step and the grid: the rate a whole fraction
    of 1/dt, each channel pattern naming a channel; a warning when the file would
    pass WAVEFORM_WARN_BYTES, or when the options are set without ``waveforms``."""
    from zigrid_cli.report.timeseries import select_waveform_channels, waveform_channels, waveform_size_bytes

    dt, rate = sim.dt, sim.waveform_rate_hz
    where = ("simulation", "waveform_rate_hz")
    if rate is not None:
        k = 1.0 / (rate * dt)
        if k < 1.0 - _RATE_TOL:
            fail(where, f"{rate:g} Hz is faster than the step: at most 1/dt = {1.0 / dt:g} Hz (dt = {dt:g} s)")
        if abs(k - round(k)) > _RATE_TOL * k:
            near = sorted((math.floor(k), math.ceil(k)), key=lambda n: abs(1.0 / (n * dt) - rate))
            fail(where, f"{rate:g} Hz is not 1/dt = {1.0 / dt:g} Hz divided by a whole number (samples are every "
                        "k-th step, no interpolation): nearest "
                        + " or ".join(f"{1.0 / (n * dt):g} Hz (k = {n})" for n in near))
    groups = waveform_channels(grid)
    channels, unmatched = select_waveform_channels(groups, sim.waveform_channels)
    if unmatched:
        i = unmatched[0]
        fail(("simulation", "waveform_channels", i), f"{sim.waveform_channels[i]!r} names no channel"
             + _did_you_mean(sim.waveform_channels[i], [*groups, *(n for g in groups.values() for n in g)]))
    if not sim.waveforms:
        # not the defaults: a resolved scenario (every default written out) is no warning
        opts = ("waveform_rate_hz", "waveform_dtype", "waveform_channels")
        if any(getattr(sim, f) != S.Simulation.model_fields[f].get_default(call_default_factory=True) for f in opts):
            warnings.append("simulation: waveform options are set but waveforms is false: no waveforms.parquet "
                            "is written (waveforms: true writes it)")
        return
    every = waveform_every(sim)
    samples = int(math.floor(sim.t_end / (every * dt) + 1e-9)) + 1
    size = waveform_size_bytes(samples, len(channels), sim.waveform_dtype)
    if size > WAVEFORM_WARN_BYTES:
        cut = ["waveform_rate_hz (a lower rate)", "waveform_channels (fewer channels)"]
        if sim.waveform_dtype == "float64":
            cut.append("waveform_dtype: float32 (half)")
        warnings.append(f"simulation.waveforms: waveforms.parquet will be about {size / 1e9:.1f} GB before "
                        f"compression ({samples} samples x {len(channels)} channels x "
                        f"{np.dtype(sim.waveform_dtype).itemsize} bytes; more than that in memory during the run); "
                        f"cut it with {', '.join(cut)}")


def _check_substep(sc: S.Scenario, grid: Grid, names: list[str], kinds: dict[str, str], fail,
                   warnings: list[str]) -> set[str]:
    """The units of ``simulation.substep`` (empty without one), each checked: an
    inverter in service behind a transformer it can interface through, once; the
    substep a whole fraction of the step."""
    from zigrid_cli.components.substep_interface import interface_transformer

    sub = sc.simulation.substep
    if sub is None:
        return set()
    dt = sc.simulation.dt
    k = dt / sub.dt
    if abs(k - round(k)) > 1e-9 * k or round(k) < 1:
        n = max(1, math.ceil(k))
        fail(("simulation", "substep", "dt"), f"the substep {sub.dt:g} s does not divide the step dt = {dt:g} s "
             f"into a whole number of substeps (dt / substep = {k:.6g}); try substep dt: {dt / n:.6g} "
             f"({n} substeps a step)")
    seen: set[str] = set()
    for i, n in enumerate(sub.units):
        loc = ("simulation", "substep", "units", i)
        if n not in names:
            fail(loc, f"unknown unit {n} (grid {grid.name} has {', '.join(names)})")
        if n in seen:
            fail(loc, f"unit {n} is named twice")
        seen.add(n)
        if kinds.get(n) != "ibr":
            fail(loc, f"unit {n} is kind {kinds.get(n)}: only inverter units (kind ibr) run in a substep")
        tr = interface_transformer(grid, n)
        if isinstance(tr, str):
            fail(loc, tr)
    if sub.waveforms:
        from zigrid_cli.report.timeseries import waveform_size_bytes

        samples = int(math.floor(sc.simulation.t_end / sub.dt + 1e-9)) + 1
        size = waveform_size_bytes(samples, 6 * len(sub.units), sc.simulation.waveform_dtype)
        if size > WAVEFORM_WARN_BYTES:
            warnings.append(f"simulation.substep.waveforms: waveforms_substep.parquet will be about {size / 1e9:.1f} GB "
                            f"before compression ({samples} samples x {6 * len(sub.units)} channels); cut it with a "
                            "shorter t_end, fewer units or waveform_dtype: float32")
    return seen


def _resolve_converter(name: str, p: UnitParams, sc: S.Scenario, dt_override: float | None, fail,
                       warnings: list[str], in_substep: bool = False) -> UnitParams:
    """Fill in the unit's converter model from the scenario and check that the step
    (the substep for a unit in it) resolves its carrier (a switching bridge or a
    sampled control)."""
    conv = p.ibr.converter
    model = conv.model or sc.simulation.inverter_model
    sampling = conv.sampling(model)
    dt = sc.simulation.substep.dt if in_substep else sc.simulation.dt
    mod = CONVERTERS.entry(model).module
    why = getattr(mod, "NEEDS_FILTER_CAPACITOR", None)
    if why and p.ibr.filter.b_pu <= 0:
        fail(("units", name, "params", "b_pu"), f"{name}: the {model} model needs the filter capacitor (b_pu > 0): {why}")
    pwm = getattr(mod, "PWM", False)
    if pwm or sampling != "step":
        dt_max = MAX_STEP_PER_CARRIER / conv.f_sw_hz
        what = f"the {model} model" if pwm else f"control_sampling {sampling}"
        if dt > dt_max * (1 + 1e-9):
            msg = (f"{dt:g} s is too coarse for {name}'s {conv.f_sw_hz:g} Hz carrier ({what}): at most "
                   f"1/(20 f_sw) = {dt_max:g} s; try dt: {_nice_step(dt_max, conv)}"
                   + ("" if in_substep else ", or run the unit in a substep (simulation.substep, docs/substep.md)"))
            if in_substep:
                fail(("simulation", "substep", "dt"), msg.replace("try dt:", "try substep dt:"))
            if dt_override is not None:
                raise InputError(msg, field="--dt")
            fail(("simulation", "dt"), msg)
        if sampling != "step":
            ts = (0.5 if sampling == "half_carrier" else 1.0) / conv.f_sw_hz
            n = ts / dt
            if abs(n - round(n)) > 1e-6 * n:
                warnings.append(f"{name}: the control's sampling period {ts * 1e6:g} us is not a multiple of dt = "
                                f"{dt:g} s: it samples at the first step after each instant (late by up to one step)")
    return p.model_copy(update={"ibr": p.ibr.model_copy(update={"converter": conv.model_copy(update={"model": model})})})


def _nice_step(dt_max: float, conv) -> str:
    """A step at most ``dt_max`` that divides the control's sampling period."""
    half = 0.5 / conv.f_sw_hz
    n = 1
    while half / n > dt_max * (1 + 1e-12):
        n += 1
    return f"{half / n:.6g}"


def _did_you_mean(key: str, known) -> str:
    """', did you mean X?' for the nearest known names, or a list of a few of them."""
    import difflib

    known = sorted(set(known))
    near = difflib.get_close_matches(key, known, n=3, cutoff=0.6)
    if near:
        return f" (did you mean {' or '.join(near)}?)"
    return f" (known: {', '.join(known[:12])}{', ...' if len(known) > 12 else ''})"


def _apply_params(base: UnitParams, overrides: dict[str, Any], fail) -> UnitParams:
    """Overrides by nested block (``machine: {h_s: 5}``) or by a flat name that is
    found in exactly one block of the unit's synchronous-machine data."""
    if base.sg is None:
        fail((), "this unit has no synchronous-machine data to override")
    sg = base.sg.model_dump()
    blocks = {k: v for k, v in sg.items() if isinstance(v, dict)}
    for key, value in overrides.items():
        if key in sg:
            if isinstance(value, dict) and isinstance(sg[key], dict):
                for k2 in value:
                    if k2 not in sg[key]:
                        fail((key, k2), f"unknown parameter of the {key}" + _did_you_mean(k2, sg[key]))
                sg[key] = {**sg[key], **value}
            else:
                sg[key] = value
            continue
        owners = [b for b, fields in blocks.items() if key in fields]
        if not owners:
            fail((key,), "unknown parameter" + _did_you_mean(key, [*sg, *(f for v in blocks.values() for f in v)]))
        if len(owners) > 1:
            fail((key,), f"ambiguous parameter (in {', '.join(owners)}): give it as {owners[0]}: {{{key}: ...}}")
        sg[owners[0]][key] = value
    try:
        return base.model_copy(update={"sg": type(base.sg).model_validate(sg)})
    except ValidationError as exc:
        err = exc.errors()[0]
        fail(tuple(p for p in err["loc"] if isinstance(p, (str, int)) and p not in MACHINES.names), err["msg"])
        raise  # unreachable


def _apply_ibr_params(base: UnitParams, overrides: dict[str, Any], fail) -> UnitParams:
    """Inverter overrides: a field of the unit (p_max_mw, c_p, ...), of its filter or of
    its control law, by flat name or as a nested block."""
    ibr = base.ibr.model_dump()
    blocks = {b: ibr[b] for b in ("filter", "cascaded", "current_limit", "converter", "dc_link", "control")}
    for key, value in overrides.items():
        if key in ibr and not isinstance(ibr[key], dict):
            ibr[key] = value
        elif key in blocks and isinstance(value, dict):
            for k2 in value:
                if k2 not in blocks[key]:
                    fail((key, k2), f"unknown parameter of the {key}" + _did_you_mean(k2, blocks[key]))
            ibr[key] = {**ibr[key], **value}
        else:
            owners = [b for b, fields in blocks.items() if key in fields and key != "control"]
            if not owners:
                fail((key,), "unknown parameter" + _did_you_mean(key, [*(k for k, v in ibr.items() if not isinstance(v, dict)),
                                                                        *(f for v in blocks.values() for f in v)]))
            if len(owners) > 1:
                # i_max_pu, k_ff: the same name in two blocks (the AC current limit, the DC source)
                fail((key,), f"ambiguous: {key} is a parameter of {' and '.join(owners)}; give it inside its block, "
                     f"e.g. {owners[0]}: {{{key}: ...}}")
            ibr[owners[0]][key] = value
    try:
        return base.model_copy(update={"ibr": type(base.ibr).model_validate(ibr)})
    except ValidationError as exc:
        err = exc.errors()[0]
        fail(tuple(p for p in err["loc"] if isinstance(p, str) and p not in CONTROLS), err["msg"])
        raise


def _listing(items: list, most: int = 40) -> str:
    """Items for a message: all of them, or the first ``most`` and how many more."""
    text = ", ".join(str(x) for x in items[:most])
    return text + (f", ... ({len(items) - most} more)" if len(items) > most else "")


def _line_models(grid: Grid, sc: S.Scenario, dt: float, grid_file: Path, fail) -> Grid:
    """The scenario's ``lines:`` choices applied to the grid, and every line's
    limits at the step checked (each line model's check: a Bergeron line's travel time)."""
    known = [ln.label for ln in grid.lines]
    for label in sc.lines:
        if label not in known:
            fail(("lines", label), f"unknown line {label} (grid {grid.name} has {', '.join(known)})")
    lines = [ln.model_copy(update={"model": sc.lines[ln.label].model}) if ln.label in sc.lines else ln for ln in grid.lines]
    w = 2 * math.pi * grid.frequency_hz
    for i, ln in enumerate(lines):
        msg = LINE_MODELS.entry(ln.model).module.check(ln, dt, w)
        if msg is not None:
            if ln.label in sc.lines:
                fail(("lines", ln.label, "model"), msg)
            raise InputError(msg, file=grid_file, field=f"lines[{i}].model")
    return grid.model_copy(update={"lines": lines}) if sc.lines else grid


def _load_models(grid: Grid, sc: S.Scenario, fail) -> Grid:
    """The scenario's ``loads:`` choices applied to the grid's loads: by bus (every
    load at it), or ``all``; a bus's choice goes over ``all``'s."""
    if not sc.loads:
        return grid
    buses = sorted({ld.bus for ld in grid.loads})
    for key in sc.loads:
        if key != "all" and (not key.isdigit() or str(int(key)) != key or int(key) not in buses):
            fail(("loads", key), f"no load at bus {key} (loads at buses {_listing(buses)}; or all)")
    zip_fields = ("zip_p", "zip_q", "k_pf", "k_qf", "v_brk_pu", "motor")
    out = []
    for ld in grid.loads:
        key = str(ld.bus) if str(ld.bus) in sc.loads else ("all" if "all" in sc.loads and ld.p_mw > 0 else None)
        if key is None:  # (all: not the P < 0 loads, which are injections)
            out.append(ld)
            continue
        doc = ld.model_dump(mode="json")
        choice = sc.loads[key].model_dump(exclude_none=True)
        if choice["model"] != doc.get("model", "constant_impedance"):
            doc = {k: v for k, v in doc.items() if k not in zip_fields}  # a new model: its own fields only
        try:
            out.append(type(ld).model_validate({**doc, **choice}))
        except ValidationError as exc:
            err = exc.errors()[0]
            fail(("loads", key, *[p for p in err["loc"] if isinstance(p, str)]), err["msg"].removeprefix("Value error, "))
    return grid.model_copy(update={"loads": out})


def _without_off_units(grid: Grid, kinds: dict[str, str], fail) -> Grid:
    off = {n for n, k in kinds.items() if k == "off"}
    if not off:
        return grid
    units = [u for u in grid.units if u.name not in off]
    if not any(u.slack for u in units):
        # The slack's unit is off: the largest remaining unit holds voltage and angle.
        big = max(units, key=lambda u: u.rating_mva)
        units = [u.model_copy(update={"slack": True, "p_mw": None}) if u is big else u for u in units]
    new = grid.model_copy(update={"units": units})
    try:
        check_grid(new, LineMap({}), f"grid {grid.name}")
    except InputError as exc:
        fail(sorted(off)[0], f"with {', '.join(sorted(off))} off: {exc.message}")
    return new
