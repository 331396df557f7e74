"""Column layout of the inverter-unit arrays (one row per grid-forming inverter).

Control quantities are per unit on the unit's rating ``S_r`` (its active-power
capacity, MW); the network branch is on the system base. ``ω`` is the per-unit
frequency deviation of the control, ``θ`` its angle relative to the frame that
rotates at the rated frequency.
"""

from __future__ import annotations

# Parameters Q[m, :]
(
    CONTROL,  # CONTROL_* code
    SR,  # rating / system base (S_r / S_base)
    TAU_W, ALPHA_MIN, ALPHA_MAX, C_ALPHA, C_THETA, C_OMEGA, TAU_G,  # dynamic VSG
    PMAX, PMIN,  # power limits, pu on the rating
    H_VSM, D_VSM,  # fixed VSM: 2H dω/dt = P_ref - P - D ω
    MP, TAU_PF,  # droop: ω = m_p (P_ref - P_f), T_pf dP_f/dt = P - P_f
    CP, CI,  # voltage PI
    TAU_M,  # measurement filter of P, Q, V
    PREF, VREF,
    KQ, QREF,  # Q-V droop: V_ref,eff = V_ref - k_q (Q_f - Q_ref)
    INNER,  # INNER_* code
    KPV, KIV, KPI, KII, IMAX, KAW, KFF, THOLD,  # cascaded inner control
    XF, BF,  # filter reactance and capacitor susceptance, pu on the rating
    N_PAR,
) = range(34)

# States Y[m, :]
(
    W, THETA, GAMMA, XI, PF, QF, VF,
    ZVD, ZVQ, ZID, ZIQ,  # cascaded: voltage and current PI integrators (dq)
    N_STATE,
) = range(12)

# Algebraic values B[m, :]
(
    P, Q, V, ALPHA, VSET, THSET, FREQ_PU, I_PU, COS_T, SIN_T, ON,
    VD, VQ, ID, IQ,  # cascaded: terminal voltage, bridge current in the control's dq frame (rating pu)
    IOD, IOQ,  # cascaded: output current (bridge minus capacitor), dq
    IRD, IRQ, LIMITED,  # cascaded: current reference after the limiter; 1 while it limits
    HOLD,  # cascaded: time left (s) for which the outer voltage PI still holds after the limit released
    V0,  # zero-sequence terminal voltage of the last step (the bridge follows it: no zero-sequence path)
    I_PH,  # largest instantaneous phase current of the bridge, pu of the rating's amplitude
    N_ALG,
) = range(24)

INNER_DIRECT = 0
INNER_CASCADED = 1

CONTROL_DYNAMIC_VSG = 0
CONTROL_VSM = 1
CONTROL_DROOP = 2
