"""From the control's voltage reference to the three modulating voltages.

The control gives the bridge voltage it wants as a space vector ``v* = v_r + j v_i``
(pu of the AC phase peak, amplitude-invariant). The phase references are its
projections, plus, optionally, the third harmonic that widens the linear range of
a sine-triangle modulator by 2/√3 (it is a zero-sequence voltage: a three-wire
bridge does not pass it to the currents)::

    v*_a = v_r,   v*_b = −v_r/2 + (√3/2) v_i,   v*_c = −v_r/2 − (√3/2) v_i
    z    = −(|v*|/6) cos 3φ = −(4 v_r³/|v*|² − 3 v_r)/6          (third harmonic)

The bridge's linear range is ``|v*_k + z| ≤ v_dc V_dc,n / 2`` per phase.
"""

from __future__ import annotations

from zigrid_cli._numba import jit_inline, jit_inline_py
from zigrid_cli.inverters import layout as L
from zigrid_cli.network.frames import SQ3_2

K = L.PAR.take("converter", "THIRD")


@jit_inline_py
def references(Q, m, vr, vi):
    """The modulating voltages (a, b, c) of the space vector ``vr + j vi``."""
    va = vr
    vb = -0.5 * vr + SQ3_2 * vi
    vc = -0.5 * vr - SQ3_2 * vi
    if Q[m, K.THIRD] > 0.0:
        m2 = vr * vr + vi * vi
        if m2 > 0.0:
            z = -(4.0 * vr * vr * vr / m2 - 3.0 * vr) / 6.0
            va += z
            vb += z
            vc += z
    return va, vb, vc


@jit_inline
def hold(B, m, va, vb, vc):
    B[m, L.REF_A] = va
    B[m, L.REF_B] = vb
    B[m, L.REF_C] = vc
