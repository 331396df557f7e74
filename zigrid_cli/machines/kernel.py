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
"""

from __future__ import annotations

from collections import namedtuple

import numpy as np

from zigrid_cli._numba import jit_inline
from zigrid_cli.machines.layout import (
    CD, CQ, D, DELTA, ED1, EFD, EQ1, EXC_ON, GDT, GOV_ON, GPOWER, GT23, GVMAX, GVMIN, GX1, GX2, I2H, ID, IGR, IGT1,
    IGT3, IN_SERVICE, IQ, IQ_PREV, ITA, ITD10, ITD20, ITE, ITF, ITQ10, ITQ20, ITR, KA, KD1, KD2, KE, KFTF, KQ1,
    KQ2, MODEL, MODEL_TWO_AXIS, OMEGA, PE, PREF, PSI1D, PSI2Q, QE, RF, SEA, SEB, SPEEDV, TE_, THETA_C, THETA_S, TM, TR,
    VM, VR, VREF, VRMAX, VRMIN, VT, XD, XD1, XD2, XINT, XL, XQ, XQ1, XQ2,
)

#: P parameters, X states, F derivatives at the last step, FP the step before, XP
#: the predicted states, W scratch, A algebraic values; br the network branch of
#: each phase (computational index), node its bus node; hp[0] the previous step size.
Units = namedtuple("Units", "P X F FP XP W A br node hp")

SQ3_2 = np.sqrt(3.0) / 2.0
INV_SQ3 = 1.0 / np.sqrt(3.0)


@jit_inline
def _psi2(p, x, f, iq_pred, diq):
    """Subtransient flux linkages (behind X_int) and their time derivatives."""
    if p[MODEL] == MODEL_TWO_AXIS:
        dx = p[XQ1] - p[XINT]
        return x[EQ1], -x[ED1] - dx * iq_pred, f[EQ1], -f[ED1] - dx * diq
    psid = p[KD1] * x[EQ1] + p[KD2] * x[PSI1D]
    psiq = -p[KQ1] * x[ED1] + p[KQ2] * x[PSI2Q]
    return psid, psiq, p[KD1] * f[EQ1] + p[KD2] * f[PSI1D], -p[KQ1] * f[ED1] + p[KQ2] * f[PSI2Q]


@jit_inline
def _derivs(p, x, i_d, i_q, vt, se, wb, out, a):
    """State derivatives of one unit (``se``: the exciter saturation factor, taken
    once per step); also writes Te and Tm into ``a``. Divisions and ratios of
    parameters are precomputed when packing (see unit.derive)."""
    w = x[OMEGA]
    if p[MODEL] == MODEL_TWO_AXIS:
        out[EQ1] = (-x[EQ1] - (p[XD] - p[XD1]) * i_d + x[EFD]) * p[ITD10]
        out[ED1] = (-x[ED1] + (p[XQ] - p[XQ1]) * i_q) * p[ITQ10]
        out[PSI1D] = 0.0
        out[PSI2Q] = 0.0
        psid = -p[XD1] * i_d + x[EQ1]
        psiq = -p[XQ1] * i_q - x[ED1]
    else:  # GENROU, Sauer & Pai sixth-order model
        xd1l = p[XD1] - p[XL]
        xq1l = p[XQ1] - p[XL]
        out[EQ1] = (
            -x[EQ1] - (p[XD] - p[XD1]) * (i_d - p[CD] * (x[PSI1D] + xd1l * i_d - x[EQ1])) + x[EFD]
        ) * p[ITD10]
        out[PSI1D] = (-x[PSI1D] + x[EQ1] - xd1l * i_d) * p[ITD20]
        out[ED1] = (-x[ED1] + (p[XQ] - p[XQ1]) * (i_q - p[CQ] * (x[PSI2Q] + xq1l * i_q + x[ED1]))) * p[ITQ10]
        out[PSI2Q] = (-x[PSI2Q] - x[ED1] - xq1l * i_q) * p[ITQ20]
        psid = -p[XD2] * i_d + p[KD1] * x[EQ1] + p[KD2] * x[PSI1D]
        psiq = -p[XQ2] * i_q - p[KQ1] * x[ED1] + p[KQ2] * x[PSI2Q]
    te = psid * i_q - psiq * i_d

    # Governor TGOV1: valve lag with non-windup limits, then (1 + s T2)/(1 + s T3).
    if p[GOV_ON] > 0.0:
        pin = p[PREF] - (w - 1.0) * p[IGR]
        d1 = (pin - x[GX1]) * p[IGT1]
        if (x[GX1] >= p[GVMAX] and d1 > 0.0) or (x[GX1] <= p[GVMIN] and d1 < 0.0):
            d1 = 0.0
        out[GX1] = d1
        out[GX2] = ((1.0 - p[GT23]) * x[GX1] - x[GX2]) * p[IGT3]
        tm = p[GT23] * x[GX1] + x[GX2] - p[GDT] * (w - 1.0)
        if p[GPOWER] > 0.0:
            tm = tm / w
    else:
        out[GX1] = 0.0
        out[GX2] = 0.0
        tm = p[PREF]

    out[DELTA] = wb * (w - 1.0)
    out[OMEGA] = (tm - te - p[D] * (w - 1.0)) * p[I2H]

    # Exciter IEEE Type 1 (DC1A): transducer lag, amplifier with non-windup limits,
    # exciter with saturation S_E = A exp(B Efd), rate feedback.
    if p[EXC_ON] > 0.0:
        vm = x[VM]
        if p[TR] > 0.0:
            out[VM] = (vt - vm) * p[ITR]
        else:
            out[VM] = 0.0
            vm = vt
        out[EFD] = (-(p[KE] + se) * x[EFD] + x[VR]) * p[ITE]
        dvr = (-x[VR] + p[KA] * x[RF] - p[KA] * p[KFTF] * x[EFD] + p[KA] * (p[VREF] - vm)) * p[ITA]
        if (x[VR] >= p[VRMAX] and dvr > 0.0) or (x[VR] <= p[VRMIN] and dvr < 0.0):
            dvr = 0.0
        out[VR] = dvr
        out[RF] = (-x[RF] + p[KFTF] * x[EFD]) * p[ITF]
    else:
        out[VM] = 0.0
        out[EFD] = 0.0
        out[VR] = 0.0
        out[RF] = 0.0
    a[TE_] = te
    a[TM] = tm


@jit_inline
def _clamp(p, x):
    if p[EXC_ON] > 0.0:
        x[VR] = min(max(x[VR], p[VRMIN]), p[VRMAX])
    if p[GOV_ON] > 0.0:
        x[GX1] = min(max(x[GX1], p[GVMIN]), p[GVMAX])


@jit_inline
def units_predict(t_new, h, wb, un, br, rhs):
    """Predict the states at ``t_new``, write each unit's EMF and its injection."""
    P, X, F, FP, XP, A = un.P, un.X, un.F, un.FP, un.XP, un.A
    hp = un.hp[0]
    r = h / (2.0 * hp)
    for m in range(P.shape[0]):
        if A[m, IN_SERVICE] == 0.0:
            continue
        p = P[m]
        for s in range(X.shape[1]):
            XP[m, s] = X[m, s] + h * ((1.0 + r) * F[m, s] - r * FP[m, s])
        # derivative at t_new by linear extrapolation (for the transformer voltage term)
        fpr = un.W[m]
        for s in range(X.shape[1]):
            fpr[s] = F[m, s] + (h / hp) * (F[m, s] - FP[m, s])
        diq = (A[m, IQ] - A[m, IQ_PREV]) / hp
        iq_pred = A[m, IQ] + h * diq
        psid, psiq, dpsid, dpsiq = _psi2(p, XP[m], fpr, iq_pred, diq)
        # speed voltage with the rotor speed (EMT), or at 1 pu (the phasor tools' stator)
        w = XP[m, OMEGA] if p[SPEEDV] > 0.0 else 1.0
        ed = -w * psiq + dpsid / wb
        eq = w * psid + dpsiq / wb
        th = wb * t_new + XP[m, DELTA] - 0.5 * np.pi
        c = np.cos(th)
        s_ = np.sin(th)
        A[m, THETA_C] = c
        A[m, THETA_S] = s_
        esr = ed * c - eq * s_
        esi = ed * s_ + eq * c
        ea = esr
        eb = -0.5 * esr + SQ3_2 * esi
        ec = -0.5 * esr - SQ3_2 * esi
        k0, k1, k2 = un.br[m, 0], un.br[m, 1], un.br[m, 2]
        br.e[k0] = ea
        br.e[k1] = eb
        br.e[k2] = ec
        rhs[br.f[k0]] += br.g[k0] * ea
        rhs[br.f[k1]] += br.g[k1] * eb
        rhs[br.f[k2]] += br.g[k2] * ec


