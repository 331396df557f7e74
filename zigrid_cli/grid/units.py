"""Unit parameter sets from ``configs/units/<grid>.yaml``."""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict, Field, RootModel

from zigrid_cli.configs import configs_dir
from zigrid_cli.errors import InputError
from zigrid_cli.grid.model import Grid, UnitSetpoint
from zigrid_cli.io.validation import validate
from zigrid_cli.io.yaml_loader import load_yaml
from zigrid_cli.inverters.unit import IbrParams
from zigrid_cli.machines.unit import SgParams


class SourceParams(BaseModel):
    """Stand-in unit: ideal EMF behind R + jX (per unit on the system base)."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    r_pu: float = Field(default=0.0, ge=0, description="source resistance, on the system base", json_schema_extra={"unit": "pu"})
    x_pu: float = Field(gt=0, description="source reactance, on the system base", json_schema_extra={"unit": "pu"})


class UnitParams(BaseModel):
    """Everything a unit can be: its stand-in source, its synchronous machine and its
    inverter (``kind: sg`` / ``kind: ibr`` in a scenario; ``params:`` overrides the
    block of that kind, see :mod:`zigrid_cli.schema.params`)."""

    model_config = ConfigDict(extra="forbid")
    rating_mva: float = Field(gt=0, description="the synchronous machine's rating (its governor's per-unit base)",
                              json_schema_extra={"unit": "MVA"})
    source: SourceParams = Field(description="the stand-in source (zigrid steady-state)")
    sg: SgParams | None = Field(default=None, description="the synchronous-machine data (kind: sg)")
    ibr: IbrParams | None = Field(default=None, description="the inverter data (kind: ibr)")


class UnitParamSet(RootModel[dict[str, UnitParams]]):
    pass


#: Headroom of a default inverter over the dispatch of the machine it replaces: the
#: paper's dynamic VSG works on the distance to its power limit, and a unit dispatched
#: at its limit has none.
DEFAULT_IBR_HEADROOM = 1.25


def default_ibr(unit: UnitSetpoint, rating_mva: float) -> IbrParams:
    """An inverter for a generator bus whose parameter set has none (the PSS/E grids):
    capacities sized to the machine it replaces, ``p_max_mw = q_max_mvar =
    max(rating, 1.25 P_dispatch)`` (MW, Mvar; the slack's dispatch is not known before
    the power flow, so its rating), every other block at its default, which is per
    unit on that rating (docs/grids.md, "Inverters on any generator bus")."""
    p = rating_mva if unit.p_mw is None else max(rating_mva, DEFAULT_IBR_HEADROOM * unit.p_mw)
    return IbrParams(p_max_mw=p, q_max_mvar=p)


def load_unit_params(grid: Grid | str) -> dict[str, UnitParams]:
    """The parameter sets of ``configs/units/<grid name>.yaml``; with a :class:`Grid`,
    also checks that every unit of the grid has one."""
    name = grid if isinstance(grid, str) else grid.name
    path = configs_dir() / "units" / f"{name}.yaml"
    data, lines = load_yaml(path)
    if not isinstance(data, dict):
        raise InputError("expected a mapping of unit names to parameter sets", file=path, line=1)
    # Keys starting with "_" hold YAML anchors shared by the units.
    data = {k: v for k, v in data.items() if not str(k).startswith("_")}
    params = validate(UnitParamSet, data, lines, path).root
    if isinstance(grid, Grid):
        for u in grid.units:
            if u.name not in params:
                raise InputError(f"no parameter set for unit {u.name} of grid {name}", file=path, line=1, field=u.name)
    return params
