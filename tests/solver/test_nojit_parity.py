"""The no-JIT path (``ZIGRID_NO_JIT=1``: every ``@jit`` function run as plain Python)
against the compiled kernels, on short runs with synchronous machines and their
controls and with grid-forming inverters (``test_invariants.py`` has the ideal
sources).

Each case is one ``zigrid run`` of a scenario both ways, each in its own process
(``_numba.py`` reads the variable at import), and compares what the run writes:
every column of ``timeseries.parquet`` and ``waveforms.parquet`` (every step),
``metrics.json`` (less the wall-clock fields) and ``events.log``.

Tolerance: none, bit for bit. The kernels are compiled without fastmath
(``_numba._OPTIONS``: ``fastmath=False``, so LLVM may neither reorder nor fuse
floating-point operations, nor contract a multiply-add into an FMA): the compiled
code does the same IEEE operations in the same order as the Python it is compiled
from. (``error_model="numpy"``: a float division by zero gives inf/nan compiled,
where plain Python raises; such a run would fail here, not differ.) What could still
differ is a transcendental function (sin, cos, exp, atan2: numba calls the C
library's, plain Python the C library's through ``math`` or numpy's own through
``np``), in its last bit; on this platform (x86-64 Linux, glibc, numpy 2) none does,
every case is bit-identical. Should a change or another platform break that, the
failure names the columns that differ and the largest relative difference, to tell a
real difference between the two paths from a last-bit one of a math library.

Pure Python is slow (about 1 ms a step on these grids): each run is 0.1 s at 50 µs
(2000 steps) or 10 ms at 5 µs with the switching bridge, a fault in every case so
that exciters, stabilisers, governors and the current limits act (the limits'
``current_limited_s`` is checked to be > 0: a case whose limit never engages would
test nothing of it). With the stabiliser or the governors of the ieee14 case taken
out, 63 of its 64 columns change within these 0.1 s: they are on the compared path.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

from tests.scenario_helpers import ZIGRID, write

FAST = {"t_end": 0.1, "dt": 50e-6, "output_rate_hz": 20000, "waveforms": True}  # every step recorded

CASES = {
    # PSS/E data: GENROU, ESST3A (G1, G3, G6, G8), EXST1 (G2), IEEEST (G3), TGOV1
    "ieee14-sg": {
        "grid": "ieee14",
        "events": [{"type": "fault", "bus": 4, "at": 0.01, "duration": 0.05, "phases": "abcg", "resistance_ohm": 0.5}],
        "simulation": FAST,
    },
    # GENROU, EXDC2, TGOV1
    "kundur-sg": {
        "grid": "kundur",
        "events": [{"type": "fault", "bus": 8, "at": 0.01, "duration": 0.05, "phases": "abcg", "resistance_ohm": 1.0}],
        "simulation": FAST,
    },
    # averaged bridges, three controls, three current-limit modes, a DC-link capacitor
    "ieee9-ibr-limits": {
        "grid": "ieee9",
        "units": {
            "G1": {"kind": "ibr", "control": "droop", "params": {"inner": "cascaded", "current_limit": {"mode": "circular"}}},
            "G2": {"kind": "ibr", "control": "vsm", "params": {"inner": "direct", "current_limit": {"mode": "virtual_impedance"},
                                                                 "dc_link": {"kind": "capacitor"}}},
            "G3": {"kind": "ibr", "control": "dynamic_vsg",
                   "params": {"inner": "cascaded", "current_limit": {"mode": "magnitude_feedback"}}},
        },
        "events": [{"type": "fault", "bus": 7, "at": 0.01, "duration": 0.05, "phases": "bcg", "resistance_ohm": 0.01}],
        "simulation": FAST,
    },
    # machines (GENROU, IEEE T1, TGOV1) and averaged inverters in one network: matching
    # control on its DC link, dVOC with the per-axis limit and the K-factor
    "ieee9-sg-ibr": {
        "grid": "ieee9",
        "units": {
            "G1": {"kind": "ibr", "control": "matching", "params": {"inner": "direct", "dc_link": {"kind": "capacitor"}}},
            "G2": {"kind": "ibr", "control": "dvoc",
                   "params": {"inner": "cascaded", "current_limit": {"mode": "per_axis", "k_factor": 2.0}}},
            "G3": {"kind": "sg"},
        },
        "events": [{"type": "fault", "bus": 7, "at": 0.01, "duration": 0.05, "phases": "ag", "resistance_ohm": 0.01}],
        "simulation": FAST,
    },
    # the switching two-level bridge (5 kHz carrier, control sampled at half its period)
    "ieee9-switching": {
        "grid": "ieee9",
        "units": {
            "G1": {"kind": "ibr", "control": "dynamic_vsg", "params": {"inner": "direct"}},
            "G2": {"kind": "ibr", "control": "dynamic_vsg", "params": {"inner": "cascaded"}},
            "G3": {"kind": "sg"},
        },
        "events": [{"type": "fault", "line": "5-7", "at": 0.002, "duration": 0.004, "phases": "abcg",
                    "resistance_ohm": 0.01}],
        "simulation": {"t_end": 0.01, "dt": 5e-6, "output_rate_hz": 200000, "waveforms": True,
                       "inverter_model": "switching"},
    },
}

#: the units whose current limit must act in the case (else the case checks none of it)
LIMITED = {"ieee9-ibr-limits": ("G1", "G2", "G3"), "ieee9-sg-ibr": ("G2",), "ieee9-switching": ("G2",)}

WALL_CLOCK = {"wall_s", "real_time_factor"}


def run(scenario: Path, out: Path, no_jit: bool) -> Path:
    env = dict(os.environ, ZIGRID_NO_JIT="1" if no_jit else "0")
    r = subprocess.run([ZIGRID, "run", str(scenario), "--out", str(out), "-q", "--no-plots"], env=env,
                       capture_output=True, text=True, timeout=600)
    assert r.returncode in (0, 1), r.stderr  # 1: the grid did not survive (still a result)
    return out


def differences(a: Path, b: Path) -> list[str]:
    """The columns of a Parquet file that are not bit-identical in the two runs, each with
    its largest difference relative to the column's largest magnitude."""
    ta, tb = pq.read_table(a), pq.read_table(b)
    assert ta.column_names == tb.column_names and ta.num_rows == tb.num_rows
    out = []
    for c in ta.column_names:
        x = ta.column(c).to_numpy(zero_copy_only=False)
        y = tb.column(c).to_numpy(zero_copy_only=False)
        # bit for bit: the same bytes (NaN where the other has NaN, and -0.0 is not 0.0)
        if x.dtype != y.dtype or x.tobytes() != y.tobytes():
            scale = float(np.nanmax(np.abs(y))) if np.isfinite(y).any() else 1.0
            rel = float(np.nanmax(np.abs(x.astype(float) - y.astype(float)))) / (scale or 1.0)
            out.append(f"{c} (largest relative difference {rel:.3g})")
    return out


