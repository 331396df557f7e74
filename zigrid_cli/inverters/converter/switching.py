"""Two-level three-phase bridge, switching-function model with exact volt-seconds.

Each leg k is at the positive rail (s_k = 1) or the negative one (s_k = 0); sine-
triangle PWM (``pwm.py``) sets s_k from its modulating signal
``m_k = v*_k / (v_dc V_dc,n / 2)`` held by the control's sampler. Over one network
step ``[t_a, t_b]`` the leg is on for the exact fraction ``d_k`` of the step (carrier
crossings in closed form, dead time by current direction), so the bridge's phase
voltage averaged over the step, against the floating neutral of a three-wire
bridge, is exactly::

    ē_k = v_dc V_dc,n (d_k − (d_a + d_b + d_c)/3)

It enters the filter's companion model as that integral over the step, not as a
trapezoid of endpoint values (see ``frames.set_emf_step_average``): the volt-seconds
per step are exact whatever the step, and the network matrix never changes (no
refactorisation, no damping step at a PWM edge). The DC side sees the switched
currents, ``i_dc = Σ_k s_k i_k``; over the step (pu of S_r / V_dc,n)::

    i_dc = (2/3) V_dc,n Σ_k d_k ī_k / S_r,     ī_k = (i_k(t_a) + i_k(t_b)) / 2

which is the power balance ``v_dc i_dc = (2/3) Σ ē_k ī_k / S_r`` of the step (the
bridge currents have no zero sequence), so no energy is lost or made.
What this model does not show: the ripple's shape inside a step (only its
step-boundary values), the ringing of a commutation, diode blocking when all gates
are off.
"""

from __future__ import annotations

from zigrid_cli._numba import jit_inline
from zigrid_cli.inverters import layout as L
from zigrid_cli.inverters.converter.pwm import on_time, on_time_at_end

#: the ``model:`` name
NAME = "switching"
#: ``control_sampling: auto``: a regular-sampled modulator's, at the carrier's valleys and peaks
AUTO_SAMPLING = "half_carrier"
#: the bridge switches at the carrier: the step must resolve it (schema/load.py)
PWM = True
#: why the filter capacitor is needed (``filter.b_pu > 0``)
NEEDS_FILTER_CAPACITOR = ("a node with only inductance around it would see every PWM pulse, where the trapezoidal "
                          "rule's voltage is undamped")

K = L.PAR.take("converter", "VDC_N", "FSW", "TDEAD", "EDGES")
A = L.ALG.take("converter", "D_A", "D_B", "D_C")  # on-time fraction of each leg over the last step


@jit_inline
def _leg(Q, m, mk, t_a, t_b, i_leg):
    f_sw = Q[m, K.FSW]
    if Q[m, K.EDGES] == L.EDGES_STEP_GRID:
        return on_time_at_end(mk, t_a, t_b, f_sw)
    td = Q[m, K.TDEAD]
    return on_time(mk, t_a, t_b, f_sw, td if i_leg > 0.0 else 0.0, td if i_leg < 0.0 else 0.0)


@jit_inline
def emfs(Q, m, B, va, vb, vc, vdc, t_a, t_b):
    """(ē_a, ē_b, ē_c, over) over ``[t_a, t_b]``; writes the on-time fractions into B."""
    half = 0.5 * Q[m, K.VDC_N] * vdc
    ma, mb, mc = va / half, vb / half, vc / half
    over = abs(ma) > 1.0 or abs(mb) > 1.0 or abs(mc) > 1.0
    h = t_b - t_a
    da = _leg(Q, m, ma, t_a, t_b, B[m, L.IL_A]) / h
    db = _leg(Q, m, mb, t_a, t_b, B[m, L.IL_B]) / h
    dc = _leg(Q, m, mc, t_a, t_b, B[m, L.IL_C]) / h
    B[m, A.D_A], B[m, A.D_B], B[m, A.D_C] = da, db, dc
    vd = Q[m, K.VDC_N] * vdc
    mean = (da + db + dc) / 3.0
    return vd * (da - mean), vd * (db - mean), vd * (dc - mean), over


@jit_inline
def dc_current(Q, m, B, d, ibr, sr, vdc, ia, ib, ic):
    """Bridge DC current, pu of S_r / V_dc,n, from the step-average leg currents ī_k
    (out of the legs, system pu)."""
    return (2.0 / 3.0) * Q[m, K.VDC_N] * (B[m, A.D_A] * ia + B[m, A.D_B] * ib + B[m, A.D_C] * ic) / sr
