#!/usr/bin/env python3
"""Kundur's two-area system with salient-pole machines: ``kundur_gensal.dyr`` beside
this script, made from zigrid's kundur.dyr (ANDES 2.0.0's kundur_full.dyr) by
rewriting each GENROU record as a GENSAL record of the same machine, the EXDC2 and
TGOV1 records kept as they are.

GENROU CONs T'd0 T''d0 T'q0 T''q0 H D Xd Xq X'd X'q X''d Xl S(1.0) S(1.2) ->
GENSAL CONs T'd0 T''d0 T''q0 H D Xd Xq X'd X''d Xl S(1.0) S(1.2): T'q0 and X'q dropped
(GENSAL has no transient q winding), and a d-axis saturation S(1.0) = 0.09,
S(1.2) = 0.38 (ieee14's typical GENROU values; kundur.dyr's are 0) so that the flat
start also exercises the saturated equilibrium (E'q 0.87-0.95 pu at the power flow,
S_e 0.003-0.046, Efd 1.85-2.07 pu). On MBASE = 900 MVA, as the GENROU data.

How to re-run (any Python)::

    python tests/machines/reference/gensal_cases.py
"""

import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import exciter_cases as EC  # noqa: E402

HERE = EC.HERE
RAW = EC.RAW
DYR = os.path.join(HERE, "kundur_gensal.dyr")
S10, S12 = 0.09, 0.38


def gensal_cons(genrou: list[float]) -> list[float]:
    """GENSAL CONs of a GENROU record's machine (module docstring)."""
    td10, td20, _tq10, tq20, h, d, xd, xq, xd1, _xq1, xd2, xl = genrou[:12]
    return [td10, td20, tq20, h, d, xd, xq, xd1, xd2, xl, S10, S12]


def dyr_text() -> str:
    lines = []
    for bus, model, ident, v in EC.records(open(EC.DYR_IN).read()):
        if model == "GENROU":
            model, v = "GENSAL", gensal_cons(v)
        lines.append(f"{bus} '{model}' {ident} " + " ".join(f"{x:.10g}" for x in v) + " /")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    with open(DYR, "w") as fh:
        fh.write(dyr_text())
    print(DYR)
