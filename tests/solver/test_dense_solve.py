"""The dense path of the network solve (solver/kernel.py ``_solve``): three phases
sharing one inverse are solved together, row by row with the phases as lanes up to
``LANES_MAX`` nodes (``_solve_lanes``) and column by column beyond (four columns a pass
from ``QUAD_MIN``). Against
numpy's solve of the assembled matrix, and bit for bit against each phase solved
alone (one set: the general column path, the same order of summation)."""

from __future__ import annotations

import numpy as np
import pytest

from zigrid_cli.network import factor as F
from zigrid_cli.solver.kernel import LANES_MAX, QUAD_MIN

from tests.solver.test_sparse_factor import _net, _solve


def _phases(n_sets: int, m: int, rng: np.random.Generator):
    """``n_sets`` identical blocks of ``m`` nodes: a ring (a chain for m < 3), a chord,
    a conductance to ground at every node; dense inverses."""
    base = [(k, (k + 1) % m) for k in range(m if m > 2 else m - 1)]
    if m > 3:
        base.append((0, m // 2))
    gs = rng.uniform(5.0, 50.0, len(base))
    gg = rng.uniform(0.1, 1.0, m)
    edges = [(a + p * m, b + p * m, x) for p in range(n_sets) for (a, b), x in zip(base, gs)]
    ground = [(a + p * m, gg[a]) for p in range(n_sets) for a in range(m)]
    net, g = _net(n_sets * m, edges, ground)
    fac = F.factorise(net, g, sparse_min=10**9)
    assert fac.n_sparse == 0 and fac.n_inverses == 1 and fac.n_blocks == n_sets
    return net, g, fac


@pytest.mark.parametrize("m", [1, 2, 3, 5, 6, 7, LANES_MAX, LANES_MAX + 1, 12, QUAD_MIN, QUAD_MIN + 3, 31])
def test_three_phases_are_each_alone_and_numpys(m):
    rng = np.random.default_rng(100 + m)
    net, g, three = _phases(3, m, rng)
    _, _, one = _phases(1, m, np.random.default_rng(100 + m))
    rhs = rng.standard_normal(3 * m)
    v = _solve(three, rhs)
    ref = np.linalg.solve(F.assemble(net, g), rhs)
    assert np.abs(v - ref).max() < 1e-12 * np.abs(ref).max()
    for p in range(3):
        assert np.array_equal(v[p * m:(p + 1) * m], _solve(one, rhs[p * m:(p + 1) * m])), p
