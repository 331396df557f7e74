"""ANDES time-domain run shared by the reference scripts (run with ANDES 2.0.0's
Python, not by pytest): the initial point prepended when ANDES's series starts
after t = 0, and the repeated time points ANDES stores at events dropped."""

from __future__ import annotations

import numpy as np


def run_tds(ss, check=None):
    """Initialise and run ``ss.TDS``; ``check(ss)``, if given, runs after the
    initialisation (asserts on the evaluated services). Returns ``(t, x, y)``."""
    ss.TDS.init()
    assert ss.TDS.initialized
    if check is not None:
        check(ss)
    x0, y0 = ss.dae.x.copy(), ss.dae.y.copy()
    ok = ss.TDS.run()
    if ok is False or ss.exit_code != 0:
        raise RuntimeError(f'TDS failed ({ss.exit_code})')
    ss.dae.ts.unpack()
    t = np.asarray(ss.dae.ts.t, dtype=float)
    x, y = ss.dae.ts.x, ss.dae.ts.y
    if t[0] > 1e-12:
        t, x, y = np.concatenate([[0.0], t]), np.vstack([x0, x]), np.vstack([y0, y])
    keep = np.ones(len(t), dtype=bool)
    keep[:-1] = np.diff(t) > 1e-9
    return t[keep], x[keep], y[keep]
