"""The zigrid command through its real entry point."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ZIGRID = shutil.which("zigrid") or str(Path(sys.executable).parent / "zigrid")


def run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([ZIGRID, *args], capture_output=True, text=True, timeout=120)


def test_steady_state_demo_runs():
    r = run("steady-state", "ieee9", "--t-end", "0.2")
    assert r.returncode == 0, r.stderr
    assert "power flow in" in r.stdout
    rows = [ln.split() for ln in r.stdout.splitlines() if ln.strip()[:1].isdigit()]
    assert len(rows) == 9
    for row in rows:
        pf_v, emt_v = float(row[1]), float(row[3])
        assert abs(pf_v - emt_v) < 1e-3


@pytest.mark.parametrize(
    "content,words",
    [(None, "file not found"), ("name: [\n", "YAML syntax error"), ("name: x\n", "frequency_hz: required field is missing")],
)
def test_bad_grid_exits_2_with_one_line(tmp_path, content, words):
    p = tmp_path / "grid.yaml"
    if content is not None:
        p.write_text(content)
    r = run("powerflow", str(p))
    assert r.returncode == 2
    assert r.stdout == ""
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in r.stderr, r.stderr
    assert str(p) in lines[0] and words in lines[0], lines[0]


def test_usage_error_exits_2():
    r = run("steady-state", "--dt", "-1")
    assert r.returncode == 2 and "Traceback" not in r.stderr
