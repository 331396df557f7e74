"""Bus admittance matrix of a :class:`~zigrid_cli.grid.Grid` (positive sequence, per unit).

Line (pi section): series ``y = 1/(r + jx)``, ``jb/2`` to ground at each end. A
Bergeron line (``model: bergeron``) enters with the two-port of the distributed line
it models, exact at the rated frequency (``network.bergeron.exact_two_port``): the
EMT's travelling-wave line then starts at this power flow, to its lumped-loss and
interpolation errors (``O(R^2/Z_c^2)``, ``(w dt)^2/8``), instead of at the nominal pi
section's solution (up to 1 % of Z away on a 300 km line).
Transformer with off-nominal tap ``t`` on the from side (ideal t:1 then the leakage
impedance on the to side)::

    [I_f]   [ y/t^2  -y/t ] [V_f]
    [I_t] = [ -y/t    y   ] [V_t]
"""

from __future__ import annotations

import numpy as np

from zigrid_cli.grid.model import Grid
from zigrid_cli.network.bergeron import exact_two_port


def build_ybus(grid: Grid) -> np.ndarray:
    idx = grid.bus_index()
    n = len(grid.buses)
    Y = np.zeros((n, n), dtype=complex)
    w = 2.0 * np.pi * grid.frequency_hz
    for ln in grid.lines:
        f, t = idx[ln.from_bus], idx[ln.to_bus]
        if ln.model == "bergeron":
            yp = exact_two_port(ln.r_pu, ln.x_pu / w, ln.b_pu / w, w)
            Y[f, f] += yp[0, 0]
            Y[t, t] += yp[1, 1]
            Y[f, t] += yp[0, 1]
            Y[t, f] += yp[1, 0]
            continue
        y = 1.0 / complex(ln.r_pu, ln.x_pu)
        ysh = 0.5j * ln.b_pu
        Y[f, f] += y + ysh
        Y[t, t] += y + ysh
        Y[f, t] -= y
        Y[t, f] -= y
    for tr in grid.transformers:
        f, t = idx[tr.from_bus], idx[tr.to_bus]
        y = 1.0 / complex(tr.r_pu, tr.x_pu)
        a = tr.ratio
        Y[f, f] += y / a**2
        Y[t, t] += y
        Y[f, t] -= y / a
        Y[t, f] -= y / a
    return Y
