"""The cascaded inner control's loops as a discrete-time linear model.

Written separately from the EMT kernel, for choosing the gains of
``inverters/inner/cascaded.py`` and for testing them. Per unit on the unit's rating,
in the control's dq frame (rotating at ω_b), deviations from a steady state:

    plant (exact over a step, zero-order hold on e):
        L di/dt  = e − v − (r + jω_b L) i                 filter inductor (x = ω_b L)
        C dv/dt  = i − i_g − jω_b C v                     filter capacitor (b = ω_b C)
        L_g di_g/dt = v − (R_g + jω_b L_g) i_g            grid: the step-up transformer,
                                                          line and a stiff bus, lumped
    control (from the step's measurements, applied over the next step):
        i* = k_ff i_g − k_pv v + ζ_v,  e = v + j x i + k_pi (i* − i) + ζ_i
        ζ_v ← ζ_v − h k_iv v,          ζ_i ← ζ_i + h k_ii (i* − i)

(the limiter is inactive for small deviations). ``poles`` returns the continuous
equivalents log(z)/h of the eigenvalues z of the one-step map.

Left out, compared with the EMT: the line charging (a second LC resonance near
800 Hz in the test system), loads, the outer loops, and the exact delay: here e
is held over the step after the one it was computed in (about 1.5 steps), the
kernel's trapezoidal network sees about 1. A model with the kernel's structure,
written for the review of this module, put the poles within 0.2 % (default gains)
and 5 % (the unstable setting of the tests) of these.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as sl

WB = 2 * np.pi * 60.0


def _c(z: complex) -> np.ndarray:
    """A complex gain as the 2 x 2 real matrix acting on (re, im)."""
    return np.array([[z.real, -z.imag], [z.imag, z.real]])


def poles(*, r: float = 0.005, x: float = 0.10, b: float = 0.05, r_g: float = 0.01, x_g: float = 0.1485,
          kp_v: float, ki_v: float, kp_i: float, ki_i: float, k_ff: float, h: float = 50e-6) -> np.ndarray:
    if not (b > 0 and x > 0 and x_g > 0):
        raise ValueError("the model needs a filter capacitor and inductor and a grid reactance (b, x, x_g > 0)")
    L, C, Lg = x / WB, b / WB, x_g / WB
    w = 1j * WB
    I2 = np.eye(2)
    A = np.zeros((6, 6))
    Bm = np.zeros((6, 2))
    A[0:2, 0:2], A[0:2, 2:4], Bm[0:2] = _c(-(r + w * L) / L), -I2 / L, I2 / L
    A[2:4, 0:2], A[2:4, 2:4], A[2:4, 4:6] = I2 / C, _c(-w + 0j), -I2 / C
    A[4:6, 2:4], A[4:6, 4:6] = I2 / Lg, _c(-(r_g + w * Lg) / Lg)
    # e and the integrators' rates as linear maps of [i, v, i_g, ζ_v, ζ_i]
    Ke = np.zeros((2, 10))
    Ke[:, 0:2] = _c(1j * x) - kp_i * I2
    Ke[:, 2:4] = (1.0 - kp_i * kp_v) * I2
    Ke[:, 4:6] = kp_i * k_ff * I2
    Ke[:, 6:8] = kp_i * I2
    Ke[:, 8:10] = I2
    Kz = np.zeros((4, 10))
    Kz[0:2, 2:4] = -ki_v * I2
    Kz[2:4, 0:2], Kz[2:4, 2:4], Kz[2:4, 4:6], Kz[2:4, 6:8] = -ki_i * I2, -ki_i * kp_v * I2, ki_i * k_ff * I2, ki_i * I2
    Ad = sl.expm(A * h)
    Bd = np.linalg.solve(A, Ad - np.eye(6)) @ Bm
    M = np.zeros((12, 12))
    M[0:6, 0:6], M[0:6, 10:12] = Ad, Bd  # the plant over the step, driven by the e held from the step before
    M[6:10, 0:10] = np.eye(4, 10, 6) + h * Kz
    M[10:12, 0:10] = Ke
    return np.log(np.linalg.eigvals(M).astype(complex)) / h


def worst_pole(x_g_scales=(0.5, 1.0, 4.0), **gains) -> complex:
    """The pole with the largest real part over grids of several strengths."""
    ps = np.concatenate([poles(x_g=0.1485 * s, **gains) for s in x_g_scales])
    return complex(ps[np.argmax(ps.real)])
