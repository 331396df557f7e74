"""Column layout of the synchronous-unit arrays (one row per unit).

The compiled code reads unit parameters and states from 2-D arrays by these named
columns instead of dozens of positional arguments. Per unit on the system base
(``s_base_mva``); the governor's data, given on the machine rating, are converted
when packed.
"""

from __future__ import annotations

# Parameters P[m, :]
(
    XD, XQ, XD1, XQ1, XD2, XQ2, XL, TD10, TQ10, TD20, TQ20, H, D, RA, XINT, MODEL,
    KA, TA, KE, TE, KF, TF, TR, VRMAX, VRMIN, SEA, SEB, EXC_ON,
    GR, GT1, GT2, GT3, GDT, GVMAX, GVMIN, GOV_ON,
    VREF, PREF,
    # derived when packed (reciprocals and ratios: the step does no division)
    ITD10, ITQ10, ITD20, ITQ20, I2H, KD1, KD2, KQ1, KQ2, CD, CQ,
    ITA, ITE, ITF, ITR, KFTF, IGR, IGT1, IGT3, GT23,
    SPEEDV, GPOWER,
    N_PAR,
) = range(61)

# States X[m, :] (their derivatives in F[m, :] with the same columns)
(
    EQ1, PSI1D, ED1, PSI2Q, DELTA, OMEGA,  # machine
    VM, VR, RF, EFD,  # exciter
    GX1, GX2,  # governor
    N_STATE,
) = range(13)

# Algebraic quantities A[m, :], written by the kernel every step
(
    ID, IQ, IQ_PREV, VT, TE_, TM, PE, QE, THETA_C, THETA_S, IN_SERVICE,
    N_ALG,
) = range(12)

MODEL_GENROU = 0
MODEL_TWO_AXIS = 1
