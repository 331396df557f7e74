"""Grid-forming inverter units: the averaged converter and its controls.

- ``unit.py``      parameters, network branch (bridge EMF behind the RL filter,
                   shunt C filter), initialisation from the steady state
- ``kernel.py``    the compiled per-step stages (predict the bridge voltage,
                   correct the control states)
- ``controls/``    one module per outer control law: dynamic_vsg (the paper's),
                   vsm, droop
- ``layout.py``    named columns of the packed arrays
"""
