"""The catalogue of unit parameters: what a scenario's ``units.<name>.params`` accepts.

One source for ``zigrid params``, the typed ``params`` of ``zigrid schema`` and
docs/parameters.md: the pydantic parameter models themselves (each field's
description, ``json_schema_extra={"unit": ...}``, range and default), walked in
the order and with the name rules of the scenario loader
(:func:`zigrid_cli.schema.load._apply_params`, ``_apply_ibr_params``):

- ``sg``: the blocks ``machine``, ``exciter``, ``governor``; a field is given
  flat (``h_s: 5``) when exactly one block has it, else nested
  (``governor: {model: tgov1}``).
- ``ibr``: the unit's own fields (``p_max_mw``, ``c_p``, ``inner``, ...) flat;
  the blocks ``filter``, ``cascaded``, ``converter``, ``dc_link``, ``control``
  nested or flat, a flat name going to the first block that has it in that
  order (``i_max_pu`` and ``k_ff`` are the cascaded control's; the DC link's are
  ``dc_link: {i_max_pu: ...}``).

Units (the ``unit`` key): ``pu`` (on the base the block's docstring names),
``s``, ``s^2``, ``1/s``, ``Hz``, ``MW``, ``Mvar``, ``MVA``, ``rad``, ``deg``, ratios such as
``pu/pu``, and ``-`` for dimensionless gains, flags and choices. Defaults are the
model's; ``shipped`` holds the values of the grid's unit data
(the unit-data file the grid names, ``unit_data:``) where that data sets the field.
"""

from __future__ import annotations

import copy
import functools
import sys
from dataclasses import dataclass, field
from typing import Any

from pydantic import BaseModel

from zigrid_cli.errors import InputError
from zigrid_cli.inverters.controls import CONTROLS
from zigrid_cli.inverters.unit import IbrParams
from zigrid_cli.machines.exciters.ieeet1 import Ieeet1Params
from zigrid_cli.machines.governors.tgov1 import Tgov1Params
from zigrid_cli.machines import COMPENSATORS, EXCITERS, GOVERNORS, MACHINES, STABILIZERS
from zigrid_cli.machines.unit import SgParams

#: the unit kinds that take parameters (``off`` takes none)
KINDS = {
    "sg": "synchronous generator: machine model, IEEE T1 exciter, TGOV1 governor",
    "ibr": "inverter (grid-forming or grid-following): control law, inner control, filter, converter, DC link",
}
#: the default variant of each kind (the shipped machines; the loader's default control)
DEFAULT_VARIANT = {"sg": "genrou", "ibr": "dynamic_vsg"}
#: the order in which the loader looks a flat ibr name up in the blocks
IBR_BLOCKS = ("filter", "cascaded", "current_limit", "converter", "dc_link", "control")
SG_BLOCKS = ("machine", "exciter", "governor")
_NO_DEFAULT = object()


@dataclass(frozen=True)
class Param:
    """One parameter as a scenario writes it under ``params``."""

    name: str  # flat name, or block.name when it must be nested
    block: str  # "unit" for the unit's own fields, else the block's key
    key: tuple[str, ...]  # the path inside the kind's data: ("dc_link", "k_ff")
    flat: bool  # accepted as a flat name
    unit: str
    range: str
    default: Any  # the model's default; _NO_DEFAULT when required
    description: str
    schema: dict = field(repr=False)  # the field's JSON Schema (refs inlined)
    shipped: dict[str, Any] = field(default_factory=dict)  # unit name -> value in the unit data

    @property
    def required(self) -> bool:
        return self.default is _NO_DEFAULT

    def default_text(self) -> str:
        """The shipped unit data's value (per unit when they differ), else the model's default."""
        if self.shipped:
            vals = list(self.shipped.values())
            if all(v == vals[0] for v in vals):
                return _text(vals[0])
            return ", ".join(f"{u} {_text(v)}" for u, v in self.shipped.items())
        if self.required:
            return "required"
        return _text(self.default)

    def as_dict(self) -> dict[str, Any]:
        return {"name": self.name, "block": self.block, "key": list(self.key), "flat": self.flat, "unit": self.unit, "range": self.range,
                "required": self.required, "default": None if self.required else self.default,
                "shipped": dict(self.shipped), "description": self.description}


