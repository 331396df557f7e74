"""The parameter catalogue (``zigrid params``) and the typed ``params`` of ``zigrid schema``,
checked against what they describe: the scenario loader's behaviour (which names it
accepts, which values it refuses, what a unit resolves to) and the shipped unit
data read as plain YAML. No simulation runs.
"""

from __future__ import annotations

import copy
import json
import sys
from typing import Any

import pytest
import yaml
from pydantic import BaseModel

from zigrid_cli import cli
from zigrid_cli.configs import configs_dir
from zigrid_cli.errors import InputError
from zigrid_cli.grid.units import UnitParams
from zigrid_cli.inverters.controls import CONTROLS, NEEDS_DC_CAPACITOR
from zigrid_cli.io.yaml_loader import LineMap
from zigrid_cli.machines import MACHINES
from zigrid_cli.schema.load import load_scenario

UNITS = {"pu", "s", "1/s", "Hz", "MW", "Mvar", "MVA", "rad", "-", "pu/pu", "rad/pu", "1/pu", "s^2", "deg", "pu/s"}
SCENARIO = {"name": "p", "grid": "ieee9", "units": {"G1": {"kind": "sg"}, "G2": {"kind": "sg"}, "G3": {"kind": "sg"}},
            "simulation": {"t_end": 1.0}}


def run_cli(capsys, monkeypatch, *args: str) -> tuple[int, str, str]:
    monkeypatch.setattr(sys, "argv", ["zigrid", *args])
    with pytest.raises(SystemExit) as exc:
        cli.main()
    out = capsys.readouterr()
    return exc.value.code, out.out, out.err


def cli_json(capsys, monkeypatch, *args: str) -> Any:
    code, out, err = run_cli(capsys, monkeypatch, *args, "--format", "json")
    assert code == 0, err
    return json.loads(out)


def with_unit(unit: dict, name: str = "G1") -> dict:
    doc = copy.deepcopy(SCENARIO)
    doc["units"][name] = unit
    return doc


def load(doc: dict):
    return load_scenario("p.yaml", data=doc, lines=LineMap({}))


# --- every parameter model carries its metadata --------------------------------------


def _models() -> list[type[BaseModel]]:
    """Every pydantic model reachable from a unit's parameter set (walked from the models' annotations)."""
    seen: list[type[BaseModel]] = []

    def visit(tp: Any) -> None:
        if isinstance(tp, type) and issubclass(tp, BaseModel):
            if tp in seen:
                return
            seen.append(tp)
            for f in tp.model_fields.values():
                visit(f.annotation)
        for arg in getattr(tp, "__args__", ()) or ():
            visit(arg)

    for root in (UnitParams, *CONTROLS.values(), *MACHINES.classes()):
        visit(root)
    return seen


def test_every_field_has_description_and_unit():
    models = _models()
    names = {m.__name__ for m in models}
    # the walk reaches every block (a block left out would go unchecked)
    assert {"IbrParams", "FilterParams", "CascadedParams", "ConverterParams", "DcLinkParams", "DynamicVsgParams",
            "VsmParams", "DroopParams", "SgParams", "GenrouParams", "TwoAxisParams", "Ieeet1Params", "Saturation",
            "Tgov1Params", "SourceParams", "Exdc2Params", "Ieeex1Params", "SexsParams", "Exst1Params", "Esst3aParams",
            "IeeestParams", "QuadSaturation"} <= names, names
    for m in models:
        for k, f in m.model_fields.items():
            assert f.description, f"{m.__name__}.{k}: no description"
            sub = isinstance(f.annotation, type) and issubclass(f.annotation, BaseModel)
            if m.__name__ in ("UnitParams", "IbrParams", "SgParams") and (sub or k in ("control", "machine", "exciter", "stabilizer", "governor", "compensator", "source", "sg", "ibr")):
                continue  # a block: its fields carry the units
            unit = (f.json_schema_extra or {}).get("unit") if isinstance(f.json_schema_extra, dict) else None
            assert unit in UNITS, f"{m.__name__}.{k}: unit {unit!r}"


