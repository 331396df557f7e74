"""Sinusoidal steady state of the *discretised* network, for initialisation.

With every EMF ``e = Re(E exp(j w t))`` sampled at the steps, the trapezoidal
recurrence ``i_n = g u_n + a i_{n-1} + b u_{n-1}`` has the exact periodic solution
``i_n = Re(I z^n)``, ``z = exp(j w dt)``, with ``I = Y u`` and the discrete
admittance ``Y = (g + b/z)/(1 - a/z)`` of each branch. Solving the nodal phasor
equations with those admittances and setting every branch's ``i_0, u_0`` from
them starts a run exactly on its periodic steady state: a run with no event stays
flat to round-off from the first step (the analog and discrete steady states
differ by O((w dt)^2), the method's own error).

A Bergeron line phase (network/bergeron.py) enters with the discrete two-port of
its interpolated delay; its conductances to ground are ordinary branches, so only
the history part (the two-port less ``1/Z`` on the diagonal) is added here. A
substep interface link (network/interface.py) likewise, with its exact delay (one
main step, a whole number of steps on either side); the branches of a substep run
at their own step (``branch_dt``).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from zigrid_cli.errors import SimulationError
from zigrid_cli.network.bergeron import two_port
from zigrid_cli.network.builder import Network
from zigrid_cli.network.companion import discrete_admittance
from zigrid_cli.network.factor import stamp
from zigrid_cli.network.interface import end_conductance, node_two_port


@dataclass(frozen=True)
class SteadyState:
    v: np.ndarray  # node voltage phasors
    i: np.ndarray  # branch current phasors (f -> t)
    u: np.ndarray  # branch element voltage phasors
    #: per Bergeron line phase, the end currents into the line (i_km, i_mk)
    tw_i: np.ndarray = field(default_factory=lambda: np.zeros((0, 2), dtype=complex))
    #: per substep interface link phase, the port currents (i_km, i_mk)
    link_i: np.ndarray = field(default_factory=lambda: np.zeros((0, 2), dtype=complex))


def steady_state(net: Network, coef: np.ndarray, omega: float, dt: float,
                 branch_dt: np.ndarray | None = None) -> SteadyState:
    """``coef`` rows of zero (open switches) are branches out of service; ``branch_dt``:
    each branch's step where they differ (a substep run), else ``dt`` for all."""
    y = discrete_admittance(coef, omega, dt if branch_dt is None else branch_dt)
    y[coef[:, 0] == 0.0] = 0.0
    n = net.n_nodes
    Y = np.zeros((n, n), dtype=complex)
    rhs = np.zeros(n, dtype=complex)
    e = np.zeros(net.n_branches, dtype=complex)
    has = net.src >= 0
    e[has] = net.emf[net.src[has]]
    third = net.x if net.x.size else None
    for k in range(net.n_branches):
        if y[k] == 0:
            continue
        stamp(Y, net, k, y[k], third)
        f, t = net.f[k], net.t[k]
        if f >= 0:  # a series EMF's injection (a delta winding has none)
            rhs[f] += net.wf[k] * y[k] * e[k]
        if t >= 0:
            rhs[t] += net.wt[k] * y[k] * e[k]
    ports = []
    for tw in net.travelling:
        yp = two_port(tw.zc, tw.r, tw.tau, dt, omega)
        ports.append(yp)
        g = 1.0 / (tw.zc + tw.r / 4)
        Y[tw.k, tw.k] += yp[0, 0] - g
        Y[tw.m, tw.m] += yp[1, 1] - g
        Y[tw.k, tw.m] += yp[0, 1]
        Y[tw.m, tw.k] += yp[1, 0]
    nodal = []
    for ln in net.interfaces:
        yn = node_two_port(ln, omega)
        nodal.append(yn)
        gk, gm = end_conductance(ln)
        Y[ln.k, ln.k] += yn[0, 0] - gk
        Y[ln.m, ln.m] += yn[1, 1] - gm
        Y[ln.k, ln.m] += yn[0, 1]
        Y[ln.m, ln.k] += yn[1, 0]
    try:
        v = np.linalg.solve(Y, rhs)
    except np.linalg.LinAlgError:
        raise SimulationError("steady state: the network phasor equations are singular") from None
    vf = np.where(net.f >= 0, v[np.maximum(net.f, 0)], 0.0)
    vt = np.where(net.t >= 0, v[np.maximum(net.t, 0)], 0.0)
    u = net.wf * vf + net.wt * vt - e
    if net.x.size:
        u = u + net.wx * np.where(net.x >= 0, v[np.maximum(net.x, 0)], 0.0)
    tw_i = np.zeros((len(ports), 2), dtype=complex)
    for j, (tw, yp) in enumerate(zip(net.travelling, ports)):
        tw_i[j] = yp @ np.array([v[tw.k], v[tw.m]])
    link_i = np.zeros((len(nodal), 2), dtype=complex)
    for j, ln in enumerate(net.interfaces):  # the port currents: node currents / weights
        link_i[j] = two_port(ln.zc, ln.r, ln.tau, ln.tau, omega) @ np.array([ln.wk * v[ln.k], ln.wm * v[ln.m]])
    return SteadyState(v=v, i=y * u, u=u, tw_i=tw_i, link_i=link_i)
