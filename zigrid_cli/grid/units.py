"""Unit parameter sets from ``configs/units/<grid>.yaml``."""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict, Field, RootModel

from zigrid_cli.configs import configs_dir
from zigrid_cli.io.validation import validate
from zigrid_cli.io.yaml_loader import load_yaml


class SourceParams(BaseModel):
    """Stand-in unit: ideal EMF behind R + jX (per unit on the system base)."""

    model_config = ConfigDict(extra="forbid")
    r_pu: float = Field(default=0.0, ge=0)
    x_pu: float = Field(gt=0)


class UnitParams(BaseModel):
    model_config = ConfigDict(extra="allow")
    source: SourceParams


class UnitParamSet(RootModel[dict[str, UnitParams]]):
    pass


def load_unit_params(grid_name: str) -> dict[str, UnitParams]:
    path = configs_dir() / "units" / f"{grid_name}.yaml"
    data, lines = load_yaml(path)
    return validate(UnitParamSet, data, lines, path).root
