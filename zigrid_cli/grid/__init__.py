"""Grid data: buses, branches, loads and the power-flow setpoints of the units."""

from zigrid_cli.grid.model import Bus, Grid, Line, Load, Transformer, UnitSetpoint
from zigrid_cli.grid.load import load_grid

__all__ = ["Bus", "Grid", "Line", "Load", "Transformer", "UnitSetpoint", "load_grid"]
