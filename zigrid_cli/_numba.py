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
its call sites into one function of every model's code: a first run of a paper
scenario compiled for 53-66 s (CPU), now for 10-17 s (2 shared cores; the whole
``zigrid run`` of paper/3ibr-fault300ms, 0.2 s, from an empty cache: 16-21 s
wall). The numbers are the same bit for bit: inlining changes no floating-point
operation (no fastmath, no contraction into FMA), and LLVM still sees the whole
step at once (the averaged loop's machine code is the same size). Being
functions of their own, the stages are cached on their own too, so the loop's
variants (with or without machines or
inverters, cascaded, switching: arguments that are None select them, see
solver/kernel.py) share them, and a run compiles only the stages it uses. The
stages have no Python entry point (``no_cpython_wrapper``, ``no_cfunc_wrapper``:
making and compiling those wrappers took a fifth of the compile time) and refuse
a call from Python; the few that Python calls are ``@jit_inline_py``.

What LLVM inlining changed: each stage is optimised (O3) on its own before it is
inlined, and a small stage's ``if`` with a cheap side becomes a select, both
sides computed. In the cascaded current limit (``k = 1``, or ``I_max / |i*_u|``
when over the limit) that put sqrt, divide and select on the path of every
current reference, four times per unit and step, where the branch (predicted: the
limit rarely acts) lets ``k = 1`` through at once: the cascaded loop ran about 25 %
slower than with numba's inlining, which had left the branch. ``unlikely(cond)``
(``llvm.expect``) keeps it a branch: the same operations, only the hint. No call
to a stage remains in the loop (``inspect_asm`` of ``solver.kernel.advance``).

Optimisation: numba's default (``NUMBA_OPT`` 3). LLVM takes about a third of a
cold compile (4-5 s of 12); ``NUMBA_OPT=0`` saves most of it, but numba then
refuses to cache the stages ("dynamic globals").

Reference counts: every array a compiled function binds (an argument of an
inlined stage called in a branch, an array taken out of a tuple) gets an atomic
incref and decref, which numba's pruning pass removes only where it can prove
them paired in simple control flow: in the time loop, with its per-unit branches,
a third of a switching run's time went to them. The kernels allocate nothing and
return only numbers, so they are compiled without numba's reference counting
(``_nrt=False``): the arrays they get are borrowed from the caller, who owns them
for the whole call.
"""

from __future__ import annotations

import hashlib
import os
import sys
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

    jit_inline = jit_inline_py = jit

    def unlikely(cond: bool) -> bool:
        return cond

else:
    import numba

    # In case numba was imported (and configured) before zigrid.
    numba.config.CACHE_DIR = os.environ["NUMBA_CACHE_DIR"]


    _OPTIONS = dict(cache=True, fastmath=False, error_model="numpy", _nrt=False)

    from numba.core.caching import FunctionCache as _FunctionCache

    class _Cache(_FunctionCache):
        """numba's on-disk cache, loading a kernel without first "refreshing" the
        compiler. numba refreshes before every load (``Cache.load_overload``): it
        imports and registers the lowering of every function it supports (0.35-0.45 s
        of CPU, a sixth of a cached short ``zigrid run``'s main process), which a
        compilation needs but a load does not: loading links the stored machine code
        and makes its Python wrapper, and a compilation, should one follow, refreshes
        itself (numba's ``CompilerBase``). The loaded code is the stored code: the
        same results bit for bit."""

        def load_overload(self, sig: Any, target_context: Any) -> Any:
            with self._guard_against_spurious_io_errors():
                return self._load_overload(sig, target_context)

    # only where numba's load is the one this was written against (numba 0.59-0.68: a
    # refresh, then the guarded load); any other, as numba has it
    _LOAD_AS_KNOWN = getattr(getattr(_FunctionCache.load_overload, "__code__", None), "co_names", None) == (
        "refresh", "_guard_against_spurious_io_errors", "_load_overload")

    def _fast_load(d: Any) -> Any:
        if _LOAD_AS_KNOWN and type(getattr(d, "_cache", None)) is _FunctionCache:
            d._cache.__class__ = _Cache
        return d

    def jit(fn: Callable[..., Any]) -> Callable[..., Any]:
        return _fast_load(numba.njit(**_OPTIONS)(fn))

    class _KernelOnly(numba.core.registry.CPUDispatcher):
        """A stage compiled without a Python entry point: called from Python it would
        jump to no code, so it refuses instead."""

        def __call__(self, *args: Any, **kwargs: Any) -> Any:
            raise TypeError(f"{self.py_func.__qualname__} is compiled for the kernels only "
                            "(no Python entry point): decorate it with jit_inline_py, or call .py_func")

    def jit_inline(fn: Callable[..., Any]) -> Callable[..., Any]:
        d = numba.njit(forceinline=True, no_cpython_wrapper=True, no_cfunc_wrapper=True, **_OPTIONS)(fn)
        d.__class__ = _KernelOnly
        return _fast_load(d)

    def jit_inline_py(fn: Callable[..., Any]) -> Callable[..., Any]:
        return _fast_load(numba.njit(forceinline=True, **_OPTIONS)(fn))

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


def prepare() -> None:
    """Compile without scipy.linalg: call before the first kernel is compiled or
    loaded (``Simulation`` does).

    At its first compilation numba "refreshes" its compiler: it imports and registers
    the lowering of every Python and numpy function it supports, among them its
    array-math module, which checks that a BLAS exists by importing
    ``scipy.linalg.cython_blas``, and with it the whole of ``scipy.linalg`` (0.4-0.6 s),
    a package no kernel of the time loop uses. The result of that check only chooses
    how ``np.correlate``/``np.convolve`` are compiled (BLAS, or numba's own loop): no
    zigrid kernel calls either, and numba's ``np.linalg`` functions check for LAPACK
    again when they are compiled, with the import allowed by then. So the first refresh
    runs with the import blocked (a ``None`` in ``sys.modules``, Python's way to make
    an import fail) while that module loads, and allowed again at once. Where
    scipy.linalg is already imported, nothing is blocked.

    A kernel loaded from the cache needs no refresh at all (see ``_Cache``)."""
    if NO_JIT or "numba.np.arraymath" in sys.modules:
        return
    from numba.core.registry import cpu_target

    ctx = cpu_target.target_context
    if "refresh" in vars(ctx):  # already wrapped
        return
    refresh = ctx.refresh

    def first_refresh() -> None:
        del ctx.refresh  # the class's method again from now on
        name = "scipy.linalg.cython_blas"
        block = "scipy.linalg" not in sys.modules and name not in sys.modules
        if block:
            sys.modules[name] = None  # type: ignore[assignment]
        try:
            import numba.np.arraymath  # noqa: F401
        finally:
            if block and sys.modules.get(name, 0) is None:
                del sys.modules[name]
        refresh()

    ctx.refresh = first_refresh


def kernels_cached() -> bool:
    """Whether the time loop has been compiled into this version's cache (a first
    run compiles it, which takes 10-20 s)."""
    if NO_JIT:
        return True
    return any(Path(os.environ["NUMBA_CACHE_DIR"]).glob("solver_*/kernel.advance-*.nbi"))
