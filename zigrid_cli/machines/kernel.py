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
predictor-corrector, second order, explicit — the unit time constants are far
above the step (the fastest of the 9-bus data, T''d0 = 30 ms, is 600 steps of 50 us):

    predict   x* = x_n + h ((1 + r) f_n - r f_{n-1}),  r = h / (2 h_prev)   (AB2)
    network   e''(x*) -> solve -> i_{n+1}, v_{n+1}
    correct   x_{n+1} = x_n + h/2 (f_n + f(x*, i_{n+1}))                    (trapezoidal)
    evaluate  f_{n+1} = f(x_{n+1}, i_{n+1})           (PECE; PEC: f_{n+1} = f(x*, i_{n+1}))

The final evaluation (PECE) is the unit's second derivative evaluation per step,
a fifth of the unit's cost. Without it (PEC) the method is still second order but
its stability region is smaller: on y' = lambda y, z = h lambda, PEC holds for
|z| <= 0.5 in the left half plane (0.5 on the negative real axis, 0.64 at 95
degrees), PECE for |z| <= 1.33 (2 on the real axis). Each unit gets PEC when the
eigenvalues of its state Jacobian at the initial point (``unit_jacobians``, with
its currents held: the network's coupling adds a little) are within |z| <= 1/8,
a quarter of that bound, and PECE otherwise (``P[m, PECE]``, set by
unit.choose_evaluation). Every unit of the shipped grids is PEC at 50 us (h
|lambda|max from 0.0025, the 9-bus's transducers, to 0.055, the Tayyebi grid's).

Limits on states (exciter regulators, governor valve) are non-windup: the state is
clamped and its derivative is zero while it pushes against the limit; limits on
signals (input limiters, output clamps) clamp the signal. Exciters and the
stabiliser are dispatched on the integer model codes of ``P[m, EXC]`` and
``P[m, PSS]`` (layout.py). A unit's derivatives beyond its first ``P[m, NX]``
states (a unit with IEEET1 and no stabiliser: 12) are never written and stay zero,
so the state loops, which run over every column of every unit at once, leave
those states as they are.

Implementation note: these functions take their arrays as arguments and index
rows as ``P[m, COL]``, never making row views or unpacking tuples inside the step:
each new array reference costs numba an atomic reference-count pair, which at
one step in 50 us would cost more than the arithmetic.
"""

from __future__ import annotations

from collections import namedtuple

import numpy as np

from zigrid_cli._numba import jit, jit_inline
from zigrid_cli.network.columns import I
from zigrid_cli.network.frames import alpha_beta, set_emf_abc, turned_frame
from zigrid_cli.machines import layout as L
from zigrid_cli.machines.layout import (
    CD, CQ, D, DELTA, ED1, EFD, EQ1, GDT, GOV_ON, GPOWER, GQD, GSA, GSB, GT23, GVMAX, GVMIN, GX1, GX2, I2H, ID, IGR, IGT1,
    IGT3, IN_SERVICE, IQ, IQ_PREV, ITD10, ITD20, ITQ10, ITQ20, KD1, KD2, KQ1, KQ2, MODEL, MODEL_TWO_AXIS, NX, OMEGA, PE,
    PECE, PREF, PSI1D, PSI2Q, QE, SEA, SEB, SPEEDV, TE_, THETA_C, THETA_D, THETA_N, THETA_S, THETA_T,
    TM, VT, XD, XD1, XD2, XINT, XL, XQ, XQ1, XQ2,
)

#: P parameters, X states, F derivatives at the last step, FP the step before, XP
#: the predicted states, W scratch, A algebraic values; br the network branch of
#: each phase (computational index), node its bus node; hp[0] the previous step size;
#: xf, ff, fpf, xpf, wf: X, F, FP, XP, W as flat views of the same memory (the state
#: updates of every unit in one loop, below).
Units = namedtuple("Units", "P X F FP XP W A br node hp xf ff fpf xpf wf")



@jit_inline
def _lag_aw(P, m, x, out, col, ku, it, lo, hi):
    """Output of a lag ``K/(1 + sT)`` with non-windup limits [lo, hi] whose state is
    ``x[m, col]`` (``it`` = 1/T; T = 0: the clamped gain, no state); its derivative
    into ``out[m, col]``."""
    if it > 0.0:
        y = x[m, col]
        d = (ku - y) * it
        if (y >= hi and d > 0.0) or (y <= lo and d < 0.0):
            d = 0.0
        out[m, col] = d
        return y
    out[m, col] = 0.0
    return min(max(ku, lo), hi)


@jit_inline
def _lead_lag(P, m, x, out, u):
    """Output of the exciter's lead-lag ``(1 + s T_C)/(1 + s T_B)`` (state ``XLL``;
    T_B = 0: a unit gain, as ANDES's zero_out)."""
    out[m, L.XLL] = (u - x[m, L.XLL]) * P[m, L.ITB]
    return x[m, L.XLL] + P[m, L.LLR] * (u - x[m, L.XLL])


@jit_inline
def _exciter(P, m, x, vt, v_d, v_q, i_d, i_q, w, xadifd, vs, se, out):
    """Exciter derivatives into ``out[m]``; returns the field voltage it applies.
    ``vs`` the stabiliser's output (added at the summing junction), ``xadifd`` the
    machine's field current X_ad I_fd (pu field voltage), ``se`` IEEET1's saturation."""
    exc = P[m, L.EXC]
    vm = x[m, L.VM]
    if P[m, L.TR] > 0.0:
        out[m, L.VM] = (vt - vm) * P[m, L.ITR]
    else:
        out[m, L.VM] = 0.0
        vm = vt
    if exc == L.EXC_IEEET1:
        # IEEE Type 1 (DC1A): amplifier with non-windup limits, exciter with
        # saturation S_E = A exp(B Efd), rate feedback
        out[m, L.EFD] = (-(P[m, L.KE] + se) * x[m, L.EFD] + x[m, L.VR]) * P[m, L.ITE]
        dvr = (-x[m, L.VR] + P[m, L.KA] * x[m, L.RF] - P[m, L.KA] * P[m, L.KFTF] * x[m, L.EFD]
               + P[m, L.KA] * (P[m, L.VREF] - vm + vs)) * P[m, L.ITA]
        if (x[m, L.VR] >= P[m, L.VRMAX] and dvr > 0.0) or (x[m, L.VR] <= P[m, L.VRMIN] and dvr < 0.0):
            dvr = 0.0
        out[m, L.VR] = dvr
        out[m, L.RF] = (-x[m, L.RF] + P[m, L.KFTF] * x[m, L.EFD]) * P[m, L.ITF]
        return x[m, L.EFD]
    if exc == L.EXC_DC2:
        # EXDC2 / IEEEX1: lead-lag, regulator lag with non-windup limits (times V_t
        # for IEEEX1), exciter with quadratic saturation, washout feedback
        vp = x[m, L.EFD]
        out[m, L.XI] = 0.0
        out[m, L.RF] = (vp - x[m, L.RF]) * P[m, L.ITF]
        vi = P[m, L.VREF] - vm - P[m, L.KFTF] * (vp - x[m, L.RF]) + vs
        va = _lead_lag(P, m, x, out, vi)
        k = vt if P[m, L.VTLIM] > 0.0 else 1.0
        vr = _lag_aw(P, m, x, out, L.VR, P[m, L.KA] * va, P[m, L.ITA], k * P[m, L.VRMIN], k * P[m, L.VRMAX])
        sat = P[m, L.SQB] * (vp - P[m, L.SQA]) ** 2 if vp > P[m, L.SQA] else 0.0
        out[m, L.EFD] = (vr - P[m, L.KE] * vp - sat) * P[m, L.ITE]
        return vp * w if P[m, L.WMULT] > 0.0 else vp
    if exc == L.EXC_SEXS:
        # SEXS: lead-lag T_A/T_B, then K/(1 + s T_E) with non-windup limits [E_min, E_max]
        out[m, L.VR] = 0.0
        out[m, L.RF] = 0.0
        out[m, L.XI] = 0.0
        va = _lead_lag(P, m, x, out, P[m, L.VREF] - vm + vs)
        return _lag_aw(P, m, x, out, L.EFD, P[m, L.KA] * va, P[m, L.ITE], P[m, L.VRMIN], P[m, L.VRMAX])
    if exc == L.EXC_EXST1:
        # EXST1: input limiter, lead-lag, regulator lag (no limits on its state), rate
        # feedback washout, output limited to [V_Rmin, V_Rmax] - K_C X_ad I_fd
        out[m, L.EFD] = 0.0
        out[m, L.XI] = 0.0
        vr = x[m, L.VR]
        vi = P[m, L.VREF] - vm - P[m, L.KFTF] * (vr - x[m, L.RF]) + vs
        vl = min(max(vi, P[m, L.VIMIN]), P[m, L.VIMAX])
        va = _lead_lag(P, m, x, out, vl)
        if P[m, L.ITA] > 0.0:
            out[m, L.VR] = (P[m, L.KA] * va - vr) * P[m, L.ITA]
        else:  # T_A = 0 (allowed with K_F = 0 only: no algebraic loop)
            out[m, L.VR] = 0.0
            vr = P[m, L.KA] * va
        out[m, L.RF] = (vr - x[m, L.RF]) * P[m, L.ITF]
        ifd = P[m, L.KC] * xadifd
        return min(max(vr, P[m, L.VRMIN] - ifd), P[m, L.VRMAX] - ifd)
    if exc == L.EXC_ESST3A:
        # ESST3A: input limiter, lead-lag, regulator lag (non-windup), inner field
        # regulator K_M/(1 + s T_M) (non-windup) times the power source V_B
        out[m, L.EFD] = 0.0
        out[m, L.RF] = 0.0
        vi = P[m, L.VREF] - vm + vs
        vl = min(max(vi, P[m, L.VIMIN]), P[m, L.VIMAX])
        va = _lead_lag(P, m, x, out, vl)
        vr = _lag_aw(P, m, x, out, L.VR, P[m, L.KA] * va, P[m, L.ITA], P[m, L.VRMIN], P[m, L.VRMAX])
        # V_E = |K_P e^{j theta_P} V + j (K_I + K_P e^{j theta_P} X_L) I| (I on the machine base)
        er = P[m, L.KPR] * v_d - P[m, L.KPI] * v_q - (P[m, L.KQR] * i_q + P[m, L.KQI] * i_d)
        ei = P[m, L.KPR] * v_q + P[m, L.KPI] * v_d + (P[m, L.KQR] * i_d - P[m, L.KQI] * i_q)
        ve = np.sqrt(er * er + ei * ei)
        i_n = P[m, L.KC] * xadifd / ve if ve > 0.0 else 0.0
        if i_n <= 0.0:
            fex = 1.0
        elif i_n <= 0.433:
            fex = 1.0 - 0.577 * i_n
        elif i_n <= 0.75:
            fex = np.sqrt(0.75 - i_n * i_n)
        elif i_n <= 1.0:
            fex = 1.732 * (1.0 - i_n)
        else:
            fex = 0.0
        vb = min(ve * fex, P[m, L.VBMAX])
        efd = vb * x[m, L.XI]
        vg = min(P[m, L.KG] * efd, P[m, L.VGMAX])
        d = (P[m, L.KM] * (vr - vg) - x[m, L.XI]) * P[m, L.ITM]
        if (x[m, L.XI] >= P[m, L.VMMAX] and d > 0.0) or (x[m, L.XI] <= P[m, L.VMMIN] and d < 0.0):
            d = 0.0
        out[m, L.XI] = d
        return efd
    return x[m, L.EFD]  # no exciter: constant field voltage


@jit_inline
def _clamp_exciter(P, m, X, vt):
    """The non-windup limits on the corrected states."""
    exc = P[m, L.EXC]
    if exc == L.EXC_IEEET1 or exc == L.EXC_ESST3A:
        X[m, L.VR] = min(max(X[m, L.VR], P[m, L.VRMIN]), P[m, L.VRMAX])
        if exc == L.EXC_ESST3A:
            X[m, L.XI] = min(max(X[m, L.XI], P[m, L.VMMIN]), P[m, L.VMMAX])
    elif exc == L.EXC_DC2:
        k = vt if P[m, L.VTLIM] > 0.0 else 1.0
        X[m, L.VR] = min(max(X[m, L.VR], k * P[m, L.VRMIN]), k * P[m, L.VRMAX])
    elif exc == L.EXC_SEXS:
        X[m, L.EFD] = min(max(X[m, L.EFD], P[m, L.VRMIN]), P[m, L.VRMAX])


@jit_inline
def _pss(P, m, x, w, te, vt, out):
    """IEEEST stabiliser derivatives into ``out[m]``; returns its output V_S."""
    if P[m, L.PSS_IN] == 1.0:
        u = w - 1.0  # rotor speed deviation, pu
    elif P[m, L.PSS_IN] == 5.0:
        u = vt  # bus voltage magnitude, pu
    else:
        u = te * P[m, L.PSS_KIN]  # electrical power (air-gap), on the machine base
    # F1 = 1/(1 + A1 s + A2 s^2)
    if P[m, L.PA2] > 0.0:
        out[m, L.S1] = x[m, L.S2]
        out[m, L.S2] = (u - x[m, L.S1] - P[m, L.PA1] * x[m, L.S2]) / P[m, L.PA2]
        y = x[m, L.S1]
    elif P[m, L.PA1] > 0.0:
        out[m, L.S1] = (u - x[m, L.S1]) / P[m, L.PA1]
        out[m, L.S2] = 0.0
        y = x[m, L.S1]
    else:
        out[m, L.S1] = 0.0
        out[m, L.S2] = 0.0
        y = u
    # F2 = (1 + A5 s + A6 s^2)/(1 + A3 s + A4 s^2)
    if P[m, L.PA4] > 0.0:
        d3 = (y - x[m, L.S4] - P[m, L.PA3] * x[m, L.S3]) / P[m, L.PA4]
        out[m, L.S3] = d3
        out[m, L.S4] = x[m, L.S3]
        y = x[m, L.S4] + P[m, L.PA5] * x[m, L.S3] + P[m, L.PA6] * d3
    elif P[m, L.PA3] > 0.0:
        out[m, L.S3] = (y - x[m, L.S3]) / P[m, L.PA3]
        out[m, L.S4] = 0.0
        y = x[m, L.S3] + P[m, L.PA5] / P[m, L.PA3] * (y - x[m, L.S3])
    else:
        out[m, L.S3] = 0.0
        out[m, L.S4] = 0.0
    # lead-lags (1 + s T1)/(1 + s T2), (1 + s T3)/(1 + s T4); T2, T4 = 0: unit gain
    if P[m, L.PT2] > 0.0:
        out[m, L.S5] = (y - x[m, L.S5]) / P[m, L.PT2]
        y = x[m, L.S5] + P[m, L.PT1] / P[m, L.PT2] * (y - x[m, L.S5])
    else:
        out[m, L.S5] = 0.0
    if P[m, L.PT4] > 0.0:
        out[m, L.S6] = (y - x[m, L.S6]) / P[m, L.PT4]
        y = x[m, L.S6] + P[m, L.PT3] / P[m, L.PT4] * (y - x[m, L.S6])
    else:
        out[m, L.S6] = 0.0
    # K_S, then the washout T5 s/(1 + s T6) (T5 = 0: the lag 1/(1 + s T6))
    y = P[m, L.PKS] * y
    out[m, L.S7] = (y - x[m, L.S7]) / P[m, L.PT6]
    if P[m, L.PT5] > 0.0:
        y = P[m, L.PT5] / P[m, L.PT6] * (y - x[m, L.S7])
    else:
        y = x[m, L.S7]
    y = min(max(y, P[m, L.PLSMIN]), P[m, L.PLSMAX])
    if vt <= P[m, L.PVCL] or vt >= P[m, L.PVCU]:
        return 0.0  # output cut off outside (V_CL, V_CU)
    return y


@jit_inline
def _derivs(P, m, x, i_d, i_q, v_d, v_q, vt, se, wb, out, A):
    """State derivatives of unit ``m`` at states ``x[m]`` into ``out[m]`` (``se``: the
    IEEET1 exciter's saturation factor, taken once per step); also writes Te, Tm,
    the field voltage and the stabiliser output into ``A[m]``. Divisions and ratios
    of parameters are precomputed (unit.derive), except in the stabiliser."""
    w = x[m, OMEGA]
    if P[m, MODEL] == MODEL_TWO_AXIS:
        xadifd = x[m, EQ1] + (P[m, XD] - P[m, XD1]) * i_d
        out[m, ED1] = (-x[m, ED1] + (P[m, XQ] - P[m, XQ1]) * i_q) * P[m, ITQ10]
        out[m, PSI1D] = 0.0
        out[m, PSI2Q] = 0.0
        psid = -P[m, XD1] * i_d + x[m, EQ1]
        psiq = -P[m, XQ1] * i_q - x[m, ED1]
    else:  # GENROU, Sauer & Pai sixth-order model (saturation: genrou.py)
        xd1l = P[m, XD1] - P[m, XL]
        xq1l = P[m, XQ1] - P[m, XL]
        xadifd = x[m, EQ1] + (P[m, XD] - P[m, XD1]) * (i_d - P[m, CD] * (x[m, PSI1D] + xd1l * i_d - x[m, EQ1]))
        out[m, PSI1D] = (-x[m, PSI1D] + x[m, EQ1] - xd1l * i_d) * P[m, ITD20]
        dq = -x[m, ED1] + (P[m, XQ] - P[m, XQ1]) * (i_q - P[m, CQ] * (x[m, PSI2Q] + xq1l * i_q + x[m, ED1]))
        if P[m, GSB] > 0.0:  # saturation on |psi''| (a branch: without it the sums are as they were)
            psi2d = P[m, KD1] * x[m, EQ1] + P[m, KD2] * x[m, PSI1D]
            psi2q = -P[m, KQ1] * x[m, ED1] + P[m, KQ2] * x[m, PSI2Q]
            psi2 = np.sqrt(psi2d * psi2d + psi2q * psi2q)
            if psi2 > P[m, GSA]:
                sat = P[m, GSB] * (psi2 - P[m, GSA]) ** 2 / psi2
                xadifd += sat * psi2d
                dq += sat * P[m, GQD] * psi2q
        out[m, ED1] = dq * P[m, ITQ10]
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

    # Stabiliser, then the exciter (module machines/<model>.py of each)
    vs = _pss(P, m, x, w, te, vt, out) if P[m, L.PSS] > 0.0 else 0.0
    if P[m, L.EXC] > 0.0:
        efd = _exciter(P, m, x, vt, v_d, v_q, i_d, i_q, w, xadifd, vs, se, out)
    else:
        out[m, L.VM] = 0.0
        out[m, L.EFD] = 0.0
        out[m, L.VR] = 0.0
        out[m, L.RF] = 0.0
        efd = x[m, EFD]
    out[m, EQ1] = (-xadifd + efd) * P[m, ITD10]
    A[m, TE_] = te
    A[m, TM] = tm
    A[m, L.VF] = efd
    A[m, L.VS] = vs


@jit_inline
def units_predict(t_new, h, wb, P, X, F, FP, XP, W, A, ubr, hp, d, f, rhs, xf, ff, fpf, xpf):
    """Predict the states at ``t_new``, write each unit's EMF and its injection.

    The AB2 prediction runs over every state column of every unit in one loop of the
    flat views (``xf`` .. of X, F, FP, XP): a unit's columns beyond its ``P[m, NX]``,
    and all of a unit out of service, have zero derivatives (they are never written;
    a unit's are zeroed when it leaves service, solver/simulation.py), so there the
    prediction is the state itself. Why: one loop of n x N_STATE elements instead of
    a short loop (its NX, 12 for most units) per unit; the per-unit loops' fixed costs
    were about a fifth of the IEEE 39 step."""
    r = h / (2.0 * hp[0])
    q = h / hp[0]
    for i in range(xf.size):
        xpf[i] = xf[i] + h * ((1.0 + r) * ff[i] - r * fpf[i])
    for m in range(P.shape[0]):
        if A[m, IN_SERVICE] == 0.0:
            continue
        # the flux states' derivatives at t_new, extrapolated (the only ones the EMF needs)
        w_eq1 = F[m, EQ1] + q * (F[m, EQ1] - FP[m, EQ1])
        w_ed1 = F[m, ED1] + q * (F[m, ED1] - FP[m, ED1])
        # subtransient fluxes behind X_int and their derivatives (transformer voltage)
        if P[m, MODEL] == MODEL_TWO_AXIS:
            diq = (A[m, IQ] - A[m, IQ_PREV]) / hp[0]
            dx = P[m, XQ1] - P[m, XINT]
            psid = XP[m, EQ1]
            psiq = -XP[m, ED1] - dx * (A[m, IQ] + h * diq)
            dpsid = w_eq1
            dpsiq = -w_ed1 - dx * diq
        else:
            w_psi1d = F[m, PSI1D] + q * (F[m, PSI1D] - FP[m, PSI1D])
            w_psi2q = F[m, PSI2Q] + q * (F[m, PSI2Q] - FP[m, PSI2Q])
            psid = P[m, KD1] * XP[m, EQ1] + P[m, KD2] * XP[m, PSI1D]
            psiq = -P[m, KQ1] * XP[m, ED1] + P[m, KQ2] * XP[m, PSI2Q]
            dpsid = P[m, KD1] * w_eq1 + P[m, KD2] * w_psi1d
            dpsiq = -P[m, KQ1] * w_ed1 + P[m, KQ2] * w_psi2q
        # speed voltage with the rotor speed (EMT), or at 1 pu (the phasor tools' stator)
        w = XP[m, OMEGA] if P[m, SPEEDV] > 0.0 else 1.0
        ed = -w * psiq + dpsid / wb
        eq = w * psid + dpsiq / wb
        # the rotor frame theta = w_b t + delta - pi/2 (network/frames.py: turned, not taken afresh)
        c, s_ = turned_frame(t_new, h, wb, XP[m, DELTA], 0.5 * np.pi, A, m, THETA_C, THETA_S, THETA_D,
                             THETA_T, THETA_N)
        set_emf_abc(ed * c - eq * s_, ed * s_ + eq * c, ubr[m, 0], ubr[m, 1], ubr[m, 2], d, f, rhs)


@jit_inline
def _terminal_dq(m, A, unode, v):
    """The terminal voltage of unit ``m`` in its rotor frame (``A``'s cos and sin of
    the step), and its magnitude."""
    vsr, vsi = alpha_beta(v[unode[m, 0]], v[unode[m, 1]], v[unode[m, 2]])
    c = A[m, THETA_C]
    s_ = A[m, THETA_S]
    return vsr * c + vsi * s_, -vsr * s_ + vsi * c, np.sqrt(vsr * vsr + vsi * vsi)


@jit_inline
def _saturation(P, m, XP):
    """IEEET1's saturation factor, once per step at the predicted field voltage (it
    moves slowly)."""
    return P[m, SEA] * np.exp(P[m, SEB] * XP[m, EFD]) if P[m, SEA] > 0.0 else 0.0


@jit_inline
def units_correct(h, wb, P, X, F, FP, XP, W, A, ubr, unode, hp, d, v, xf, ff, fpf, wf):
    """Correct the states with the solved currents and terminal voltages: each unit's
    derivatives at the prediction, then the trapezoidal correction of every state of
    every unit in one loop of the flat views (as the prediction, ``units_predict``),
    the limits and (PECE units) the final evaluation unit by unit, and the derivatives
    shifted, again in one loop."""
    pece = False
    for m in range(P.shape[0]):
        if A[m, IN_SERVICE] == 0.0:
            continue
        # generator currents leave the machine: minus the branch current (bus -> ground)
        isr, isi = alpha_beta(-d[ubr[m, 0], I], -d[ubr[m, 1], I], -d[ubr[m, 2], I])
        c = A[m, THETA_C]
        s_ = A[m, THETA_S]
        i_d = isr * c + isi * s_
        i_q = -isr * s_ + isi * c
        v_d, v_q, vt = _terminal_dq(m, A, unode, v)
        A[m, IQ_PREV] = A[m, IQ]
        A[m, ID] = i_d
        A[m, IQ] = i_q
        A[m, VT] = vt
        A[m, PE] = v_d * i_d + v_q * i_q
        A[m, QE] = v_q * i_d - v_d * i_q
        _derivs(P, m, XP, i_d, i_q, v_d, v_q, vt, _saturation(P, m, XP), wb, W, A)  # f(x*, i_{n+1})
        if P[m, PECE] > 0.0:
            pece = True
    k = 0.5 * h
    for i in range(xf.size):
        xf[i] += k * (ff[i] + wf[i])
    for m in range(P.shape[0]):
        if A[m, IN_SERVICE] == 0.0:
            continue
        if P[m, L.EXC] > 0.0:
            _clamp_exciter(P, m, X, A[m, VT])
        if P[m, GOV_ON] > 0.0:
            X[m, GX1] = min(max(X[m, GX1], P[m, GVMIN]), P[m, GVMAX])
        if pece and P[m, PECE] > 0.0:
            v_d, v_q, vt = _terminal_dq(m, A, unode, v)
            _derivs(P, m, X, A[m, ID], A[m, IQ], v_d, v_q, vt, _saturation(P, m, XP), wb, W, A)  # f_{n+1}
    for i in range(xf.size):
        fpf[i] = ff[i]
        ff[i] = wf[i]
    hp[0] = h


@jit
def unit_jacobians(wb, P, X, A, J, xp, fp, fm, a, p):
    """The state Jacobian df/dx of every unit (``J[m, :nx, :nx]``) at its states
    ``X[m]``, its currents and terminal voltage in ``A`` held, by central
    differences of 1e-6 (relative to the state, at least absolute): what
    unit.choose_evaluation reads the fastest eigenvalue from. ``xp``, ``fp``, ``fm``
    (1 x states), ``a`` (1 x algebraic), ``p`` (1 x parameters): work rows."""
    n = P.shape[0]
    for m in range(n):
        nx = int(P[m, NX])
        for c in range(P.shape[1]):
            p[0, c] = P[m, c]
        i_d = A[m, ID]
        i_q = A[m, IQ]
        ii = i_d * i_d + i_q * i_q
        # terminal voltage in the rotor frame from P, Q and the current
        v_d = (A[m, PE] * i_d - A[m, QE] * i_q) / ii if ii > 0.0 else 0.0
        v_q = (A[m, PE] * i_q + A[m, QE] * i_d) / ii if ii > 0.0 else A[m, VT]
        for k in range(nx):
            eps = 1e-6 * max(1.0, abs(X[m, k]))
            for sign in range(2):
                for c in range(X.shape[1]):
                    xp[0, c] = X[m, c]
                xp[0, k] += eps if sign == 0 else -eps
                se = p[0, SEA] * np.exp(p[0, SEB] * xp[0, EFD]) if p[0, SEA] > 0.0 else 0.0
                _derivs(p, 0, xp, i_d, i_q, v_d, v_q, A[m, VT], se, wb, fp if sign == 0 else fm, a)
            for r in range(nx):
                J[m, r, k] = (fp[0, r] - fm[0, r]) / (2.0 * eps)
    return 0
