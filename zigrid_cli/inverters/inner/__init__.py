"""Inner (converter-level) controls: from the outer law's set point V_set ∠ θ_set to
the bridge voltage. ``direct`` (the paper's) sends the set point to the modulator
(inverters/kernel.py); ``cascaded`` (cascaded.py) regulates the filter voltage and
the bridge current in dq with a current limit. ``INNER`` maps the scenario's
``inner:`` name to its code in the parameter row."""

from zigrid_cli.inverters import layout as L

INNER = {"direct": L.INNER_DIRECT, "cascaded": L.INNER_CASCADED}
