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

The final evaluation (PECE) is the unit's second derivative evaluation per step.
Without it (PEC) the method is still second order but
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
signals (input limiters, output clamps) clamp the signal. The machine model,
governor, stabiliser and exciter of each unit are dispatched on the integer codes
of ``P[m, MODEL]``, ``P[m, GOV]``, ``P[m, PSS]`` and ``P[m, EXC]`` to the modules
of the registries (machines/__init__.py); their equations are in those modules,
this file holds what is common: the swing equation, the field equation, the
integration and the interface. A unit's derivatives in columns its models do not
take are never written and stay zero, so the state loops, which run over every
column of every unit at once, leave those states as they are.

Implementation note: the stages take the family's arrays as one named tuple
(``Units``) and index rows as ``P[m, COL]``; the kernels are compiled without
numba's reference counting (``_numba.py``), so taking the arrays out of the tuple
costs nothing.
"""

from __future__ import annotations

from collections import namedtuple

import numpy as np

from zigrid_cli._numba import jit, jit_inline
from zigrid_cli.machines import COMPENSATORS, EXCITERS, GOVERNORS, MACHINES, STABILIZERS
from zigrid_cli.machines.layout import (
    D, DELTA, EFD, EQ1, EXC, GOV, I2H, ID, IN_SERVICE, IQ, IQ_PREV, ITD10, MODEL, NX, OMEGA, PE, PECE, PREF, PSS, QE,
    SPEEDV, TE_, THETA_C, THETA_D, THETA_N, THETA_S, THETA_T, TM, VCMP, VF, VS, VT,
)
from zigrid_cli.machines.layout import N_ALG as ML_N_ALG
from zigrid_cli.network.columns import I
from zigrid_cli.network.frames import alpha_beta, set_emf_abc, turned_frame
from zigrid_cli.numerics.integrate import ab2_predict, shift, trapezoid

#: P parameters, X states, F derivatives at the last step, FP the step before, XP
#: the predicted states, W scratch, A algebraic values; br the network branch of
#: each phase (computational index), node its bus node; hp[0] the previous step size;
#: xf, ff, fpf, xpf, wf: X, F, FP, XP, W as flat views of the same memory (the state
#: updates of every unit in one loop, below).
Units = namedtuple("Units", "P X F FP XP W A br node hp xf ff fpf xpf wf")
#: What carries from one step to the next (analysis/floquet.py; solver/kernel.py's
#: BRANCH_STEP_STATE says how): the states, their derivatives and predictions, and the
#: algebraic values but the clocks (the time and step count of the rotor angle's exact
#: evaluation) and the in-service flag. A unit's state columns past its models' last
#: (``P[m, NX]``) are never touched and are left out.
UNIT_STEP_STATE = {
    "X": "used", "F": "used", "FP": "used", "XP": "used", "W": "used",
    "A": tuple(c for c in range(ML_N_ALG) if c not in (THETA_T, THETA_N, IN_SERVICE)),
}


@jit_inline
def _no_machine(P, m, x, i_d, i_q, out):
    return 0.0, 0.0  # never taken: every unit has a machine model (code >= 1)


@jit_inline
def _no_flux(P, m, XP, F, FP, A, h, q, hp):
    return 0.0, 0.0, 0.0, 0.0


@jit_inline
def _constant_torque(P, m, x, w, out):
    return P[m, PREF]


@jit_inline
def _no_stabilizer(P, m, x, w, te, vt, out):
    return 0.0


@jit_inline
def _constant_field(P, m, x, vt, v_d, v_q, i_d, i_q, w, xadifd, vs, se, out):
    return x[m, EFD]


@jit_inline
def _no_step_constant(P, m, XP):
    return 0.0


@jit_inline
def _uncompensated(P, m, vt, v_d, v_q, i_d, i_q):
    return vt


@jit_inline
def _no_clamp(*args):
    return None


# the registered models' functions, by the unit's model codes (registry.py); the
# defaults are cheap, so that no model's code is inlined twice
_machine = MACHINES.dispatch("derivs", _no_machine)
_flux = MACHINES.dispatch("flux", _no_flux)
_governor = GOVERNORS.dispatch("derivs", _constant_torque)
_governor_clamp = GOVERNORS.dispatch("clamp", _no_clamp)
_stabilizer = STABILIZERS.dispatch("derivs", _no_stabilizer)
_exciter = EXCITERS.dispatch("derivs", _constant_field)
_exciter_clamp = EXCITERS.dispatch("clamp", _no_clamp)
_exciter_step = EXCITERS.dispatch("step_constant", _no_step_constant)
_compensator = COMPENSATORS.dispatch("voltage", _uncompensated)


@jit_inline
def _derivs(P, m, x, i_d, i_q, v_d, v_q, vt, se, wb, out, A):
    """State derivatives of unit ``m`` at states ``x[m]`` into ``out[m]`` (``se``: the
    exciter's per-step constant, ``_exciter_step``); also writes Te, Tm, the field
    voltage and the stabiliser output into ``A[m]``. Divisions and ratios of
    parameters are precomputed (each model's ``derive``), except in the stabiliser."""
    w = x[m, OMEGA]
    te, xadifd = _machine(P[m, MODEL], P, m, x, i_d, i_q, out)
    tm = _governor(P[m, GOV], P, m, x, w, out)
    out[m, DELTA] = wb * (w - 1.0)
    out[m, OMEGA] = (tm - te - P[m, D] * (w - 1.0)) * P[m, I2H]
    # the stabiliser, then the exciter (its output enters the exciter's summing junction),
    # which regulates V_t or a compensator's voltage (compensators/)
    vs = _stabilizer(P[m, PSS], P, m, x, w, te, vt, out)
    vc = _compensator(P[m, VCMP], P, m, vt, v_d, v_q, i_d, i_q)
    efd = _exciter(P[m, EXC], P, m, x, vc, v_d, v_q, i_d, i_q, w, xadifd, vs, se, out)
    out[m, EQ1] = (-xadifd + efd) * P[m, ITD10]
    A[m, TE_] = te
    A[m, TM] = tm
    A[m, VF] = efd
    A[m, VS] = vs


@jit_inline
def units_predict(t_new, h, wb, un, d, f, rhs):
    """Predict the states of the units ``un`` at ``t_new``, write each unit's EMF and
    its injection into the network's ``d``, ``f``, ``rhs``.

    The AB2 prediction (numerics/integrate.py) runs over every state column of every
    unit in one loop of the flat views (``un.xf`` .. of X, F, FP, XP): a unit's columns its models do not take,
    and all of a unit out of service, have zero derivatives (they are never written;
    a unit's are zeroed when it leaves service, solver/simulation.py), so there the
    prediction is the state itself. Why: one loop of n x N_STATE elements instead of
    a short loop per unit (docs/benchmarks.md)."""
    P, F, FP, XP, A, ubr, hp = un.P, un.F, un.FP, un.XP, un.A, un.br, un.hp
    q = h / hp[0]
    ab2_predict(un.xf, un.ff, un.fpf, un.xpf, h, hp[0])
    for m in range(P.shape[0]):
        if A[m, IN_SERVICE] == 0.0:
            continue
        # subtransient fluxes behind X_int and their derivatives (transformer voltage)
        psid, psiq, dpsid, dpsiq = _flux(P[m, MODEL], P, m, XP, F, FP, A, h, q, hp[0])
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
def units_correct(h, wb, un, d, v):
    """Correct the states of the units ``un`` with the solved branch currents ``d``
    and node voltages ``v``: each unit's derivatives at the prediction, then the
    trapezoidal correction of every state of every unit in one loop of the flat views
    (as the prediction, ``units_predict``), the limits and (PECE units) the final
    evaluation unit by unit, and the derivatives shifted, again in one loop."""
    P, X, XP, W, A, ubr, unode, hp = un.P, un.X, un.XP, un.W, un.A, un.br, un.node, un.hp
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
        se = _exciter_step(P[m, EXC], P, m, XP)
        _derivs(P, m, XP, i_d, i_q, v_d, v_q, vt, se, wb, W, A)  # f(x*, i_{n+1})
        if P[m, PECE] > 0.0:
            pece = True
    trapezoid(un.xf, un.ff, un.wf, h)
    for m in range(P.shape[0]):
        if A[m, IN_SERVICE] == 0.0:
            continue
        _exciter_clamp(P[m, EXC], P, m, X, A[m, VT])
        _governor_clamp(P[m, GOV], P, m, X)
        if pece and P[m, PECE] > 0.0:
            v_d, v_q, vt = _terminal_dq(m, A, unode, v)
            se = _exciter_step(P[m, EXC], P, m, XP)
            _derivs(P, m, X, A[m, ID], A[m, IQ], v_d, v_q, vt, se, wb, W, A)  # f_{n+1}
    shift(un.ff, un.fpf, un.wf)
    hp[0] = h


@jit
def unit_jacobians(wb, P, X, A, J, xp, fp, fm, a, p):
    """The state Jacobian df/dx of every unit (``J[m, :nx, :nx]``) at its states
    ``X[m]``, its currents and terminal voltage in ``A`` held, by central
    differences of 1e-6 (relative to the state, at least absolute): what
    unit.choose_evaluation reads the fastest eigenvalue from. ``xp``, ``fp``, ``fm``
    (1 x states), ``a`` (1 x algebraic), ``p`` (1 x parameters): work rows (the
    derivative rows cleared for each unit: its models write only their columns)."""
    n = P.shape[0]
    for m in range(n):
        nx = int(P[m, NX])
        for c in range(P.shape[1]):
            p[0, c] = P[m, c]
        for c in range(X.shape[1]):
            fp[0, c] = 0.0
            fm[0, c] = 0.0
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
                se = _exciter_step(p[0, EXC], p, 0, xp)
                _derivs(p, 0, xp, i_d, i_q, v_d, v_q, A[m, VT], se, wb, fp if sign == 0 else fm, a)
            for r in range(nx):
                J[m, r, k] = (fp[0, r] - fm[0, r]) / (2.0 * eps)
    return 0
