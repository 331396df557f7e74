"""Newton-Raphson power flow: the steady state every run starts from."""

from zigrid_cli.powerflow.newton import PowerFlowResult, solve_power_flow
from zigrid_cli.powerflow.ybus import build_ybus

__all__ = ["PowerFlowResult", "build_ybus", "solve_power_flow"]
