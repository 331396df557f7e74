"""Modes of a ringdown: the matrix-pencil fit of a sampled signal as damped sinusoids.

A signal after the last disturbance is modelled as a sum of exponentials::

    y(t_k) ≈ Σ_i R_i z_i^k,     z_i = exp(s_i T_s),   s_i = σ_i + j ω_i

and the poles ``z_i`` are the eigenvalues of the matrix pencil of its Hankel
matrix, filtered by a truncated SVD (Hua & Sarkar, IEEE Trans. ASSP 38(5), 1990;
the method behind the ringdown tools of power-system practice). Each complex pair
is a mode of frequency ``f = ω / 2π`` and damping ratio ``ζ = −σ / |s|``; its
amplitude ``2 |R|`` is the mode's peak at the window's first sample.

Numerical choices: the signal is block-averaged to ``FS_HZ`` (a mean over each
block, whose first zero is at the new sampling rate: the electromechanical band,
0.2-4 Hz, is kept, network and switching frequencies are removed) and its mean
taken out; the pencil parameter is a third of the samples (the noise-robust choice
of Hua & Sarkar); singular values below ``SV_REL`` of the largest are dropped
(model order at most ``MAX_ORDER``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

FS_HZ = 20.0
SV_REL = 1e-4
MAX_ORDER = 16
BAND_HZ = (0.2, 4.0)  # local and inter-area electromechanical modes; governors are slower


@dataclass(frozen=True)
class Mode:
    freq_hz: float
    zeta: float          # damping ratio (negative: growing)
    amplitude: float     # peak at the start of the window, in the signal's units

    @property
    def sigma(self) -> float:
        return -self.zeta * 2 * math.pi * self.freq_hz / math.sqrt(max(1e-12, 1 - self.zeta**2))


def decimate(t: np.ndarray, y: np.ndarray, fs: float = FS_HZ) -> tuple[np.ndarray, np.ndarray]:
    """Block means of ``y`` at the rate ``fs`` (the block's centre times)."""
    dt = float(np.median(np.diff(t)))
    n = max(1, int(round(1.0 / (fs * dt))))
    m = y.size // n
    if m == 0:
        return t[:0], y[:0]
    yb = y[: m * n].reshape(m, n).mean(axis=1)
    tb = t[: m * n].reshape(m, n).mean(axis=1)
    return tb, yb


def matrix_pencil(y: np.ndarray, ts: float) -> list[tuple[complex, complex]]:
    """(s_i, R_i) of every pole of the samples ``y`` taken every ``ts`` seconds."""
    n = y.size
    if n < 8:
        return []
    lp = n // 3
    hank = np.lib.stride_tricks.sliding_window_view(y, lp + 1)  # (n - lp) x (lp + 1)
    _, sv, vh = np.linalg.svd(hank, full_matrices=False)
    if sv[0] <= 0.0:
        return []
    order = int(min(MAX_ORDER, np.sum(sv > SV_REL * sv[0])))
    v = vh[:order].conj().T  # (lp + 1) x order
    z = np.linalg.eigvals(np.linalg.pinv(v[:-1]) @ v[1:]).astype(complex)
    z = z[np.abs(z) > 1e-9]
    vand = z[None, :] ** np.arange(n)[:, None]
    r, *_ = np.linalg.lstsq(vand, y.astype(complex), rcond=None)
    return [(complex(np.log(zi) / ts), complex(ri)) for zi, ri in zip(z, r)]


def modes(t: np.ndarray, y: np.ndarray, band: tuple[float, float] = BAND_HZ) -> list[Mode]:
    """The oscillatory modes of ``y(t)`` in ``band``, largest amplitude first."""
    tb, yb = decimate(t, y)
    if yb.size < 8:
        return []
    yb = yb - yb.mean()
    ts = float(tb[1] - tb[0])
    out = []
    for s, r in matrix_pencil(yb, ts):
        f = s.imag / (2 * math.pi)
        if f <= 0.0 or not band[0] <= f <= band[1]:
            continue  # each pair counted once, at its positive frequency
        zeta = -s.real / abs(s)
        # R is the amplitude at the first decimated sample; the mode's peak there is 2|R|
        out.append(Mode(float(f), float(zeta), float(2 * abs(r))))
    return sorted(out, key=lambda m: -m.amplitude)
