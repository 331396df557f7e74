"""Compiled per-step stages of the inverter units (grid-forming and grid-following).

A unit is three stages in turn, each in its own module:

- **control** (``controls/``, ``inner/``, the voltage PI below): from measurements
  at the terminal to the bridge voltage the unit wants, a space vector;
- **converter** (``converter/``): from that reference, held by the control's
  sampler, to the bridge's phase EMFs over each network step (``averaged`` or
  ``switching``) and the current the bridge draws from its DC side;
- **DC link** (``dc_link.py``): ideal, or a capacitor fed by a limited source.

Network interface: per phase, the bridge EMF behind the filter ``R_f + L_f`` from
the unit's bus to ground, with the shunt filter capacitor at that bus (a plain
branch of the network). Inner control ``direct`` (the paper's): the bridge
voltage is the outer control's set point,

    e_k(t) = V_set cos(w_b t + θ_set − 2π k/3)

The two-level bridge of a three-wire converter has no zero-sequence path: its
phase branches here go to ground, so each phase EMF also carries the terminal's
zero-sequence voltage of the step before (a floating neutral, one step late),
which keeps the zero-sequence current small in unbalanced ground faults, not
zero: the step's lag leaves ``i_0 ≈ ω_b h |v_0| / x_f`` (0.19 |v_0| pu of the
rating at 50 µs; 0.11 pu in a phase-to-ground fault on line 5-7 of the 9-bus
system). Cascaded units, whose phase currents are limited, also feed i_0 back
into that EMF (``inner/cascaded.py``); the others keep the plain lagged neutral.

Measurements at the filter terminal (the unit's bus), from the bridge current (so
P and Q include the filter capacitor's) and the bus voltage (amplitude-invariant
space vectors), filtered with τ_m::

    P = Re(v i*) / S_r,  Q = Im(v i*) / S_r,  V = |v|;   τ_m dx_f/dt = x − x_f

Voltage control (PI): V_set = c_P (V_ref,eff − V_f) + ξ,  dξ/dt = c_I (V_ref,eff − V_f),
with the optional Q-V droop V_ref,eff = V_ref − k_q (Q_f − Q_ref) (k_q = 0: none); ξ
holds while the modulator clips and the error would push it further (anti-windup).
A control law may set its own magnitude (dVOC, ``controls/dvoc.py``: its state, no PI; the
law's ``vset`` hook).

Inner control ``cascaded`` (``inner/cascaded.py``): V_set ∠ θ_set is the reference of
the filter voltage, and dq voltage and current loops with a current limit give the
bridge voltage.

Control timing (``control_sampling``):

- ``step``: the control runs at every network step; the bridge voltage of a step
  comes from the states predicted at its end (the averaged model's default, and
  the only mode the fast path below has);
- ``carrier`` / ``half_carrier``: a digital controller sampling at the carrier's
  valleys (and peaks): at each sampling instant (a step boundary at or after it)
  the measurements are taken, the control states advanced over the sampling
  interval (the same predictor-corrector, with that interval as its step), and
  the new modulating voltages held until the next instant, while the bridge,
  filter and network advance at the small step. The held angle is the one at the
  middle of the hold interval, which compensates the hold's half-interval lag;
  the computation itself is taken as instantaneous.

States are integrated like the synchronous units', with the same predictor-corrector
(numerics/integrate.py over each unit's row: AB2 predict, trapezoidal correct,
evaluate; see machines/kernel.py). The outer law's equations and hooks come from its
module in ``controls/`` and the converter's from ``converter/``, dispatched on the
unit's codes through their registries (``CONTROLS``, ``CONVERTERS``: registry.py); a
module without a hook gets the default below.

Compilation: two arguments may be None, and numba then compiles the stages
without the code they guard (a separate specialisation: the cascaded code merely
present slows the whole time loop, with or without inverters; docs/benchmarks.md):

- ``casc`` (the filter capacitors' branches, n x 3, for the output-current
  measurement): None when no unit is cascaded;
- ``conv`` (any array): None when every unit is averaged, controlled at every
  step and on an ideal DC source. That fast path writes the endpoint EMFs of
  each step (the trapezoidal rule averages them), as zigrid always did; with
  ``conv`` the general converter stage runs, which writes each step's EMFs as
  their exact average over the step.
"""

