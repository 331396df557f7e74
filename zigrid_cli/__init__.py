"""zigrid: EMT scenario runner for fault and islanding studies of low- and zero-inertia grids.

Package map (each layer only imports the ones above it):

- ``grid``        grid data (buses, branches, loads, units) loaded from ``configs/grids``
- ``powerflow``   Newton-Raphson power flow on that data (the steady state every run starts from)
- ``components``  the network components, each reduced to primitive companion branches
- ``network``     topology (bus -> abc nodes), assembly of the conductance matrix, factorisation
- ``solver``      steady-state initialisation, the compiled time loop and its Python driver
- ``io``          YAML loading with line numbers, result files
- ``cli``         the ``zigrid`` command
"""

__version__ = "0.1.0"

import os as _os

# One BLAS thread, unless the user says otherwise: zigrid's Python-side linear
# algebra (power flow, factorisations at each topology) is on small matrices, where
# threads only cost (docs/benchmarks.md has a measurement), and sweeps already run a
# process per core. Effective only
# when numpy is not yet imported (always so for the zigrid command).
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    _os.environ.setdefault(_var, "1")
del _os, _var