@jit_inline
def units_correct(h, wb, un, br, v):
    """Correct the states with the solved currents and terminal voltages."""
    P, X, F, FP, XP, W, A = un.P, un.X, un.F, un.FP, un.XP, un.W, un.A
    for m in range(P.shape[0]):
        if A[m, IN_SERVICE] == 0.0:
            continue
        p = P[m]
        k0, k1, k2 = un.br[m, 0], un.br[m, 1], un.br[m, 2]
        # generator currents leave the machine: minus the branch current (bus -> ground)
        ia, ib, ic = -br.i[k0], -br.i[k1], -br.i[k2]
        isr = (2.0 * ia - ib - ic) / 3.0
        isi = (ib - ic) * INV_SQ3
        va, vb, vc = v[un.node[m, 0]], v[un.node[m, 1]], v[un.node[m, 2]]
        vsr = (2.0 * va - vb - vc) / 3.0
        vsi = (vb - vc) * INV_SQ3
        c, s_ = A[m, THETA_C], A[m, THETA_S]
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
        wm = W[m]
        # saturation once per step, at the predicted field voltage (it moves slowly)
        se = p[SEA] * np.exp(p[SEB] * XP[m, EFD]) if p[SEA] > 0.0 else 0.0
        _derivs(p, XP[m], i_d, i_q, vt, se, wb, wm, A[m])
        xm = X[m]
        for s in range(xm.size):
            xm[s] += 0.5 * h * (F[m, s] + wm[s])
        _clamp(p, xm)
        _derivs(p, xm, i_d, i_q, vt, se, wb, wm, A[m])
        for s in range(xm.size):
            FP[m, s] = F[m, s]
            F[m, s] = wm[s]


@jit_inline
def units_step_done(h, un):
    un.hp[0] = h
