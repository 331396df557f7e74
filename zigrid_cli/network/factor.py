"""Assemble the nodal conductance matrix and factorise it per connected component.

``G v = rhs`` is assembled from the companion conductances (``G[f,f] += w_f^2 g``,
``G[f,t] += w_f w_t g``, ...). Without mutual coupling the matrix falls apart into
independent blocks (one per phase for a transposed network, more where switches
are open); each block is inverted densely once per topology and every step is a
small matrix-vector product per block. For the 9-bus system, its machines folded
(network/merge.py), that is three 6x6 products instead of one 27x27 solve.

A block of ``SPARSE_MIN_SIZE`` nodes or more is factorised sparsely instead
(``scipy.sparse.linalg.splu``, minimum-degree ordering of A + A^T, no pivoting
away from the diagonal: the nodal matrix is symmetric and diagonally dominant),
its L and U stored row-wise (CSR) for a forward and a back substitution per step.
The dense product costs m^2 multiply-adds per phase, the substitutions about
nnz(L + U) (NPCC's 140-node block: 19 600 against 926); which is faster depends on
the block's size, measured with the kernel's own solve by
benchmarks/sparse_threshold.py (sparse_threshold.json; the figures and their
history in docs/benchmarks.md): dense up to about 128 nodes, sparse from there.
So NPCC's blocks are sparse and every smaller grid's dense.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from scipy.sparse import csr_matrix

# scipy.sparse is imported where a block is large enough for the sparse LU: its import
# is a noticeable part of a short run's start (docs/benchmarks.md), and grids up to
# 39 buses never use it.

from zigrid_cli.errors import SimulationError
from zigrid_cli.network.builder import Network

#: blocks of this many nodes or more get a sparse LU instead of a dense inverse
#: (module docstring; benchmarks/sparse_threshold.py measures it)
SPARSE_MIN_SIZE = 128


@dataclass(frozen=True)
class Factor:
    """Block inverses, flat. Blocks with the same matrix (the three phases of a
    balanced network) share one inverse: inverse ``u`` (size ``m = size[u]``) serves
    the node sets ``set_ptr[u] .. set_ptr[u+1]-1``; set ``s`` has the nodes
    ``nodes[node_ptr[s] : node_ptr[s] + m]``. Each inverse is stored column-major
    with its leading dimension ``ld = 4 ceil(m / 4)`` (rows beyond ``m`` zero):
    element (r, j) at ``inv[inv_ptr[u] + j ld + r]``, so that the solve takes the
    rows in tiles of four, each column of a tile one contiguous load
    (solver/kernel.py ``_solve``).

    ``sparse[u]`` = 1: inverse ``u`` is not stored (``inv_ptr[u]`` unused) but a
    sparse LU, ``P_r A P_c = L U``: with ``o = perm_ptr[u]``, ``perm_r[o + i]`` is
    the row of ``L U`` that row ``i`` of A goes to, and row ``i`` of the solution
    is row ``perm_c[o + i]`` of ``U^-1 L^-1 P_r b``; with ``p = row_ptr[u]``, row ``i`` of
    L (strictly lower, unit diagonal implied) holds ``l_val[l_ptr[p + i] :
    l_ptr[p + i + 1]]`` at columns ``l_idx[...]``, row ``i`` of U (strictly upper)
    likewise in ``u_*``, its diagonal's reciprocal ``u_dinv[o + i]``."""

    size: np.ndarray
    inv_ptr: np.ndarray
    inv: np.ndarray
    set_ptr: np.ndarray
    node_ptr: np.ndarray
    nodes: np.ndarray
    sparse: np.ndarray
    perm_ptr: np.ndarray
    perm_r: np.ndarray
    perm_c: np.ndarray
    row_ptr: np.ndarray
    l_ptr: np.ndarray
    l_idx: np.ndarray
    l_val: np.ndarray
    u_ptr: np.ndarray
    u_idx: np.ndarray
    u_val: np.ndarray
    u_dinv: np.ndarray

    @property
    def n_blocks(self) -> int:
        return int(self.node_ptr.size)

    @property
    def n_inverses(self) -> int:
        return int(self.size.size)

    def inverse(self, u: int) -> np.ndarray:
        """Inverse ``u`` as an (m, m) matrix."""
        m = int(self.size[u])
        ld = (m + 3) // 4 * 4
        if self.sparse[u]:
            return np.linalg.inv(self.lu_matrix(u))
        return self.inv[self.inv_ptr[u] : self.inv_ptr[u] + m * ld].reshape(m, ld)[:, :m].T

    def lu_matrix(self, u: int) -> np.ndarray:
        """``A`` back from the sparse LU of inverse ``u`` (a check)."""
        m, o, p = int(self.size[u]), int(self.perm_ptr[u]), int(self.row_ptr[u])
        L, U = np.eye(m), np.zeros((m, m))
        for i in range(m):
            a, b = self.l_ptr[p + i], self.l_ptr[p + i + 1]
            L[i, self.l_idx[a:b]] = self.l_val[a:b]
            a, b = self.u_ptr[p + i], self.u_ptr[p + i + 1]
            U[i, self.u_idx[a:b]] = self.u_val[a:b]
            U[i, i] = 1.0 / self.u_dinv[o + i]
        LU = L @ U
        pr, pc = self.perm_r[o : o + m], self.perm_c[o : o + m]
        return LU[np.ix_(pr, pc)]  # P_r A P_c = L U

    @property
    def n_sparse(self) -> int:
        return int(self.sparse.sum())

    def solve_args(self, rhs: np.ndarray, v: np.ndarray) -> tuple:
        """The arguments of solver/kernel.py ``solve_repeat`` (and ``Solve``) for this
        factor: ``rhs`` and ``v`` have n + 1 entries (ground last)."""
        # dense: the gathered right-hand sides, then the accumulators (ld rows per set);
        # three sets of m <= LANES_MAX nodes (kernel._solve_lanes) use 4 m + 1 of them
        work = max(int(self.set_ptr[u + 1] - self.set_ptr[u])
                   * (2 * int(self.size[u]) if self.sparse[u] else int(self.size[u]) + (int(self.size[u]) + 3) // 4 * 4)
                   for u in range(self.n_inverses))
        return (self.size, self.inv_ptr, self.inv, self.set_ptr, self.node_ptr, self.nodes, rhs, v, np.zeros(work),
                self.sparse, self.perm_ptr, self.perm_r, self.perm_c, self.row_ptr, self.l_ptr, self.l_idx,
                self.l_val, self.u_ptr, self.u_idx, self.u_val, self.u_dinv)

    def lu_nnz(self) -> int:
        return int(self.l_idx.size + self.u_idx.size + self.u_dinv.size)

    def block_sizes(self) -> list[int]:
        return [int(self.size[u]) for u in range(self.n_inverses) for _ in range(self.set_ptr[u], self.set_ptr[u + 1])]


def assemble(net: Network, g: np.ndarray) -> np.ndarray:
    n = net.n_nodes
    G = np.zeros((n, n))
    third = getattr(net, "x", None)  # a network without delta windings may not carry the field
    third = third if third is not None and third.size else None
    for k in np.flatnonzero(g):
        stamp(G, net, k, g[k], third)
    return G


def stamp(M: np.ndarray, net: Network, k: int, y, third: np.ndarray | None) -> None:
    """Add branch ``k``'s ``y w w^T`` to the nodal matrix ``M`` (real or complex): its
    terminals f, t and, where ``third`` gives one (a delta winding), x, each with its
    weight; ground (-1) left out. Each entry gets one addition per branch, in branch
    order, whatever the order within the branch."""
    f, t, wf, wt = net.f[k], net.t[k], net.wf[k], net.wt[k]
    if f >= 0:
        M[f, f] += wf * wf * y
    if t >= 0:
        M[t, t] += wt * wt * y
    if f >= 0 and t >= 0:
        M[f, t] += wf * wt * y
        M[t, f] += wf * wt * y
    if third is not None and third[k] >= 0:
        x, wx = third[k], net.wx[k]
        M[x, x] += wx * wx * y
        for n, w in ((f, wf), (t, wt)):
            if n >= 0:
                M[x, n] += wx * w * y
                M[n, x] += wx * w * y


def factorise(net: Network, g: np.ndarray, sparse_min: int | None = None, fold: tuple | None = None,
              nodes: np.ndarray | None = None) -> Factor:
    """Invert (or, from ``sparse_min`` nodes, default ``SPARSE_MIN_SIZE``, factorise
    sparsely) each connected block of ``G``; a block with no path to ground is an error.

    ``fold``: ``(nodes, far, g_fold)`` of the folded branches (network/merge.py): the
    original branches of each pair are given zero in ``g``, each pair is a shunt of
    ``g_fold`` at its far node, and its bus node is left out of the matrix. ``nodes``:
    only the blocks of these nodes (a substep run factorises its two rates apart; no
    branch joins a node of the set to one outside it)."""
    sparse_min = SPARSE_MIN_SIZE if sparse_min is None else sparse_min
    G = assemble(net, g)
    keep = np.arange(net.n_nodes)
    if fold is not None and len(fold[0]):
        drop, far, gf = fold
        np.add.at(G, (far, far), gf)
        keep = np.setdiff1d(keep, drop)
    if nodes is not None:
        keep = np.intersect1d(keep, nodes)
    Gk = G[np.ix_(keep, keep)]
    ncomp, labels = components(Gk != 0.0)
    # Group the blocks by their matrix, bit for bit.
    groups: dict[tuple[int, bytes], list[np.ndarray]] = {}
    mats: dict[tuple[int, bytes], np.ndarray] = {}
    for c in range(ncomp):
        members = keep[np.flatnonzero(labels == c)]
        block = G[np.ix_(members, members)]
        # A block that floats (no conductance to ground) is singular; say which nodes.
        scale = np.max(np.abs(block)) if block.size else 0.0
        if scale == 0.0 or _ill_conditioned(block, sparse_min):
            names = ", ".join(net.node_names[i] for i in members[:6])
            raise SimulationError(f"network has a part with no path to ground (nodes {names}{', ...' if members.size > 6 else ''})")
        key = (members.size, block.tobytes())
        groups.setdefault(key, []).append(members)
        mats[key] = block
    size, inv_ptr, inv, set_ptr, node_ptr, nodes = [], [], [], [0], [], []
    sp = _SparseParts()
    off = 0
    for key, sets in groups.items():
        m = key[0]
        size.append(m)
        inv_ptr.append(off)
        if m >= sparse_min:
            sp.add(mats[key])
        else:
            sp.skip()
            ld = (m + 3) // 4 * 4
            col_major = np.zeros((m, ld))  # column j at [j, :], its rows r < m the inverse's
            col_major[:, :m] = np.linalg.inv(mats[key]).T
            inv.append(col_major.ravel())
            off += m * ld
        for members in sets:
            node_ptr.append(len(nodes))
            nodes.extend(members.tolist())
        set_ptr.append(len(node_ptr))
    i64 = lambda x: np.array(x, dtype=np.int64)  # noqa: E731
    return Factor(
        size=i64(size), inv_ptr=i64(inv_ptr), inv=np.concatenate(inv) if inv else np.zeros(1), set_ptr=i64(set_ptr),
        node_ptr=i64(node_ptr), nodes=i64(nodes), **sp.arrays(),
    )


def components(adj: np.ndarray) -> tuple[int, np.ndarray]:
    """Connected components of the graph of a symmetric boolean matrix: their number
    and each node's label, numbered in the order of their lowest node (the labels of
    scipy's ``connected_components``, checked in tests/solver/test_sparse_factor.py)."""
    n = adj.shape[0]
    labels = np.full(n, -1, dtype=np.int64)
    nbrs = [np.flatnonzero(adj[i]) for i in range(n)]
    ncomp = 0
    for start in range(n):
        if labels[start] >= 0:
            continue
        labels[start] = ncomp
        stack = [start]
        while stack:
            i = stack.pop()
            for j in nbrs[i]:
                if labels[j] < 0:
                    labels[j] = ncomp
                    stack.append(j)
        ncomp += 1
    return ncomp, labels


def _ill_conditioned(block: np.ndarray, sparse_min: int) -> bool:
    if block.shape[0] < sparse_min:
        return bool(np.linalg.cond(block) > 1e14)
    from scipy.sparse import csc_matrix
    from scipy.sparse.linalg import splu

    # large blocks: the 1-norm estimate from the sparse LU (cond() is an SVD, m^3)
    try:
        lu = splu(csc_matrix(block), permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0)
    except RuntimeError:  # exactly singular
        return True
    from scipy.sparse.linalg import LinearOperator, onenormest

    m = block.shape[0]
    inv_op = LinearOperator((m, m), matvec=lu.solve, rmatvec=lambda x: lu.solve(x, trans="T"), dtype=float)
    return bool(np.abs(block).sum(axis=0).max() * onenormest(inv_op) > 1e14)


class _SparseParts:
    """The flat arrays of the sparse LUs of a Factor, inverse by inverse."""

    def __init__(self) -> None:
        self.flag: list[int] = []
        self.perm_ptr: list[int] = []
        self.row_ptr: list[int] = []
        self.perm_r: list[np.ndarray] = []
        self.perm_c: list[np.ndarray] = []
        self.dinv: list[np.ndarray] = []
        self.l_ptr: list[np.ndarray] = []
        self.u_ptr: list[np.ndarray] = []
        self.l_idx: list[np.ndarray] = []
        self.l_val: list[np.ndarray] = []
        self.u_idx: list[np.ndarray] = []
        self.u_val: list[np.ndarray] = []
        self.n_perm = 0
        self.n_rows = 0
        self.n_l = 0
        self.n_u = 0

    def skip(self) -> None:
        self.flag.append(0)
        self.perm_ptr.append(self.n_perm)
        self.row_ptr.append(self.n_rows)

    def add(self, A: np.ndarray) -> None:
        from scipy.sparse import csc_matrix, csr_matrix
        from scipy.sparse.linalg import splu

        m = A.shape[0]
        lu = splu(csc_matrix(A), permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                  options={"SymmetricMode": True})
        L = csr_matrix(lu.L)
        U = csr_matrix(lu.U)
        L.sort_indices()
        U.sort_indices()
        d = U.diagonal()
        if np.any(d == 0.0):
            raise SimulationError("network block singular in its sparse factorisation")
        lo = csr_matrix((L.data, L.indices, L.indptr), shape=L.shape)
        lo = _strict(lo, lower=True)
        up = _strict(U, lower=False)
        self.flag.append(1)
        self.perm_ptr.append(self.n_perm)
        self.row_ptr.append(self.n_rows)
        self.perm_r.append(np.asarray(lu.perm_r, dtype=np.int64))
        self.perm_c.append(np.asarray(lu.perm_c, dtype=np.int64))
        self.dinv.append(1.0 / d)
        self.l_ptr.append(lo.indptr[:-1].astype(np.int64) + self.n_l)
        self.u_ptr.append(up.indptr[:-1].astype(np.int64) + self.n_u)
        self.l_idx.append(lo.indices.astype(np.int64))
        self.l_val.append(lo.data.astype(float))
        self.u_idx.append(up.indices.astype(np.int64))
        self.u_val.append(up.data.astype(float))
        self.n_l += lo.nnz
        self.n_u += up.nnz
        self.n_perm += m
        self.n_rows += m + 1
        # the row pointer's end (row_ptr[u] + m) closes the last row
        self.l_ptr.append(np.array([self.n_l], dtype=np.int64))
        self.u_ptr.append(np.array([self.n_u], dtype=np.int64))

    def arrays(self) -> dict[str, np.ndarray]:
        def cat(parts, dtype):
            return np.concatenate(parts).astype(dtype) if parts else np.zeros(1, dtype=dtype)

        return {"sparse": np.array(self.flag, dtype=np.int64), "perm_ptr": np.array(self.perm_ptr, dtype=np.int64),
                "perm_r": cat(self.perm_r, np.int64), "perm_c": cat(self.perm_c, np.int64),
                "row_ptr": np.array(self.row_ptr, dtype=np.int64),
                "l_ptr": cat(self.l_ptr, np.int64), "l_idx": cat(self.l_idx, np.int64), "l_val": cat(self.l_val, float),
                "u_ptr": cat(self.u_ptr, np.int64), "u_idx": cat(self.u_idx, np.int64), "u_val": cat(self.u_val, float),
                "u_dinv": cat(self.dinv, float)}


def _strict(M: csr_matrix, lower: bool) -> csr_matrix:
    """The strictly lower (upper) part of a CSR matrix, explicit zeros kept out."""
    from scipy.sparse import csr_matrix

    coo = M.tocoo()
    keep = (coo.row > coo.col) if lower else (coo.row < coo.col)
    keep &= coo.data != 0.0
    out = csr_matrix((coo.data[keep], (coo.row[keep], coo.col[keep])), shape=M.shape)
    out.sort_indices()
    return out
