"""Columns of the branch data the compiled loop works on (one row per
computational branch, ``solver.kernel.Branches.d``).

- ``G``: companion conductance (``i = g u + h``), the same for both rules
- ``A, B``: the history coefficients (``h' = a i + b u``) in use, copied from
  ``A_TR, B_TR`` (trapezoidal rule) or ``A_BE, B_BE`` (backward-Euler half step,
  after a topology change); all zero while a switch is open
- ``E``: series EMF of the step (written by the source and unit stages)
- ``I, U``: current and element voltage at the last step; ``H``: history
- ``WF, WT``: terminal weights (``u = w_f v_f + w_t v_t - e``)

One row per branch keeps each branch's numbers together in memory, which the
update's loop reads in order (docs/benchmarks.md for what it gained). The rule in use
sits in fixed columns (``A, B``) so that the step's loops index constant columns.
"""

G, A_TR, B_TR, A_BE, B_BE, A, B, E, I, U, H, WF, WT = range(13)
N_COL = 13

#: Section rows of the folded branches (network/merge.py: a machine M behind its
#: series branch T, one computational row), one row each, in a second array
#: (``solver.kernel.Branches.s``) so the other rows stay narrow: ``S_RT``, ``S_RM``
#: the sections' 1/g; their history coefficients in use (``S_AT`` .. ``S_BM``) and
#: of each rule (``*_TR``, ``*_BE``, as ``A_TR`` .. ``B_BE`` above); ``S_UT`` the
#: series section's voltage (far node to bus), ``S_HT``, ``S_HM`` the histories.
#: The machine section's voltage is the row's U minus S_UT.
(S_RT, S_RM, S_AT_TR, S_BT_TR, S_AT_BE, S_BT_BE, S_AM_TR, S_BM_TR, S_AM_BE, S_BM_BE,
 S_AT, S_BT, S_AM, S_BM, S_UT, S_HT, S_HM) = range(17)
S_N_COEF = 10  # the columns coefficients set (S_RT .. S_BM_BE)
S_N_COL = 17
