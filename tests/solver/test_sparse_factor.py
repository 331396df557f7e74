"""The sparse LU path of the network solve (network/factor.py, blocks of
SPARSE_MIN_SIZE nodes or more; solver/kernel.py ``_solve_lu``) against the dense
inverse: a closed form, a random grid-like nodal matrix, the NPCC network, and a
short NPCC simulation both ways; bit for bit from run to run."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from zigrid_cli.network import factor as F
from zigrid_cli.solver.kernel import solve_repeat


def _net(n, edges, ground):
    f = [a for a, _, _ in edges] + [a for a, _ in ground]
    t = [b for _, b, _ in edges] + [-1] * len(ground)
    g = [x for _, _, x in edges] + [x for _, x in ground]
    k = len(f)
    return SimpleNamespace(n_nodes=n, f=np.array(f), t=np.array(t), wf=np.ones(k), wt=-np.ones(k),
                           node_names=[f"n{i}" for i in range(n)]), np.array(g, dtype=float)


def _solve(fac, rhs):
    r = np.append(rhs, 0.0)
    v = np.zeros_like(r)
    solve_repeat(*fac.solve_args(r, v), 1)
    return v[:-1]


def test_closed_form_ladder():
    """0 - 1 - 2, 1 S each, 1 S to ground at both ends: G = tridiag(-1, 2, -1),
    G^-1 = [[3, 2, 1], [2, 4, 2], [1, 2, 3]] / 4; 4 A into node 0 gives 3, 2, 1 V."""
    net, g = _net(3, [(0, 1, 1.0), (1, 2, 1.0)], [(0, 1.0), (2, 1.0)])
    fac = F.factorise(net, g, sparse_min=1)
    assert fac.n_sparse == 1
    assert np.array_equal(_solve(fac, np.array([4.0, 0.0, 0.0])), [3.0, 2.0, 1.0])
    assert np.allclose(fac.inverse(0), np.array([[3, 2, 1], [2, 4, 2], [1, 2, 3]]) / 4, rtol=0, atol=1e-15)


def test_random_grid_like_matrix():
    """Three identical blocks (the phases), 200 buses each, ring + chords."""
    rng = np.random.default_rng(7)
    m = 200
    base = [(k, (k + 1) % m) for k in range(m)] + [tuple(rng.choice(m, 2, replace=False)) for _ in range(m // 2)]
    gs = rng.uniform(5, 50, len(base))
    gg = rng.uniform(0.1, 1.0, m)
    edges = [(a + p * m, b + p * m, x) for p in range(3) for (a, b), x in zip(base, gs)]
    ground = [(a + p * m, gg[a]) for p in range(3) for a in range(m)]
    net, g = _net(3 * m, edges, ground)
    dense, sparse = F.factorise(net, g, sparse_min=10**9), F.factorise(net, g)
    assert dense.n_sparse == 0 and sparse.n_sparse == 1 and sparse.n_inverses == 1 and sparse.n_blocks == 3
    assert sparse.lu_nnz() < m * m / 10
    rhs = rng.standard_normal(3 * m)
    vd, vs = _solve(dense, rhs), _solve(sparse, rhs)
    ref = np.linalg.solve(F.assemble(net, g), rhs)
    scale = np.abs(ref).max()
    assert np.abs(vs - ref).max() < 1e-12 * scale
    assert np.abs(vs - vd).max() < 1e-12 * scale
    assert np.array_equal(vs, _solve(F.factorise(net, g), rhs))  # deterministic, factorisation included


def test_three_phases_together_are_each_alone():
    """Three phases sharing one LU are substituted together (``_solve_lu``'s three-set
    path); each must come out bit for bit as its own block solved alone (the general
    path, one set), and as one of four sets (the general path, four interleaved)."""
    rng = np.random.default_rng(11)
    m = 160
    base = [(k, (k + 1) % m) for k in range(m)] + [tuple(rng.choice(m, 2, replace=False)) for _ in range(m // 2)]
    gs = rng.uniform(5, 50, len(base))
    gg = rng.uniform(0.1, 1.0, m)

    def phases(n):
        edges = [(a + p * m, b + p * m, x) for p in range(n) for (a, b), x in zip(base, gs)]
        ground = [(a + p * m, gg[a]) for p in range(n) for a in range(m)]
        net, g = _net(n * m, edges, ground)
        fac = F.factorise(net, g)
        assert fac.n_sparse == 1 and fac.n_inverses == 1 and fac.n_blocks == n
        return fac

    rhs = rng.standard_normal(4 * m)
    three = _solve(phases(3), rhs[:3 * m])
    four = _solve(phases(4), rhs)
    one = phases(1)
    for p in range(3):
        alone = _solve(one, rhs[p * m:(p + 1) * m])
        assert np.array_equal(three[p * m:(p + 1) * m], alone), p
        assert np.array_equal(four[p * m:(p + 1) * m], alone), p


@pytest.fixture(scope="module")
def npcc_case():
    import benchmarks.grid_scaling as B

    make, net, _ = B._case("npcc", {}, False)
    return make, net


def test_npcc_network_both_ways(npcc_case):
    make, net = npcc_case
    sim = make(1e-3)
    g = sim._coef(sim.dt)[:, 0]
    dense, sparse = F.factorise(net, g, sparse_min=10**9), F.factorise(net, g)
    assert sparse.block_sizes() == [140, 140, 140] and sparse.n_sparse == 1
    G = F.assemble(net, g)
    blk = G[np.ix_(sparse.nodes[:140], sparse.nodes[:140])]
    assert np.abs(sparse.lu_matrix(0) - blk).max() < 1e-14 * np.abs(blk).max()
    rhs = np.random.default_rng(3).standard_normal(net.n_nodes)
    vd, vs = _solve(dense, rhs), _solve(sparse, rhs)
    assert np.abs(vs - vd).max() < 1e-12 * np.abs(vd).max()


def test_npcc_simulation_both_ways(npcc_case, monkeypatch):
    """20 ms of the NPCC flat start, sparse and dense: the same node voltages to
    1e-12 relative; two sparse runs identical bit for bit."""
    make, _ = npcc_case

    def run():
        sim = make(0.02)
        sim.advance_to(0.02)
        assert sim.status == "running"
        return sim.v.copy(), sim.factor.n_sparse

    v1, n1 = run()
    v2, _ = run()
    monkeypatch.setattr(F, "SPARSE_MIN_SIZE", 10**9)
    vd, nd = run()
    assert (n1, nd) == (1, 0)
    assert np.array_equal(v1, v2)
    assert np.abs(v1 - vd).max() < 1e-12 * np.abs(vd).max()


def test_components_are_scipys(npcc_case):
    """network.factor.components labels the blocks as scipy's connected_components
    does (the order of the blocks in a Factor), on random graphs and NPCC's network."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    rng = np.random.default_rng(7)
    cases = []
    for n, p in ((1, 0.0), (30, 0.02), (60, 0.05), (200, 0.01)):
        a = rng.random((n, n)) < p
        cases.append(a | a.T | np.eye(n, dtype=bool))
    make, net = npcc_case
    sim = make(1e-3)
    cases.append(F.assemble(net, sim._coef(sim.dt)[:, 0]) != 0.0)
    for adj in cases:
        r, c = np.nonzero(adj)
        ref = connected_components(coo_matrix((np.ones(r.size), (r, c)), shape=adj.shape), directed=False)
        got = F.components(adj)
        assert got[0] == ref[0] and np.array_equal(got[1], ref[1])
