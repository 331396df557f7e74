"""Phasors from instantaneous three-phase quantities.

Amplitude-invariant scaling: a balanced set ``x_k = X cos(w t + phi - 2 pi k/3)``
has the positive-sequence phasor ``X exp(j phi)``:

    X_1(t) = (2/3) (x_a + a x_b + a^2 x_c) exp(-j w t),   a = exp(j 2 pi / 3)

which for a per-unit network is the RMS per-unit positive-sequence value.
"""

from __future__ import annotations

import numpy as np

A = np.exp(2j * np.pi / 3)


def positive_sequence(abc: np.ndarray, t: np.ndarray, omega: float) -> np.ndarray:
    """``abc`` of shape (rows, 3) -> complex phasor per row in the frame rotating at ``omega``."""
    return (2.0 / 3.0) * (abc[:, 0] + A * abc[:, 1] + A * A * abc[:, 2]) * np.exp(-1j * omega * t)


def fundamental(x: np.ndarray, t: np.ndarray, omega: float) -> complex:
    """Fundamental-frequency phasor (peak) ``X`` of samples ``x(t) ~ Re(X exp(j w t)) + c``.

    A least-squares fit of cosine, sine and a constant over the window: exact for a
    sinusoid riding on a DC offset (which a bolted fault through lossless branches
    keeps for ever), whatever the window length and step.
    """
    if x.size < 4:
        raise ValueError("need at least four samples")
    A = np.column_stack([np.cos(omega * t), -np.sin(omega * t), np.ones_like(t)])
    (xr, xi, _), *_ = np.linalg.lstsq(A, x, rcond=None)
    return complex(xr, xi)


def positive_sequence_rms(abc: np.ndarray, t: np.ndarray, omega: float) -> np.ndarray:
    """Positive-sequence RMS magnitude over a sliding window of one cycle (2 pi / omega).

    The phasor of the frame rotating at ``omega`` is averaged over the cycle before
    each sample: the negative sequence (which turns at -2 omega in that frame) and
    any harmonic cancel exactly, as in an RMS meter with a one-cycle window; a step
    change shows after one cycle. Before the first sample the signal is taken as it
    was at the first sample (the run starts in steady state).
    """
    z = positive_sequence(abc, t, omega)
    if z.size < 2:
        return np.abs(z)
    period = 2 * np.pi / omega
    # cumulative trapezoidal integral, then the integral over [t - T, t] by interpolation
    cum = np.concatenate([[0.0 + 0.0j], np.cumsum(0.5 * (z[1:] + z[:-1]) * np.diff(t))])
    back = t - period
    inside = back >= t[0]
    past = np.where(inside, np.interp(back, t, cum.real) + 1j * np.interp(back, t, cum.imag),
                    (back - t[0]) * z[0])  # before t0: the steady state at t0
    return np.abs((cum - past) / period)
