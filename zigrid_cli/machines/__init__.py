"""Synchronous generating units: machine models, exciters, governors.

- ``genrou.py``   sixth-order machine (default)       ``two_axis.py``  two-axis machine
- ``ieeet1.py``   IEEE Type 1 exciter                 ``tgov1.py``     TGOV1 governor
- ``unit.py``     a unit = machine + exciter + governor, its network branch, its initialisation
- ``kernel.py``   the compiled per-step stages (predict EMF, correct states)
- ``layout.py``   named columns of the packed arrays

Adding a machine model: a module with its parameter block (``pack``,
``init_states``), its derivatives in ``kernel.py`` under a new ``MODEL_*`` code,
and a line in ``unit.MACHINE_MODELS``.
"""
