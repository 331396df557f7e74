"""Where a sparse LU beats the dense block inverse in the network solve: writes
``benchmarks/sparse_threshold.json`` (network/factor.py ``SPARSE_MIN_SIZE`` is set
from it).

Synthetic grid-like nodal matrices, three identical blocks (the phases) sharing one
factor as in a balanced network: m buses on a ring with m/2 random chords (mean
degree 3, as transmission grids), series conductances 5-50 pu, a conductance to
ground 0.1-1 pu at every node. Each size solved both ways by the kernel's own
``_solve`` (solver/kernel.py ``solve_repeat``), the minimum of 5 runs of 20 000
solves, one core. Also the blocks of the built-in grids as they are.

    python benchmarks/sparse_threshold.py
"""

from __future__ import annotations

import json
import os
import time
from pathlib import Path
from types import SimpleNamespace

for var in ("NUMBA_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(var, "1")

import numpy as np  # noqa: E402

HERE = Path(__file__).resolve().parent
SIZES = (8, 16, 24, 32, 40, 48, 64, 80, 96, 112, 128, 144, 160, 176, 192, 256, 384)
N_SOLVES, REPEATS = 20_000, 5


def synthetic(m: int, seed: int = 0):
    """A Network-like object of three identical grid-like blocks, and its g."""
    rng = np.random.default_rng(seed)
    edges = [(k, (k + 1) % m) for k in range(m)]
    edges += [tuple(rng.choice(m, 2, replace=False)) for _ in range(m // 2)]
    gs = rng.uniform(5, 50, len(edges))
    gg = rng.uniform(0.1, 1.0, m)
    f, t, g = [], [], []
    for p in range(3):
        for (a, b), x in zip(edges, gs):
            f.append(a + p * m)
            t.append(b + p * m)
            g.append(x)
        for a in range(m):
            f.append(a + p * m)
            t.append(-1)
            g.append(gg[a])
    n = len(f)
    net = SimpleNamespace(n_nodes=3 * m, f=np.array(f), t=np.array(t), wf=np.ones(n), wt=-np.ones(n),
                          node_names=[f"n{k}" for k in range(3 * m)])
    return net, np.array(g)


def time_solve(net, g, sparse: bool) -> tuple[float, int]:
    from zigrid_cli.network.factor import factorise
    from zigrid_cli.solver.kernel import solve_repeat

    fac = factorise(net, g, sparse_min=1 if sparse else 10**9)
    rhs = np.zeros(net.n_nodes + 1)
    rhs[:-1] = np.random.default_rng(1).standard_normal(net.n_nodes)
    v = np.zeros(net.n_nodes + 1)
    args = fac.solve_args(rhs, v)
    solve_repeat(*args, 10)
    best = np.inf
    for _ in range(REPEATS):
        t0 = time.perf_counter()
        solve_repeat(*args, N_SOLVES)
        best = min(best, time.perf_counter() - t0)
    return best / N_SOLVES * 1e6, (fac.lu_nnz() if sparse else int(fac.size.max()) ** 2)


def grid_block(name: str):
    import grid_scaling as B  # beside this script

    make, net, _ = B._case(name, B.GRIDS.get(name, {}), False)
    sim = make(1e-3)
    return net, sim._coef(sim.dt)[:, 0]


def main() -> None:
    out = {"n_solves": N_SOLVES, "synthetic": {}, "grids": {}}
    for m in SIZES:
        net, g = synthetic(m)
        (td, nd), (ts, ns) = time_solve(net, g, False), time_solve(net, g, True)
        out["synthetic"][m] = {"dense_us": td, "sparse_us": ts, "dense_entries": nd, "lu_nnz": ns}
        print(f"m={m:4d}  dense {td:8.3f} us ({nd} entries)  sparse {ts:8.3f} us (nnz {ns})")
    for name in ("ieee9", "ieee14", "kundur", "ieee39", "npcc"):
        net, g = grid_block(name)
        (td, nd), (ts, ns) = time_solve(net, g, False), time_solve(net, g, True)
        out["grids"][name] = {"dense_us": td, "sparse_us": ts, "dense_entries": nd, "lu_nnz": ns}
        print(f"{name:8s} dense {td:8.3f} us  sparse {ts:8.3f} us (nnz {ns})")
    (HERE / "sparse_threshold.json").write_text(json.dumps(out, indent=2) + "\n")


if __name__ == "__main__":
    main()
