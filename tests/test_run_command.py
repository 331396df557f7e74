"""``zigrid run`` through its real entry point: the output contract of the README,
metrics recomputed here from the Parquet, determinism, and divergence."""

from __future__ import annotations

import copy
import json

import numpy as np
import pyarrow.parquet as pq
import pytest
import yaml

from tests.scenario_helpers import LOADSTEP, write, zigrid


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("run")
    p = write(tmp, LOADSTEP)
    r = zigrid("run", p, "--out", tmp / "out", "-q")
    assert r.returncode == 0, r.stderr
    return tmp / "out"


def test_files(run_dir):
    for f in ("timeseries.parquet", "metrics.json", "scenario.resolved.yaml", "events.log",
              "plots/frequencies.png", "plots/bus_voltages.png", "plots/unit_G1.png"):
        assert (run_dir / f).exists(), f
    assert not list(run_dir.rglob(".*tmp*"))


def test_timeseries_columns_and_metadata(run_dir):
    t = pq.read_table(run_dir / "timeseries.parquet")
    cols = set(t.column_names)
    expect = {"time_s"} | {f"G{i}_{q}" for i in (1, 2, 3) for q in ("freq_hz", "p_mw", "q_mvar", "i_pu")}
    expect |= {f"bus{b}_{q}" for b in range(1, 10) for q in ("v_pu", "v_kv", "freq_hz")}
    assert expect <= cols
    meta = {k.decode(): v.decode() for k, v in t.schema.metadata.items()}
    units = json.loads(meta["zigrid.units"])
    assert units["bus5_v_kv"].startswith("kV") and units["G1_p_mw"] == "MW" and units["time_s"] == "s"
    assert "rating" in units["G1_i_pu"]
    assert yaml.safe_load(meta["zigrid.scenario"])["name"] == "t-loadstep"
    d = t.to_pydict()
    time = np.array(d["time_s"])
    assert np.allclose(np.diff(time), 1e-3)  # 1 kHz output
    # plausible values: powers add up to the load, voltages near nominal, kV = pu x base
    p0 = sum(d[f"G{i}_p_mw"][0] for i in (1, 2, 3))
    assert abs(p0 - 319.64) < 0.1
    assert abs(d["bus5_v_kv"][0] - 230 * d["bus5_v_pu"][0]) < 1e-9
    assert 0.99 < d["bus5_v_pu"][0] < 1.0
    assert all(abs(x - 60) < 1e-3 for x in d["bus8_freq_hz"][:400])  # before the step: the PLL is locked


def test_metrics_match_the_parquet(run_dir):
    m = json.loads((run_dir / "metrics.json").read_text())
    d = pq.read_table(run_dir / "timeseries.parquet").to_pydict()
    t = np.array(d["time_s"])
    H = {"G1": 23.64, "G2": 6.40, "G3": 3.01}
    f_sys = sum(H[u] * np.array(d[f"{u}_freq_hz"]) for u in H) / sum(H.values())
    s = m["system"]
    # the field's definitions, computed here from the Parquet: a trailing 100 ms mean
    # (100 samples at 1 kHz), nadir and zenith after the load step at 0.5 s, RoCoF as
    # the largest change of that mean over 500 ms
    n = 100
    fs = np.array([f_sys[max(0, k - n + 1): k + 1].mean() for k in range(f_sys.size)])
    after = t >= 0.5
    assert s["freq_nadir_hz"] == pytest.approx(fs[after].min(), abs=1e-9)
    assert s["t_nadir_s"] == pytest.approx(t[after][np.argmin(fs[after])], abs=1e-9)
    assert s["freq_zenith_hz"] == pytest.approx(fs[after].max(), abs=1e-9)
    assert s["freq_min_instant_hz"] == pytest.approx(f_sys.min(), abs=1e-9)
    assert s["freq_final_hz"] == pytest.approx(f_sys[t >= t[-1] - 0.5].mean(), abs=1e-9)
    lag = 500
    slope = np.abs(fs[lag:] - fs[:-lag]) / 0.5
    assert s["rocof_max_hz_s"] == pytest.approx(slope[t[lag:] >= 0.5].max(), rel=1e-9)
    assert s["rocof_max_instant_hz_s"] == pytest.approx(np.max(np.abs(f_sys[100:] - f_sys[:-100])) / 0.1, rel=1e-9)
    assert m["definitions"]["nadir_window_s"] == 0.1 and m["definitions"]["rocof_window_s"] == 0.5
    g2 = np.array(d["G2_p_mw"])
    assert m["units"]["G2"]["p_peak_mw"] == pytest.approx(g2[np.argmax(np.abs(g2))], abs=1e-9)
    v5 = np.array(d["bus5_v_pu"])
    assert m["buses"]["5"]["v_min_pu"] == pytest.approx(v5.min(), abs=1e-12)
    assert m["status"] == "completed" and m["survived"] is True
    # the load step really happened, and is logged with its exact time
    assert s["freq_nadir_hz"] < 59.7
    log = (run_dir / "events.log").read_text()
    assert "0.500000000\tLOAD step0: closed" in log


