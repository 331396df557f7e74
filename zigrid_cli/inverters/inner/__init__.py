"""Inner (converter-level) controls: from the outer law's set point V_set ∠ θ_set to
the bridge voltage. ``direct`` (the paper's; code 0) sends the set point to the
modulator (inverters/kernel.py; with a current limit ``current_limit.direct_emf``);
``cascaded`` (cascaded.py) regulates the filter voltage and the bridge current in
dq with a current limit. ``INNER`` names them (the scenario's ``inner:``) and gives
their codes in the parameter row."""

from zigrid_cli.inverters.inner import cascaded
from zigrid_cli.registry import Registry

#: the inner controls (a unit's ``inner:``)
INNER = Registry("inner", [cascaded], key="inner", none="direct")