from __future__ import annotations

import math
from collections import namedtuple

import numpy as np

from zigrid_cli._numba import jit, jit_inline
from zigrid_cli.inverters import CONTROLS, CONVERTERS, INNER, current_limit, dc_link
from zigrid_cli.inverters import layout as L
from zigrid_cli.inverters.converter import averaged, modulator
from zigrid_cli.inverters.dc_link import V_DC_FLOOR
from zigrid_cli.inverters.inner import direct
from zigrid_cli.network.columns import E, I
from zigrid_cli.network.frames import alpha_beta, set_emf_step_average, turned_frame
from zigrid_cli.numerics.integrate import ab2_predict, shift, trapezoid

#: Q parameters, Y states, F/FP derivatives now/before, YP predicted, W scratch,
#: B algebraic values, br the bridge branch of each phase, node the bus nodes,
#: hp[r] the previous step of the units at rate r (0: the main step, 1: the substep;
#: ``Q[m, RATE]``; before the first step, the nominal one).
Inverters = namedtuple("Inverters", "Q Y F FP YP W B br node hp")
#: What carries from one step to the next (analysis/floquet.py; solver/kernel.py's
#: BRANCH_STEP_STATE says how): the states, their derivatives and predictions, and the
#: algebraic values but the clocks (the sampled control's instants, the voltage PI's hold
#: timer, the frame's time and steps to its next exact evaluation), the flags (in service,
#: on a current limit, clipping) and the running integrals of the outputs, which a small
#: perturbation about a steady state does not move or which grow without bound. State columns no model of a unit takes stay as they are
#: and the analysis drops them (an inert column).
INVERTER_STEP_STATE = {
    "Y": None, "F": None, "FP": None, "YP": None, "W": None,
    "B": tuple(c for c in range(L.N_ALG) if c not in (L.T_NEXT, L.T_LAST, L.HOLD, L.TH_T, L.TH_N, L.ON, L.LIMITED,
                                                       L.SAT, L.OVERMOD, L.E_DC, L.E_P, L.E_Q)),
}


@jit_inline
def _voltage_pi(Q, m, Y):
    """(V_set, err): the voltage PI on the filtered terminal voltage, with the Q-V droop."""
    err = Q[m, L.VREF] - Q[m, L.KQ] * (Y[m, L.QF] - Q[m, L.QREF]) - Y[m, L.VF]
    return Q[m, L.CP] * err + Y[m, L.XI], err


@jit_inline
def _fixed_angle(Q, m, Y, wb, out, B):
    return Y[m, L.THETA]


@jit_inline
def _theta_rate(Q, m, F):
    return F[m, L.THETA]


@jit_inline
def _unscaled(Q, m, B, er, ei):
    return er, ei


@jit_inline
def _held_at_middle(*args):
    return False


@jit_inline
def _no_emfs(Q, m, B, va, vb, vc, vdc, t_a, t_b):
    return 0.0, 0.0, 0.0, False  # never taken: every unit has a converter model (code >= 1)


@jit_inline
def _no_dc_current(Q, m, B, d, ibr, sr, vdc, ia, ib, ic):
    return 0.0


# the registered models' hooks, by the unit's codes (registry.py; controls/base.py,
# converter/__init__.py); a default that no registered model takes is cheap, so
# that no model's code is inlined twice
_control = CONTROLS.dispatch("derivs", _fixed_angle)
_control_vset = CONTROLS.dispatch("vset", _voltage_pi)
_control_dtheta = CONTROLS.dispatch("dtheta_set", _theta_rate)
_control_bridge = CONTROLS.dispatch("bridge_reference", _unscaled)
_converter_emfs = CONVERTERS.dispatch("emfs", _no_emfs)
_converter_endpoint = CONVERTERS.dispatch("endpoint_emfs", _held_at_middle)
_converter_dc = CONVERTERS.dispatch("dc_current", _no_dc_current)
# the inner controls' hooks (inner/direct.py lists them): direct's are the defaults (code 0)
_inner_derivs = INNER.dispatch("derivs", direct.derivs)
_inner_emf = INNER.dispatch("bridge_emf", direct.bridge_emf)
_inner_measure = INNER.dispatch("measure", direct.measure)
_inner_neutral = INNER.dispatch("neutral", direct.neutral)
_inner_capacitor = INNER.dispatch("capacitor_current", direct.capacitor_current)