def test_resolved_scenario_reproduces(run_dir, tmp_path):
    """scenario.resolved.yaml is itself a valid scenario giving the same hash."""
    res = yaml.safe_load((run_dir / "scenario.resolved.yaml").read_text())
    assert res["zigrid_version"] and res["hash"].startswith("sha256:")
    assert res["unit_parameters"]["G1"]["sg"]["machine"]["h_s"] == 23.64
    doc = {k: res[k] for k in ("name", "grid", "units", "events", "simulation")}
    p = write(tmp_path, doc)
    r = zigrid("validate", p)
    assert r.returncode == 0, r.stderr


def test_same_input_same_output(run_dir, tmp_path):
    p = write(tmp_path, LOADSTEP)
    r = zigrid("run", p, "--out", tmp_path / "again", "-q", "--no-plots")
    assert r.returncode == 0
    a = pq.read_table(run_dir / "timeseries.parquet")
    b = pq.read_table(tmp_path / "again" / "timeseries.parquet")
    assert a.equals(b)
    assert a.schema.metadata == b.schema.metadata


def test_figures_after_the_run_and_later(tmp_path):
    """``zigrid run`` draws a figure per unit (SG units first, then inverters, as the
    frequency figure lists them), the frequencies and the bus voltages; ``--no-plots``
    none; ``zigrid plot RUN`` then draws the same bytes as the run did."""
    doc = copy.deepcopy(LOADSTEP)
    doc["units"]["G1"] = {"kind": "ibr"}  # an inverter first in the grid, last in the figures
    doc["simulation"]["t_end"] = 0.7
    p = write(tmp_path, doc)
    r = zigrid("run", p, "--out", tmp_path / "with", "-q")
    assert r.returncode == 0, r.stderr
    names = ["bus_voltages.png", "frequencies.png", "unit_G1.png", "unit_G2.png", "unit_G3.png"]
    assert sorted(f.name for f in (tmp_path / "with" / "plots").iterdir()) == names
    r = zigrid("run", p, "--out", tmp_path / "later", "-q", "--no-plots")
    assert r.returncode == 0, r.stderr
    assert not (tmp_path / "later" / "plots").exists()
    r = zigrid("plot", tmp_path / "later")
    assert r.returncode == 0, r.stderr
    order = ["frequencies.png", "unit_G2.png", "unit_G3.png", "unit_G1.png", "bus_voltages.png"]
    assert r.stdout.split() == [str(tmp_path / "later" / "plots" / n) for n in order]
    for n in names:
        assert (tmp_path / "later" / "plots" / n).read_bytes() == (tmp_path / "with" / "plots" / n).read_bytes(), n


def test_t_end_shorter_than_events_warns(tmp_path):
    p = write(tmp_path, LOADSTEP)
    r = zigrid("run", p, "--out", tmp_path / "short", "--t-end", "0.3", "-q", "--no-plots")
    assert r.returncode == 0
    assert r.stderr.count("warning") == 3 and "events[0] (load_step at 0.5 s) is after t_end" in r.stderr


