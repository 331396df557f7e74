"""Compiled per-step stages of the grid-forming inverter units (averaged model).

Network interface: per phase, the bridge voltage ``e = m V_dc/2`` (averaged: the
modulator follows its reference exactly) behind the filter ``R_f + L_f`` from
the unit's bus to ground, with the shunt filter capacitor at that bus (a plain
branch of the network). Inner control ``direct`` (the paper's): the bridge
voltage is the outer control's set point,

    e_k(t) = V_set cos(w_b t + θ_set − 2π k/3)

The two-level bridge of a three-wire converter has no zero-sequence path: its
phase branches here go to ground, so each phase EMF also carries the terminal's
zero-sequence voltage of the step before (a floating neutral, one step late),
which keeps the zero-sequence current near zero in unbalanced ground faults.

Measurements at the filter terminal (the unit's bus), from the bridge current (so
P and Q include the filter capacitor's) and the bus voltage (amplitude-invariant
space vectors), filtered with τ_m::

    P = Re(v i*) / S_r,  Q = Im(v i*) / S_r,  V = |v|;   τ_m dx_f/dt = x − x_f

Voltage control (PI, DESIGN.md): V_set = c_P (V_ref,eff − V_f) + ξ,  dξ/dt = c_I (V_ref,eff − V_f),
with the optional Q-V droop V_ref,eff = V_ref − k_q (Q_f − Q_ref) (k_q = 0: none).

Inner control ``cascaded`` (``inner/cascaded.py``): V_set ∠ θ_set is the reference of
the filter voltage, and dq voltage and current loops with a current limit give the
bridge voltage. Its code is behind ``casc is not None``: ``casc`` (the filter
capacitors' computational branches, n x 3, for the output-current measurement) is
None when no unit is cascaded, and numba then compiles the stages without it (a
separate specialisation: with the code present the whole time loop ran 1.7 times
slower, with or without inverters).

States are integrated like the synchronous units' (AB2 predict, trapezoidal
correct, evaluate; see machines/kernel.py); the outer law's derivatives come from
its module in ``controls/``.
"""

from __future__ import annotations

from collections import namedtuple

import numpy as np

from zigrid_cli._numba import jit_inline
from zigrid_cli.inverters import layout as L
from zigrid_cli.inverters.controls import droop, dynamic_vsg, vsm
from zigrid_cli.inverters.inner import cascaded
from zigrid_cli.network.frames import alpha_beta, set_emf_abc

#: Q parameters, Y states, F/FP derivatives now/before, YP predicted, W scratch,
#: B algebraic values, br the bridge branch of each phase, node the bus nodes,
#: hp[0] the previous step.
Inverters = namedtuple("Inverters", "Q Y F FP YP W B br node hp")



@jit_inline
def _vset(Q, m, Y):
    err = Q[m, L.VREF] - Q[m, L.KQ] * (Y[m, L.QF] - Q[m, L.QREF]) - Y[m, L.VF]
    return Q[m, L.CP] * err + Y[m, L.XI], err


@jit_inline
def _derivs(Q, m, Y, wb, out, B, casc):
    """Derivatives of unit m's states at Y[m] into out[m]; returns θ_set."""
    tm = Q[m, L.TAU_M]
    out[m, L.PF] = (B[m, L.P] - Y[m, L.PF]) / tm
    out[m, L.QF] = (B[m, L.Q] - Y[m, L.QF]) / tm
    out[m, L.VF] = (B[m, L.V] - Y[m, L.VF]) / tm
    vset, err = _vset(Q, m, Y)
    out[m, L.XI] = Q[m, L.CI] * err
    if casc is not None:
        if Q[m, L.INNER] == L.INNER_CASCADED:
            cascaded.derivs(Q, m, Y, B, vset, out)
            if B[m, L.LIMITED] != 0.0 or B[m, L.HOLD] > 0.0:
                # conditional integration: the outer PI holds while the current is limited and for
                # T_hold after, while the voltage loop's integrator unwinds (else ξ winds up then)
                out[m, L.XI] = 0.0
    c = Q[m, L.CONTROL]
    if c == L.CONTROL_DYNAMIC_VSG:
        return dynamic_vsg.derivs(Q, m, Y, wb, out, B)
    if c == L.CONTROL_VSM:
        return vsm.derivs(Q, m, Y, wb, out, B)
    return droop.derivs(Q, m, Y, wb, out, B)


