"""Compiled per-step stages of the synchronous units (machine + exciter + governor).

Interface to the network (voltage behind the interface reactance ``X_int``): each
unit is, per phase, the EMF ``e''_abc`` behind ``R_a + L_int`` (``L_int = X_int /
w_b``), a primitive branch from the bus to ground. In the rotor's dq frame, with
the space vector ``x_s = (2/3)(x_a + a x_b + a^2 x_c)`` and ``x_dq = x_s exp(-j theta)``,
``theta = w_b t + delta - pi/2`` (Sauer & Pai's convention: q axis on the internal
EMF in steady state), the stator (with its transients) reads

    psi_d = -X_int i_d + psi''_d,     psi_q = -X_int i_q + psi''_q
    v_dq  = -R_a i_dq - (X_int/w_b) d i_dq/dt - j w X_int i_dq + e''_dq
    e''_dq = j w psi''_dq + (1/w_b) d psi''_dq/dt

(``stator_speed_voltage: false`` in a machine's data puts w = 1 in that speed
voltage, as phasor-domain tools' stators do (ANDES's GENROU, PSS/E): then T_e = P_e
at any speed. It exists to compare with those tools; the default is the physics.)

so in the stationary frame ``v_abc = -R_a i_abc - L_int di_abc/dt + e''_abc`` exactly:
the network sees a plain R-L branch whose EMF the unit writes before each solve.
For GENROU with X''d = X''q (the 9-bus data) ``X_int = X''`` and the interface is
exact; for the two-axis model ``X_int = X'd`` and the saliency X'q - X'd enters
``psi''_q`` through the q-axis current, extrapolated from the two previous steps.

Integration of the unit states (rotor, exciter, governor), step ``h``: a
predictor-corrector, second order, explicit — every unit time constant is far
above the step (the fastest, T''d0 = 30 ms, is 600 steps of 50 us):

    predict   x* = x_n + h ((1 + r) f_n - r f_{n-1}),  r = h / (2 h_prev)   (AB2)
    network   e''(x*) -> solve -> i_{n+1}, v_{n+1}
    correct   x_{n+1} = x_n + h/2 (f_n + f(x*, i_{n+1}))                    (trapezoidal)
    evaluate  f_{n+1} = f(x_{n+1}, i_{n+1})

Limits (exciter V_R, governor valve) are non-windup: the state is clamped and its
derivative is zero while it pushes against the limit.

Implementation note: these functions take their arrays as arguments and index
rows as ``P[m, COL]``, never making row views or unpacking tuples inside the step:
each new array reference costs numba an atomic reference-count pair, which at
one step in 50 us would cost more than the arithmetic.
"""

from __future__ import annotations

from collections import namedtuple

import numpy as np

from zigrid_cli._numba import jit_inline
from zigrid_cli.network.columns import I
from zigrid_cli.network.frames import alpha_beta, set_emf_abc
from zigrid_cli.machines.layout import (
    CD, CQ, D, DELTA, ED1, EFD, EQ1, EXC_ON, GDT, GOV_ON, GPOWER, GT23, GVMAX, GVMIN, GX1, GX2, I2H, ID, IGR, IGT1,
    IGT3, IN_SERVICE, IQ, IQ_PREV, ITA, ITD10, ITD20, ITE, ITF, ITQ10, ITQ20, ITR, KA, KD1, KD2, KE, KFTF, KQ1,
    KQ2, MODEL, MODEL_TWO_AXIS, OMEGA, PE, PREF, PSI1D, PSI2Q, QE, RF, SEA, SEB, SPEEDV, TE_, THETA_C, THETA_S, TM,
    TR, VM, VR, VREF, VRMAX, VRMIN, VT, XD, XD1, XD2, XINT, XL, XQ, XQ1, XQ2,
)

#: P parameters, X states, F derivatives at the last step, FP the step before, XP
#: the predicted states, W scratch, A algebraic values; br the network branch of
#: each phase (computational index), node its bus node; hp[0] the previous step size.
Units = namedtuple("Units", "P X F FP XP W A br node hp")