# --- zigrid params: listings and errors ----------------------------------------------


def test_params_lists_kinds_and_variants(capsys, monkeypatch):
    kinds = cli_json(capsys, monkeypatch, "params")
    assert set(kinds) == {"sg", "ibr"}
    assert kinds["ibr"]["variants"] == list(CONTROLS)
    assert kinds["sg"]["variants"] == [m.model_fields["model"].default for m in MACHINES.classes()]
    code, out, _ = run_cli(capsys, monkeypatch, "params", "ibr")
    assert code == 0 and all(c in out for c in CONTROLS), out


@pytest.mark.parametrize("args,words", [
    (["wind"], "unknown kind 'wind' (one of sg, ibr)"),
    (["ibr", "magic"], "unknown control 'magic' for kind ibr (one of dynamic_vsg, vsm, droop, matching, dvoc, grid_following)"),
    (["sg", "dynamic_vsg"], "unknown machine model 'dynamic_vsg' for kind sg (one of genrou, two_axis, gensal)"),
    (["ibr", "vsm", "--format", "xml"], "unknown format 'xml'"),
])
def test_params_bad_input_is_one_line_exit_2(capsys, monkeypatch, args, words):
    code, out, err = run_cli(capsys, monkeypatch, "params", *args)
    assert code == 2 and out == "", (code, out, err)
    assert len(err.strip().splitlines()) == 1 and words in err, err


@pytest.mark.parametrize("fmt", ["table", "markdown"])
def test_params_table_has_every_parameter(capsys, monkeypatch, fmt):
    names = [p["name"] for p in cli_json(capsys, monkeypatch, "params", "ibr", "dynamic_vsg")["parameters"]]
    code, out, _ = run_cli(capsys, monkeypatch, "params", "ibr", "dynamic_vsg", "--format", fmt)
    assert code == 0
    head = out.splitlines()[0]
    for col in ("parameter", "block", "unit", "range", "default", "description"):
        assert col in head, head
    first = [ln.strip("| ").split()[0] for ln in out.splitlines()[1:] if ln.strip() and not ln.startswith(("|---", "units."))]
    assert [n for n in first if n in names] == names


# --- defaults: the values a unit really gets --------------------------------------------


def _at(d: Any, key: list[str]) -> Any:
    for k in key:
        d = d[k]
    return d


@pytest.mark.parametrize("control", list(CONTROLS))
def test_ibr_defaults_are_what_the_loader_resolves(capsys, monkeypatch, control):
    cat = cli_json(capsys, monkeypatch, "params", "ibr", control)["parameters"]
    doc = copy.deepcopy(SCENARIO)
    # a grid-following law on G1 and G2 only: alone, it has nothing to follow (refused)
    units = ("G1", "G2", "G3") if CONTROLS[control].GRID_FORMING else ("G1", "G2")
    doc["units"] = {u: {"kind": "ibr", "control": control} for u in units}
    cap = control in NEEDS_DC_CAPACITOR  # matching refuses the default ideal DC link
    if cap:
        for u in doc["units"].values():
            u["params"] = {"dc_link": {"kind": "capacitor"}}
    rs = load(doc)
    for p in cat:
        for u in units:
            got = _at(rs.params[u].ibr.model_dump(), p["key"])
            if cap and p["key"] == ["dc_link", "kind"]:
                assert got == "capacitor"
                continue
            if p["key"] == ["converter", "model"]:
                assert got == rs.scenario.simulation.inverter_model  # unset: the scenario's model, filled in
                continue
            want = p["shipped"][u] if u in p["shipped"] else p["default"]
            assert got == want, (control, p["name"], u, got, want)


