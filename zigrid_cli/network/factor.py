"""Assemble the nodal conductance matrix and factorise it per connected component.

``G v = rhs`` is assembled from the companion conductances (``G[f,f] += w_f^2 g``,
``G[f,t] += w_f w_t g``, ...). Without mutual coupling the matrix falls apart into
independent blocks (one per phase for a transposed network, more where switches
are open); each block is inverted densely once per topology and every step is a
small matrix-vector product per block. For the 9-bus system that is three 9x9
products instead of one 27x27 solve.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from zigrid_cli.errors import SimulationError
from zigrid_cli.network.builder import Network


@dataclass(frozen=True)
class Factor:
    """Block inverses, flat. Blocks with the same matrix (the three phases of a
    balanced network) share one inverse: inverse ``u`` (size ``m = size[u]``) serves
    the node sets ``set_ptr[u] .. set_ptr[u+1]-1``; set ``s`` has the nodes
    ``nodes[node_ptr[s] : node_ptr[s] + m]``. Each inverse is stored column-major
    with its leading dimension ``ld = 4 ceil(m / 4)`` (rows beyond ``m`` zero):
    element (r, j) at ``inv[inv_ptr[u] + j ld + r]``, so that the solve takes the
    rows in tiles of four, each column of a tile one contiguous load
    (solver/kernel.py ``_solve``)."""

    size: np.ndarray
    inv_ptr: np.ndarray
    inv: np.ndarray
    set_ptr: np.ndarray
    node_ptr: np.ndarray
    nodes: np.ndarray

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
        return self.inv[self.inv_ptr[u] : self.inv_ptr[u] + m * ld].reshape(m, ld)[:, :m].T

    def block_sizes(self) -> list[int]:
        return [int(self.size[u]) for u in range(self.n_inverses) for _ in range(self.set_ptr[u], self.set_ptr[u + 1])]


def assemble(net: Network, g: np.ndarray) -> np.ndarray:
    n = net.n_nodes
    G = np.zeros((n, n))
    for k in np.flatnonzero(g):
        f, t, wf, wt = net.f[k], net.t[k], net.wf[k], net.wt[k]
        if f >= 0:
            G[f, f] += wf * wf * g[k]
        if t >= 0:
            G[t, t] += wt * wt * g[k]
        if f >= 0 and t >= 0:
            G[f, t] += wf * wt * g[k]
            G[t, f] += wf * wt * g[k]
    return G


def factorise(net: Network, g: np.ndarray) -> Factor:
    """Invert each connected block of ``G``; a block with no path to ground is an error."""
    G = assemble(net, g)
    n = net.n_nodes
    rows, cols = np.nonzero(G)
    ncomp, labels = connected_components(coo_matrix((np.ones(rows.size), (rows, cols)), shape=(n, n)), directed=False)
    # Group the blocks by their matrix, bit for bit.
    groups: dict[tuple[int, bytes], list[np.ndarray]] = {}
    mats: dict[tuple[int, bytes], np.ndarray] = {}
    for c in range(ncomp):
        members = np.flatnonzero(labels == c)
        block = G[np.ix_(members, members)]
        # A block that floats (no conductance to ground) is singular; say which nodes.
        scale = np.max(np.abs(block)) if block.size else 0.0
        if scale == 0.0 or np.linalg.cond(block) > 1e14:
            names = ", ".join(net.node_names[i] for i in members[:6])
            raise SimulationError(f"network has a part with no path to ground (nodes {names}{', ...' if members.size > 6 else ''})")
        key = (members.size, block.tobytes())
        groups.setdefault(key, []).append(members)
        mats[key] = block
    size, inv_ptr, inv, set_ptr, node_ptr, nodes = [], [], [], [0], [], []
    off = 0
    for key, sets in groups.items():
        m = key[0]
        size.append(m)
        inv_ptr.append(off)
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
        size=i64(size), inv_ptr=i64(inv_ptr), inv=np.concatenate(inv), set_ptr=i64(set_ptr),
        node_ptr=i64(node_ptr), nodes=i64(nodes),
    )