def without_wall_clock(m):
    if isinstance(m, dict):
        return {k: without_wall_clock(v) for k, v in m.items() if k not in WALL_CLOCK}
    if isinstance(m, list):
        return [without_wall_clock(v) for v in m]
    return m


@pytest.mark.parametrize("case", list(CASES))
def test_plain_python_is_the_compiled_kernel_bit_for_bit(tmp_path, case):
    scenario = write(tmp_path, {"name": f"nojit-{case}", **CASES[case]})
    compiled = run(scenario, tmp_path / "compiled", no_jit=False)
    python = run(scenario, tmp_path / "python", no_jit=True)
    for f in ("timeseries.parquet", "waveforms.parquet"):
        diff = differences(compiled / f, python / f)
        assert not diff, f"{f}: {len(diff)} columns differ: " + ", ".join(diff[:10])
    mc = json.loads((compiled / "metrics.json").read_text())
    mp = json.loads((python / "metrics.json").read_text())
    assert without_wall_clock(mc) == without_wall_clock(mp)
    assert (compiled / "events.log").read_text() == (python / "events.log").read_text()
    for u in LIMITED.get(case, ()):
        assert mc["units"][u]["current_limited_s"] > 0, (u, mc["units"][u]["current_limit"])


def test_the_variable_takes_numba_out_of_the_run():
    """With ``ZIGRID_NO_JIT=1`` the command's modules load without numba and the
    decorators return the functions themselves: the parity above compares two paths,
    not the compiled one twice."""
    code = ("import sys, zigrid_cli.cli, zigrid_cli.api\n"
            "from zigrid_cli import _numba\n"
            "def f(): pass\n"
            "assert _numba.NO_JIT and _numba.jit(f) is f and _numba.jit_inline(f) is f\n"
            "assert 'numba' not in sys.modules, 'numba imported'\n")
    r = subprocess.run([sys.executable, "-c", code], env=dict(os.environ, ZIGRID_NO_JIT="1"), capture_output=True,
                       text=True, timeout=120)
    assert r.returncode == 0, r.stderr