def test_sg_defaults_are_the_shipped_yaml(capsys, monkeypatch):
    raw = yaml.safe_load((configs_dir() / "units" / "ieee9.yaml").read_text())
    for p in cli_json(capsys, monkeypatch, "params", "sg", "genrou")["parameters"]:
        for u in ("G1", "G2", "G3"):
            try:
                want = _at(raw[u]["sg"], p["key"])
            except KeyError:  # not in the file: the model's default, or in an optional block the file leaves out
                assert u not in p["shipped"], p
                try:
                    _at(raw[u]["sg"], p["key"][:-1])
                except KeyError:
                    continue
                assert not p["required"], p
                continue
            assert p["shipped"][u] == want, (p["name"], u)


def test_ranges_are_what_the_loader_enforces(capsys, monkeypatch):
    """Each bound the catalogue states: a value just beyond it is refused by the loader."""
    from zigrid_cli.schema.params import params_schema

    schema = params_schema("ibr", "dynamic_vsg")["properties"]
    checked = 0
    for p in cli_json(capsys, monkeypatch, "params", "ibr", "dynamic_vsg")["parameters"]:
        s = schema[p["key"][0]] if len(p["key"]) == 1 else schema[p["key"][0]]["properties"][p["key"][1]]
        bad = []
        if "exclusiveMinimum" in s:
            bad.append(s["exclusiveMinimum"])
        if "minimum" in s:
            bad.append(s["minimum"] - 1.0)
        if "maximum" in s:
            bad.append(s["maximum"] + 1.0)
        for v in bad:
            nested = {p["key"][0]: v} if len(p["key"]) == 1 else {p["key"][0]: {p["key"][1]: v}}
            with pytest.raises(InputError, match="greater than|less than"):
                load(with_unit({"kind": "ibr", "params": nested}))
            checked += 1
        assert (p["range"] == "any") == (not bad and s.get("type") == "number"), p
    assert checked >= 30


# --- zigrid schema: typed params, and the loader's accepted names ----------------------

KEYWORDS = {"type", "properties", "additionalProperties", "required", "items", "anyOf", "allOf", "oneOf", "if",
            "then", "else", "enum", "const", "default", "description", "title", "minimum", "maximum",
            "exclusiveMinimum", "exclusiveMaximum", "minLength", "maxLength", "pattern", "$ref", "$defs",
            "discriminator", "mapping", "propertyName", "examples", "unit", "block", "minItems", "maxItems"}
TYPES = {"object", "array", "string", "number", "integer", "boolean", "null"}


def _check_schema(node: Any, root: dict, where: str) -> None:
    """The structure of a JSON Schema (draft 2020-12) as far as this schema uses it."""
    assert isinstance(node, dict), where
    for k, v in node.items():
        assert k in KEYWORDS, f"{where}: unknown keyword {k}"
        if k == "type":
            assert (v in TYPES) if isinstance(v, str) else set(v) <= TYPES, where
        elif k in ("properties", "$defs"):
            for name, sub in v.items():
                _check_schema(sub, root, f"{where}.{name}")
        elif k in ("anyOf", "allOf", "oneOf"):
            assert isinstance(v, list) and v, where
            for i, sub in enumerate(v):
                _check_schema(sub, root, f"{where}[{i}]")
        elif k in ("if", "then", "else", "items") or (k == "additionalProperties" and isinstance(v, dict)):
            _check_schema(v, root, f"{where}.{k}")
        elif k == "$ref":
            assert v.startswith("#/$defs/") and v.split("/")[-1] in root["$defs"], f"{where}: dangling {v}"
        elif k == "required":
            assert isinstance(v, list) and all(isinstance(x, str) for x in v), where
        elif k == "enum":
            assert isinstance(v, list) and v, where


@pytest.fixture(scope="module")
def schema() -> dict:
    from zigrid_cli.schema.params import scenario_schema

    return scenario_schema()


