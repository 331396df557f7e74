"""Compiled stages of the EMFs that follow a bus voltage's angle (the injections of
P < 0 loads, components/load.py), of the ZIP loads' EMFs (components/zip_load.py)
and of the induction motors' (``Z[j, 0] = 2``, components/motor_load.py: their EMF
is their state E', which they advance with their slip after each solve).

Each follower is a balanced three-phase EMF of phasor ``E`` (phase a, at t = 0)
behind its branches' reactance, turned by an angle ``psi`` that follows the bus
voltage's angle relative to the rated-frequency frame, through a first-order lag
``T_f``::

    e_s(t)  = E exp(j (w_b t + psi))                       (space vector of e_abc)
    theta_v = arg(v_s exp(-j w_b t))                       (v_s: the bus voltage's space vector)
    psi'    = wrap(theta_v - theta_v0 - psi) / T_f         (wrap: into (-pi, pi])

``theta_v0`` is the bus voltage's angle in the network's steady state at the start
(within 1e-5 rad of the power flow's), so ``psi`` starts at its equilibrium, 0, and
the source at its power-flow injection. Before the solve the EMF is written for the
step's end (``followers_emf``); after it, ``psi`` takes one forward-Euler step with
the solved voltage (``followers_track``; T_f = 0.1 s is 2000 steps of 50 us). In a
frequency excursion the bus angle drifts at 2 pi delta_f: psi follows with a lag of
2 pi delta_f T_f (2.5 deg at 70 mHz).

A follower with ``Z[j, 0] > 0`` is a ZIP load's I and P parts (components/zip_load.py):
its EMF's magnitude is set too, before each solve, from two more states of
``zs[j]``: ``vm``, the bus voltage's space-vector magnitude through a lag
``1/Z[j, 4]``, and ``dw``, the followed angle's rate ``psi'`` (the bus frequency's
deviation, rad/s) through the same lag. With ``v = vm / V0`` and ``r = 1 + dw/w_b``
the parts draw (below ``v_brk`` the I and P parts as an impedance)::

    P = [Pi v_i + Pp v_p] r^k_pf + Pz v^2 (r^k_pf - 1)
    Q = [Qi v_i + Qp v_p] r^k_qf + Qz v^2 (r^k_qf - r^n_q)
    v_i = v, v_p = 1 (v >= v_brk);  v_i = v^2 / v_brk, v_p = (v / v_brk)^2 (below)

(the Pz, Qz terms: the frequency correction of the load's constant-impedance
part, whose own reactance varies as r^n_q, n_q = -1 inductive, +1 capacitive) and
the EMF behind the reactance X (r X at the followed frequency) is
``E = exp(j theta_v0) (vm - j r X conj(P + jQ) / vm)``
turned by ``psi``: the current the network sees is that load's current at the
filtered voltage, plus ``(v_filtered - v) / (j X)``. Followers with ``Z[j, 0] = 0``
take the code above unchanged (their arithmetic is that of before).
"""

from __future__ import annotations

from collections import namedtuple

import numpy as np

from zigrid_cli._numba import jit_inline
from zigrid_cli.network.frames import alpha_beta, set_emf_abc

#: br, node: (n, 3) computational branch indices and bus nodes of phases a, b, c;
#: E: (n, 2) the phasor's real and imaginary parts; theta0, itf: the voltage angle it
#: starts from and 1/T_f; psi: the followed angle (the state); Z: (n, N_Z) the ZIP
#: parameters (row of zeros: an angle follower only); zs: (n, N_ZS) vm and dw (ZIP states), or a
#: motor's EMF behind its branch (re, im: E' third order, E'' fifth), its slip and, fifth
#: order, its E' (re, im)
Followers = namedtuple("Followers", "br node E theta0 itf psi Z zs")
#: What carries from one step to the next (analysis/floquet.py; solver/kernel.py's
#: BRANCH_STEP_STATE says how): the EMF phasors (a ZIP load rewrites its own), the
#: followed angles and the ZIP loads' and motors' states.
FOLLOWER_STEP_STATE = {"E": None, "psi": None, "zs": None}

#: columns of ``Followers.Z`` (Z_ON: 0 an angle follower, ZIP_ON a ZIP load, MOTOR_ON a motor)
Z_ON, Z_V0, Z_X, Z_VBRK, Z_ITV, Z_PI, Z_PP, Z_PZ, Z_QI, Z_QP, Z_QZ, Z_KPF, Z_KQF, Z_NQ = range(14)
#: a motor's (components/motor_load.py; system pu): R_s, the stator branch's reactance (X',
#: or X'' fifth order), X_0 - X', 1/T'_0, 2H, T_m0, the torque's exponent k, the slip s_0
#: at which T_m = T_m0, the order (3, 5) and, fifth order, X' - X'' and 1/T''_0; its
#: states in ``zs``: the EMF behind the branch (re, im), s, and fifth order E' (re, im)
M_RS, M_XP, M_DX, M_IT0, M_2H, M_TM0, M_K, M_S0, M_ORD, M_DX2, M_IT2 = range(14, 25)
N_Z = 25
N_ZS = 5
ZIP_ON, MOTOR_ON = 1.0, 2.0


