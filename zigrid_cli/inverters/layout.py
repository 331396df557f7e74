"""Column layout of the inverter-unit arrays (one row per inverter, grid-forming or grid-following).

Control quantities are per unit on the unit's rating ``S_r`` (its active-power
capacity, MW); the network branch is on the system base. ``ω`` is the per-unit
frequency deviation of the control, ``θ`` its angle relative to the frame that
rotates at the rated frequency.

The columns are not counted here by hand: this module takes the unit-level ones
(the model codes, the rating and filter, the voltage PI and the measurements, the
control's frame, the sampler, the converter's and the DC side's interface, the dq
quantities the inner controls and current limits share), and each model module
takes its own from :data:`PAR`, :data:`STATE` and :data:`ALG` when it is imported
(the controls' gains and states, the cascaded loops' integrators, the current
limits', the converter's and the DC link's data). :mod:`zigrid_cli.inverters`
imports every registered model and then calls :func:`finish`, which sets the
sizes (``N_PAR``, ``N_STATE``, ``N_ALG``), makes every column a name of this
module (``L.W``, ``L.GAMMA``: the kernel, the tests and the readers of results use
them) and every registry's codes too (``L.LIMIT_NONE``, ``L.INNER_CASCADED``).
Within one axis a name is one quantity: the controls with a frequency state share
``W`` (a unit has one control).

A unit's derivatives in state columns its models do not take are never written
and stay zero (as the states themselves, which the initialisation leaves at zero
there), so the state loops, which run over every column, leave those as they are.
"""

from __future__ import annotations

from typing import Any

from zigrid_cli.registry import Columns, export

#: parameter columns Q[m, :]
PAR = Columns("Q")
#: state columns Y[m, :] (their derivatives in F[m, :], the same columns)
STATE = Columns("Y")
#: algebraic columns B[m, :], written by the kernel every step
ALG = Columns("B")

# Parameters
(
    CONTROL, MODEL, INNER, LIM_MODE, DCLINK, SAMPLING,  # the registries' codes (control, converter, ...); sampling: SAMPLING_*
    SR,  # rating / system base (S_r / S_base)
    PMAX, PMIN,  # power limits, pu on the rating
    CP, CI,  # voltage PI
    TAU_M,  # measurement filter of P, Q, V
    PREF, VREF,
    KQ, QREF,  # Q-V droop: V_ref,eff = V_ref - k_q (Q_f - Q_ref)
    XF, BF, RF,  # filter reactance, capacitor susceptance and resistance, pu on the rating
    TS,  # control sampling period, s (0 for SAMPLING_STEP)
) = PAR.take("unit", "CONTROL", "MODEL", "INNER", "LIM_MODE", "DCLINK", "SAMPLING", "SR", "PMAX", "PMIN", "CP", "CI",
             "TAU_M", "PREF", "VREF", "KQ", "QREF", "XF", "BF", "RF", "TS")

#: the reactive-power capacity, pu on the rating (q_max_mvar / p_max_mw): the grid-following
#: law's Q order is held within it
QMAX, = PAR.take("unit", "QMAX")
#: 1: the law does not read the filtered P and Q (controls/base.py READS_PQ), whose states
#: the kernel then leaves alone
NO_PQF, = PAR.take("unit", "NO_PQF")
#: the rate the unit runs at: 0 the main step, 1 the substep (solver/substep.py); the
#: kernel's stages of each rate take only their units
RATE, = PAR.take("unit", "RATE")

# States (XI: the voltage PI's integrator; for dVOC the oscillator's voltage magnitude); the
# controls take their own (W, GAMMA), the cascaded inner control its integrators
THETA, XI, PF, QF, VF = STATE.take("unit", "THETA", "XI", "PF", "QF", "VF")

