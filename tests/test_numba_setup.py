"""zigrid_cli/_numba.py: numba's lowering loads without scipy.linalg, and numba's
linear algebra still compiles afterwards; a kernel loaded from the cache loads
without numba's lowering at all, and gives what the compiled one gave (in fresh
processes: the import state is what is tested)."""

from __future__ import annotations

import subprocess
import sys

SCRIPT = r"""
import sys
from zigrid_cli import _numba
_numba.prepare()
assert "scipy.linalg" not in sys.modules, "scipy.linalg imported"
assert sys.modules.get("scipy.linalg.cython_blas", 0) is not None, "import left blocked"
import numba, numpy as np

@numba.njit(cache=False)
def twice(x):
    return 2.0 * x

assert twice(1.5) == 3.0
assert "numba.np.arraymath" in sys.modules  # compiled: numba refreshed its lowering
assert "scipy.linalg" not in sys.modules, "scipy.linalg imported by the first compilation"

@numba.njit(cache=False)
def solve(a, b):
    return np.linalg.solve(a, b)

a = np.array([[4.0, 1.0], [2.0, 3.0]])
x = solve(a, np.array([1.0, 2.0]))
assert np.allclose(a @ x, [1.0, 2.0])
assert "scipy.linalg" in sys.modules  # numba's LAPACK found it when it was needed
print("ok")
"""


def test_prepare_skips_scipy_and_keeps_linear_algebra():
    r = subprocess.run([sys.executable, "-c", SCRIPT], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == "ok"


KERNEL = """
from zigrid_cli._numba import jit

@jit
def step(x, n):
    for _ in range(n):
        x = x - 0.1 * (x * x - 2.0)
    return x
"""

LOAD = r"""
import sys
from zigrid_cli import _numba
_numba.prepare()
import kern
x = kern.step(1.0, 50)
assert x == kern.step.py_func(1.0, 50)  # the same IEEE operations as plain Python
print(repr(x), sum(kern.step.stats.cache_hits.values()), "numba.np.arraymath" in sys.modules)
"""


def test_cached_kernel_loads_without_lowering(tmp_path):
    (tmp_path / "kern.py").write_text(KERNEL)
    env = {**__import__("os").environ, "NUMBA_CACHE_DIR": str(tmp_path / "cache"), "PYTHONPATH": str(tmp_path)}
    runs = [subprocess.run([sys.executable, "-c", LOAD], capture_output=True, text=True, timeout=300, env=env,
                           cwd=tmp_path) for _ in range(2)]
    for r in runs:
        assert r.returncode == 0, r.stderr
    (x0, hits0, lowered0), (x1, hits1, lowered1) = (r.stdout.split() for r in runs)
    assert (hits0, lowered0) == ("0", "True")  # compiled (and refreshed) the first time
    assert (hits1, lowered1) == ("1", "False")  # loaded, numba's lowering never imported
    assert x1 == x0
