"""Network components and their registry.

A component is a small parameter block with a ``build(builder)`` method that adds
its primitive companion branches (see :mod:`zigrid_cli.network.companion`) to a
:class:`~zigrid_cli.network.NetworkBuilder`. Values are per unit on the system
base and the bus nominal voltage; inductances and capacitances are per-unit
reactances divided by the rated angular frequency (pu*s).

Components that stand for grid data declare ``grid_section`` (the field of
:class:`~zigrid_cli.grid.Grid` they come from) and ``from_grid(item, ctx)``; the
network of a grid is built by walking ``REGISTRY`` in order
(:func:`zigrid_cli.solver.grid_network.build_grid_network`).

Adding a component: one module here, one line in ``REGISTRY``, one test file in
``tests/components``. The solver loop is not touched.
"""

from zigrid_cli.components.breaker import Breaker
from zigrid_cli.components.fault import Fault
from zigrid_cli.components.line_bergeron import LineBergeron
from zigrid_cli.components.line_pi import LinePi
from zigrid_cli.components.load import ConstantImpedanceLoad
from zigrid_cli.components.rlc import Capacitor, Inductor, Resistor, SeriesRL
from zigrid_cli.components.source import VoltageSource
from zigrid_cli.components.transformer import Transformer

#: Every component type, in build order (passive branches first, switches last).
REGISTRY = (
    Resistor,
    Inductor,
    Capacitor,
    SeriesRL,
    LinePi,
    LineBergeron,
    Transformer,
    ConstantImpedanceLoad,
    VoltageSource,
    Breaker,
    Fault,
)

__all__ = [c.__name__ for c in REGISTRY] + ["REGISTRY"]