def test_divergence_keeps_the_partial_result(tmp_path):
    """A unit whose voltage transducer is far too fast for the step (T_R = 0.4 ms at
    1 ms: h lambda = -2.5, outside the unit integrator's stability region, |h lambda|
    <= 2, machines/kernel.py): the run blows up within its first steps, keeps its
    rows, says so, exits 1."""
    doc = copy.deepcopy(LOADSTEP)
    doc["name"] = "t-diverge"
    doc["units"]["G2"]["params"] = {"tr_s": 4e-4}
    doc["simulation"] = {"t_end": 2.0, "dt": 1e-3, "output_rate_hz": 1000}
    p = write(tmp_path, doc)
    r = zigrid("run", p, "--out", tmp_path / "div", "-q", "--no-plots")
    m = json.loads((tmp_path / "div" / "metrics.json").read_text())
    assert m["status"] == "diverged"
    assert r.returncode == 1
    assert m["survived"] is False and "diverged" in m["reason"]
    t = pq.read_table(tmp_path / "div" / "timeseries.parquet").column("time_s").to_numpy()
    assert t.size > 2 and 0.0 < t[-1] < 1.0


def test_waveforms_when_asked(tmp_path):
    doc = copy.deepcopy(LOADSTEP)
    doc["name"] = "t-wave"
    doc["simulation"] = {"t_end": 0.05, "dt": 50e-6, "output_rate_hz": 1000, "waveforms": True}
    doc["events"] = []
    p = write(tmp_path, doc)
    r = zigrid("run", p, "--out", tmp_path / "w", "-q", "--no-plots")
    assert r.returncode == 0, r.stderr
    w = pq.read_table(tmp_path / "w" / "waveforms.parquet").to_pydict()
    t = np.array(w["time_s"])
    assert np.allclose(np.diff(t), 50e-6)  # every step
    va = np.array(w["bus5_va_kv"])
    # phase-to-ground peak = sqrt(2/3) x 230 kV x |V5| (0.9956 pu in the power flow)
    assert abs(np.max(np.abs(va)) - np.sqrt(2 / 3) * 230 * 0.99563) < 0.01
    ia = np.array(w["G1_ia_ka"])
    # G1: 71.6 MW + j27.0 Mvar at 16.5 kV * 1.04: |I| = 2.68 kA RMS, 3.79 kA peak
    i_rms = abs(complex(71.641, -27.046)) / (np.sqrt(3) * 16.5 * 1.04)
    assert abs(np.max(np.abs(ia)) - np.sqrt(2) * i_rms) < 0.01 * np.sqrt(2) * i_rms
    # and the decimated time series is still there
    assert (tmp_path / "w" / "timeseries.parquet").exists()


def test_islands_get_their_own_metrics(tmp_path):
    doc = copy.deepcopy(LOADSTEP)
    doc["name"] = "t-island"
    doc["events"] = [{"type": "line_open", "line": "5-7", "at": 0.5}, {"type": "line_open", "line": "6-9", "at": 0.5}]
    doc["simulation"]["t_end"] = 3.0
    p = write(tmp_path, doc)
    r = zigrid("run", p, "--out", tmp_path / "isl", "-q", "--no-plots")
    assert r.returncode == 0, r.stderr
    m = json.loads((tmp_path / "isl" / "metrics.json").read_text())
    isl = {tuple(x["units"]): x for x in m["islands"]}
    assert set(isl) == {("G1",), ("G2", "G3")}
    # G1 alone with buses 5 and 6 sinks; the other island rises; each island's nadir
    # is its own, not the mixture the system figure is
    assert isl[("G1",)]["freq_nadir_hz"] == pytest.approx(m["units"]["G1"]["freq_nadir_hz"], abs=1e-9)
    assert isl[("G2", "G3")]["freq_zenith_hz"] > 60.5 and isl[("G1",)]["freq_nadir_hz"] < 59.5
    # the system figures are the worst island's, named; the run line is per island
    assert m["system"]["freq_nadir_hz"] == isl[("G1",)]["freq_nadir_hz"]
    assert m["system"]["island_of_freq_nadir_hz"] == "G1"
    assert m["system"]["freq_zenith_hz"] == isl[("G2", "G3")]["freq_zenith_hz"]
    assert "island of G1: nadir" in r.stdout and "island of G2, G3: nadir" in r.stdout
    d = pq.read_table(tmp_path / "isl" / "timeseries.parquet").to_pydict()
    k1 = next(x["island"] for x in m["islands"] if x["units"] == ["G1"])
    assert np.allclose(d[f"island{k1}_freq_hz"], d["G1_freq_hz"])  # an island of one is its unit
