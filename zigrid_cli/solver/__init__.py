"""Steady-state initialisation, the compiled time loop and its Python driver.

``Simulation`` is imported on first use: the model families below import this
package's ``integrate`` module, and the simulation imports them.
"""

from __future__ import annotations

from typing import Any

__all__ = ["Simulation"]


def __getattr__(name: str) -> Any:
    if name == "Simulation":
        from zigrid_cli.solver.simulation import Simulation

        return Simulation
    raise AttributeError(name)
