"""Travelling-wave (Bergeron, Dommel) line: the constants and the discrete two-port.

Per phase, a line of total series ``R``, inductance ``L`` and capacitance ``C`` (per
unit, the whole length) has the surge impedance ``Z_c = sqrt(L/C)`` and the travel
time ``tau = sqrt(L C)``. The lossless line seen from its end k (the other end m,
``i_km`` the current from node k into the line) is exactly

    i_km(t) = v_k(t) / Z_c + I_k(t),     I_k(t) = -(v_m(t - tau) / Z_c + i_mk(t - tau))

(Dommel 1969): a conductance ``1/Z_c`` to ground and a current source that only
depends on the other end's past. The two ends share no matrix entry.

Losses as in EMTP's constant-parameter model: ``R/4`` at each end and ``R/2`` in
the middle of two lossless halves. Eliminating the middle gives, with
``Z = Z_c + R/4`` and ``h = (Z_c - R/4) / (Z_c + R/4)``,

    i_km(t) = v_k(t) / Z + I_k(t)
    I_k(t)  = (1+h)/2 (-v_m(t-tau)/Z - h i_mk(t-tau)) + (1-h)/2 (-v_k(t-tau)/Z - h i_km(t-tau))

(EMTP Theory Book, sec. 4.2.2); ``R = 0`` gives ``h = 1`` and the lossless form.

The past values at ``t - tau`` come from ring buffers of the stored steps by
linear interpolation between the two stored steps around ``t - tau``. With
``tau = (N + alpha) dt`` (``N >= 1``; the rule ``tau >= dt`` keeps the newest
sample needed at or before the last solved step), a sinusoid at ``w`` sees the
delay ``D = z^-N ((1 - alpha) + alpha z^-1)``, ``z = exp(j w dt)``, in place of
``exp(-j w tau)``: an amplitude error at most ``(w dt)^2 / 8`` (alpha = 1/2) and a
phase error ``O((w dt)^3)``. The steady state of the *discrete* model (what a
flat start needs) uses ``D``: :func:`two_port`.
"""

from __future__ import annotations

import math

import numpy as np


def constants(r: float, l: float, c: float) -> tuple[float, float, float]:
    """``(Z_c, tau, h)`` of a line of total ``R``, ``L``, ``C`` (per unit, pu*s)."""
    zc = math.sqrt(l / c)
    tau = math.sqrt(l * c)
    h = (zc - r / 4) / (zc + r / 4)
    return zc, tau, h


def interpolated_delay(tau: float, dt: float, omega: float) -> complex:
    """The delay ``tau`` as linear interpolation between steps of ``dt`` sees a
    sinusoid at ``omega`` (``exp(-j omega tau)`` in the limit dt -> 0)."""
    q = tau / dt
    n = math.floor(q)
    alpha = q - n
    z1 = np.exp(-1j * omega * dt)
    return complex(z1**n * ((1 - alpha) + alpha * z1))


def two_port(zc: float, r: float, tau: float, dt: float, omega: float) -> np.ndarray:
    """2x2 admittance ``[i_km, i_mk] = Y [v_k, v_m]`` of the discrete model in
    sinusoidal steady state (the conductance ``1/Z`` included)."""
    d = interpolated_delay(tau, dt, omega)
    z = zc + r / 4
    y = 1.0 / z
    h = (zc - r / 4) / (zc + r / 4)
    a, b = (1 + h) / 2, (1 - h) / 2
    # i_k + D (b h i_k + a h i_m) = y v_k - D y (a v_m + b v_k), and the mirror
    M = np.array([[1 + d * b * h, d * a * h], [d * a * h, 1 + d * b * h]])
    N = y * np.array([[1 - d * b, -d * a], [-d * a, 1 - d * b]])
    return np.linalg.solve(M, N)


def exact_two_port(r: float, l: float, c: float, omega: float) -> np.ndarray:
    """2x2 admittance of the exact distributed line (the analog reference)."""
    z = complex(r, omega * l)
    yc = 1j * omega * c
    gl = np.sqrt(z * yc)  # gamma times length
    zc = np.sqrt(z / yc)
    return np.array([[1 / (zc * np.tanh(gl)), -1 / (zc * np.sinh(gl))],
                     [-1 / (zc * np.sinh(gl)), 1 / (zc * np.tanh(gl))]])
