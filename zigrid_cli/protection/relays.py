"""The relays of a run: resolved from the scenario's ``protection:`` block, timed on
the measurements of meter.py, acting through the network's breakers.

Each relay is one element at one bus: it picks up when its measured value passes
its level, resets when the value comes back before its delay has run, and operates
when the value has stayed beyond the level for the delay (timed on the samples:
the operating time is a multiple of the sample interval, 1 ms at the default output
rate). Operating, a load-shedding relay orders open the breaker of its share of the
bus's load (``SHED <stage> @<bus>``), a unit's relay the unit's breaker (``UNIT
<name>``); the breakers open each pole at its next current zero. Pickups, resets and
operations, with the measured value, go to the run's events (events.log).

The frequency and RoCoF elements (load shedding and unit trips) have an
undervoltage inhibit (``V_INHIBIT_PU``): below it they neither pick up nor time (a
fault's voltage dip moves the measured frequency by its angle jump, 58.3 Hz for
130 ms at a unit's bus in a bolted fault; relays in service block on it the same
way). A unit's relays stop once its breaker is open or ordered open, by one of them
or by an event.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import numpy as np

from zigrid_cli.io.validation import validate
from zigrid_cli.io.yaml_loader import load_yaml
from zigrid_cli.protection.meter import BusMeters
from zigrid_cli.protection.spec import (CurveFile, LoadShedding, ProtectionSpec, SchemeFile, UnitTrips, builtin_names,
                                        data_file)
from zigrid_cli.solver.grid_network import LoadShedSpec, NetworkNeeds

#: the load-shedding relays neither pick up nor time below this voltage (pu)
V_INHIBIT_PU = 0.5
#: physical ranges of the levels (frequencies per unit of f_n)
F_RANGE_PU = (0.8, 1.2)
V_RANGE_PU = (0.0, 2.0)
ROCOF_MAX_HZ_S = 20.0


@dataclass
class Relay:
    name: str
    bus_index: int          # into the meters
    quantity: str           # frequency, voltage, rocof
    below: bool
    level: float
    delay_s: float
    window_s: float
    kind: str               # shed or trip
    target: str             # the device (shed) or the unit (trip)
    mw: float = 0.0         # shed: the load it disconnects (at the start)
    bus: int = 0
    picked_at: float | None = None
    operated_at: float | None = None
    value_at_operation: float | None = None


@dataclass
class Protection:
    """The run's relays (:func:`resolve` builds it). As an event: the devices it needs
    (its shares of load behind their breakers) and no scheduled action; the study
    calls :meth:`start` once and :meth:`sample` after every recorded row."""

    relays: list[Relay]
    bus_ids: list[int]
    f_n: float
    freq_window_s: float
    sheds: list[LoadShedSpec] = field(default_factory=list)
    meters: BusMeters | None = None
    _row: int = 0

    def needs(self, grid, req: NetworkNeeds) -> None:
        req.load_sheds.extend(self.sheds)

    def actions(self, grid) -> list:
        return []

    def start(self, sim) -> None:
        ts = sim.rec.every * sim.dt
        nodes = np.array([sim.net.bus_nodes[b] for b in self.bus_ids], dtype=np.int64).reshape(-1, 3)
        self.meters = BusMeters(nodes, self.f_n, ts, sim.rec.t.size, self.freq_window_s)
        self._row = 0
        for rl in self.relays:  # a run starts every relay afresh
            rl.picked_at = rl.operated_at = rl.value_at_operation = None

    @property
    def interval_s(self) -> float:
        return self.meters.ts  # type: ignore[union-attr]

    def sample(self, sim) -> None:
        """Take the rows recorded since the last call, and act on what the relays decide."""
        m = self.meters
        assert m is not None
        for r in range(self._row, sim.n_rows):
            t = float(sim.rec.t[r])
            m.push(t, sim.node_v_row(r))  # as the bus measurements read it (a switching bridge's ripple out)
            for rl in self.relays:
                if rl.operated_at is None:
                    self._time(sim, rl, t)
        self._row = sim.n_rows

    def _value(self, rl: Relay) -> float:
        m = self.meters
        if rl.quantity == "frequency":
            return m.frequency(rl.bus_index)
        if rl.quantity == "voltage":
            return m.voltage(rl.bus_index)
        return m.rocof(rl.bus_index, rl.window_s)

    def _time(self, sim, rl: Relay, t: float) -> None:
        if rl.kind == "trip" and _out_of_service(sim, rl.target):
            return  # tripped already (by another relay or by an event)
        x = self._value(rl)
        beyond = x < rl.level if rl.below else x > rl.level
        if rl.quantity != "voltage" and self.meters.voltage(rl.bus_index) < V_INHIBIT_PU:
            beyond = False  # undervoltage inhibit of the frequency and RoCoF elements
        unit = "Hz" if rl.quantity == "frequency" else ("pu" if rl.quantity == "voltage" else "Hz/s")
        if beyond and rl.picked_at is None:
            rl.picked_at = t
            sim.events.append((t, f"relay {rl.name}: pickup at {x:.4f} {unit}"))
        elif not beyond and rl.picked_at is not None:
            sim.events.append((t, f"relay {rl.name}: reset at {x:.4f} {unit} after {t - rl.picked_at:.3f} s"))
            rl.picked_at = None
        if beyond and rl.picked_at is not None and t - rl.picked_at >= rl.delay_s - 1e-9:
            rl.operated_at, rl.value_at_operation = t, x
            what = f"sheds {rl.mw:.2f} MW at bus {rl.bus}" if rl.kind == "shed" else f"trips {rl.target}"
            sim.events.append((t, f"relay {rl.name}: operates at {x:.4f} {unit}, {what}"))
            if rl.kind == "shed":
                sim.open(rl.target)
            else:
                sim.open(f"UNIT {rl.target}")
                for other in self.relays:  # the unit's other relays have nothing left to protect
                    if other.kind == "trip" and other.target == rl.target and other is not rl:
                        other.picked_at = None

    def summary(self, sim, grid) -> dict[str, Any]:
        """metrics.json's ``protection``: every operation; the load shed per island (MW at
        the start's voltage) and the units tripped, and a sentence for the verdict."""
        from zigrid_cli.solver.verdict import _node_parts

        ops = [rl for rl in self.relays if rl.operated_at is not None]
        ops.sort(key=lambda rl: (rl.operated_at, rl.name))
        operations = [{"t_s": rl.operated_at, "relay": rl.name, "quantity": rl.quantity, "value": rl.value_at_operation,
                       "action": ("shed" if rl.kind == "shed" else "trip"), "target": rl.target,
                       **({"bus": rl.bus, "mw": rl.mw} if rl.kind == "shed" else {})} for rl in ops]
        find = _node_parts(sim)
        units = list(sim.units) + list(sim.inverters)
        roots: dict[int, list[str]] = {}
        for u in units:
            roots.setdefault(find(u.nodes[0]), []).append(u.name)
        split = len(roots) > 1
        shed: dict[str, float] = {}
        for rl in ops:
            if rl.kind != "shed":
                continue
            members = roots.get(find(int(sim.net.bus_nodes[rl.bus][0])))
            label = "whole grid" if not split else (f"island of {', '.join(members)}" if members else "an island without units")
            shed[label] = shed.get(label, 0.0) + rl.mw
        tripped = [{"unit": rl.target, "t_s": rl.operated_at, "relay": rl.name, "value": rl.value_at_operation}
                   for rl in ops if rl.kind == "trip"]
        notes = []
        if shed:
            notes.append(f"load shed by protection: {sum(shed.values()):.1f} MW")
        if tripped:
            notes.append("units tripped by protection: " + ", ".join(f"{u['unit']} at {u['t_s']:.3f} s" for u in tripped))
        return {"operations": operations, "load_shed_mw": shed, "load_shed_mw_total": float(sum(shed.values())),
                "units_tripped": tripped, "note": "; ".join(notes) or None}