@jit_inline
def _vset(Q, m, Y):
    return _control_vset(Q[m, L.CONTROL], Q, m, Y)


@jit_inline
def _derivs(Q, m, Y, wb, out, B, casc):
    """Derivatives of unit m's states at Y[m] into out[m]; returns θ_set."""
    tm = Q[m, L.TAU_M]
    if Q[m, L.NO_PQF] == 0.0:
        p, q = B[m, L.P], B[m, L.Q]
        if casc is not None:
            # magnitude_feedback: the outer loop also sees the clipped excess's power (current_limit.py)
            p, q = p + B[m, L.P_FB], q + B[m, L.Q_FB]
        out[m, L.PF] = (p - Y[m, L.PF]) / tm
        out[m, L.QF] = (q - Y[m, L.QF]) / tm
    else:  # a law that does not read them (grid-following): two divisions less per evaluation
        out[m, L.PF] = 0.0
        out[m, L.QF] = 0.0
    out[m, L.VF] = (B[m, L.V] - Y[m, L.VF]) / tm
    vset, err = _vset(Q, m, Y)
    out[m, L.XI] = Q[m, L.CI] * err
    if B[m, L.SAT] != 0.0 and err > 0.0:
        out[m, L.XI] = 0.0  # the modulator clips: no further push (conditional integration)
    if casc is not None:
        if B[m, L.LIMITED] != 0.0 or B[m, L.HOLD] > 0.0:
            # conditional integration: the outer PI holds while the current is limited and for
            # T_hold after, while the voltage loop's integrator unwinds (else ξ winds up then)
            out[m, L.XI] = 0.0
    th_set = _control(Q[m, L.CONTROL], Q, m, Y, wb, out, B)  # the law's states (dVOC: also dξ/dt)
    if casc is not None:
        # after the law: a grid-following law writes the current reference the inner stage follows
        _inner_derivs(Q[m, L.INNER], Q, m, Y, B, vset, out)
    return th_set


@jit_inline
def _derivs_at_prediction(Q, m, Y, wb, out, B, casc):
    """The predict_outputs default (controls/base.py): the full evaluation, into scratch."""
    return _derivs(Q, m, Y, wb, out, B, casc)


# θ_set and the outputs at the predicted states, with the inner stage (a law's hook, or the above)
_control_predict = CONTROLS.dispatch("predict_outputs", _derivs_at_prediction)


@jit_inline
def _bridge_reference(Q, m, Y, B, vset, c, s_, casc):
    """The bridge voltage the control asks for, a space vector in the stationary
    frame, with the control frame at angle (cos, sin) = (c, s_); the law may scale it
    (matching: by the DC voltage)."""
    if casc is not None:
        er, ei = _inner_emf(Q[m, L.INNER], Q, m, Y, B, vset, c, s_)
    else:
        er, ei = vset * c, vset * s_
    return _control_bridge(Q[m, L.CONTROL], Q, m, B, er, ei)


@jit_inline
def _predict_states(Q, m, Y, F, FP, YP, h, h_prev):
    ab2_predict(Y[m], F[m], FP[m], YP[m], h, h_prev)


@jit_inline
def _correct_states(Q, m, Y, F, FP, YP, W, B, wb, h, casc):
    """Trapezoidal correction with the measurements in B; returns θ_set at the new states."""
    _derivs(Q, m, YP, wb, W, B, casc)
    trapezoid(Y[m], F[m], W[m], h)
    th_set = _derivs(Q, m, Y, wb, W, B, casc)
    shift(F[m], FP[m], W[m])
    return th_set


