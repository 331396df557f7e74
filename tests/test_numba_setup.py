"""zigrid_cli/_numba.py: numba's lowering loads without scipy.linalg, and numba's
linear algebra still compiles afterwards (in a fresh process: the import state is
what is tested)."""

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
