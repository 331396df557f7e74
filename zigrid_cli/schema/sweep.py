"""Sweep file schema: a base scenario and named variations along axes.

    name: paper-matrix
    base: sg3-loadstep.yaml           # relative to the sweep file
    axes:
      mix:                             # axis -> {value name: patch}
        3sg: {units: {G1: {kind: sg}}}
        ibr1: {units: {G1: {kind: ibr, control: dynamic_vsg}}}
      event:
        loadstep: {events: [...]}

Every case is the base with one patch per axis merged in (mappings merge, lists
replace; ``events`` given as a mapping by event id changes those events:
``events: {f1: {duration: 0.3}}``), named ``<sweep name>-<value>-<value>...``; the
cartesian product runs.
"""

from __future__ import annotations

from collections.abc import Callable

import copy
import itertools
import re
from pathlib import Path
from typing import Annotated, Any

from pydantic import Field

from zigrid_cli.errors import InputError, InputErrors
from zigrid_cli.io.yaml_loader import LineMap, format_path
from zigrid_cli.schema.scenario import _Strict

NAME = r"^[A-Za-z0-9][A-Za-z0-9._-]{0,79}$"


class Sweep(_Strict):
    name: str = Field(pattern=NAME)
    description: str = ""
    base: str = Field(description="path of the base scenario, relative to the sweep file")
    axes: dict[str, Annotated[dict[str, dict[str, Any]], Field(min_length=1)]] = Field(
        min_length=1, description="axis -> value name -> patch (at least one value per axis)"
    )


class PatchError(ValueError):
    """A patch that cannot be merged: ``where`` is the key path within the patch."""

    def __init__(self, where: tuple, message: str) -> None:
        super().__init__(message)
        self.where = where
        self.message = message


def merge(base: Any, patch: Any, path: tuple = ()) -> Any:
    """A patch merged into a scenario document: mappings merge key by key, anything
    else replaces. Two exceptions: a patch that sets a unit's ``kind`` replaces that
    unit's entry (an ``sg`` patch on a base ``ibr`` unit must not inherit its
    ``control`` and inverter ``params``); ``events`` given as a mapping merges into
    the events by their ids (:func:`merge_events`). A :class:`PatchError` if it
    cannot be applied."""
    if isinstance(base, dict) and isinstance(patch, dict):
        if len(path) == 2 and path[0] == "units" and "kind" in patch and patch.get("kind") != base.get("kind"):
            return copy.deepcopy(patch)
        out = dict(base)
        for k, v in patch.items():
            if path == () and k == "events" and isinstance(v, dict):
                out[k] = merge_events(base.get(k), v)
            else:
                out[k] = merge(base.get(k), v, path + (k,)) if k in base else copy.deepcopy(v)
        return out
    return copy.deepcopy(patch)


def merge_events(events: Any, by_id: dict) -> list:
    """A patch of ``events`` by id (``{f1: {duration: 0.3}}``) merged into the
    scenario's list of events: each key names the one event with that ``id``, whose
    entry the value merges into as a mapping does (a value that sets another
    ``type`` replaces the entry, keeping its id). The other events and the order
    stay. An id that no event has, or that two have, is a :class:`PatchError`."""
    if not isinstance(events, list):
        raise PatchError(("events",), "a patch by event id needs the scenario's events (a list of events with ids)")
    index: dict[str, list[int]] = {}
    for i, ev in enumerate(events):
        if isinstance(ev, dict) and isinstance(ev.get("id"), str):
            index.setdefault(ev["id"], []).append(i)
    out = list(events)
    for key, change in by_id.items():
        where = ("events", key)
        found = index.get(key, []) if isinstance(key, str) else []
        if not found:
            known = ", ".join(sorted(index))
            raise PatchError(where, f"no event has id {key!r}" + (f" (ids: {known})" if known else
                             " (no event of the scenario has an id: give the event id: ...)"))
        if len(found) > 1:
            raise PatchError(where, f"id {key!r} names events[{found[0]}] and events[{found[1]}]: an id names one event")
        if not isinstance(change, dict):
            raise PatchError(where, f"a patch of event {key} by its id is a mapping of its fields, e.g. "
                                    f"events: {{{key}: {{at: 1.5}}}}")
        i = found[0]
        if "type" in change and change["type"] != out[i].get("type"):
            out[i] = {"id": key, **copy.deepcopy(change)}
        else:
            out[i] = merge(out[i], change, ("events", i))
    return out


