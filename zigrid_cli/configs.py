"""Where the data of ``configs/`` is found.

The repository's ``configs/`` folder (grids, unit parameter sets) is used from an
editable install or a checkout; ``ZIGRID_CONFIGS`` points elsewhere.
"""

from __future__ import annotations

import os
from pathlib import Path


def configs_dir() -> Path:
    env = os.environ.get("ZIGRID_CONFIGS")
    if env:
        return Path(env)
    return Path(__file__).resolve().parents[1] / "configs"


def grid_path(name_or_path: str | Path) -> Path:
    """A built-in grid name (``ieee9``) or a path to a grid YAML."""
    p = Path(name_or_path)
    if p.suffix in (".yaml", ".yml") or p.exists():
        return p
    return configs_dir() / "grids" / f"{name_or_path}.yaml"
