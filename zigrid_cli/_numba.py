"""The one place that sets how zigrid compiles its kernels.

Every compiled function is ``@jit``: numba ``njit`` with ``cache=True`` (a second
process loads the machine code from ``__pycache__`` instead of recompiling) and
no fastmath, so results are bit-for-bit reproducible. ``ZIGRID_NO_JIT=1`` runs the
same functions as plain Python, for debugging and coverage.
"""

from __future__ import annotations

import os
from typing import Any, Callable

NO_JIT = os.environ.get("ZIGRID_NO_JIT", "") not in ("", "0")

if NO_JIT:

    def jit(fn: Callable[..., Any]) -> Callable[..., Any]:
        return fn

    def jit_inline(fn: Callable[..., Any]) -> Callable[..., Any]:
        return fn

else:
    import numba

    def jit(fn: Callable[..., Any]) -> Callable[..., Any]:
        return numba.njit(cache=True, fastmath=False, error_model="numpy")(fn)

    def jit_inline(fn: Callable[..., Any]) -> Callable[..., Any]:
        """For the step's stages: inlined into the loop by numba itself, so the
        blocks of arrays are not passed through a call on every step."""
        return numba.njit(cache=True, fastmath=False, error_model="numpy", inline="always")(fn)
