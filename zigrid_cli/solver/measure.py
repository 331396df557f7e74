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
