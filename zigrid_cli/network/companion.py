"""Companion models of the primitive branches (Dommel's method).

A primitive branch with element voltage ``u = w_f v_f + w_t v_t - e`` (``e`` the
series EMF) and current ``i`` (leaving node f) is replaced at every step by

    i_n = g u_n + h_n,        h_n = a i_{n-1} + b u_{n-1}

with ``(g, a, b)`` from the integration rule. Trapezoidal rule, step ``dt``:

- resistor R:       g = 1/R,              a = 0,                 b = 0
- inductor L:       g = dt/(2L),          a = 1,                 b = g
- capacitor C:      g = 2C/dt,            a = -1,                b = -g
- series R-L:       g = 1/(R + 2L/dt),    a = g (2L/dt - R),     b = g

Backward Euler over a *half* step ``dt/2`` (the critical damping adjustment, used
for the step after every topology change) gives the same ``g`` for every kind, so
the factorised matrix is reused; only the history changes:

- inductor:         a = 1,                b = 0
- capacitor:        a = 0,                b = -g
- series R-L:       a = g 2L/dt,          b = 0

In sinusoidal steady state at angular frequency w, with ``z = exp(j w dt)``, the
discrete branch is the admittance ``Y = (g + b/z) / (1 - a/z)``; for an inductor
this is ``1 / (j (2L/dt) tan(w dt/2))``, the known frequency warping of the
trapezoidal rule (relative error (w dt)^2/12: 3e-5 at 50 us and 60 Hz).
"""

from __future__ import annotations

import numpy as np

KIND_R, KIND_L, KIND_C, KIND_RL = 0, 1, 2, 3


def coefficients(kind: np.ndarray, r: np.ndarray, l: np.ndarray, c: np.ndarray, dt: float) -> np.ndarray:
    """Return an (n, 5) array of ``g, a_trap, b_trap, a_be, b_be`` for every branch."""
    n = kind.size
    out = np.zeros((n, 5))
    k = 2.0 / dt
    m = kind == KIND_R
    out[m, 0] = 1.0 / r[m]
    m = kind == KIND_L
    g = 1.0 / (k * l[m])
    out[m] = np.column_stack([g, np.ones_like(g), g, np.ones_like(g), np.zeros_like(g)])
    m = kind == KIND_C
    g = k * c[m]
    out[m] = np.column_stack([g, -np.ones_like(g), -g, np.zeros_like(g), -g])
    m = kind == KIND_RL
    g = 1.0 / (r[m] + k * l[m])
    out[m] = np.column_stack([g, g * (k * l[m] - r[m]), g, g * k * l[m], np.zeros_like(g)])
    return out


def discrete_admittance(coef: np.ndarray, omega: float, dt: float) -> np.ndarray:
    """Steady-state admittance of each branch as the trapezoidal rule sees it."""
    zi = np.exp(-1j * omega * dt)
    g, a, b = coef[:, 0], coef[:, 1], coef[:, 2]
    return (g + b * zi) / (1.0 - a * zi)