@jit_inline
def _derivs(P, m, x, i_d, i_q, vt, se, wb, out, A):
    """State derivatives of unit ``m`` at states ``x[m]`` into ``out[m]`` (``se``: the
    exciter saturation factor, taken once per step); also writes Te and Tm into
    ``A[m]``. Divisions and ratios of parameters are precomputed (unit.derive)."""
    w = x[m, OMEGA]
    if P[m, MODEL] == MODEL_TWO_AXIS:
        out[m, EQ1] = (-x[m, EQ1] - (P[m, XD] - P[m, XD1]) * i_d + x[m, EFD]) * P[m, ITD10]
        out[m, ED1] = (-x[m, ED1] + (P[m, XQ] - P[m, XQ1]) * i_q) * P[m, ITQ10]
        out[m, PSI1D] = 0.0
        out[m, PSI2Q] = 0.0
        psid = -P[m, XD1] * i_d + x[m, EQ1]
        psiq = -P[m, XQ1] * i_q - x[m, ED1]
    else:  # GENROU, Sauer & Pai sixth-order model
        xd1l = P[m, XD1] - P[m, XL]
        xq1l = P[m, XQ1] - P[m, XL]
        out[m, EQ1] = (
            -x[m, EQ1] - (P[m, XD] - P[m, XD1]) * (i_d - P[m, CD] * (x[m, PSI1D] + xd1l * i_d - x[m, EQ1])) + x[m, EFD]
        ) * P[m, ITD10]
        out[m, PSI1D] = (-x[m, PSI1D] + x[m, EQ1] - xd1l * i_d) * P[m, ITD20]
        out[m, ED1] = (
            -x[m, ED1] + (P[m, XQ] - P[m, XQ1]) * (i_q - P[m, CQ] * (x[m, PSI2Q] + xq1l * i_q + x[m, ED1]))
        ) * P[m, ITQ10]
        out[m, PSI2Q] = (-x[m, PSI2Q] - x[m, ED1] - xq1l * i_q) * P[m, ITQ20]
        psid = -P[m, XD2] * i_d + P[m, KD1] * x[m, EQ1] + P[m, KD2] * x[m, PSI1D]
        psiq = -P[m, XQ2] * i_q - P[m, KQ1] * x[m, ED1] + P[m, KQ2] * x[m, PSI2Q]
    te = psid * i_q - psiq * i_d

    # Governor TGOV1: valve lag with non-windup limits, then (1 + s T2)/(1 + s T3).
    if P[m, GOV_ON] > 0.0:
        pin = P[m, PREF] - (w - 1.0) * P[m, IGR]
        d1 = (pin - x[m, GX1]) * P[m, IGT1]
        if (x[m, GX1] >= P[m, GVMAX] and d1 > 0.0) or (x[m, GX1] <= P[m, GVMIN] and d1 < 0.0):
            d1 = 0.0
        out[m, GX1] = d1
        out[m, GX2] = ((1.0 - P[m, GT23]) * x[m, GX1] - x[m, GX2]) * P[m, IGT3]
        tm = P[m, GT23] * x[m, GX1] + x[m, GX2] - P[m, GDT] * (w - 1.0)
        if P[m, GPOWER] > 0.0:
            tm = tm / w
    else:
        out[m, GX1] = 0.0
        out[m, GX2] = 0.0
        tm = P[m, PREF]

    out[m, DELTA] = wb * (w - 1.0)
    out[m, OMEGA] = (tm - te - P[m, D] * (w - 1.0)) * P[m, I2H]

    # Exciter IEEE Type 1 (DC1A): transducer lag, amplifier with non-windup limits,
    # exciter with saturation S_E = A exp(B Efd), rate feedback.
    if P[m, EXC_ON] > 0.0:
        vm = x[m, VM]
        if P[m, TR] > 0.0:
            out[m, VM] = (vt - vm) * P[m, ITR]
        else:
            out[m, VM] = 0.0
            vm = vt
        out[m, EFD] = (-(P[m, KE] + se) * x[m, EFD] + x[m, VR]) * P[m, ITE]
        dvr = (-x[m, VR] + P[m, KA] * x[m, RF] - P[m, KA] * P[m, KFTF] * x[m, EFD] + P[m, KA] * (P[m, VREF] - vm)) * P[m, ITA]
        if (x[m, VR] >= P[m, VRMAX] and dvr > 0.0) or (x[m, VR] <= P[m, VRMIN] and dvr < 0.0):
            dvr = 0.0
        out[m, VR] = dvr
        out[m, RF] = (-x[m, RF] + P[m, KFTF] * x[m, EFD]) * P[m, ITF]
    else:
        out[m, VM] = 0.0
        out[m, EFD] = 0.0
        out[m, VR] = 0.0
        out[m, RF] = 0.0
    A[m, TE_] = te
    A[m, TM] = tm


