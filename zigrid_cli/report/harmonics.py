"""Fundamental phasors and distortion of full-rate waveforms (an inverter's current).

Over a window of whole fundamental cycles, each phase signal is fitted by least
squares with ``x(t) ≈ x_0 + Re(X e^{j w t})`` (``w`` the rated angular frequency):
``X`` is the fundamental phasor (amplitude), ``x_0`` the DC part, and the rest
``r(t) = x − x_0 − Re(X e^{j w t})`` everything else (harmonics, the PWM's
sidebands, interharmonics). The current's total harmonic distortion is

    THD = rms(r) / rms(Re(X e^{j w t})) = sqrt(2 mean(r²)) / |X|

(all frequencies but the fundamental and DC, up to half the step rate: what a
switching converter's THD needs; for whole cycles this is the DFT's sum over the
non-fundamental bins). Fundamental power per unit (amplitude-invariant phasors:
a balanced 1 pu set has amplitude 1)::

    P + jQ = (1/3) Σ_k V_k conj(I_k)
"""

from __future__ import annotations

import math

import numpy as np


def fundamental(t: np.ndarray, x: np.ndarray, omega: float) -> tuple[np.ndarray, np.ndarray]:
    """Fundamental phasors (one per column of ``x``) and the residuals, by least
    squares over the samples ``t`` (trimmed to whole cycles from the end)."""
    t, x = whole_cycles(t, x, omega)
    basis = np.column_stack([np.ones_like(t), np.cos(omega * t), np.sin(omega * t)])
    coef, *_ = np.linalg.lstsq(basis, x, rcond=None)
    resid = x - basis @ coef
    return coef[1] - 1j * coef[2], resid


def whole_cycles(t: np.ndarray, x: np.ndarray, omega: float) -> tuple[np.ndarray, np.ndarray]:
    """The samples of the last whole fundamental cycles (at least one; all if shorter)."""
    if t.size < 3:
        return t, x
    period = 2 * math.pi / omega
    step = t[1] - t[0]
    n = math.floor((t[-1] - t[0] + step) / period + 1e-6)  # each sample stands for one step
    if n < 1:
        return t, x
    keep = t > t[-1] - n * period + 0.5 * step
    return t[keep], x[keep]


def thd(t: np.ndarray, x: np.ndarray, omega: float) -> np.ndarray:
    """Total harmonic distortion of each column of ``x`` (a ratio, not percent)."""
    ph, resid = fundamental(t, x, omega)
    rms_r = np.sqrt(np.mean(resid**2, axis=0))
    return np.where(np.abs(ph) > 0, math.sqrt(2.0) * rms_r / np.abs(ph), np.nan)


def fundamental_power(v: np.ndarray, i: np.ndarray) -> complex:
    """P + jQ (pu) of three phase phasors of voltage and current."""
    return complex(np.sum(v * np.conj(i)) / 3.0)
