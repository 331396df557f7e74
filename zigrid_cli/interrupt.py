"""A stop asked for (Ctrl-C, SIGTERM), kept as a flag as well as raised.

The command's signal handler raises KeyboardInterrupt, and Python delivers it in
whatever code runs when the signal comes. Where that is a C callback (numba's
compiler and LLVM call back into Python while a kernel is compiled or loaded),
Python prints the exception and drops it, and the run would go on to its end. So
the handler also sets this flag, and the time loop's driver looks at it between
its blocks (solver/simulation.py), where a stop keeps the result bit for bit what
it was up to there; a sweep's in-process loop looks at it between its cases.
"""

from __future__ import annotations

_requested = False


def request() -> None:
    global _requested
    _requested = True


def clear() -> None:
    global _requested
    _requested = False


def check() -> None:
    """KeyboardInterrupt if a stop was asked for."""
    if _requested:
        raise KeyboardInterrupt
