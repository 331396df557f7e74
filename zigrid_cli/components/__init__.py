"""Network components, the line and load model registries, and the grid's build order.

A component is a small parameter block with a ``build(builder)`` method that adds
its primitive companion branches (see :mod:`zigrid_cli.network.companion`) to a
:class:`~zigrid_cli.network.NetworkBuilder`. Values are per unit on the system
base and the bus nominal voltage; inductances and capacitances are per-unit
reactances divided by the rated angular frequency (pu*s).

Where the grid data chooses a model (``lines[i].model``, ``loads[i].model``), the
models are registries, ``LINE_MODELS`` and ``LOAD_MODELS``: each model is its
module (``NAME``; ``component(item, ctx)``, the component a grid item becomes;
for a line also ``two_port(line, w)``, its power-flow admittance, and
``check(line, dt, w)``, why it cannot run at a step). The grid's schema takes its
``model`` literals from them.

The network of a grid is built by walking ``GRID_SECTIONS`` in order (passive
branches first; :func:`zigrid_cli.solver.grid_network.build_grid_network`).

Adding a line or load model: its module here, one line in its registry, its tests
in ``tests/components``. Adding a component of another grid section: its module,
one line in ``GRID_SECTIONS``. The solver loop is not touched.
"""

from collections.abc import Callable
from typing import Any

from zigrid_cli.components import line_bergeron, line_pi, line_series_capacitor, load, motor_load, zip_load
from zigrid_cli.components.breaker import Breaker
from zigrid_cli.components.fault import Fault
from zigrid_cli.components.line_bergeron import LineBergeron
from zigrid_cli.components.line_pi import LinePi
from zigrid_cli.components.load import ConstantImpedanceLoad
from zigrid_cli.components.rlc import Capacitor, Inductor, Resistor, SeriesRL
from zigrid_cli.components.source import VoltageSource
from zigrid_cli.components.substep_interface import SubstepInterface
from zigrid_cli.components.transformer import Transformer
from zigrid_cli.registry import Registry

LINE_MODELS = Registry("line model", [line_pi, line_bergeron, line_series_capacitor])
LOAD_MODELS = Registry("load model", [load, zip_load, motor_load])


def _by_model(registry: Registry) -> Callable[[Any, Any], Any]:
    def component(item: Any, ctx: Any) -> Any:
        return registry.entry(item.model).module.component(item, ctx)

    return component


def _transformer(item: Any, ctx: Any) -> Any:
    """A transformer, or the substep interface it becomes where a unit behind it runs
    in a substep (components/substep_interface.py)."""
    sub = ctx.interfaces.get(item.label)
    if sub is None:
        return Transformer.from_grid(item, ctx)
    tau, bus, unit = sub
    return SubstepInterface(item.label, item.from_bus, item.to_bus, item.r_pu, item.x_pu, item.ratio, tau, bus, unit)


#: The grid's sections in build order: (field of :class:`~zigrid_cli.grid.Grid`,
#: the component an item of it becomes).
GRID_SECTIONS: tuple[tuple[str, Callable[[Any, Any], Any]], ...] = (
    ("lines", _by_model(LINE_MODELS)),
    ("transformers", _transformer),
    ("loads", _by_model(LOAD_MODELS)),
)

__all__ = ["Breaker", "Capacitor", "ConstantImpedanceLoad", "Fault", "GRID_SECTIONS", "Inductor", "LINE_MODELS",
           "LOAD_MODELS", "LineBergeron", "LinePi", "Resistor", "SeriesRL", "SubstepInterface", "Transformer",
           "VoltageSource"]