@jit_inline
def _interval_measure(Q, m, B, wb, h, casc):
    """The control's measurement at a sampling instant: the averages over the last
    carrier period (integrate-and-dump; with half-carrier sampling the two intervals
    before the instant), which put a zero at every multiple of the carrier
    frequency, where the PWM's sidebands would otherwise alias onto the
    fundamental or, multiplied, bias the measured power; turned forward by the
    half window they lag the instant by."""
    both = Q[m, L.SAMPLING] == L.SAMPLING_HALF_CARRIER and B[m, L.PV_T] > 0.0
    T = B[m, L.AV_T] + (B[m, L.PV_T] if both else 0.0)
    if T <= 0.0:
        return
    svr = B[m, L.AV_VR] + (B[m, L.PV_VR] if both else 0.0)
    svi = B[m, L.AV_VI] + (B[m, L.PV_VI] if both else 0.0)
    sir = B[m, L.AV_IR] + (B[m, L.PV_IR] if both else 0.0)
    sii = B[m, L.AV_II] + (B[m, L.PV_II] if both else 0.0)
    scr = B[m, L.AV_CR] + (B[m, L.PV_CR] if both else 0.0)
    sci = B[m, L.AV_CI] + (B[m, L.PV_CI] if both else 0.0)
    # the mean of the rated-frequency rotation over the N steps of h ending at the
    # instant, exp(-j w (T - h) / 2) sin(N w h / 2) / (N sin(w h / 2)): divided out
    n = max(1.0, math.floor(T / h + 0.5))
    c, s_ = np.cos(0.5 * wb * (T - h)), np.sin(0.5 * wb * (T - h))
    g = np.sin(0.5 * wb * h) / (np.sin(0.5 * n * wb * h) * h)
    _control_measure(Q, m, B, (svr * c - svi * s_) * g, (svr * s_ + svi * c) * g, (sir * c - sii * s_) * g,
                     (sir * s_ + sii * c) * g, (scr * c - sci * s_) * g, (scr * s_ + sci * c) * g, 0.0, casc)
    for k in range(L.AV_T - L.AV_VR + 1):
        B[m, L.PV_VR + k] = B[m, L.AV_VR + k]
        B[m, L.AV_VR + k] = 0.0


@jit
def _sample(t, h, wb, Q, m, Y, F, FP, YP, W, B, casc):
    """A sampling instant of the digital control at time ``t`` (the measurements in B
    are those of t): advance the control over the interval since the last instant,
    hold the new modulating voltages until the next, predict for it."""
    hc = t - B[m, L.T_LAST]
    ts = Q[m, L.TS]
    _interval_measure(Q, m, B, wb, h, casc)
    th_set = _correct_states(Q, m, Y, F, FP, YP, W, B, wb, hc, casc)
    vset, _ = _vset(Q, m, Y)
    B[m, L.VSET] = vset
    B[m, L.THSET] = th_set
    B[m, L.FTH] = _control_dtheta(Q[m, L.CONTROL], Q, m, F)
    # the next instant on the carrier's grid (after this one)
    t_next = (math.floor(t / ts + 1e-6) + 1.0) * ts
    th_mid = wb * 0.5 * (t + t_next) + th_set + B[m, L.FTH] * 0.5 * (t_next - t)
    er, ei = _bridge_reference(Q, m, Y, B, vset, np.cos(th_mid), np.sin(th_mid), casc)
    va, vb, vc = modulator.references(Q, m, er, ei)
    modulator.hold(B, m, va, vb, vc)
    # the control frame at the next instant, for the dq measurements taken there
    th_next = wb * t_next + th_set + B[m, L.FTH] * (t_next - t)
    B[m, L.COS_T] = np.cos(th_next)
    B[m, L.SIN_T] = np.sin(th_next)
    _predict_states(Q, m, Y, F, FP, YP, t_next - t, hc)
    B[m, L.T_LAST] = t
    B[m, L.T_NEXT] = t_next


