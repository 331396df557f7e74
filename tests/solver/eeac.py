"""Extended equal-area criterion (EEAC) on the classical model: an independent
estimate of the critical clearing time of a fault, for checking the EMT verdict.

Classical model (Anderson & Fouad ch. 2; Pavella, Ernst & Ruiz-Vega, "Transient
Stability of Power Systems: A Unified Approach", 2000): each machine is a constant
EMF E'_i behind X'd_i, loads are constant admittances at their power-flow
voltage, the network is Kron-reduced to the internal nodes (pre-fault, fault-on,
post-fault). The machines are split into a critical cluster C and the rest N; the
one-machine equivalent (OMIB) has

    M = M_C M_N / (M_C + M_N),    delta = delta_C - delta_N   (cluster COI angles)
    Pm = (M_N sum_C Pm_i - M_C sum_N Pm_j) / (M_C + M_N), likewise Pe(delta)
    M d^2 delta/dt^2 = Pm - Pe(delta),     M_i = 2 H_i / w_b

The fault-on trajectory is integrated to the clearing time t_c; the OMIB is
stable when its kinetic energy at t_c, M w_c^2 / 2, is below the decelerating area
of the post-fault curve, int_{delta_c}^{delta_u} (Pe_post - Pm) d delta, with
delta_u the unstable equilibrium. The critical clearing time is found by bisection
and the smallest over the candidate clusters is the CCT.
"""

from __future__ import annotations

import itertools

import numpy as np
from scipy.integrate import solve_ivp


def _ybus(grid, pf, skip_line=None, fault_mid_of=None, r_fault=0.0):
    idx = grid.bus_index()
    n = len(grid.buses)
    extra = 1 if fault_mid_of else 0
    Y = np.zeros((n + extra, n + extra), complex)

    def branch(f, t, z, b):
        y = 1 / z
        Y[f, f] += y + 0.5j * b
        Y[t, t] += y + 0.5j * b
        Y[f, t] -= y
        Y[t, f] -= y

    for ln in grid.lines:
        f, t = idx[ln.from_bus], idx[ln.to_bus]
        z = complex(ln.r_pu, ln.x_pu)
        if ln.label == skip_line:
            continue
        if ln.label == fault_mid_of:
            branch(f, n, z / 2, ln.b_pu / 2)
            branch(n, t, z / 2, ln.b_pu / 2)
            Y[n, n] += 1 / r_fault
        else:
            branch(f, t, z, ln.b_pu)
    for tr in grid.transformers:
        branch(idx[tr.from_bus], idx[tr.to_bus], complex(tr.r_pu, tr.x_pu), 0.0)
    for ld in grid.loads:
        Y[idx[ld.bus], idx[ld.bus]] += complex(ld.p_mw, -ld.q_mvar) / grid.s_base_mva / abs(pf.bus_v(ld.bus)) ** 2
    return Y


def _reduce(grid, Y, xd1):
    """Kron reduction to the machines' internal nodes."""
    idx = grid.bus_index()
    n = Y.shape[0]
    m = len(grid.units)
    Yf = np.zeros((n + m, n + m), complex)
    Yf[:n, :n] = Y
    for k, u in enumerate(grid.units):
        y = 1 / (1j * xd1[u.name])
        b = idx[u.bus]
        Yf[n + k, n + k] += y
        Yf[b, b] += y
        Yf[b, n + k] -= y
        Yf[n + k, b] -= y
    A, B, C, D = Yf[n:, n:], Yf[n:, :n], Yf[:n, n:], Yf[:n, :n]
    return A - B @ np.linalg.solve(D, C)


def critical_clearing_time(grid, pf, h, xd1, fault_line, r_fault_pu, t_max=1.0):
    """Return (CCT in s, critical cluster) of a mid-line fault cleared by tripping the line."""
    wb = 2 * np.pi * grid.frequency_hz
    names = [u.name for u in grid.units]
    E = np.array([pf.bus_v(u.bus) + 1j * xd1[u.name] * np.conj(pf.unit_s[u.name] / pf.bus_v(u.bus)) for u in grid.units])
    Emag, d0 = np.abs(E), np.angle(E)
    pm = np.array([pf.unit_s[n].real for n in names])  # lossless X'd: Pm = P at the terminal
    M = np.array([2 * h[n] / wb for n in names])
    Yf = _reduce(grid, _ybus(grid, pf, fault_mid_of=fault_line, r_fault=r_fault_pu), xd1)
    Yp = _reduce(grid, _ybus(grid, pf, skip_line=fault_line), xd1)

    def pe(Y, d):
        e = Emag * np.exp(1j * d)
        return (e * np.conj(Y @ e)).real

    best = (np.inf, None)
    for size in range(1, len(names)):
        for C in itertools.combinations(range(len(names)), size):
            c = np.zeros(len(names), bool)
            c[list(C)] = True
            mc, mn = M[c].sum(), M[~c].sum()
            mt = mc + mn
            meq = mc * mn / mt
            dc0 = np.sum(M[c] * d0[c]) / mc - np.sum(M[~c] * d0[~c]) / mn

            def angles(delta):
                s = delta - dc0
                return np.where(c, d0 + s * mn / mt, d0 - s * mc / mt)

            def omib(Y, delta):
                p = pe(Y, angles(delta))
                return (mn * p[c].sum() - mc * p[~c].sum()) / mt

            pm_eq = (mn * pm[c].sum() - mc * pm[~c].sum()) / mt

            def stable(tc):
                sol = solve_ivp(lambda t, x: [x[1], (pm_eq - omib(Yf, x[0])) / meq], (0, tc), [dc0, 0.0],
                                rtol=1e-9, atol=1e-12, max_step=1e-3)
                dl, wl = sol.y[0, -1], sol.y[1, -1]
                ke = 0.5 * meq * wl**2
                grid_d = np.linspace(dl, dl + 2 * np.pi, 4001)
                net = np.array([omib(Yp, x) for x in grid_d]) - pm_eq
                if wl < 0:  # swinging back already: not the forward-swing mode
                    return True
                # delta_u: where Pe - Pm, having been positive (past the stable
                # equilibrium), turns negative again; the area counts the accelerating
                # part below the stable equilibrium too.
                pos = np.flatnonzero(net > 0)
                if pos.size == 0:
                    return False  # no post-fault equilibrium at all
                after = np.flatnonzero(net[pos[0]:] < 0)
                if after.size == 0:
                    return True
                k = pos[0] + after[0]
                area = np.trapezoid(net[: k + 1], grid_d[: k + 1])
                return ke < area

            if not stable(t_max):
                lo, hi = 0.0, t_max
                if not stable(1e-4):
                    return 0.0, [names[i] for i in C]
                for _ in range(40):
                    mid = 0.5 * (lo + hi)
                    lo, hi = (mid, hi) if stable(mid) else (lo, mid)
                if lo < best[0]:
                    best = (lo, [names[i] for i in C])
    return best
