"""Compiled stages of the EMFs that follow a bus voltage's angle (the injections of
P < 0 loads, components/load.py).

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
"""

from __future__ import annotations

from collections import namedtuple

import numpy as np

from zigrid_cli._numba import jit_inline
from zigrid_cli.network.frames import alpha_beta, set_emf_abc

#: br, node: (n, 3) computational branch indices and bus nodes of phases a, b, c;
#: E: (n, 2) the phasor's real and imaginary parts; theta0, itf: the voltage angle it
#: starts from and 1/T_f; psi: the followed angle (the state)
Followers = namedtuple("Followers", "br node E theta0 itf psi")


@jit_inline
def followers_emf(t_b, wb, br, E, psi, d, f, rhs):
    """Write each follower's EMF at ``t_b`` and add its injection to ``rhs``."""
    for j in range(psi.size):
        th = wb * t_b + psi[j]
        c = np.cos(th)
        s = np.sin(th)
        set_emf_abc(E[j, 0] * c - E[j, 1] * s, E[j, 0] * s + E[j, 1] * c, br[j, 0], br[j, 1], br[j, 2], d, f, rhs)


@jit_inline
def followers_track(t_b, h, wb, node, theta0, itf, psi, v):
    """One step of each follower's angle with the solved bus voltages."""
    c = np.cos(wb * t_b)
    s = np.sin(wb * t_b)
    for j in range(psi.size):
        vr, vi = alpha_beta(v[node[j, 0]], v[node[j, 1]], v[node[j, 2]])
        err = np.arctan2(vi * c - vr * s, vr * c + vi * s) - theta0[j] - psi[j]
        err -= 2.0 * np.pi * np.floor((err + np.pi) / (2.0 * np.pi))
        psi[j] += h * itf[j] * err
