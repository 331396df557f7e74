"""Shared fixtures: the IEEE 9-bus grid, its power flow and the stand-in sources."""

from __future__ import annotations

import pytest

from zigrid_cli.grid import load_grid
from zigrid_cli.grid.units import load_unit_params
from zigrid_cli.powerflow import solve_power_flow


@pytest.fixture(scope="session")
def ieee9():
    return load_grid("ieee9")


@pytest.fixture(scope="session")
def ieee9_pf(ieee9):
    return solve_power_flow(ieee9)


@pytest.fixture(scope="session")
def ieee9_sources():
    return {k: v.source for k, v in load_unit_params("ieee9").items()}


@pytest.fixture(scope="session")
def ieee9_params(ieee9):
    return load_unit_params(ieee9)
