"""Synchronous generating units: machine models, exciters, governors.

- ``genrou.py``   sixth-order machine (default)       ``two_axis.py``  two-axis machine
- ``ieeet1.py``   IEEE Type 1 exciter                 ``tgov1.py``     TGOV1 governor
- ``exdc2.py``    EXDC2, IEEEX1 exciters              ``sexs.py``      SEXS exciter
- ``exst1.py``    EXST1 exciter                       ``esst3a.py``    ESST3A exciter
- ``ieeest.py``   IEEEST stabiliser                   ``limits.py``    their shared checks
- ``unit.py``     a unit = machine + exciter + governor, its network branch, its initialisation
- ``kernel.py``   the compiled per-step stages (predict EMF, correct states)
- ``layout.py``   named columns of the packed arrays

Adding a machine model: a module with its parameter block (``pack``,
``init_states``), its derivatives in ``kernel.py`` under a new ``MODEL_*`` code,
and a line in ``unit.MACHINE_MODELS``. An exciter likewise: its module (``pack``
filling the P columns its kernel branch reads, ``init_states``), a branch in
``kernel._exciter`` under a new ``EXC_*`` code (and its clamps in
``_clamp_exciter``), a line in ``unit.EXCITER_MODELS`` and ``ExciterParams``.
"""
