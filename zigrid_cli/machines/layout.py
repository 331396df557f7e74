"""Column layout of the synchronous-unit arrays (one row per unit).

The compiled code reads unit parameters and states from 2-D arrays by named columns
instead of dozens of positional arguments. Per unit on the system base
(``s_base_mva``); data given on the machine rating are converted when packed.

The columns are not counted here by hand: this module takes the unit-level ones
(the model codes, the rotor, the interface, the algebraic quantities), and each
model module takes its own from :data:`PAR` and :data:`STATE` when it is imported
(its ``K`` and ``S`` named tuples). :mod:`zigrid_cli.machines` imports every
registered model and then calls :func:`finish`, which sets the sizes (``N_PAR``,
``N_STATE``, ``N_ALG``) and makes every column a name of this module (``L.VR``,
``L.KA``: the tests and the readers of results use them). Within one axis a name
is one quantity: the exciters that have a regulator state share ``VR`` (a unit has
one exciter).

States: the machine's come first, then the governors', the exciters' and the
stabilisers' (the registry's order): a unit uses the columns up to its models'
last (``P[m, NX]``, its Jacobian's size); the others' derivatives stay zero.
"""

from __future__ import annotations

from zigrid_cli.registry import Columns, export

#: parameter columns P[m, :]
PAR = Columns("P")
#: state columns X[m, :] (their derivatives in F[m, :], the same columns)
STATE = Columns("X")
#: algebraic columns A[m, :], written by the kernel every step
ALG = Columns("A")

# the unit: its models' codes (registry order, 0: none), its state count, PECE flag
MODEL, EXC, GOV, PSS, NX, PECE = PAR.take("unit", "MODEL", "EXC", "GOV", "PSS", "NX", "PECE")
# the rotor and interface, which every machine model has; I2H = 1/(2H), ITD10 = 1/T'd0
H, D, RA, XINT, SPEEDV, TD10, ITD10, I2H = PAR.take("machine", "H", "D", "RA", "XINT", "SPEEDV", "TD10", "ITD10", "I2H")
# the references the exciter and governor are initialised to
VREF, PREF = PAR.take("unit", "VREF", "PREF")

# the machine's electrical states and the rotor (every machine model has them, or keeps them at zero)
EQ1, PSI1D, ED1, PSI2Q, DELTA, OMEGA = STATE.take("machine", "EQ1", "PSI1D", "ED1", "PSI2Q", "DELTA", "OMEGA")

(
    ID, IQ, IQ_PREV, VT, TE_, TM, PE, QE, THETA_C, THETA_S, IN_SERVICE,
    VF, VS,  # field voltage applied to the machine, stabiliser output
    THETA_D, THETA_T, THETA_N,  # the rotor angle (c, s) were taken at, its time, steps to the next exact one
) = ALG.take("unit", "ID", "IQ", "IQ_PREV", "VT", "TE_", "TM", "PE", "QE", "THETA_C", "THETA_S", "IN_SERVICE",
             "VF", "VS", "THETA_D", "THETA_T", "THETA_N")

N_PAR = N_STATE = N_ALG = 0  # set by finish()


def finish() -> None:
    """Every column a module-level name, and the array widths: called once, after
    every registered model has taken its columns (machines/__init__.py)."""
    export(globals(), PAR, STATE, ALG)
