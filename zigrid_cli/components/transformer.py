"""Two-winding transformer, grounded wye on both sides, per phase leakage R + L.

Per unit on the bus bases, an off-nominal tap ``n`` on the from side is an ideal
n:1 transformer followed by the leakage impedance::

    v_f / n - v_t = R i + L di/dt,     L = X / w_b
    i_f = i / n (into the winding at f),  i_t = -i

which is a primitive branch with terminal weights ``(1/n, -1)``. The magnetising
branch is neglected.

A phase shift of +-30 degrees (a vector group with a delta winding: the grid's
``phase_deg``, PSS/E's ANG1, as the power flow's complex tap ``n e^{j phi}``, the
from side leading by phi) is exact: the from side is a delta winding, each phase
``p`` of the to side a single-phase transformer whose winding lies across two phases
of the from side,

    (v_F,p - v_F,q) / (sqrt(3) n) - v_t,p = R i_p + L di_p/dt,
    q = p - 1 (phi = +30: c for a, a for b, b for c), q = p + 1 (phi = -30),

a branch with three terminals and weights ``(1/(sqrt(3) n), -1, -1/(sqrt(3) n))``
(network/builder.py ``winding``). In positive sequence v_a - v_c = sqrt(3) e^{-j30} v_a,
so the to side lags the from side by 30 degrees, as in the power flow; no
zero-sequence current passes (the delta side has no ground path), and a
single-phase fault on the wye side shows on two phases of the delta side. Other
angles couple the phases with no winding arrangement: refused.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

from zigrid_cli.network.builder import PHASES, NetworkBuilder

if TYPE_CHECKING:
    from zigrid_cli.components.context import GridContext
    from zigrid_cli.grid import model


@dataclass(frozen=True)
class Transformer:
    name: str
    bus_f: int
    bus_t: int
    r_pu: float
    x_pu: float
    ratio: float = 1.0

    phase_deg: float = 0.0  # 0, or +-30 (module docstring)

    @classmethod
    def from_grid(cls, tr: "model.Transformer", ctx: "GridContext") -> "Transformer":
        if tr.phase_deg != 0.0 and abs(abs(tr.phase_deg) - 30.0) > 1e-9:
            # any other angle is an ideal phase shifter, which couples the three phases (the
            # alpha-beta frame turned by phi) in a way no arrangement of windings gives
            raise ValueError(f"transformer {tr.label}: a phase shift of {tr.phase_deg:g} deg is in the power flow "
                             "only; zigrid's EMT has the +-30 deg of a delta winding, no phase-shifting transformer "
                             "(set ANG1 to 0 or +-30 to run it)")
        return cls(tr.label, tr.from_bus, tr.to_bus, tr.r_pu, tr.x_pu, tr.ratio, tr.phase_deg)

    def build(self, nb: NetworkBuilder) -> None:
        wb = 2 * math.pi * nb.frequency_hz
        nf, nt = nb.bus_nodes[self.bus_f], nb.bus_nodes[self.bus_t]
        if self.phase_deg == 0.0:
            for p, ph in enumerate(PHASES):
                nb.series_rl(
                    nf[p], nt[p], self.r_pu, self.x_pu / wb,
                    name=f"{self.name}.{ph}", group=self.name, wf=1.0 / self.ratio, wt=-1.0,
                )
            return
        w = 1.0 / (math.sqrt(3.0) * self.ratio)
        step = -1 if self.phase_deg > 0 else 1  # the other delta phase of each winding
        for p, ph in enumerate(PHASES):
            nb.winding(nf[p], nt[p], nf[(p + step) % 3], self.r_pu, self.x_pu / wb, w, -1.0, -w,
                       name=f"{self.name}.{ph}", group=self.name)
