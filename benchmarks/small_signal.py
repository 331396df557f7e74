"""The cost of ``zigrid modes``: wall time and memory of the linearisation, after the
kernels are compiled, one core (written to benchmarks/small_signal.json).

Each case runs in its own process twice: the first compiles (or loads) the
kernels of its kind of run, the second is timed. The figures are the analysis'
own wall time (monodromy matrix, eigen-decomposition, resolution of the
frequencies, participation), the part of it that is the matrix, the number of
states, and the process's peak resident memory (everything: Python, numba, the
kernels, the matrices).

    python benchmarks/small_signal.py     # part of make bench
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent

CHILD = r"""
import json, resource, sys, time
from zigrid_cli.grid import load_grid
from zigrid_cli.grid.units import load_unit_params
from zigrid_cli.solver.study import prepare_study
from zigrid_cli.analysis.modes import analyse
grid_name, kind, dt = sys.argv[1], sys.argv[2], float(sys.argv[3])
g = load_grid(grid_name)
params = load_unit_params(g)
kinds = {u.name: kind for u in g.units} if kind != "sg" else {}
_, _, sim = prepare_study(g, params, kinds, [], t_end=1.0, dt=dt, record_every=10**9)
sim._run(1, dt)  # the kernels loaded before the clock starts
t0 = time.perf_counter()
ms = analyse(sim, fmax=0.1 / dt)
wall = time.perf_counter() - t0
print(json.dumps({"wall_s": wall, "monodromy_s": ms.mono.wall_s, "states": int(ms.mono.matrix.shape[0]),
                  "states_declared": int(ms.mono.matrix.shape[0] + ms.mono.removed), "steps": ms.mono.steps,
                  "modes": len(ms), "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0}))
"""

CASES = {
    "ieee9_3ibr_50us": ("ieee9", "ibr", 50e-6),
    "ieee9_3ibr_20us": ("ieee9", "ibr", 20e-6),
    "ieee9_3sg_50us": ("ieee9", "sg", 50e-6),
    "ieee39_10sg_50us": ("ieee39", "sg", 50e-6),
}
TARGETS = {"ieee9_3ibr_50us wall_s": 10.0, "ieee9_3ibr_20us wall_s": 10.0, "ieee39_10sg_50us wall_s": 60.0}


def child(grid: str, kind: str, dt: float) -> dict:
    env = {**os.environ, "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
    r = subprocess.run([sys.executable, "-c", CHILD, grid, kind, repr(dt)], capture_output=True, text=True, env=env,
                       check=True)
    return json.loads(r.stdout.strip().splitlines()[-1])


def main() -> None:
    res = {}
    for name, (grid, kind, dt) in CASES.items():
        child(grid, kind, dt)  # compiles the kernels of this kind of run (cached afterwards)
        res[name] = child(grid, kind, dt)
        print(name, res[name], flush=True)
    res["targets"] = TARGETS
    res["met"] = {k: res[k.split()[0]]["wall_s"] <= v for k, v in TARGETS.items()}
    out = HERE / "small_signal.json"
    out.write_text(json.dumps(res, indent=2) + "\n")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
