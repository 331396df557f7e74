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
replace), named ``<sweep name>-<value>-<value>...``; the cartesian product runs.
"""

from __future__ import annotations

import copy
import itertools
from typing import Annotated, Any

from pydantic import Field

from zigrid_cli.schema.scenario import _Strict

NAME = r"^[A-Za-z0-9][A-Za-z0-9._-]{0,79}$"


class Sweep(_Strict):
    name: str = Field(pattern=NAME)
    description: str = ""
    base: str = Field(description="path of the base scenario, relative to the sweep file")
    axes: dict[str, Annotated[dict[str, dict[str, Any]], Field(min_length=1)]] = Field(
        min_length=1, description="axis -> value name -> patch (at least one value per axis)"
    )


def merge(base: Any, patch: Any, path: tuple = ()) -> Any:
    """A patch merged into a scenario document: mappings merge key by key, anything
    else replaces. One exception: a patch that sets a unit's ``kind`` replaces that
    unit's entry (an ``sg`` patch on a base ``ibr`` unit must not inherit its
    ``control`` and inverter ``params``)."""
    if isinstance(base, dict) and isinstance(patch, dict):
        if len(path) == 2 and path[0] == "units" and "kind" in patch and patch.get("kind") != base.get("kind"):
            return copy.deepcopy(patch)
        out = dict(base)
        for k, v in patch.items():
            out[k] = merge(base.get(k), v, path + (k,)) if k in base else copy.deepcopy(v)
        return out
    return copy.deepcopy(patch)


def cases(sweep: Sweep, base: dict) -> list[tuple[str, dict[str, str], dict]]:
    """(case name, {axis: value}, scenario document) for every combination."""
    axes = list(sweep.axes.items())
    out = []
    for combo in itertools.product(*[list(values.items()) for _, values in axes]):
        doc = copy.deepcopy(base)
        labels = {}
        for (axis, _), (value, patch) in zip(axes, combo):
            doc = merge(doc, patch)
            labels[axis] = value
        name = "-".join([sweep.name] + list(labels.values()))
        doc["name"] = name
        out.append((name, labels, doc))
    return out
