"""Synchronous-reference-frame PLL, run on recorded bus voltages.

Per sample ``k`` (step ``T_s``, the output interval), with the amplitude-invariant
alpha-beta components of the phase voltages::

    v_q   = (-v_a sin th + v_b cos th) / |v|          (normalised error, rad)
    w     = w_n + K_p v_q + x,    x += K_i v_q T_s     (PI)
    th   += w T_s

Gains from a bandwidth ``f_c`` (default 10 Hz) and damping 0.707: K_p = 2 z w_c,
K_i = w_c^2 (w_c = 2 pi f_c), well inside the discrete stability limit at 1 kHz.
The PLL is started locked (angle of the first sample, w = w_n). The measured bus
frequency is w / 2 pi.
"""

from __future__ import annotations

import numpy as np

from zigrid_cli._numba import jit


@jit
def _run(va, vb, th0, wn, ts, kp, ki, out):
    th = th0
    x = 0.0
    for k in range(va.size):
        mag = np.sqrt(va[k] * va[k] + vb[k] * vb[k])
        if k > 0:
            th += out[k - 1] * ts
        vq = 0.0
        if mag > 1e-6:
            vq = (-va[k] * np.sin(th) + vb[k] * np.cos(th)) / mag
        x += ki * vq * ts
        out[k] = wn + kp * vq + x


def pll_frequency_hz(abc: np.ndarray, ts: float, f_n: float, f_c: float = 10.0) -> np.ndarray:
    """Frequency (Hz) of each row of ``abc`` (shape (rows, 3)) sampled every ``ts`` s."""
    va = (2 * abc[:, 0] - abc[:, 1] - abc[:, 2]) / 3.0
    vb = (abc[:, 1] - abc[:, 2]) / np.sqrt(3.0)
    wc = 2 * np.pi * f_c
    out = np.empty(va.size)
    th0 = float(np.arctan2(vb[0], va[0])) if va.size else 0.0
    _run(np.ascontiguousarray(va), np.ascontiguousarray(vb), th0, 2 * np.pi * f_n, ts, 2 * 0.7071 * wc, wc * wc, out)
    return out / (2 * np.pi)
