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