# Algebraic values
(
    P, Q, V, VSET, THSET, FREQ_PU, I_PU, COS_T, SIN_T, ON,
    VD, VQ, ID, IQ,  # cascaded: terminal voltage, bridge current in the control's dq frame (rating pu); ID, IQ also for a direct unit's virtual impedance
    IRD, IRQ, LIMITED,  # cascaded: current reference after the limiter; 1 while a current limit acts (any inner control)
    IUD, IUQ,  # the current reference before the limit (dq, rating pu)
    HOLD,  # time left (s) for which the outer voltage PI still holds after the limit released
    V0,  # zero-sequence EMF of the bridge's floating neutral: the terminal's zero-sequence voltage of the
    # last step (the bridge follows it: no zero-sequence path); cascaded units: minus R_n i_0 (inner/cascaded.py)
    I_PH,  # largest instantaneous phase current of the bridge, pu of the rating's amplitude
    # converter stage
    REF_A, REF_B, REF_C,  # modulating voltages held by the control (phase, pu; third harmonic included)
    T_NEXT, T_LAST,  # sampled control: next and last sampling instant, s
    FTH,  # sampled control: dθ_set/dt at the last sample, rad/s (to place the next frame)
    EP_A, EP_B, EP_C,  # bridge EMFs of the step before (endpoint EMFs: their step average)
    IL_A, IL_B, IL_C,  # bridge (leg) currents out of the legs at the end of the last step, system pu
    SAT,  # 1 while the modulator clips (the voltage PI holds its integral then)
    OVERMOD,  # steps with a phase beyond the modulator's linear range (count)
    VDC, ISRC, IDC,  # DC voltage (pu of V_dc), DC source and bridge DC currents (pu of S_r / V_dc)
    E_DC, E_P, E_Q,  # running integrals: DC energy into the bridge, P and Q at the terminal (pu s)
    P_INST, Q_INST,  # instantaneous P and Q at the terminal at the last step (for E_P, E_Q)
    # sampled control: integrals over the interval (v, i, i_cap; time) and the same over the interval
    # before (half_carrier: the window is both); two blocks in this order (the kernel copies one to the other)
    AV_VR, AV_VI, AV_IR, AV_II, AV_CR, AV_CI, AV_T,
    PV_VR, PV_VI, PV_IR, PV_II, PV_CR, PV_CI, PV_T,
    TH_A, TH_T, TH_N,  # control at every step: the θ_set COS_T, SIN_T were taken at, its time, turns left (frames.py)
) = ALG.take("unit", "P", "Q", "V", "VSET", "THSET", "FREQ_PU", "I_PU", "COS_T", "SIN_T", "ON",
             "VD", "VQ", "ID", "IQ", "IRD", "IRQ", "LIMITED", "IUD", "IUQ", "HOLD", "V0", "I_PH",
             "REF_A", "REF_B", "REF_C", "T_NEXT", "T_LAST", "FTH", "EP_A", "EP_B", "EP_C", "IL_A", "IL_B", "IL_C",
             "SAT", "OVERMOD", "VDC", "ISRC", "IDC", "E_DC", "E_P", "E_Q", "P_INST", "Q_INST",
             "AV_VR", "AV_VI", "AV_IR", "AV_II", "AV_CR", "AV_CI", "AV_T",
             "PV_VR", "PV_VI", "PV_IR", "PV_II", "PV_CR", "PV_CI", "PV_T",
             "TH_A", "TH_T", "TH_N")

# the control's sampling (converter.control_sampling) and the PWM's edges (converter.pwm_edges)
SAMPLING_STEP = 0
SAMPLING_CARRIER = 1
SAMPLING_HALF_CARRIER = 2

EDGES_EXACT = 0
EDGES_STEP_GRID = 1

N_PAR = N_STATE = N_ALG = 0  # set by finish()


def finish(**codes: Any) -> None:
    """Every column a module-level name, the array widths, and each registry's codes
    as ``PREFIX_NAME`` (``finish(LIMIT=CURRENT_LIMITS)``: ``LIMIT_NONE``,
    ``LIMIT_CIRCULAR``, ...): called once, after every registered model has taken its
    columns (inverters/__init__.py)."""
    g = globals()
    export(g, PAR, STATE, ALG)
    for prefix, registry in codes.items():
        for e in registry.entries():
            g[f"{prefix}_{e.name.upper()}"] = e.code
