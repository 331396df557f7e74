"""A small-signal current injection at a bus: the probe of an impedance scan
(analysis/scan.py).

Per phase a resistor R_INJ from the bus to ground with a series EMF, at zero in
steady state (it draws v/R_INJ, 1e-6 of a 1 pu load at 1 pu). Written step by step
by the scan, the EMF drives e/R_INJ into the bus: a Norton current source. The
scan measures the current the branch actually injects, (e − v)/R_INJ, so the
resistor is no part of the impedances it reports.

    per phase:  bus ──[ R_INJ ]──( e )── ground          (pu on the system base)
"""

from __future__ import annotations

from dataclasses import dataclass

from zigrid_cli.network.builder import NetworkBuilder

#: the injection branch's resistance, pu on the system base
R_INJ = 1e6
PHASES = "abc"


def injection_name(bus: int) -> str:
    return f"INJ {bus}"


@dataclass(frozen=True)
class CurrentInjection:
    bus: int

    def build(self, nb: NetworkBuilder) -> None:
        name = injection_name(self.bus)
        for p, ph in enumerate(PHASES):
            nb.series_rl(nb.bus_nodes[self.bus][p], -1, R_INJ, 0.0, name=f"{name}.{ph}", group=name, emf=0j)
