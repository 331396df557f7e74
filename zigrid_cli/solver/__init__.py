"""Steady-state initialisation, the compiled time loop and its Python driver."""

from zigrid_cli.solver.simulation import Simulation

__all__ = ["Simulation"]