@jit_inline
def inverters_predict(t_new, h, wb, Q, Y, F, FP, YP, W, B, ibr, hp, e, f, g, rhs, casc):
    """Predict the control states at t_new; write the bridge voltages and their injections."""
    r = h / (2.0 * hp[0])
    for m in range(Q.shape[0]):
        if B[m, L.ON] == 0.0:
            continue
        for s in range(Y.shape[1]):
            YP[m, s] = Y[m, s] + h * ((1.0 + r) * F[m, s] - r * FP[m, s])
        th_set = _derivs(Q, m, YP, wb, W, B, casc)  # θ_set and the outputs at the predicted states
        vset, _ = _vset(Q, m, YP)
        B[m, L.VSET] = vset
        B[m, L.THSET] = th_set
        th = wb * t_new + th_set
        c = np.cos(th)
        s_ = np.sin(th)
        B[m, L.COS_T] = c
        B[m, L.SIN_T] = s_
        er, ei = vset * c, vset * s_
        if casc is not None:
            if Q[m, L.INNER] == L.INNER_CASCADED:
                ed, eq = cascaded.bridge_voltage(Q, m, YP, B, vset)
                er, ei = ed * c - eq * s_, ed * s_ + eq * c
        set_emf_abc(er, ei, ibr[m, 0], ibr[m, 1], ibr[m, 2], e, f, g, rhs, B[m, L.V0])


@jit_inline
def inverters_correct(h, wb, Q, Y, F, FP, YP, W, B, ibr, inode, hp, i, v, casc):
    """Measure P, Q, V with the solved network and correct the control states."""
    for m in range(Q.shape[0]):
        if B[m, L.ON] == 0.0:
            continue
        # the bridge current into the bus: minus the bridge branch's (bus -> ground)
        isr, isi = alpha_beta(-i[ibr[m, 0]], -i[ibr[m, 1]], -i[ibr[m, 2]])
        vsr, vsi = alpha_beta(v[inode[m, 0]], v[inode[m, 1]], v[inode[m, 2]])
        sr = Q[m, L.SR]
        B[m, L.P] = (vsr * isr + vsi * isi) / sr
        B[m, L.Q] = (vsi * isr - vsr * isi) / sr
        B[m, L.V] = np.sqrt(vsr * vsr + vsi * vsi)
        B[m, L.I_PU] = np.sqrt(isr * isr + isi * isi) / sr
        ia, ib_, ic = i[ibr[m, 0]], i[ibr[m, 1]], i[ibr[m, 2]]
        B[m, L.I_PH] = max(abs(ia), abs(ib_), abs(ic)) / sr
        B[m, L.V0] = (v[inode[m, 0]] + v[inode[m, 1]] + v[inode[m, 2]]) / 3.0
        if casc is not None:
            if Q[m, L.INNER] == L.INNER_CASCADED:
                cr, ci = 0.0, 0.0
                if casc[m, 0] >= 0:
                    cr, ci = alpha_beta(i[casc[m, 0]], i[casc[m, 1]], i[casc[m, 2]])
                cascaded.measure(m, B, vsr, vsi, isr / sr, isi / sr, cr / sr, ci / sr)
                B[m, L.HOLD] = Q[m, L.THOLD] if B[m, L.LIMITED] != 0.0 else max(0.0, B[m, L.HOLD] - h)
        _derivs(Q, m, YP, wb, W, B, casc)
        for s in range(Y.shape[1]):
            Y[m, s] += 0.5 * h * (F[m, s] + W[m, s])
        _derivs(Q, m, Y, wb, W, B, casc)
        for s in range(Y.shape[1]):
            FP[m, s] = F[m, s]
            F[m, s] = W[m, s]
    hp[0] = h
