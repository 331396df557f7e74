"""Bus admittance matrix of a :class:`~zigrid_cli.grid.Grid` (positive sequence, per unit).

A line enters with the two-port of its model (``two_port`` of its module in
``components.LINE_MODELS``): the pi section's, or a Bergeron line's exact
distributed two-port at the rated frequency (components/line_bergeron.py); a
transformer that is a substep interface likewise, its link's (network/interface.py).
Transformer with off-nominal tap ``t`` on the from side (ideal t:1 then the leakage
impedance on the to side)::

    [I_f]   [ y/t^2  -y/t ] [V_f]
    [I_t] = [ -y/t    y   ] [V_t]
"""

from __future__ import annotations

import numpy as np

from zigrid_cli.components import LINE_MODELS
from zigrid_cli.grid.model import Grid
from zigrid_cli.network.interface import InterfaceLink, constants, node_two_port


def build_ybus(grid: Grid, interfaces: dict[str, float] | None = None) -> np.ndarray:
    """``interfaces``: transformer label -> travel time (s) of those built as substep
    interface links (network/interface.py), which enter with the link's exact two-port
    at the rated frequency, as a Bergeron line does: the run then starts at this power
    flow, the capacitance the link implies included."""
    interfaces = interfaces or {}
    idx = grid.bus_index()
    n = len(grid.buses)
    Y = np.zeros((n, n), dtype=complex)
    w = 2.0 * np.pi * grid.frequency_hz
    for ln in grid.lines:
        f, t = idx[ln.from_bus], idx[ln.to_bus]
        yp = LINE_MODELS.entry(ln.model).module.two_port(ln, w)
        Y[f, f] += yp[0, 0]
        Y[t, t] += yp[1, 1]
        Y[f, t] += yp[0, 1]
        Y[t, f] += yp[1, 0]
    for tr in grid.transformers:
        f, t = idx[tr.from_bus], idx[tr.to_bus]
        y = 1.0 / complex(tr.r_pu, tr.x_pu)
        a = tr.ratio
        tau = interfaces.get(tr.label)
        if tau is not None:  # the substep interface: its line's two-port, the tap as port weights
            link = InterfaceLink(tr.label, 0, 1, 1.0 / a, 1.0, constants(tr.x_pu, w, tau), tr.r_pu, tau)
            yp = node_two_port(link, w)
            Y[f, f] += yp[0, 0]
            Y[t, t] += yp[1, 1]
            Y[f, t] += yp[0, 1]
            Y[t, f] += yp[1, 0]
        elif tr.phase_deg == 0.0:
            Y[f, f] += y / a**2
            Y[t, t] += y
            Y[f, t] -= y / a
            Y[t, f] -= y / a
        else:  # a complex tap a e^{j phi}: the from side's voltage leads by phi at no load
            c = a * np.exp(1j * np.radians(tr.phase_deg))
            Y[f, f] += y / a**2
            Y[t, t] += y
            Y[f, t] -= y / np.conj(c)
            Y[t, f] -= y / c
    return Y
