"""The substep interface: a transformer's leakage inductance as a travelling-wave link.

A unit that runs in a substep (solver/substep.py) is joined to the rest of the
network through its step-up transformer, modelled as RTDS models its substep
interface transformer: one phase of the leakage inductance ``L = X / w_b`` as a
lossless line (Bergeron, network/bergeron.py) whose travel time is one main step,
``tau = h``, so that

    Z_c = L / tau,        C = tau / Z_c = tau^2 / L

(``L = Z_c tau``, ``C = tau / Z_c`` of a line of surge impedance ``Z_c``). The link
has the transformer's whole inductance; it borrows none from elsewhere. What it
adds is the capacitance ``C``, which a lossless line cannot be without, half at
each end at low frequency. With ``B_c = w_b C = (w_b h)^2 / X`` (per unit on the
system base): 9-bus T1 (X = 0.0576) at h = 50 µs, ``B_c = 6.2e-3`` pu, 0.62 Mvar at
1 pu, against 0.05 pu of a 100 MW unit's filter capacitor on its rating. At the
rated frequency its equivalent pi is the series reactance ``w_b L (1 - (w_b h)^2/6)``
(-6e-5 of it) with about ``B_c / 2`` at each end. It is a quarter wave at
``1 / (4 h)`` (5 kHz at 50 µs), where its input impedance is ``Z_c^2 / Z_load``
rather than ``j w L``. The
main network at h does not resolve that band anyway (its trapezoidal warping there
is 43 %); what the unit's filter and bridge see at their own frequencies comes
from the substep side.

The transformer's resistance is lumped R/4, R/2, R/4 as in a Bergeron line, and an
off-nominal tap ``n`` on a side is an ideal n:1 transformer at that end: the port
voltage is ``w v`` and the node current ``w i_port`` with ``w = 1/n`` there (1 on
the other side), so the end's conductance to ground is ``w^2 / Z`` with
``Z = Z_c + R/4``.

Each end k (the other m) of a phase obeys, with the port quantities,

    i_km(t) = w_k v_k(t) / Z + I_k(t)
    I_k(t)  = (1+q)/2 (-w_m v_m(t-tau)/Z - q i_mk(t-tau)) + (1-q)/2 (-w_k v_k(t-tau)/Z - q i_km(t-tau))

``q = (Z_c - R/4)/(Z_c + R/4)``. The main network's end reads the substep end's
values one main step back, which are stored every substep; the substep end reads
the main end's values one main step back, linearly interpolated between the two
main steps around it (the main end is known only at its steps): that interpolation
is the one approximation of the exchange, and it is exact for a main-end voltage
that is linear over the step.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from zigrid_cli.network.bergeron import two_port


@dataclass(frozen=True)
class InterfaceLink:
    """One phase of a substep interface between ``k`` (the substep side: the unit's
    bus) and ``m`` (the main network's side): port weights ``wk``, ``wm`` (1/tap on a
    tapped side, else 1), surge impedance ``zc``, total series resistance ``r``,
    travel time ``tau`` (s). ``unit``: the unit it serves; ``transformer``: the grid
    transformer it stands for."""

    name: str
    k: int
    m: int
    wk: float
    wm: float
    zc: float
    r: float
    tau: float
    unit: str = ""
    transformer: str = ""


def constants(x_pu: float, w_b: float, tau: float) -> float:
    """The surge impedance ``Z_c = L / tau`` of a link for the leakage ``X`` (per unit at
    ``w_b``) and travel time ``tau`` (s)."""
    return (x_pu / w_b) / tau


def node_two_port(link: InterfaceLink, omega: float) -> np.ndarray:
    """2x2 node admittance ``[i_k, i_m] = Y [v_k, v_m]`` of the link in sinusoidal steady
    state at ``omega``, its end conductances included. The delay is a whole number of
    steps on both sides (``tau`` = one main step = k substeps), so the discrete delay is
    the exact ``exp(-j omega tau)``."""
    yp = two_port(link.zc, link.r, link.tau, link.tau, omega)
    w = np.diag([link.wk, link.wm])
    return w @ yp @ w


def end_conductance(link: InterfaceLink) -> tuple[float, float]:
    """The conductances to ground at ends k and m: ``w^2 / (Z_c + R/4)``."""
    z = link.zc + link.r / 4
    return link.wk**2 / z, link.wm**2 / z
