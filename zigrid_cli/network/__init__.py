"""The network core: nodes, primitive companion branches, the conductance matrix.

Every linear component (R, L, C, lines, transformers, loads, sources, switches)
reduces to *primitive branches* between two nodes (``-1`` is ground). A primitive
branch is a series R-L (either may be zero) or a capacitor, optionally with an
EMF in series, and it may carry terminal weights ``w_f, w_t`` so that its
voltage is ``w_f v_f + w_t v_t`` (a transformer's off-nominal ratio). The
solver only ever sees primitive branches, so adding a component never touches
the time loop.
"""

from zigrid_cli.network.builder import Branch, Network, NetworkBuilder, GROUND

__all__ = ["Branch", "GROUND", "Network", "NetworkBuilder"]