def test_schema_is_json_schema(schema, capsys, monkeypatch):
    code, out, _ = run_cli(capsys, monkeypatch, "schema")
    assert code == 0 and json.loads(out) == schema  # what the command prints
    _check_schema(schema, schema, "#")
    conds = schema["$defs"]["UnitChoice"]["allOf"]
    targets = {c["then"]["properties"]["params"]["$ref"].split("/")[-1] for c in conds}
    assert targets == {"params_sg", *(f"params_ibr_{c}" for c in CONTROLS)}
    try:
        import jsonschema
    except ImportError:
        return
    jsonschema.Draft202012Validator.check_schema(schema)
    from zigrid_cli.configs import scenarios_dir

    v = jsonschema.Draft202012Validator(schema)
    for p in sorted((scenarios_dir() / "paper").glob("*.yaml")):
        doc = yaml.safe_load(p.read_text())
        if "axes" not in doc:
            assert not list(v.iter_errors(doc)), p
    bad = with_unit({"kind": "ibr", "control": "dynamic_vsg", "params": {"tau_omegaa": 1.0}})
    assert list(v.iter_errors(bad))  # the editor flags the typo too


def _accepted(unit: dict, candidates: set[str], value_of, nest: str | None = None) -> set[str]:
    """The names among ``candidates`` the loader takes in this unit's params (flat, or
    inside the block ``nest``): everything but an unknown or ambiguous parameter."""
    ok = set()
    for name in sorted(candidates):
        params = {name: value_of(name)} if nest is None else {nest: {name: value_of(name)}}
        try:
            load(with_unit({**unit, "params": params}))
        except InputError as exc:
            if "unknown parameter" in exc.message or "ambiguous parameter" in exc.message:
                continue
        ok.add(name)
    return ok


FAKE = {"tau_omegaa", "inertia", "gain", "x"}


@pytest.mark.parametrize("kind,control", [("ibr", "dynamic_vsg"), ("ibr", "droop"), ("sg", None)])
def test_schema_names_are_the_loader_names(schema, kind, control):
    unit = {"kind": kind, **({"control": control} if control else {})}
    resolved = getattr(load(with_unit(unit)).params["G1"], kind).model_dump()  # what the unit starts from
    props = schema["$defs"]["params_sg" if kind == "sg" else f"params_ibr_{control}"]["properties"]

    def value_of(name, block=None):
        src = resolved if block is None else resolved[block]
        if name in src:
            return {} if isinstance(src[name], dict) and block is None else src[name]  # a valid value
        for b in resolved.values():
            if isinstance(b, dict) and name in b:
                return b[name]
        return 1.0

    # the candidates: every name in the resolved data, every name in the schema, a few typos
    candidates = set(resolved) | {k for b in resolved.values() if isinstance(b, dict) for k in b} | set(props) | FAKE
    assert _accepted(unit, candidates, value_of) == set(props)
    for block, sub in props.items():
        inner = sub.get("properties") or (sub.get("anyOf") or [{}])[0].get("properties")
        if inner is None or not isinstance(resolved.get(block), dict):
            continue
        cands = set(resolved[block]) | set(inner) | FAKE
        assert _accepted(unit, cands, lambda n, b=block: value_of(n, b), nest=block) == set(inner), block


def test_schema_params_carry_type_unit_range_description(schema):
    for name in ("params_sg", *(f"params_ibr_{c}" for c in CONTROLS)):
        for k, s in schema["$defs"][name]["properties"].items():
            leaves = [s] if "properties" not in s and "anyOf" not in s else []
            leaves += list(s.get("properties", {}).values())
            for sub in [x for x in s.get("anyOf", []) if "properties" in x]:
                leaves += list(sub["properties"].values())
            for leaf in leaves:
                assert leaf.get("description") and leaf.get("unit") in UNITS, (name, k, leaf)
                assert any(t in leaf for t in ("type", "enum", "const", "anyOf")), (name, k, leaf)
    tau = schema["$defs"]["params_ibr_dynamic_vsg"]["properties"]["tau_omega"]
    assert tau["type"] == "number" and tau["exclusiveMinimum"] == 0 and tau["unit"] == "s" and tau["default"] == 1.0
