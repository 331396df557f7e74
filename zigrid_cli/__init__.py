"""zigrid: EMT scenario runner for fault and islanding studies of low- and zero-inertia grids.

Package map (each layer only imports the ones above it):

- ``grid``        grid data (buses, branches, loads, units) loaded from ``configs/grids``
- ``powerflow``   Newton-Raphson power flow on that data (the steady state every run starts from)
- ``components``  the network components, each reduced to primitive companion branches
- ``network``     topology (bus -> abc nodes), assembly of the conductance matrix, factorisation
- ``solver``      steady-state initialisation, the compiled time loop and its Python driver
- ``io``          YAML loading with line numbers, result files
- ``cli``         the ``zigrid`` command
- ``analysis``    beside the core: ringdown fits, phasor linearisations, and the modes of
                  the EMT model itself (``floquet``, ``modes``; docs/small-signal.md)
- ``library``     the Python API: ``zigrid_cli.run``, ``load_run``, ``run_sweep``,
                  ``load_sweep``, ``Run``, ``modes``, ``scan`` (docs/python-api.md), re-exported here on
                  first use, so that ``import zigrid_cli`` imports nothing heavy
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

#: the Python API (zigrid_cli/library.py), imported on first access by __getattr__
_LIBRARY = ("Run", "run", "load_run", "run_sweep", "load_sweep", "modes", "scan")


def __getattr__(name: str):
    """``zigrid_cli.run`` and the rest of the Python API, imported when first used:
    the library brings numpy, and a run the compiled kernels, which ``import
    zigrid_cli`` (the command's start-up included) should not pay for."""
    if name in _LIBRARY:
        from zigrid_cli import library

        value = getattr(library, name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted([*globals(), *_LIBRARY])