def _out_of_service(sim, unit: str) -> bool:
    """Every pole of the unit's breaker open (or ordered open): nothing left to trip."""
    poles = sim.net.devices[f"UNIT {unit}"]
    return not bool((sim.closed[poles] == 1).any()) or bool((sim.sw.pending[poles] == 1).all())


def resolve(spec: ProtectionSpec, grid, base: Path, on: set[str], dt: float, output_dt: float,
            fail: Callable[[tuple, str], None]) -> tuple[Protection, ProtectionSpec]:
    """The relays of ``spec`` on ``grid`` (``on``: the units in service; ``base``: the
    scenario's folder, for paths; ``fail(loc, message)`` raises at the scenario's field),
    and the spec written out in full (the schemes' and curves' stages and elements at
    the grid's frequency, the buses and units named): what the resolved scenario records,
    so that it runs without the files."""
    f_n = grid.frequency_hz
    if output_dt > 1.0 / (8 * f_n) * (1 + 1e-9):
        fail(("simulation", "output_rate_hz"), f"protection samples at the output rate: it needs at least 8 samples "
             f"per cycle (output_rate_hz >= {8 * f_n:g})")
    relays: list[Relay] = []
    sheds: list[LoadShedSpec] = []
    buses: list[int] = []

    def meter(b: int) -> int:
        if b not in buses:
            buses.append(b)
        return buses.index(b)

    def check_delay(loc: tuple, d: float) -> None:
        if d < output_dt - 1e-12 and d != 0.0:
            fail(loc, f"a delay of {d:g} s is below the relays' sample interval ({output_dt:g} s); use 0 or at least that")
        if d != 0.0 and d < dt:
            fail(loc, f"a delay of {d:g} s is below one step ({dt:g} s)")

    ls = spec.load_shedding
    full_ls = None
    full_ut: list[UnitTrips] = []
    if ls is not None:
        loc0 = ("protection", "load_shedding")
        stages, scale = ls.stages, 1.0
        if ls.scheme is not None:
            doc = _data(ls.scheme, base, SchemeFile, loc0 + ("scheme",), fail)
            stages, scale = doc.stages, f_n / doc.f_n_hz
        loads_at: dict[int, list] = {}
        for ld in grid.loads:
            loads_at.setdefault(ld.bus, []).append(ld)
        bus_list = ls.buses if ls.buses is not None else sorted(b for b, lds in loads_at.items() if any(x.p_mw > 0 for x in lds))
        known = {b.id for b in grid.buses}
        for i, b in enumerate(bus_list):
            if b not in known:
                fail(loc0 + ("buses", i), f"unknown bus {b}")
            if b in bus_list[:i]:
                fail(loc0 + ("buses", i), f"bus {b} is listed twice")
            lds = [x for x in loads_at.get(b, []) if x.p_mw > 0]
            if not lds:
                fail(loc0 + ("buses", i), f"bus {b} has no load to shed")
            if any(x.model != "constant_impedance" for x in lds):
                fail(loc0 + ("buses", i), f"bus {b}: load shedding needs constant-impedance loads (its load is "
                     f"{next(x.model for x in lds if x.model != 'constant_impedance')})")
        total = sum(s.fraction for s in stages)  # type: ignore[union-attr]
        if total >= 1.0 - 1e-12:
            fail(loc0 + ("stages",) if ls.stages is not None else loc0 + ("scheme",),
                 f"the stages shed {total:g} of the load: they must leave a part of it")
        for k, st in enumerate(stages, start=1):  # type: ignore[arg-type]
            sloc = loc0 + ("stages", k - 1, "below_hz") if ls.stages is not None else loc0 + ("scheme",)
            f_lvl = st.below_hz * scale
            if not F_RANGE_PU[0] * f_n < f_lvl < f_n:
                fail(sloc, f"stage {k}: {f_lvl:g} Hz is outside ({F_RANGE_PU[0] * f_n:g}, {f_n:g}) Hz")
            check_delay(sloc[:-1] + ("delay_s",) if ls.stages is not None else sloc, st.delay_s)
        full_ls = LoadShedding(stages=[s.model_copy(update={"below_hz": s.below_hz * scale}) for s in stages],  # type: ignore[union-attr]
                               buses=list(bus_list))
        for k, st in enumerate(stages, start=1):  # type: ignore[arg-type]
            f_lvl = st.below_hz * scale
            for b in bus_list:
                p = sum(x.p_mw for x in loads_at[b] if x.p_mw > 0)
                name = f"UFLS{k} @{b}"
                sheds.append(LoadShedSpec(name, b, st.fraction))
                relays.append(Relay(f"UFLS {k} @ bus {b} (< {f_lvl:g} Hz, {st.delay_s:g} s)", meter(b), "frequency",
                                    True, f_lvl, st.delay_s, 0.0, "shed", f"SHED {name}", st.fraction * p, b))
    seen: dict[str, int] = {}
    names = [u.name for u in grid.units]
    for j, ut in enumerate(spec.unit_trips):
        loc0 = ("protection", "unit_trips", j)
        elements, scale = ut.elements, 1.0
        if ut.curve is not None:
            doc = _data(ut.curve, base, CurveFile, loc0 + ("curve",), fail)
            elements, scale = doc.elements, f_n / doc.f_n_hz
        units = ut.units if ut.units is not None else [n for n in names if n in on]
        for i, u in enumerate(units):
            if u not in names:
                fail(loc0 + ("units", i), f"unknown unit {u} (grid {grid.name} has {', '.join(names)})")
            if u not in on:
                fail(loc0 + ("units", i), f"unit {u} is not in service")
            if u in seen:
                fail(loc0 + ("units", i), f"unit {u} is already in unit_trips[{seen[u]}]: one set of elements a unit")
            seen[u] = j
        full_ut.append(UnitTrips(units=list(units), elements=[
            el.model_copy(update={k: (v * scale if v is not None and el.quantity in ("frequency", "rocof") else v)
                                  for k, v in (("below", el.below), ("above", el.above))})
            for el in elements]))  # type: ignore[union-attr]
        for e_i, el in enumerate(elements):  # type: ignore[arg-type]
            eloc = loc0 + ("elements", e_i) if ut.elements is not None else loc0 + ("curve",)
            lvl = el.level * (scale if el.quantity in ("frequency", "rocof") else 1.0)
            if el.quantity == "frequency" and not F_RANGE_PU[0] * f_n < lvl < F_RANGE_PU[1] * f_n:
                fail(eloc, f"element {e_i + 1}: {lvl:g} Hz is outside the physical range "
                     f"({F_RANGE_PU[0] * f_n:g}, {F_RANGE_PU[1] * f_n:g}) Hz")
            if el.quantity == "voltage" and not V_RANGE_PU[0] < lvl < V_RANGE_PU[1]:
                fail(eloc, f"element {e_i + 1}: {lvl:g} pu is outside ({V_RANGE_PU[0]:g}, {V_RANGE_PU[1]:g}) pu")
            if el.quantity == "rocof" and not 0.0 < abs(lvl) < ROCOF_MAX_HZ_S:
                fail(eloc, f"element {e_i + 1}: {lvl:g} Hz/s is outside 0 < |RoCoF| < {ROCOF_MAX_HZ_S:g} Hz/s")
            check_delay(eloc + ("delay_s",) if ut.elements is not None else eloc, el.delay_s)
            side = "<" if el.below is not None else ">"
            unit_txt = {"frequency": "Hz", "voltage": "pu", "rocof": "Hz/s"}[el.quantity]
            for u in units:
                bus = next(x.bus for x in grid.units if x.name == u)
                relays.append(Relay(f"{u} {el.quantity} {side} {lvl:g} {unit_txt}, {el.delay_s:g} s", meter(bus),
                                    el.quantity, el.below is not None, lvl, el.delay_s, el.window_s, "trip", u, 0.0, bus))
    full = ProtectionSpec(load_shedding=full_ls, unit_trips=full_ut, frequency_window_s=spec.frequency_window_s)
    return Protection(relays, buses, f_n, spec.frequency_window_s, sheds), full


def _data(name: str, base: Path, model, loc: tuple, fail):
    path = data_file(name, base)
    if not path.is_file():
        fail(loc, f"no scheme or curve {name!r} (built in: {', '.join(builtin_names())}; or a path to a YAML file)")
    data, lines = load_yaml(path)
    return validate(model, data, lines, path)
