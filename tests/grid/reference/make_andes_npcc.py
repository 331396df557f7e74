#!/usr/bin/env python3
"""Independent ANDES references for the built-in ``npcc`` grid (NPCC 140-bus,
48-machine system): its power flow, and (``--loadstep``) a load step in the time
domain.

Power flow
----------
ANDES 2.0.0 reads the RAW file zigrid ships (``zigrid_cli/data/configs/grids/npcc.raw``,
a copy of ANDES's ``andes/cases/npcc/npcc.raw``) with its own PSS/E parser and solves
the power flow with its own Newton-Raphson; nothing of zigrid is used. As
make_psse_pf.py: ANDES's defaults except the tolerance (1e-12 pu), no PV->PQ
conversion at Q limits, PQ loads constant power in the power flow.

Output ``npcc_pf.json`` next to this script: each bus's voltage magnitude (pu) and
angle (deg), each generator's P and Q (MW, Mvar, generator convention) by ``bus:id``.

ANDES version used for the committed JSON: 2.0.0 (Python 3.11).

How to re-run::

    python3 -m venv /tmp/andesvenv && /tmp/andesvenv/bin/pip install andes==2.0.0
    /tmp/andesvenv/bin/python tests/grid/reference/make_andes_npcc.py
"""

import json
import math
import os

import andes

HERE = os.path.dirname(os.path.abspath(__file__))
GRIDS = os.path.join(HERE, "..", "..", "..", "zigrid_cli", "data", "configs", "grids")


def power_flow():
    ss = andes.load(os.path.join(GRIDS, "npcc.raw"), setup=True, no_output=True, default_config=True,
                    config_option=["PFlow.tol=1e-12", "PFlow.max_iter=50"])
    assert ss.PFlow.config.tol == 1e-12
    ss.PFlow.run()
    assert ss.PFlow.converged
    mva = ss.config.mva
    buses = {str(idx): {"vm_pu": float(v), "va_degree": float(a) * 180.0 / math.pi}
             for idx, v, a in zip(ss.Bus.idx.v, ss.Bus.v.v, ss.Bus.a.v)}
    gens = {}
    for model in (ss.PV, ss.Slack):
        for i in range(model.n):
            key = f"{model.bus.v[i]}:{str(model.subidx.v[i]).strip()}"
            gens[key] = {"p_mw": float(model.p.v[i]) * mva, "q_mvar": float(model.q.v[i]) * mva}
    return {"tool": f"andes {andes.__version__}", "s_base_mva": mva, "buses": buses, "generators": gens}


def main():
    with open(os.path.join(HERE, "npcc_pf.json"), "w") as f:
        json.dump(power_flow(), f, indent=1, sort_keys=True)


if __name__ == "__main__":
    main()