def cases(sweep: Sweep, base: dict, file: str | Path | None = None,
          lines: LineMap | None = None) -> list[tuple[str, dict[str, str], dict]]:
    """(case name, {axis: value}, scenario document) for every combination. A patch
    that cannot be merged is an :class:`InputError` at its line of the sweep
    ``file`` (``lines``: that file's line map)."""
    axes = list(sweep.axes.items())
    out = []
    for combo in itertools.product(*[list(values.items()) for _, values in axes]):
        doc = copy.deepcopy(base)
        labels = {}
        for (axis, _), (value, patch) in zip(axes, combo):
            try:
                doc = merge(doc, patch)
            except PatchError as exc:
                loc = ("axes", axis, value) + exc.where
                raise InputError(exc.message, file=file, line=lines.line_of(loc) if lines is not None else None,
                                 field=format_path(loc)) from None
            labels[axis] = value
        name = "-".join([sweep.name] + list(labels.values()))
        doc["name"] = name
        out.append((name, labels, doc))
    return out


def check_cases(sweep: Sweep, sweep_path: Path, sweep_lines: LineMap, base_path: Path, base_lines: LineMap,
                all_cases: list[tuple[str, dict[str, str], dict]], inverter_model: str | None = None,
                check: Callable[[Any], None] | None = None) -> dict[str, Any]:
    """Load every case as its run will (the scenario loader, no simulation; with
    ``check``, also what ``check(resolved)`` refuses, e.g. what a run does before its
    first step): the resolved scenarios by case name. Raise
    the first case's error as an :class:`InputError` at the line of the file the bad
    value came from: the sweep file's line of the axis value's patch that set it
    (field ``axes.<axis>.<value>.<path>``), or the base scenario's line."""
    from zigrid_cli.schema.load import load_scenario

    resolved = {}
    for name, labels, doc in all_cases:
        try:
            resolved[name] = load_scenario(base_path, data=doc, lines=LineMap({}), inverter_model=inverter_model)
            if check is not None:
                check(resolved[name])
        except InputError as exc:
            where = ", ".join(f"{a}={v}" for a, v in labels.items())
            if exc.file != str(base_path):  # another file's error (the grid's) or a command-line option's
                if isinstance(exc, InputErrors):  # a grid file's several errors: as they are
                    raise
                raise InputError(f"case {name} ({where}): {exc.message}", file=exc.file, line=exc.line,
                                 field=exc.field) from None
            path = _doc_path(doc, exc.field)
            for axis, value in reversed(list(labels.items())):  # the last patch merged wins
                in_patch = _patched(sweep.axes[axis][value], path, doc)
                if in_patch is not None:
                    loc = ("axes", axis, value) + in_patch
                    raise InputError(f"{exc.message} (case {name})", file=sweep_path, line=sweep_lines.line_of(loc),
                                     field=format_path(loc)) from None
            raise InputError(f"{exc.message} (the sweep's base scenario, case {name}: {where})", file=base_path,
                             line=base_lines.line_of(path), field=format_path(path) or None) from None
    return resolved


def _patched(patch: Any, path: tuple, doc: dict) -> tuple | None:
    """The key path within ``patch`` that sets the value at ``path`` of the case's
    document ``doc`` (or something inside it), None if the patch does not set it. An
    event patched by its id (``events: {f1: ...}``) is found by the id of the
    document's event at that index."""
    node: Any = patch
    where: list = []
    for depth, k in enumerate(path):
        if (depth == 1 and path[0] == "events" and isinstance(k, int) and isinstance(node, dict)
                and isinstance(doc.get("events"), list) and 0 <= k < len(doc["events"])
                and isinstance(doc["events"][k], dict)):
            k = doc["events"][k].get("id")  # the patch is keyed by event id
        if isinstance(node, dict) and k in node:
            node = node[k]
        elif isinstance(node, list) and isinstance(k, int) and 0 <= k < len(node):
            node = node[k]
        else:
            return None
        where.append(k)
    return tuple(where)


def _doc_path(doc: dict, field: str | None) -> tuple:
    """The key path of the document that an error's field (``units.G2.params.x``) names,
    or its nearest parent in the document. The loader names a flat parameter by its
    block (``params.control.tau_omega`` for ``params: {tau_omega: ...}``): that
    is the flat key's path."""
    if not field:
        return ()
    known: dict[str, tuple] = {}

    def walk(node: Any, path: tuple) -> None:
        known[format_path(path)] = path
        items = node.items() if isinstance(node, dict) else enumerate(node) if isinstance(node, list) else ()
        for k, v in items:
            walk(v, path + (k,))

    walk(doc, ())
    flat = re.sub(r"\.params\.[A-Za-z_]+\.([A-Za-z0-9_]+)$", r".params.\1", field)
    for f in (field, flat):
        if f in known:
            return known[f]
    f = field
    while f:
        shorter = re.sub(r"(\.[^.\[]*|\[\d+\]|^[^.\[]*)$", "", f)
        if shorter == f:
            break
        f = shorter
        if f in known:
            return known[f]
    return ()
