"""Column layout of the synchronous-unit arrays (one row per unit).

The compiled code reads unit parameters and states from 2-D arrays by these named
columns instead of dozens of positional arguments. Per unit on the system base
(``s_base_mva``); the governor's data, given on the machine rating, are converted
when packed.

Exciters share one set of columns: ``EXC`` is the model code (``EXC_*`` below,
0: none), and each model reads the columns its module's ``pack`` fills (the
meaning of each, per model: that module's docstring). ``PSS`` likewise (0: none,
``PSS_IEEEST``).
"""

from __future__ import annotations

# Parameters P[m, :]
(
    XD, XQ, XD1, XQ1, XD2, XQ2, XL, TD10, TQ10, TD20, TQ20, H, D, RA, XINT, MODEL,
    KA, TA, KE, TE, KF, TF, TR, VRMAX, VRMIN, SEA, SEB, EXC,
    GR, GT1, GT2, GT3, GDT, GVMAX, GVMIN, GOV_ON,
    VREF, PREF,
    # derived when packed (reciprocals and ratios: the step does no division)
    ITD10, ITQ10, ITD20, ITQ20, I2H, KD1, KD2, KQ1, KQ2, CD, CQ,
    ITA, ITE, ITF, ITR, KFTF, IGR, IGT1, IGT3, GT23,
    SPEEDV, GPOWER,
    # exciters other than IEEET1 (lead-lag T_C/T_B, input and inner limits, ...)
    TB, TC, ITB, LLR, VIMAX, VIMIN, KC, SQA, SQB, VTLIM, WMULT,
    KM, TMI, ITM, VMMAX, VMMIN, KG, VGMAX, VBMAX, KPR, KPI, KQR, KQI,
    # stabiliser IEEEST
    PSS, PSS_IN, PSS_KIN, PA1, PA2, PA3, PA4, PA5, PA6, PT1, PT2, PT3, PT4, PT5, PT6, PKS,
    PLSMAX, PLSMIN, PVCU, PVCL,
    # GENROU saturation S_e(psi'') psi'' = GSB (psi'' - GSA)^2 (GSB = 0: none); GQD = (Xq - Xl)/(Xd - Xl)
    GSA, GSB, GQD,
    NX,  # the number of state columns the unit uses (its Jacobian's size; the others' derivatives stay zero)
    PECE,  # 1: the final evaluation of the derivatives (PECE), 0: PEC (kernel.py, "Integration")
    N_PAR,
) = range(109)

# States X[m, :] (their derivatives in F[m, :] with the same columns); the ones
# most units use come first: a unit uses its first P[m, NX] columns only
(
    EQ1, PSI1D, ED1, PSI2Q, DELTA, OMEGA,  # machine
    VM, VR, RF, EFD,  # exciter: transducer, regulator, feedback, field (model docstrings)
    GX1, GX2,  # governor
    XLL, XI,  # exciter: lead-lag state, inner loop (ESST3A V_M)
    S1, S2, S3, S4, S5, S6, S7,  # stabiliser (ieeest.py)
    N_STATE,
) = range(22)
#: states of a unit with an IEEE T1 exciter (or none) and no stabiliser
NX_BASE = XLL
NX_EXC = S1

# Algebraic quantities A[m, :], written by the kernel every step
(
    ID, IQ, IQ_PREV, VT, TE_, TM, PE, QE, THETA_C, THETA_S, IN_SERVICE,
    VF, VS,  # field voltage applied to the machine, stabiliser output
    THETA_D, THETA_T, THETA_N,  # the rotor angle (c, s) were taken at, its time, steps to the next exact one
    N_ALG,
) = range(17)

MODEL_GENROU = 0
MODEL_TWO_AXIS = 1

EXC_NONE = 0
EXC_IEEET1 = 1
EXC_DC2 = 2  # EXDC2 and IEEEX1 (one block diagram, two flags)
EXC_SEXS = 3
EXC_EXST1 = 4
EXC_ESST3A = 5

PSS_NONE = 0
PSS_IEEEST = 1