def _text(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return f"{v:g}"
    if v is None:
        return "unset"
    return str(v)


def variants(kind: str) -> dict[str, str]:
    """The controls (ibr) or machine models (sg) of a kind, with a one-line description."""
    _check_kind(kind)
    if kind == "sg":
        return {m.model_fields["model"].default: _first_line(m) for m in MACHINES.classes()}
    return {name: _first_line(cls) for name, cls in CONTROLS.items()}


def _first_line(cls: type) -> str:
    doc = sys.modules[cls.__module__].__doc__ or cls.__doc__ or ""
    return doc.strip().splitlines()[0].rstrip(".") if doc.strip() else ""


def _check_kind(kind: str) -> None:
    if kind not in KINDS:
        raise InputError(f"unknown kind {kind!r} (one of {', '.join(KINDS)})", field="KIND")


def _check_variant(kind: str, variant: str) -> None:
    names = variants(kind)
    if variant not in names:
        what = "control" if kind == "ibr" else "machine model"
        raise InputError(f"unknown {what} {variant!r} for kind {kind} (one of {', '.join(names)})", field="CONTROL_OR_MODEL")


def _blocks(kind: str, variant: str) -> list[tuple[str, type[BaseModel]]]:
    if kind == "sg":
        machine = {m.model_fields["model"].default: m for m in MACHINES.classes()}[variant]
        return [("machine", machine), ("exciter", Ieeet1Params), ("governor", Tgov1Params)]
    return [("filter", IbrParams.model_fields["filter"].annotation), ("control", CONTROLS[variant]),
            ("cascaded", IbrParams.model_fields["cascaded"].annotation),
            ("current_limit", IbrParams.model_fields["current_limit"].annotation),
            ("converter", IbrParams.model_fields["converter"].annotation),
            ("dc_link", IbrParams.model_fields["dc_link"].annotation)]


def _ibr_top() -> list[str]:
    """The unit's own (non-block) fields of an inverter."""
    return [k for k in IbrParams.model_fields if k not in IBR_BLOCKS]


@functools.lru_cache(maxsize=None)
def _model_schema(cls: type[BaseModel]) -> dict:
    return cls.model_json_schema()


def field_schema(cls: type[BaseModel], name: str) -> dict:
    """The JSON Schema of one field of a parameter model, ``$ref`` inlined, no titles."""
    s = _model_schema(cls)
    return _inline(copy.deepcopy(s["properties"][name]), s.get("$defs", {}))


def _inline(node: Any, defs: dict) -> Any:
    if isinstance(node, dict):
        if "$ref" in node:
            target = _inline(copy.deepcopy(defs[node["$ref"].rsplit("/", 1)[-1]]), defs)
            rest = {k: _inline(v, defs) for k, v in node.items() if k != "$ref"}
            return {**target, **rest}
        return {k: _inline(v, defs) for k, v in node.items() if k != "title"}
    if isinstance(node, list):
        return [_inline(v, defs) for v in node]
    return node


def range_text(s: dict) -> str:
    """``> 0``, ``[0, 1]``, ``averaged | switching``, ``true | false``, ``any``."""
    alts = [a for a in s.get("anyOf", []) if a.get("type") != "null"]
    nullable = len(alts) < len(s.get("anyOf", []))
    if alts:
        inner = " or ".join(range_text(a) for a in alts)
        return inner + (" | unset" if nullable else "")
    if "const" in s:
        return str(s["const"])
    if "enum" in s:
        return " | ".join(str(v) for v in s["enum"])
    if s.get("type") == "boolean":
        return "true | false"
    if s.get("type") == "object":
        return "{" + ", ".join(s.get("properties", {})) + "}"
    lo = ("[", s["minimum"]) if "minimum" in s else ("(", s["exclusiveMinimum"]) if "exclusiveMinimum" in s else None
    hi = ("]", s["maximum"]) if "maximum" in s else (")", s["exclusiveMaximum"]) if "exclusiveMaximum" in s else None
    if lo and hi:
        return f"{lo[0]}{lo[1]:g}, {hi[1]:g}{hi[0]}"
    if lo:
        return f"{'>=' if lo[0] == '[' else '>'} {lo[1]:g}"
    if hi:
        return f"{'<=' if hi[0] == ']' else '<'} {hi[1]:g}"
    return "any"


def _flat_names(kind: str, variant: str) -> dict[str, str]:
    """Flat name -> the block it goes to, by the loader's rules (module docstring)."""
    out: dict[str, str] = {}
    if kind == "ibr":
        top = _ibr_top()
        out.update({k: "unit" for k in top})
        order = dict(_blocks(kind, variant))
        for b in IBR_BLOCKS:
            for k in order[b].model_fields:
                if k not in top and k != "control" and k not in out:
                    out[k] = b
        return out
    owners: dict[str, list[str]] = {}
    for b, cls in _blocks(kind, variant):
        for k in cls.model_fields:
            owners.setdefault(k, []).append(b)
    return {k: bs[0] for k, bs in owners.items() if len(bs) == 1 and k not in SG_BLOCKS}


def _shipped(kind: str, variant: str, grid: str) -> dict[str, dict]:
    """unit name -> the kind's data as the loader starts from it (only the blocks of this variant)."""
    from zigrid_cli.grid.units import load_unit_params

    out: dict[str, dict] = {}
    for name, up in load_unit_params(grid).items():
        data = getattr(up, kind)
        if data is None:
            continue
        d = data.model_dump(exclude_unset=True)  # what the file sets (the rest is the model's default)
        if kind == "sg" and (d.get("machine") or {}).get("model") != variant:
            d.pop("machine", None)
        if kind == "ibr" and (d.get("control") or {}).get("control", DEFAULT_VARIANT["ibr"]) != variant:
            d.pop("control", None)  # a unit switched to this control starts from its defaults
        out[name] = d
    return out


def _get(d: Any, key: tuple) -> tuple[bool, Any]:
    for k in key:
        if not isinstance(d, dict) or k not in d:
            return False, None
        d = d[k]
    return True, d


def catalogue(kind: str, variant: str | None = None, grid: str = "ieee9") -> list[Param]:
    """Every parameter of a kind and its control (ibr) or machine model (sg), in the
    order unit, filter, control, cascaded, converter, dc_link (ibr) or machine,
    exciter, governor (sg); ``shipped`` from the grid's unit data (``unit_data:``)."""
    _check_kind(kind)
    variant = variant or DEFAULT_VARIANT[kind]
    _check_variant(kind, variant)
    flat = _flat_names(kind, variant)
    shipped = _shipped(kind, variant, grid)
    fields: list[tuple[str, tuple[str, ...], dict]] = []
    if kind == "ibr":
        fields += [("unit", (k,), field_schema(IbrParams, k)) for k in _ibr_top()]
    for b, cls in _blocks(kind, variant):
        for k in cls.model_fields:
            if (b, k) in (("control", "control"), ("machine", "model"), ("exciter", "model"), ("governor", "model")):
                continue  # the block's tag: fixed by the unit data or the unit's control:, not a setting
            s = field_schema(cls, k)
            sub = [a for a in s.get("anyOf", [s]) if a.get("type") == "object"]
            if sub:  # a nested model (the exciter's saturation): one row per field of it
                for k2, s2 in sub[0]["properties"].items():
                    fields.append((b, (b, k, k2), dict(s2)))
            else:
                fields.append((b, (b, k), s))
    out = []
    need = CONTROLS[variant].REQUIRED_INNER if kind == "ibr" else None
    for block, key, s in fields:
        if need is not None and key == ("inner",):
            # the control fixes its inner control (the loader sets it whatever the unit data say)
            s = {**s, "default": need, "enum": [need], "description": f"inner control: '{need}', which control "
                 f"{variant} needs (the loader sets it)"}
            s.pop("anyOf", None)
        if len(key) == 1:  # the unit's own field
            is_flat, name = True, key[0]
        else:  # a block's field: flat when the loader sends that name to this block
            is_flat = flat.get(key[1]) == block
            name = ".".join(key[1:] if is_flat else key)
        vals = {u: v for u, d in shipped.items() for ok, v in [_get(d, key)] if ok}
        if need is not None and key == ("inner",):
            vals = {}
        out.append(Param(
            name=name, block=block, key=key, flat=is_flat, unit=str(s.get("unit", "")), range=range_text(s),
            default=s.get("default", _NO_DEFAULT), description=s.get("description", ""), schema=s, shipped=vals,
        ))
    return out


def block_catalogue(block: str, cls: type[BaseModel], grid: str | None = None) -> list[Param]:
    """The parameters of one block model (an exciter or the stabiliser of ``sg``
    other than the catalogue's default), as the loader takes them for a unit whose
    data hold that model: flat when no other block of the unit (the genrou machine,
    tgov1) has the name; ``shipped`` from the grid's unit data (``unit_data:``; units with
    this model)."""
    others = {k for c in (*MACHINES.classes(), *GOVERNORS.classes()) for k in c.model_fields}
    shipped: dict[str, dict] = {}
    if grid is not None:
        from zigrid_cli.grid.units import load_unit_params

        for name, up in load_unit_params(grid).items():
            b = getattr(up.sg, block, None) if up.sg is not None else None
            if isinstance(b, cls):
                shipped[name] = {block: b.model_dump(exclude_unset=True)}
    out = []
    for k in cls.model_fields:
        if k == "model":
            continue
        s = field_schema(cls, k)
        sub = [a for a in s.get("anyOf", [s]) if a.get("type") == "object"]
        keys = [((block, k, k2), dict(s2)) for k2, s2 in sub[0]["properties"].items()] if sub else [((block, k), s)]
        for key, sch in keys:
            flat = k not in others
            name = ".".join(key[1:] if flat else key)
            vals = {u: v for u, d in shipped.items() for ok, v in [_get(d, key)] if ok}
            out.append(Param(name=name, block=block, key=key, flat=flat, unit=str(sch.get("unit", "")), range=range_text(sch),
                             default=sch.get("default", _NO_DEFAULT), description=sch.get("description", ""), schema=sch,
                             shipped=vals))
    return out


# ---------------------------------------------------------------------------
# JSON Schema of ``params``


def _block_schema(cls: type[BaseModel], description: str) -> dict:
    return {"type": "object", "description": description,
            "properties": {k: field_schema(cls, k) for k in cls.model_fields}, "additionalProperties": False}


def _with_block(s: dict, block: str) -> dict:
    s = dict(s)
    s["description"] = f"{s.get('description', '')} [{block}]".strip()
    s["block"] = block
    return s


def params_schema(kind: str, variant: str | None = None) -> dict:
    """The JSON Schema of ``units.<name>.params`` for a kind and control (ibr); for
    ``sg`` the union of the machine models' fields (the model is the unit data's)."""
    _check_kind(kind)
    props: dict[str, dict] = {}
    if kind == "ibr":
        variant = variant or DEFAULT_VARIANT[kind]
        _check_variant(kind, variant)
        for k in _ibr_top():
            props[k] = _with_block(field_schema(IbrParams, k), "unit")
        blocks = dict(_blocks(kind, variant))
        for b in IBR_BLOCKS:
            props[b] = _block_schema(blocks[b], IbrParams.model_fields[b].description or b)
        for k, b in _flat_names(kind, variant).items():
            if b != "unit":
                props[k] = _with_block(field_schema(blocks[b], k), b)
        title = f"params of an inverter unit with control {variant}"
    else:
        machines = {m.model_fields["model"].default: m for m in MACHINES.classes()}
        mprops: dict[str, dict] = {}
        for mname, cls in machines.items():
            for k in cls.model_fields:
                s = field_schema(cls, k)
                if k == "model":
                    s = {**s, "enum": list(machines)}
                    s.pop("const", None)
                    s["description"] = "machine model: the unit data's (a scenario cannot change it)"
                mprops.setdefault(k, s)
        for k, s in mprops.items():
            only = [m for m, cls in machines.items() if k in cls.model_fields]
            if len(only) < len(machines):
                mprops[k] = {**s, "description": f"{s.get('description', '')} ({', '.join(only)} only)".strip()}
        props["machine"] = {"type": "object", "description": SgParams.model_fields["machine"].description,
                            "properties": mprops, "additionalProperties": False}
        for b, classes in (("exciter", (Ieeet1Params, *[c for c in EXCITERS.classes() if c is not Ieeet1Params])),
                           ("governor", GOVERNORS.classes()), ("stabilizer", STABILIZERS.classes()),
                           ("compensator", COMPENSATORS.classes())):
            # the first model's fields give the flat names (IEEET1: the shipped 9-bus exciter)
            props[b] = {"anyOf": [_block_schema(c, SgParams.model_fields[b].description) for c in classes] + [{"type": "null"}],
                        "description": SgParams.model_fields[b].description}
        owners: dict[str, list[str]] = {}
        for b in SG_BLOCKS:
            keys = mprops if b == "machine" else (props[b]["anyOf"][0]["properties"])
            for k in keys:
                owners.setdefault(k, []).append(b)
        for k, bs in owners.items():
            if len(bs) == 1:
                src = mprops[k] if bs[0] == "machine" else props[bs[0]]["anyOf"][0]["properties"][k]
                props[k] = _with_block(src, bs[0])
        title = "params of a synchronous unit"
    return {"type": "object", "title": title,
            "description": f"{title}: overrides of its data in configs/units/ (zigrid params {kind}"
                           f"{' ' + variant if kind == 'ibr' else ''})",
            "properties": props, "additionalProperties": False}


def scenario_schema() -> dict:
    """The scenario file's JSON Schema with typed ``units.<name>.params``: one
    ``if``/``then`` per kind and control (editors complete and check the
    parameters of the unit's kind; the loader's own checks are unchanged)."""
    from zigrid_cli.schema.scenario import Scenario

    s = Scenario.model_json_schema()
    defs = s["$defs"]
    defs["params_sg"] = params_schema("sg")
    conds = [{"if": {"properties": {"kind": {"const": "sg"}}, "required": ["kind"]},
              "then": {"properties": {"params": {"$ref": "#/$defs/params_sg"}}}}]
    for c in CONTROLS:
        defs[f"params_ibr_{c}"] = params_schema("ibr", c)
        if c == DEFAULT_VARIANT["ibr"]:  # also when control: is left out
            cond = {"properties": {"kind": {"const": "ibr"}, "control": {"enum": [c, None]}}, "required": ["kind"]}
        else:
            cond = {"properties": {"kind": {"const": "ibr"}, "control": {"const": c}}, "required": ["kind", "control"]}
        conds.append({"if": cond, "then": {"properties": {"params": {"$ref": f"#/$defs/params_ibr_{c}"}}}})
    uc = defs["UnitChoice"]
    uc["allOf"] = conds
    # the loader refuses any other control: say so to the editor too
    uc["properties"]["control"]["anyOf"] = [{"enum": list(CONTROLS), "type": "string"}, {"type": "null"}]
    return s


# ---------------------------------------------------------------------------
# Rendering (zigrid params, docs/parameters.md)

COLUMNS = ("parameter", "block", "unit", "range", "default", "description")


def rows(params: list[Param]) -> list[list[str]]:
    return [[p.name, p.block, p.unit, p.range, p.default_text(), p.description] for p in params]


def render(head: list[str] | tuple[str, ...], body: list[list[str]], fmt: str) -> str:
    """``table`` (aligned columns, the last one unpadded) or ``markdown``."""
    if fmt == "markdown":
        esc = lambda c: c.replace("|", "\\|")  # noqa: E731
        return "\n".join(["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
                         + ["| " + " | ".join(esc(c) for c in r) + " |" for r in body])
    width = [max([len(h), *(len(r[j]) for r in body)]) for j, h in enumerate(head)]
    line = lambda r: "  ".join(c.ljust(w) for c, w in zip(r, width)).rstrip()  # noqa: E731
    return "\n".join([line(list(head))] + [line(r) for r in body])
