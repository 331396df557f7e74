"""What a component needs from the study to be built from a grid element."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # the grid's schema takes its model names from components/: no import at run time
    from zigrid_cli.grid.model import Grid
    from zigrid_cli.powerflow.newton import PowerFlowResult


@dataclass
class GridContext:
    grid: Grid
    pf: PowerFlowResult
    #: line label -> (from-end nodes, to-end nodes) when the line sits behind breakers
    line_ends: dict[str, tuple[tuple[int, int, int], tuple[int, int, int]]] = field(default_factory=dict)
    #: line label -> cut fractions (a fault on the line)
    line_splits: dict[str, tuple[float, ...]] = field(default_factory=dict)
    #: what each component's build returned (a line's internal nodes), by component name
    built: dict[str, object] = field(default_factory=dict)
    #: bus -> the share of its loads (P > 0) left in them when load-shedding relays hold the
    #: rest behind their own breakers (solver/grid_network.py, LoadShedSpec)
    load_scale: dict[int, float] = field(default_factory=dict)
    #: transformer label -> (travel time s, the unit's bus, the unit): the transformers built
    #: as substep interfaces (components/substep_interface.py)
    interfaces: dict[str, tuple[float, int, str]] = field(default_factory=dict)