@jit_inline
def inverters_predict(t_a, t_b, h, bh, wb, iv, d, f, rhs, casc, conv, rate):
    """Write the bridge EMFs of the step [t_a, t_b] of the inverters ``iv`` that run at
    ``rate`` (0 the main step, 1 the substep) and their injections (controls at every
    step: predict their states at t_b first)."""
    Q, Y, F, FP, YP, W, B, ibr, hp = iv.Q, iv.Y, iv.F, iv.FP, iv.YP, iv.W, iv.B, iv.br, iv.hp
    for m in range(Q.shape[0]):
        if B[m, L.ON] == 0.0 or Q[m, L.RATE] != rate:
            continue
        k0, k1, k2 = ibr[m, 0], ibr[m, 1], ibr[m, 2]
        vdc = 1.0
        if conv is not None:
            vdc = max(B[m, L.VDC], V_DC_FLOOR)
            B[m, L.EP_A], B[m, L.EP_B], B[m, L.EP_C] = d[k0, E], d[k1, E], d[k2, E]
        if conv is None or Q[m, L.SAMPLING] == L.SAMPLING_STEP:
            _predict_states(Q, m, Y, F, FP, YP, h, hp[rate])
            if casc is None:
                th_set = _derivs(Q, m, YP, wb, W, B, casc)  # θ_set and the outputs at the predicted states
            else:
                th_set = _control_predict(Q[m, L.CONTROL], Q, m, YP, wb, W, B, casc)
            vset, _ = _vset(Q, m, YP)
            B[m, L.VSET] = vset
            B[m, L.THSET] = th_set
            # the control frame θ = ω_b t + θ_set (network/frames.py: turned, not taken afresh)
            c, s_ = turned_frame(t_b, h, wb, th_set, 0.0, B, m, L.COS_T, L.SIN_T, L.TH_A, L.TH_T, L.TH_N)
            er, ei = _bridge_reference(Q, m, YP, B, vset, c, s_, casc)
            if conv is None:
                # the fast path (every unit averaged): endpoint EMFs, which the trapezoidal
                # rule averages over the step
                averaged.endpoint_emfs(Q, m, B, er, ei, vdc, k0, k1, k2, d, f, rhs)
                continue
            if _converter_endpoint(Q[m, L.MODEL], Q, m, B, er, ei, vdc, k0, k1, k2, d, f, rhs):
                continue
            # a bridge without endpoint EMFs (switching) controlled at every step: its
            # reference held over the step, at the step's middle
            tm = 0.5 * (t_a + t_b)
            thm = wb * tm + th_set
            er, ei = _bridge_reference(Q, m, YP, B, vset, np.cos(thm), np.sin(thm), casc)
            va, vb, vc = modulator.references(Q, m, er, ei)
            modulator.hold(B, m, va, vb, vc)
        # the general converter stage: the held modulating voltages over the step
        if conv is not None:
            va, vb, vc = B[m, L.REF_A], B[m, L.REF_B], B[m, L.REF_C]
            ea, eb, ec, over = _converter_emfs(Q[m, L.MODEL], Q, m, B, va, vb, vc, vdc, t_a, t_b)
            B[m, L.SAT] = 1.0 if over else 0.0
            if over:
                B[m, L.OVERMOD] += 1.0
            set_emf_step_average(ea, eb, ec, k0, k1, k2, d, f, rhs, bh, B[m, L.V0])


@jit_inline
def _control_measure(Q, m, B, vsr, vsi, isr, isi, cr, ci, h, casc):
    """What the control measures: P, Q, V (and the cascaded loops' dq values) from
    terminal voltage, bridge current and capacitor current (αβ, system pu)."""
    sr = Q[m, L.SR]
    B[m, L.P] = (vsr * isr + vsi * isi) / sr
    B[m, L.Q] = (vsi * isr - vsr * isi) / sr
    B[m, L.V] = np.sqrt(vsr * vsr + vsi * vsi)
    if casc is not None:
        _inner_measure(Q[m, L.INNER], Q, m, B, vsr, vsi, isr, isi, cr, ci)
        B[m, L.HOLD] = Q[m, L.THOLD] if B[m, L.LIMITED] != 0.0 else max(0.0, B[m, L.HOLD] - h)


