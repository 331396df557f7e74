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
    """Flat block inverses: block ``c`` has nodes ``nodes[ptr[c]:ptr[c+1]]`` and its
    row-major inverse at ``inv[inv_ptr[c]: inv_ptr[c] + m*m]``."""

    ptr: np.ndarray
    nodes: np.ndarray
    inv_ptr: np.ndarray
    inv: np.ndarray

    @property
    def n_blocks(self) -> int:
        return int(self.ptr.size - 1)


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
    ptr = [0]
    nodes: list[int] = []
    inv_ptr = []
    inv: list[np.ndarray] = []
    off = 0
    for c in range(ncomp):
        members = np.flatnonzero(labels == c)
        block = G[np.ix_(members, members)]
        # A block that floats (no conductance to ground) is singular; say which nodes.
        scale = np.max(np.abs(block)) if block.size else 0.0
        if scale == 0.0 or np.linalg.cond(block) > 1e14:
            names = ", ".join(net.node_names[i] for i in members[:6])
            raise SimulationError(f"network has a part with no path to ground (nodes {names}{', ...' if members.size > 6 else ''})")
        nodes.extend(members.tolist())
        ptr.append(len(nodes))
        inv_ptr.append(off)
        inv.append(np.linalg.inv(block).ravel())
        off += members.size**2
    return Factor(
        ptr=np.array(ptr, dtype=np.int64),
        nodes=np.array(nodes, dtype=np.int64),
        inv_ptr=np.array(inv_ptr, dtype=np.int64),
        inv=np.concatenate(inv) if inv else np.zeros(0),
    )