@jit_inline
def _zip_emf(j, wb, E, theta0, Z, zs):
    """The ZIP follower ``j``'s EMF phasor (module docstring) into ``E[j]``."""
    vm = max(zs[j, 0], 1e-6)
    v = vm / Z[j, Z_V0]
    vb = Z[j, Z_VBRK]
    if v >= vb:
        vi = v
        vp = 1.0
    else:
        vi = v * v / vb
        vp = (v / vb) ** 2
    r = 1.0 + zs[j, 1] / wb
    fp = r ** Z[j, Z_KPF]
    fq = r ** Z[j, Z_KQF]
    p = (Z[j, Z_PI] * vi + Z[j, Z_PP] * vp) * fp + Z[j, Z_PZ] * v * v * (fp - 1.0)
    q = (Z[j, Z_QI] * vi + Z[j, Z_QP] * vp) * fq + Z[j, Z_QZ] * v * v * (fq - r ** Z[j, Z_NQ])
    x = Z[j, Z_X] * r  # the branch's reactance at the followed frequency
    er = vm - x * q / vm
    ei = -x * p / vm
    c = np.cos(theta0[j])
    s = np.sin(theta0[j])
    E[j, 0] = er * c - ei * s
    E[j, 1] = er * s + ei * c


@jit_inline
def followers_emf(t_b, wb, br, E, psi, theta0, Z, zs, d, f, rhs):
    """Write each follower's EMF at ``t_b`` and add its injection to ``rhs``."""
    for j in range(psi.size):
        if Z[j, Z_ON] == ZIP_ON:
            _zip_emf(j, wb, E, theta0, Z, zs)
        elif Z[j, Z_ON] == MOTOR_ON:
            E[j, 0], E[j, 1] = zs[j, 0], zs[j, 1]  # the motor's E' (it does not turn: psi stays 0)
        th = wb * t_b + psi[j]
        c = np.cos(th)
        s = np.sin(th)
        set_emf_abc(E[j, 0] * c - E[j, 1] * s, E[j, 0] * s + E[j, 1] * c, br[j, 0], br[j, 1], br[j, 2], d, f, rhs)


@jit_inline
def followers_track(t_b, h, wb, node, theta0, itf, psi, Z, zs, v):
    """One step of each follower's angle (and a ZIP follower's filtered voltage
    magnitude and frequency) with the solved bus voltages."""
    c = np.cos(wb * t_b)
    s = np.sin(wb * t_b)
    for j in range(psi.size):
        vr, vi = alpha_beta(v[node[j, 0]], v[node[j, 1]], v[node[j, 2]])
        err = np.arctan2(vi * c - vr * s, vr * c + vi * s) - theta0[j] - psi[j]
        err -= 2.0 * np.pi * np.floor((err + np.pi) / (2.0 * np.pi))
        psi[j] += h * itf[j] * err
        if Z[j, Z_ON] == ZIP_ON:
            a = h * Z[j, Z_ITV]
            zs[j, 0] += a * (np.sqrt(vr * vr + vi * vi) - zs[j, 0])
            zs[j, 1] += a * (itf[j] * err - zs[j, 1])
        elif Z[j, Z_ON] == MOTOR_ON:
            _motor_step(j, h, wb, vr * c + vi * s, vi * c - vr * s, Z, zs)


@jit_inline
def _relax(xr, xi, fr, fi, it, w, decay, c, s):
    """One step of ``dX/dt = -(it + j w) X + it F`` (F = fr + j fi held over the
    step), exactly: ``X_ss + exp(-(it + j w) h) (X - X_ss)``, X_ss = it F / (it + j w);
    ``decay, c, s``: exp(-it h), cos(w h), sin(w h)."""
    k = it / (it * it + w * w)
    sr = k * (fr * it + fi * w)
    si = k * (fi * it - fr * w)
    dr, di = xr - sr, xi - si
    return sr + decay * (dr * c + di * s), si + decay * (di * c - dr * s)


@jit_inline
def _motor_step(j, h, wb, vr, vi, Z, zs):
    """One step of motor ``j``'s EMFs and slip at the bus voltage phasor (vr, vi)
    (components/motor_load.py: the equations, and why the EMFs' step is exact)."""
    er, ei, sl = zs[j, 0], zs[j, 1], zs[j, 2]
    rs, xp = Z[j, M_RS], Z[j, M_XP]
    z2 = rs * rs + xp * xp
    ar, ai = vr - er, vi - ei
    ir, ii = (ar * rs + ai * xp) / z2, (ai * rs - ar * xp) / z2  # I = (V - E) / (R_s + jX)
    te = er * ir + ei * ii
    dx, it0 = Z[j, M_DX], Z[j, M_IT0]
    w = wb * sl
    c = np.cos(w * h)
    s = np.sin(w * h)
    if Z[j, M_ORD] == 5.0:
        e1r, e1i = zs[j, 3], zs[j, 4]
        dx2, it2 = Z[j, M_DX2], Z[j, M_IT2]
        e1r, e1i = _relax(e1r, e1i, -dx * ii, dx * ir, it0, w, np.exp(-it0 * h), c, s)
        dr, di = _relax(er - zs[j, 3], ei - zs[j, 4], -dx2 * ii, dx2 * ir, it2, w, np.exp(-it2 * h), c, s)
        zs[j, 3] = e1r
        zs[j, 4] = e1i
        zs[j, 0] = e1r + dr
        zs[j, 1] = e1i + di
    else:
        zs[j, 0], zs[j, 1] = _relax(er, ei, -dx * ii, dx * ir, it0, w, np.exp(-it0 * h), c, s)
    tm = Z[j, M_TM0] * ((1.0 - sl) / (1.0 - Z[j, M_S0])) ** Z[j, M_K]
    zs[j, 2] = min(sl + h * (tm - te) / Z[j, M_2H], 1.0)  # no load turns the rotor backwards