@jit_inline
def _measure(Q, m, B, ibr, inode, d, v, h, casc, sampled):
    """Terminal quantities at the end of the step; the control's measurement too
    unless the control is sampled (which integrates them over its interval)."""
    # the bridge current into the bus: minus the bridge branch's (bus -> ground)
    isr, isi = alpha_beta(-d[ibr[m, 0], I], -d[ibr[m, 1], I], -d[ibr[m, 2], I])
    vsr, vsi = alpha_beta(v[inode[m, 0]], v[inode[m, 1]], v[inode[m, 2]])
    sr = Q[m, L.SR]
    p = (vsr * isr + vsi * isi) / sr
    q = (vsi * isr - vsr * isi) / sr
    B[m, L.E_P] += 0.5 * h * (B[m, L.P_INST] + p)
    B[m, L.E_Q] += 0.5 * h * (B[m, L.Q_INST] + q)
    B[m, L.P_INST], B[m, L.Q_INST] = p, q
    B[m, L.I_PU] = np.sqrt(isr * isr + isi * isi) / sr
    ia, ib_, ic = d[ibr[m, 0], I], d[ibr[m, 1], I], d[ibr[m, 2], I]
    B[m, L.I_PH] = max(abs(ia), abs(ib_), abs(ic)) / sr
    B[m, L.V0] = (v[inode[m, 0]] + v[inode[m, 1]] + v[inode[m, 2]]) / 3.0
    cr, ci = 0.0, 0.0
    if casc is not None:
        current_limit.track_magnitude(Q, m, B, h)
        B[m, L.V0] = _inner_neutral(Q[m, L.INNER], Q, m, B, B[m, L.V0], -(ia + ib_ + ic) / 3.0)
        cr, ci = _inner_capacitor(Q[m, L.INNER], Q, m, d, casc)
    if sampled:
        B[m, L.AV_VR] += h * vsr
        B[m, L.AV_VI] += h * vsi
        B[m, L.AV_IR] += h * isr
        B[m, L.AV_II] += h * isi
        B[m, L.AV_CR] += h * cr
        B[m, L.AV_CI] += h * ci
        B[m, L.AV_T] += h
        if casc is not None:
            B[m, L.HOLD] = max(0.0, B[m, L.HOLD] - h)
    else:
        _control_measure(Q, m, B, vsr, vsi, isr, isi, cr, ci, h, casc)


@jit_inline
def _dc_side(Q, m, B, ibr, d, h):
    """The bridge's DC current over the step just solved, and the DC link's step."""
    sr = Q[m, L.SR]
    # leg currents out of the bridge: at the step's start (kept) and end
    ia, ib_, ic = -d[ibr[m, 0], I], -d[ibr[m, 1], I], -d[ibr[m, 2], I]
    ma, mb, mc = 0.5 * (B[m, L.IL_A] + ia), 0.5 * (B[m, L.IL_B] + ib_), 0.5 * (B[m, L.IL_C] + ic)
    B[m, L.IL_A], B[m, L.IL_B], B[m, L.IL_C] = ia, ib_, ic
    vdc = max(B[m, L.VDC], V_DC_FLOOR)
    i_dc = _converter_dc(Q[m, L.MODEL], Q, m, B, d, ibr, sr, vdc, ma, mb, mc)
    B[m, L.E_DC] += h * vdc * i_dc
    dc_link.step(Q, m, B, h, i_dc)


@jit_inline
def inverters_correct(t_b, h, wb, iv, d, v, casc, conv, rate):
    """Measure P, Q, V with the solved network, advance the DC side and correct the
    control states of the inverters ``iv`` that run at ``rate`` (every step, or at the
    control's sampling instants)."""
    Q, Y, F, FP, YP, W, B, ibr, inode, hp = iv.Q, iv.Y, iv.F, iv.FP, iv.YP, iv.W, iv.B, iv.br, iv.node, iv.hp
    for m in range(Q.shape[0]):
        if B[m, L.ON] == 0.0 or Q[m, L.RATE] != rate:
            continue
        _measure(Q, m, B, ibr, inode, d, v, h, casc, conv is not None and Q[m, L.SAMPLING] != L.SAMPLING_STEP)
        if conv is not None:
            _dc_side(Q, m, B, ibr, d, h)
            if Q[m, L.SAMPLING] != L.SAMPLING_STEP:
                if t_b >= B[m, L.T_NEXT] - 1e-3 * h:
                    _sample(t_b, h, wb, Q, m, Y, F, FP, YP, W, B, casc)
                continue
        _correct_states(Q, m, Y, F, FP, YP, W, B, wb, h, casc)
    hp[rate] = h