@jit_inline
def units_predict(t_new, h, wb, P, X, F, FP, XP, W, A, ubr, hp, d, f, rhs):
    """Predict the states at ``t_new``, write each unit's EMF and its injection."""
    r = h / (2.0 * hp[0])
    q = h / hp[0]
    for m in range(P.shape[0]):
        if A[m, IN_SERVICE] == 0.0:
            continue
        for s in range(X.shape[1]):
            XP[m, s] = X[m, s] + h * ((1.0 + r) * F[m, s] - r * FP[m, s])
            W[m, s] = F[m, s] + q * (F[m, s] - FP[m, s])  # derivative at t_new, extrapolated
        # subtransient fluxes behind X_int and their derivatives (transformer voltage)
        if P[m, MODEL] == MODEL_TWO_AXIS:
            diq = (A[m, IQ] - A[m, IQ_PREV]) / hp[0]
            dx = P[m, XQ1] - P[m, XINT]
            psid = XP[m, EQ1]
            psiq = -XP[m, ED1] - dx * (A[m, IQ] + h * diq)
            dpsid = W[m, EQ1]
            dpsiq = -W[m, ED1] - dx * diq
        else:
            psid = P[m, KD1] * XP[m, EQ1] + P[m, KD2] * XP[m, PSI1D]
            psiq = -P[m, KQ1] * XP[m, ED1] + P[m, KQ2] * XP[m, PSI2Q]
            dpsid = P[m, KD1] * W[m, EQ1] + P[m, KD2] * W[m, PSI1D]
            dpsiq = -P[m, KQ1] * W[m, ED1] + P[m, KQ2] * W[m, PSI2Q]
        # speed voltage with the rotor speed (EMT), or at 1 pu (the phasor tools' stator)
        w = XP[m, OMEGA] if P[m, SPEEDV] > 0.0 else 1.0
        ed = -w * psiq + dpsid / wb
        eq = w * psid + dpsiq / wb
        th = wb * t_new + XP[m, DELTA] - 0.5 * np.pi
        c = np.cos(th)
        s_ = np.sin(th)
        A[m, THETA_C] = c
        A[m, THETA_S] = s_
        set_emf_abc(ed * c - eq * s_, ed * s_ + eq * c, ubr[m, 0], ubr[m, 1], ubr[m, 2], d, f, rhs)


@jit_inline
def units_correct(h, wb, P, X, F, FP, XP, W, A, ubr, unode, hp, d, v):
    """Correct the states with the solved currents and terminal voltages."""
    for m in range(P.shape[0]):
        if A[m, IN_SERVICE] == 0.0:
            continue
        # generator currents leave the machine: minus the branch current (bus -> ground)
        isr, isi = alpha_beta(-d[ubr[m, 0], I], -d[ubr[m, 1], I], -d[ubr[m, 2], I])
        vsr, vsi = alpha_beta(v[unode[m, 0]], v[unode[m, 1]], v[unode[m, 2]])
        c = A[m, THETA_C]
        s_ = A[m, THETA_S]
        i_d = isr * c + isi * s_
        i_q = -isr * s_ + isi * c
        v_d = vsr * c + vsi * s_
        v_q = -vsr * s_ + vsi * c
        vt = np.sqrt(vsr * vsr + vsi * vsi)
        A[m, IQ_PREV] = A[m, IQ]
        A[m, ID] = i_d
        A[m, IQ] = i_q
        A[m, VT] = vt
        A[m, PE] = v_d * i_d + v_q * i_q
        A[m, QE] = v_q * i_d - v_d * i_q
        # saturation once per step, at the predicted field voltage (it moves slowly)
        se = P[m, SEA] * np.exp(P[m, SEB] * XP[m, EFD]) if P[m, SEA] > 0.0 else 0.0
        _derivs(P, m, XP, i_d, i_q, vt, se, wb, W, A)  # f(x*, i_{n+1})
        for s in range(X.shape[1]):
            X[m, s] += 0.5 * h * (F[m, s] + W[m, s])
        if P[m, EXC_ON] > 0.0:
            X[m, VR] = min(max(X[m, VR], P[m, VRMIN]), P[m, VRMAX])
        if P[m, GOV_ON] > 0.0:
            X[m, GX1] = min(max(X[m, GX1], P[m, GVMIN]), P[m, GVMAX])
        _derivs(P, m, X, i_d, i_q, vt, se, wb, W, A)  # f_{n+1}
        for s in range(X.shape[1]):
            FP[m, s] = F[m, s]
            F[m, s] = W[m, s]
    hp[0] = h
