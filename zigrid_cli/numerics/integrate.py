"""The predictor-corrector the units' states are integrated with (machines and
inverters alike), compiled, over 1-D arrays: a unit family's states as one flat view
(every unit at once) or one unit's row.

    predict   x* = x_n + h ((1 + r) f_n - r f_{n-1}),  r = h / (2 h_prev)   (AB2)
    correct   x_{n+1} = x_n + h/2 (f_n + f(x*))                              (trapezoidal)
    shift     f_{n-1} <- f_n, f_n <- the last evaluation

Second order and explicit: the unit time constants are far above the network step
(machines/kernel.py, "Integration", for the stability bounds with and without the
final evaluation). The step size may change from step to step (a damped step is two
half steps; a sampled control integrates over its sampling interval): ``h_prev`` is
the size of the step that made ``f_{n-1}``.
"""

from __future__ import annotations

from zigrid_cli._numba import jit_inline


@jit_inline
def ab2_predict(x, f, fp, xp, h, h_prev):
    """``xp`` = the AB2 prediction of ``x`` one step ``h`` ahead."""
    r = h / (2.0 * h_prev)
    for i in range(x.size):
        xp[i] = x[i] + h * ((1.0 + r) * f[i] - r * fp[i])


@jit_inline
def trapezoid(x, f, w, h):
    """``x`` += h/2 (f + w): the trapezoidal correction with ``w`` = f(x*)."""
    k = 0.5 * h
    for i in range(x.size):
        x[i] += k * (f[i] + w[i])


@jit_inline
def shift(f, fp, w):
    """The derivatives one step on: ``fp`` <- ``f``, ``f`` <- ``w``."""
    for i in range(f.size):
        fp[i] = f[i]
        f[i] = w[i]
