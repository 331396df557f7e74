"""``scenario.resolved.yaml`` reproduces its run: ``zigrid run`` on it uses the grid
and unit data it recorded (not today's configs/), gives the same time series bit for
bit and the same scenario hash, and says so when the recorded data were edited."""

from __future__ import annotations

import pyarrow.parquet as pq
import yaml

from tests.scenario_helpers import write, zigrid

DOC = {
    "name": "rerun",
    "grid": "ieee9",
    "units": {"G1": {"kind": "ibr", "control": "dynamic_vsg", "params": {"inner": "cascaded"}},
              "G2": {"kind": "sg"}, "G3": {"kind": "sg", "params": {"machine": {"h_s": 4.0}}}},
    "lines": {"5-7": {"model": "bergeron"}},
    "events": [{"type": "load_step", "bus": 5, "at": 0.2, "p_mw": 20, "q_mvar": 0.0}],
    "simulation": {"t_end": 0.5, "dt": 50e-6, "output_rate_hz": 1000},
}


def _table(folder):
    return pq.read_table(folder / "timeseries.parquet")


def test_resolved_file_reruns_bit_for_bit(tmp_path):
    first = tmp_path / "first"
    r = zigrid("run", write(tmp_path, DOC), "--out", first, "-q", "--no-plots")
    assert r.returncode == 0, r.stderr
    resolved = first / "scenario.resolved.yaml"
    again = tmp_path / "again"
    r = zigrid("run", resolved, "--out", again, "-q", "--no-plots")
    assert r.returncode == 0, r.stderr
    assert "warning" not in r.stderr
    assert _table(again).equals(_table(first))
    a, b = (yaml.safe_load((d / "scenario.resolved.yaml").read_text()) for d in (first, again))
    assert a["hash"] == b["hash"]

    # the recorded data are what runs: an edited inertia changes the run and is said
    doc = yaml.safe_load(resolved.read_text())
    doc["unit_parameters"]["G2"]["sg"]["machine"]["h_s"] *= 2
    edited = tmp_path / "edited.yaml"
    edited.write_text(yaml.safe_dump(doc, sort_keys=False))
    r = zigrid("run", edited, "--out", tmp_path / "edited", "-q", "--no-plots")
    assert r.returncode == 0, r.stderr
    assert "hash changed" in r.stderr
    assert not _table(tmp_path / "edited").equals(_table(first))


def test_resolved_file_without_its_data_is_refused(tmp_path):
    r = zigrid("run", write(tmp_path, {**DOC, "zigrid_version": "0.1.0"}), "--out", tmp_path / "o", "-q")
    assert r.returncode == 2
    assert "grid_data" in r.stderr
