"""The result files and the YAML readers: libyaml where PyYAML has it, the same
output as PyYAML's own Python code; Parquet files that give back every value."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest
import yaml

from zigrid_cli.io import results as R
from zigrid_cli.io import yaml_loader as Y

ROOT = Path(__file__).resolve().parents[2]
LIBYAML = pytest.mark.skipif(not getattr(yaml, "__with_libyaml__", False), reason="PyYAML built without libyaml")


def _repo_yaml() -> list[Path]:
    return sorted(p for d in ("configs", "scenarios") for p in (ROOT / d).rglob("*.yaml"))


def _python_load(path: Path):
    root = yaml.compose(path.read_text(encoding="utf-8"), Loader=yaml.SafeLoader)
    lines: dict = {}
    return Y._walk(root, (), lines, set()), lines


@LIBYAML
def test_libyaml_reads_every_shipped_file_as_the_python_parser_does():
    files = _repo_yaml()
    assert len(files) > 50
    for path in files:
        data, lines = Y.load_yaml(path)
        want, want_lines = _python_load(path)
        assert data == want, path
        # every key path's line, which the error messages name
        assert {k: lines.line_of(k) for k in want_lines} == want_lines, path


def test_a_tab_is_refused_as_the_python_parser_refuses_it(tmp_path):
    """libyaml reads ``a:<tab>1`` and a tab before a comment, which the Python parser
    refuses: a file must load, or not, whichever parser PyYAML has."""
    from zigrid_cli.errors import InputError

    for text in ("name: x\nt_end:\t1\n", "name: x  \t# a comment\n", "xs: [1,\t2]\n"):
        bad = tmp_path / "tab.yaml"
        bad.write_text(text)
        try:
            want = _python_load(bad)[0]
        except yaml.YAMLError:
            with pytest.raises(InputError, match="YAML syntax error"):
                Y.load_yaml(bad)
        else:
            assert Y.load_yaml(bad)[0] == want


def test_a_syntax_error_is_worded_by_the_python_parser(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: x\nunits: {G1: {kind: sg}\nevents: []\n")
    with pytest.raises(yaml.YAMLError) as py:
        yaml.compose(bad.read_text(), Loader=yaml.SafeLoader)
    with pytest.raises(Exception) as ours:
        Y.load_yaml(bad)
    assert ours.value.message == f"YAML syntax error: {py.value.problem}"
    assert ours.value.line == py.value.problem_mark.line + 1


@LIBYAML
def test_libyaml_writes_the_resolved_scenarios_as_the_python_emitter_does():
    from zigrid_cli.errors import ZigridError
    from zigrid_cli.schema.load import load_scenario

    n = 0
    for path in _repo_yaml():
        if "scenarios" not in path.parts:
            continue
        try:
            doc = load_scenario(path).resolved_dict()
        except ZigridError:  # a sweep file, a baseline's companion: not a scenario
            continue
        assert R.yaml_text(doc) == yaml.safe_dump(doc, sort_keys=False, default_flow_style=None), path
        n += 1
    assert n > 30


def test_text_beyond_ascii_is_written_as_the_python_emitter_writes_it():
    """The two emitters fold long escaped strings differently: such text goes to the
    Python one (a file must not depend on which PyYAML has)."""
    doc = {"name": "x", "description": "Three-machine test \u2014 a load step of 10 % at bus 5, then the governor's "
                                        "response, damped by the PSS of G2 and G3 (Zf = 0.01 \u03a9).",
           "units": {"G1": {"kind": "sg"}}, "t": [1.0, 2.5]}
    assert R.yaml_text(doc) == yaml.safe_dump(doc, sort_keys=False, default_flow_style=None)
    assert yaml.safe_load(R.yaml_text(doc)) == doc


def test_parquet_gives_back_every_value_and_codes_only_the_non_float_columns(tmp_path):
    rng = np.random.default_rng(7)
    cols = {"time_s": np.arange(5000) * 1e-3, "x": rng.standard_normal(5000),
            "edge": np.array([np.nan, np.inf, -np.inf, -0.0, 5e-324] * 1000),
            "flag": np.arange(5000) % 3 == 0, "name": np.array(["a", "bb", "a", "c", "bb"] * 1000, dtype=object)}
    path = tmp_path / "t.parquet"
    R.write_parquet(path, cols, {"zigrid.test": "1"})
    back, meta = R.read_parquet(path)
    assert meta == {"zigrid.test": "1"}
    for k in ("time_s", "x", "edge"):  # bit for bit, NaN, infinities and the sign of zero included
        assert back[k].view(np.uint64).tolist() == cols[k].view(np.uint64).tolist(), k
    assert back["flag"].tolist() == cols["flag"].tolist() and back["name"].tolist() == cols["name"].tolist()
    rg = pq.ParquetFile(path).metadata.row_group(0)
    enc = {rg.column(i).path_in_schema: rg.column(i).encodings for i in range(rg.num_columns)}
    assert all("RLE_DICTIONARY" not in enc[k] and "PLAIN_DICTIONARY" not in enc[k] for k in ("time_s", "x", "edge"))
    assert any("DICTIONARY" in e for e in enc["name"])
    assert R.parquet_bytes(cols, {"zigrid.test": "1"}) == path.read_bytes()
