"""Independent ANDES power-flow references for the built-in PSS/E grids
(ieee14, kundur, ieee39).

ANDES reads the same RAW files zigrid ships (``zigrid_cli/data/configs/grids/*.raw``,
copies of ANDES's own ``andes/cases/{ieee14,kundur,ieee39}/*.raw``) with its own
PSS/E parser and solves the power flow with its own Newton-Raphson; nothing of
zigrid is used. ANDES's defaults are kept except the tolerance (1e-12 pu, so the
reference is exact to far below the 1e-6 pu the test asks): no PV->PQ conversion
at Q limits (zigrid does not enforce Q limits either), PQ loads constant power
in the power flow, shunts (fixed, and switched ones at BINIT) constant admittance.

Output: ``psse_pf.json`` next to this script: per grid, each bus's voltage
magnitude (pu) and angle (deg), each generator's P and Q (MW, Mvar, generator
convention) by ``bus:id``. Under ``q_limits``: ieee14 and ieee39 again with ANDES's
PV-to-PQ conversion at the generators' Q limits (``PV.pv2pq=1``, its default
heuristic for how many to convert per iteration; QT/QB of the RAW): what zigrid's
``q_limits: true`` is checked against (both grids' RAW solutions have units at
their limits: ieee14's four PV units, ieee39's 10, 25, 30, 31).

ANDES version used for the committed JSON: 2.0.0 (Python 3.11).

How to re-run::

    python3 -m venv /tmp/andesvenv && /tmp/andesvenv/bin/pip install andes==2.0.0
    /tmp/andesvenv/bin/python make_psse_pf.py
"""

import json
import os

import andes

HERE = os.path.dirname(os.path.abspath(__file__))
GRIDS = os.path.join(HERE, "..", "..", "..", "zigrid_cli", "data", "configs", "grids")


def solve(name, pv2pq=False):
    opts = ["PFlow.tol=1e-12", "PFlow.max_iter=50"] + (["PV.pv2pq=1"] if pv2pq else [])
    ss = andes.load(os.path.join(GRIDS, f"{name}.raw"), setup=True, no_output=True, default_config=True,
                    config_option=opts)
    assert ss.PV.config.pv2pq == (1 if pv2pq else 0)
    assert ss.PFlow.config.tol == 1e-12
    ss.PFlow.run()
    assert ss.PFlow.converged, name
    mva = ss.config.mva
    buses = {}
    for idx, v, a in zip(ss.Bus.idx.v, ss.Bus.v.v, ss.Bus.a.v):
        buses[str(idx)] = {"vm_pu": float(v), "va_degree": float(a) * 180.0 / 3.141592653589793}
    gens = {}
    for model in (ss.PV, ss.Slack):
        for i in range(model.n):
            key = f"{model.bus.v[i]}:{str(model.subidx.v[i]).strip()}"
            gens[key] = {"p_mw": float(model.p.v[i]) * mva, "q_mvar": float(model.q.v[i]) * mva}
    return {"s_base_mva": mva, "buses": buses, "generators": gens}


def main():
    out = {"tool": f"andes {andes.__version__}", "grids": {n: solve(n) for n in ("ieee14", "kundur", "ieee39")},
           "q_limits": {n: solve(n, pv2pq=True) for n in ("ieee14", "ieee39")}}
    with open(os.path.join(HERE, "psse_pf.json"), "w") as f:
        json.dump(out, f, indent=1, sort_keys=True)


if __name__ == "__main__":
    main()
