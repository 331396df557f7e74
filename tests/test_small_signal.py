"""``zigrid modes`` through the real CLI, and the Python API behind it
(zigrid_cli/small_signal.py): files, one-line errors, agreement of the two."""

from __future__ import annotations

import copy
import json

import pyarrow.parquet as pq
import pytest

from tests.scenario_helpers import LOADSTEP, write, zigrid
from zigrid_cli import small_signal
from zigrid_cli.schema.load import load_scenario


def test_modes_command_writes_its_files(tmp_path):
    out = tmp_path / "m"
    r = zigrid("modes", "paper/3ibr-loadstep", "--out", out, "--fmax", "5", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert "states, 3 cycle(s) of 1000 steps" in r.stdout
    doc = json.loads((out / "modes.json").read_text())
    table = pq.read_table(out / "modes.parquet")
    assert table.num_rows == len(doc["modes"]) > 0
    assert set(table.column_names) >= {"freq_hz", "damping_ratio", "sigma_per_s", "kind", "top_unit", "top_state"}
    assert all(m["freq_hz"] <= 5.0 for m in doc["modes"])
    assert (out / "plots" / "modes.png").stat().st_size > 0 and (out / "plots" / "participation.png").exists()
    # the file's modes are the API's, to the last digit
    ms = small_signal.modes(load_scenario(small_signal_path("paper/3ibr-loadstep")), fmax=5.0)
    assert [m["freq_hz"] for m in doc["modes"]] == [float(f) for f in ms.freq_hz]
    assert [m["damping_ratio"] for m in doc["modes"]] == [float(z) for z in ms.damping_ratio]
    frame = table.to_pandas()
    assert frame["damping_ratio"].is_monotonic_increasing


def small_signal_path(name):
    from zigrid_cli.configs import scenario_path

    return scenario_path(name)


def test_at_a_time_that_is_not_steady_is_refused(tmp_path):
    p = write(tmp_path, LOADSTEP)
    r = zigrid("modes", p, "--at", "0.6", "--out", tmp_path / "m", cwd=tmp_path)
    assert r.returncode == 2
    line = r.stderr.strip().splitlines()[-1]
    assert "--at" in line and "not in steady state at t = 0.6 s" in line
    assert not (tmp_path / "m" / "modes.json").exists()


def test_at_past_the_end_is_refused(tmp_path):
    p = write(tmp_path, LOADSTEP)
    r = zigrid("modes", p, "--at", "100", "--out", tmp_path / "m", cwd=tmp_path)
    assert r.returncode == 2 and "past the scenario's end" in r.stderr


def test_bergeron_lines_are_refused(tmp_path):
    doc = copy.deepcopy(LOADSTEP)
    doc["lines"] = {"5-7": {"model": "bergeron"}}
    r = zigrid("modes", write(tmp_path, doc), "--out", tmp_path / "m", cwd=tmp_path)
    assert r.returncode == 2 and "Bergeron lines are not linearised yet" in r.stderr


def test_at_a_steady_time_after_an_event(tmp_path):
    """A 50 ms bus fault, cleared by itself (no breaker): the grid returns to its
    operating point, at 60 Hz, and at 30 s it is periodic again. Its modes there are
    those of the power-flow start (the same equations about the same orbit)."""
    doc = copy.deepcopy(LOADSTEP)
    doc["events"] = [{"type": "fault", "bus": 5, "at": 0.5, "duration": 0.05}]
    doc["simulation"]["t_end"] = 30.0
    rs = load_scenario(write(tmp_path, doc))
    before = small_signal.modes(rs, fmax=3.0)
    after = small_signal.modes(rs, at=30.0, fmax=3.0)
    assert after.mono.t0_s == pytest.approx(30.0)
    for ms in (before, after):
        assert ms.mono.residual < 1e-4
    # the electromechanical and control modes (a strongly damped real pair can land on
    # either side of f = 0 in the differences' noise)
    pick = lambda ms: sorted(ms.exponent[[k for k in range(len(ms))  # noqa: E731
                                          if ms.kind(k) == "oscillatory" and ms.sigma[k] > -20]], key=lambda z: z.imag)
    a, b = pick(before), pick(after)
    assert len(a) == len(b)
    for x, y in zip(a, b):
        assert abs(x - y) < 1e-3 * abs(x), (x, y)


def test_package_api_takes_a_dict_and_writes_on_request(tmp_path):
    import zigrid_cli as zg

    doc = copy.deepcopy(LOADSTEP)
    ms = zg.modes(doc, fmax=3.0)
    frame = ms.frame()
    assert list(frame["freq_hz"]) == list(ms.freq_hz)
    assert frame.iloc[-1]["kind"] == "zero"  # the free angle of a grid of machines, listed last
    assert frame.iloc[0]["freq_hz"] == pytest.approx(1.347, abs=1e-3)  # its least damped mode
    assert not list(tmp_path.iterdir())
    zg.modes(doc, fmax=3.0, out=tmp_path / "m")
    assert sorted(p.name for p in (tmp_path / "m").iterdir()) == ["modes.json", "modes.parquet"]


def test_scan_command_writes_its_files(tmp_path):
    out = tmp_path / "s"
    r = zigrid("scan", "paper/3ibr-loadstep", "--bus", "3", "--unit", "G3", "--points", "6", "--out", out, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert "return ratio Z_grid Y_G3: nearest to -1 at" in r.stdout
    table = pq.read_table(out / "scan.parquet")
    assert table.num_rows == 6
    assert {"freq_hz", "z_bus_dd_re", "y_unit_qq_im", "z_grid_dq_re", "loop_eig1_re"} <= set(table.column_names)
    meta = table.schema.metadata
    assert meta[b"zigrid.unit"] == b"G3" and meta[b"zigrid.method"] == b"linear model"
    assert (out / "plots" / "bode.png").exists() and (out / "plots" / "nyquist.png").exists()


@pytest.mark.parametrize("args,words", [
    (["--bus", "42"], "--bus: no bus 42"),
    (["--bus", "3", "--unit", "G9"], "--unit: no unit 'G9'"),
    (["--bus", "3", "--unit", "G1"], "--unit: unit G1 is not at bus 3"),
    (["--bus", "3", "--fmin", "10", "--fmax", "5"], "--fmin"),
    (["--bus", "3", "--fmax", "20000"], "below 1/(2 dt)"),
])
def test_scan_bad_options_exit_2(tmp_path, args, words):
    r = zigrid("scan", "paper/3ibr-loadstep", *args, "--out", tmp_path / "s", cwd=tmp_path)
    assert r.returncode == 2, r.stdout + r.stderr
    assert words in r.stderr and len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert not (tmp_path / "s").exists()


def test_switching_model_is_not_linearised_but_scanned_by_injection(tmp_path):
    r = zigrid("modes", "paper/3ibr-switching-loadstep", "--out", tmp_path / "m", cwd=tmp_path)
    assert r.returncode == 2 and "the switching converter model is not linearised" in r.stderr
    r = zigrid("scan", "paper/3ibr-switching-loadstep", "--bus", "3", "--unit", "G3", "--method", "injection",
               "--fmin", "200", "--fmax", "400", "--points", "2", "--settle", "0.05", "--no-plots", "--out", tmp_path / "s", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert pq.read_table(tmp_path / "s" / "scan.parquet").num_rows == 2
