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
    RN,  # cascaded: the bridge neutral's zero-sequence current feedback, pu on the rating (inner/cascaded.py)
    XF, BF, RF,  # filter reactance, capacitor susceptance and resistance, pu on the rating
    # converter (inverters/converter/): model, DC voltage, PWM, control sampling
    MODEL,  # MODEL_* code
    VDC_N,  # nominal DC voltage, pu of the AC phase peak at the unit's bus
    FSW,  # carrier frequency, Hz
    THIRD,  # 1: third-harmonic injection (1/6 of the fundamental)
    TDEAD,  # dead time, s
    EDGES,  # EDGES_* code: PWM edges exact inside the step, or on the step grid (validation)
    SAMPLING,  # SAMPLING_* code
    TS,  # control sampling period, s (0 for SAMPLING_STEP)
    # DC link (inverters/dc_link.py)
    DCLINK,  # DCLINK_* code
    CDC,  # capacitor, C V_dc^2 / S_r (= 2 H_dc), s
    TAU_DC,  # DC source time constant, s
    IDC_MAX, IDC_MIN,  # DC source current limits, pu of S_r / V_dc
    KDC,  # DC voltage regulation, pu current per pu voltage
    KFF_DC,  # feed-forward of the bridge's DC current into the source's reference (0..1)
    PDC,  # DC power at the operating point (the bridge's, filter losses included), pu of S_r
    K_THETA,  # matching control: ω = 1 + k_θ (v_dc − 1), pu frequency per pu DC voltage
    ETA, ALPHA_VOC, VSTAR,  # dVOC: η (pu frequency per pu power), α (pu), v* the oscillator's voltage set point (pu)
    # current limit (inverters/current_limit.py; IMAX above)
    LIM_MODE,  # LIMIT_* code
    K_FACTOR, V_K,  # reactive-current priority: K (pu/pu), the voltage below which it injects (pu)
    K_FB,  # magnitude_feedback: gain of the clipped excess's power into the outer loop
    RV_MAX, XV_MAX, I_TH, TAU_V,  # virtual impedance at I_max (pu), its threshold (pu), its current filter (s)
    N_PAR,
) = range(64)

# States Y[m, :] (XI: the voltage PI's integrator; for dVOC the oscillator's voltage magnitude)
(
    W, THETA, GAMMA, XI, PF, QF, VF,
    ZVD, ZVQ, ZID, ZIQ,  # cascaded: voltage and current PI integrators (dq)
    N_STATE,
) = range(12)

# Algebraic values B[m, :]
(
    P, Q, V, ALPHA, VSET, THSET, FREQ_PU, I_PU, COS_T, SIN_T, ON,
    VD, VQ, ID, IQ,  # cascaded: terminal voltage, bridge current in the control's dq frame (rating pu); ID, IQ also for a direct unit's virtual impedance
    IOD, IOQ,  # cascaded: output current (bridge minus capacitor), dq
    IRD, IRQ, LIMITED,  # cascaded: current reference after the limiter; 1 while a current limit acts (any inner control)
    HOLD,  # cascaded: time left (s) for which the outer voltage PI still holds after the limit released
    V0,  # zero-sequence EMF of the bridge's floating neutral: the terminal's zero-sequence voltage of the
    # last step (the bridge follows it: no zero-sequence path); cascaded units: minus R_n i_0 (inner/cascaded.py)
    I0,  # zero-sequence bridge current (out of the bridge) of the last step, pu of the rating
    I_PH,  # largest instantaneous phase current of the bridge, pu of the rating's amplitude
    # converter stage
    REF_A, REF_B, REF_C,  # modulating voltages held by the control (phase, pu; third harmonic included)
    T_NEXT, T_LAST,  # sampled control: next and last sampling instant, s
    FTH,  # sampled control: dθ_set/dt at the last sample, rad/s (to place the next frame)
    D_A, D_B, D_C,  # switching: on-time fraction of each leg over the last step
    EP_A, EP_B, EP_C,  # bridge EMFs of the step before (endpoint EMFs: their step average)
    IL_A, IL_B, IL_C,  # bridge (leg) currents out of the legs at the end of the last step, system pu
    SAT,  # 1 while the modulator clips (the voltage PI holds its integral then)
    OVERMOD,  # steps with a phase beyond the modulator's linear range (count)
    VDC, ISRC, IDC,  # DC voltage (pu of V_dc), DC source and bridge DC currents (pu of S_r / V_dc)
    E_DC, E_P, E_Q,  # running integrals: DC energy into the bridge, P and Q at the terminal (pu s)
    P_INST, Q_INST,  # instantaneous P and Q at the terminal at the last step (for E_P, E_Q)
    AV_VR, AV_VI, AV_IR, AV_II, AV_CR, AV_CI, AV_T,  # sampled control: integrals over the interval (v, i, i_cap; time)
    PV_VR, PV_VI, PV_IR, PV_II, PV_CR, PV_CI, PV_T,  # the same over the interval before (half_carrier: the window is both)
    # current limit (inverters/current_limit.py)
    P_FB, Q_FB,  # magnitude_feedback: the clipped excess's P and Q added to the outer loop's measurement (rating pu)
    IMAG_F,  # virtual_impedance: the filtered bridge-current magnitude (rating pu)
    VI_S,  # virtual_impedance: how far it is engaged, (|i|_f − I_th)/(I_max − I_th) (0: not)
    IUD, IUQ,  # cascaded: the current reference before the limit (dq, rating pu)
    VDF, VQF,  # direct, limited: the terminal voltage (dq) through a 2 ms filter (current_limit.py)
    TH_A, TH_T, TH_N,  # control at every step: the θ_set COS_T, SIN_T were taken at, its time, turns left (frames.py)
    N_ALG,
) = range(75)

INNER_DIRECT = 0
INNER_CASCADED = 1

CONTROL_DYNAMIC_VSG = 0
CONTROL_VSM = 1
CONTROL_DROOP = 2
CONTROL_MATCHING = 3
CONTROL_DVOC = 4

MODEL_AVERAGED = 0
MODEL_SWITCHING = 1

SAMPLING_STEP = 0
SAMPLING_CARRIER = 1
SAMPLING_HALF_CARRIER = 2

EDGES_EXACT = 0
EDGES_STEP_GRID = 1

LIMIT_NONE = 0
LIMIT_CIRCULAR = 1
LIMIT_PER_AXIS = 2
LIMIT_MAGNITUDE_FB = 3
LIMIT_VIRTUAL_IMPEDANCE = 4

DCLINK_IDEAL = 0
DCLINK_CAPACITOR = 1
