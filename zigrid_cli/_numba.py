"""The one place that sets how zigrid compiles its kernels.

Every compiled function is ``@jit``: numba ``njit`` with ``cache=True`` (a second
process loads the machine code from disk instead of recompiling) and no fastmath,
so results are bit-for-bit reproducible. ``ZIGRID_NO_JIT=1`` runs the same
functions as plain Python, for debugging and coverage.

Cache location: numba invalidates a cached function only when *its own* file
changes, not when a function it inlines from another module does; so the cache
lives in a folder named by a hash of every source file of the package
(``~/.cache/zigrid/numba/<hash>``, or under ``ZIGRID_CACHE_DIR``), and any change
to the code gets a fresh cache. ``NUMBA_CACHE_DIR``, if set, wins.

Stages (``@jit_inline``: the per-step pieces the time loop calls) are compiled as
functions of their own, once per argument types, and inlined by LLVM
(``forceinline``: the ``alwaysinline`` attribute), not by numba
(``inline="always"``), which copied and re-typed the IR of every stage at each of
its call sites into one function of every model's code and made a first compile
several times longer (docs/benchmarks.md). The numbers are the same bit for bit: inlining changes no floating-point
operation (no fastmath, no contraction into FMA), and LLVM still sees the whole
step at once (the averaged loop's machine code is the same size). Being
functions of their own, the stages are cached on their own too, so the loop's
variants (with or without machines or
inverters, cascaded, switching: arguments that are None select them, see
solver/kernel.py) share them, and a run compiles only the stages it uses. The
stages have no Python entry point (``no_cpython_wrapper``, ``no_cfunc_wrapper``:
making and compiling those wrappers is a good part of the compile time) and refuse
a call from Python; the few that Python calls are ``@jit_inline_py``.

What LLVM inlining changed: each stage is optimised (O3) on its own before it is
inlined, and a small stage's ``if`` with a cheap side becomes a select, both
sides computed. In the cascaded current limit (``k = 1``, or ``I_max / |i*_u|``
when over the limit) that put sqrt, divide and select on the path of every
current reference, four times per unit and step, where the branch (predicted: the
limit rarely acts) lets ``k = 1`` through at once (docs/benchmarks.md for the
cost). ``unlikely(cond)``
(``llvm.expect``) keeps it a branch: the same operations, only the hint. No call
to a stage remains in the loop (``inspect_asm`` of ``solver.kernel.advance``).

Optimisation: numba's default (``NUMBA_OPT`` 3); with ``NUMBA_OPT=0`` numba refuses
to cache the stages ("dynamic globals").

Reference counts: every array a compiled function binds (an argument of an
inlined stage called in a branch, an array taken out of a tuple) gets an atomic
incref and decref, which numba's pruning pass removes only where it can prove
them paired in simple control flow: in the time loop, with its per-unit branches,
they were a large part of a switching run's time. The kernels allocate nothing and
return only numbers, so they are compiled without numba's reference counting
(``_nrt=False``): the arrays they get are borrowed from the caller, who owns them
for the whole call.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path
from typing import Any, Callable


def _source_hash() -> str:
    h = hashlib.sha256()
    root = Path(__file__).resolve().parent
    for p in sorted(root.rglob("*.py")):
        h.update(p.relative_to(root).as_posix().encode())
        h.update(p.read_bytes())
    return h.hexdigest()[:16]


#: a hash of zigrid's code: names the kernel cache, and stamps results (a sweep
#: resumes only cases computed by the same code)
SOURCE_HASH = _source_hash()

if "NUMBA_CACHE_DIR" not in os.environ:
    base = Path(os.environ.get("ZIGRID_CACHE_DIR", Path.home() / ".cache" / "zigrid" / "numba"))
    os.environ["NUMBA_CACHE_DIR"] = str(base / SOURCE_HASH)

NO_JIT = os.environ.get("ZIGRID_NO_JIT", "") not in ("", "0")

if NO_JIT:

    def jit(fn: Callable[..., Any]) -> Callable[..., Any]:
        return fn

    jit_inline = jit_inline_py = jit_call = jit

    def unlikely(cond: bool) -> bool:
        return cond

else:
    import numba

    # In case numba was imported (and configured) before zigrid.
    numba.config.CACHE_DIR = os.environ["NUMBA_CACHE_DIR"]


    _OPTIONS = dict(cache=True, fastmath=False, error_model="numpy", _nrt=False)

    def jit(fn: Callable[..., Any]) -> Callable[..., Any]:
        return numba.njit(**_OPTIONS)(fn)

    class _KernelOnly(numba.core.registry.CPUDispatcher):
        """A stage compiled without a Python entry point: called from Python it would
        jump to no code, so it refuses instead."""

        def __call__(self, *args: Any, **kwargs: Any) -> Any:
            raise TypeError(f"{self.py_func.__qualname__} is compiled for the kernels only "
                            "(no Python entry point): decorate it with jit_inline_py, or call .py_func")

    def jit_inline(fn: Callable[..., Any]) -> Callable[..., Any]:
        d = numba.njit(forceinline=True, no_cpython_wrapper=True, no_cfunc_wrapper=True, **_OPTIONS)(fn)
        d.__class__ = _KernelOnly
        return d

    def jit_inline_py(fn: Callable[..., Any]) -> Callable[..., Any]:
        return numba.njit(forceinline=True, **_OPTIONS)(fn)

    def jit_call(fn: Callable[..., Any]) -> Callable[..., Any]:
        """A stage the loop calls rather than inlines (the substep's k steps: its own
        function, so that its inner loop is optimised on its own, whatever the main step
        around it holds; one call per main step)."""
        d = numba.njit(no_cpython_wrapper=True, no_cfunc_wrapper=True, **_OPTIONS)(fn)
        d.__class__ = _KernelOnly
        return d

    from llvmlite import ir as _ir
    from numba.core import types as _types
    from numba.extending import intrinsic as _intrinsic

    @_intrinsic
    def unlikely(typingctx, cond):
        """``cond``, with LLVM told it is rarely true (``llvm.expect``, lowered to
        branch weights): LLVM then keeps the ``if`` a branch instead of computing both
        sides and selecting (see the module docstring). Only a hint: the values are
        the same."""
        sig = _types.boolean(_types.boolean)

        def codegen(context, builder, signature, args):
            i1 = _ir.IntType(1)
            fn = builder.module.declare_intrinsic("llvm.expect", [i1], _ir.FunctionType(i1, [i1, i1]))
            return builder.call(fn, [args[0], _ir.Constant(i1, 0)])

        return sig, codegen


def kernels_cached() -> bool:
    """Whether the time loop has been compiled into this version's cache (a first
    run compiles it: docs/benchmarks.md, "Compiling", for how long)."""
    if NO_JIT:
        return True
    return any(Path(os.environ["NUMBA_CACHE_DIR"]).glob("solver_*/kernel.advance-*.nbi"))
