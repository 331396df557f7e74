"""Small scenario files for the command tests, and a way to call the real CLI."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import yaml

ZIGRID = shutil.which("zigrid") or str(Path(sys.executable).parent / "zigrid")

LOADSTEP = {
    "name": "t-loadstep",
    "grid": "ieee9",
    "units": {"G1": {"kind": "sg"}, "G2": {"kind": "sg"}, "G3": {"kind": "sg"}},
    "events": [{"type": "load_step", "bus": b, "at": 0.5, "p_mw": 30, "q_mvar": 0.01} for b in (5, 6, 8)],
    "simulation": {"t_end": 6.5, "dt": 50e-6, "output_rate_hz": 1000},
}


def write(tmp: Path, doc: dict, name: str = "s.yaml") -> Path:
    p = tmp / name
    p.write_text(yaml.safe_dump(doc, sort_keys=False))
    return p


def zigrid(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([ZIGRID, *map(str, args)], capture_output=True, text=True, timeout=300, cwd=cwd)
