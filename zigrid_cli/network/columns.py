"""Columns of the branch data the compiled loop works on (one row per
computational branch, ``solver.kernel.Branches.d``).

- ``G``: companion conductance (``i = g u + h``), the same for both rules
- ``A, B``: the history coefficients (``h' = a i + b u``) in use, copied from
  ``A_TR, B_TR`` (trapezoidal rule) or ``A_BE, B_BE`` (backward-Euler half step,
  after a topology change); all zero while a switch is open
- ``E``: series EMF of the step (written by the source and unit stages)
- ``I, U``: current and element voltage at the last step; ``H``: history
- ``WF, WT``: terminal weights (``u = w_f v_f + w_t v_t - e``)

One row per branch keeps each branch's numbers together in memory: the update
runs about a quarter faster than with one array per quantity. The rule in use
sits in fixed columns (``A, B``) so that the step's loops index constant columns.
"""

G, A_TR, B_TR, A_BE, B_BE, A, B, E, I, U, H, WF, WT = range(13)
N_COL = 13
