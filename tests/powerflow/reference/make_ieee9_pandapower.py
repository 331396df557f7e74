"""Independent pandapower power-flow reference for the IEEE 9-bus (WSCC 3-machine) system.

What it computes
----------------
A balanced AC power flow (Newton-Raphson, flat start, tolerance_mva=1e-10) of the
IEEE 9-bus system as given in Anderson & Fouad / Sauer & Pai: 60 Hz, 100 MVA base,
all impedances in per unit on 100 MVA.  The net is built element by element here
(pandapower's own ``case9`` is NOT used: its bus numbering and setpoints differ).

* Buses 1, 2, 3 at 16.5, 18, 13.8 kV; buses 4..9 at 230 kV.
* Generator step-up transformers T1-4 (X=0.0576), T2-7 (X=0.0625), T3-9 (X=0.0586)
  are pure series reactances at nominal ratio (no magnetising branch, no iron
  losses, no tap, no phase shift).  They are modelled with ``pp.create_impedance``
  (rft_pu = rtf_pu = 0, xft_pu = xtf_pu = X, sn_mva = 100, no shunt admittance),
  which is exactly a series impedance in the per-unit system; the script asserts
  that the active losses in these elements are zero.
* Lines 4-5, 4-6, 5-7, 6-9, 7-8, 8-9 are pi sections given in ohm with
  Z_base = 230**2/100 = 529 ohm, length_km = 1, and c_nf_per_km from the total
  charging susceptance: C = B_pu / (2*pi*60*Z_base) farad; net f_hz = 60.
* Constant-power loads: bus 5 125 MW + 50 Mvar, bus 6 90 + 30, bus 8 100 + 35.
* Bus 1: ext_grid (slack) at 1.04 pu, 0 deg.  Bus 2: PV 163 MW at 1.025 pu.
  Bus 3: PV 85 MW at 1.025 pu.  No reactive limits.

Output: ``ieee9_pandapower.json`` written next to this script, containing bus
voltage magnitudes (pu) and angles (degrees), the P/Q of units G1 (slack, bus 1),
G2 (bus 2) and G3 (bus 3) in MW/Mvar (generator convention), and the total
branch active losses (MW).

Bus-numbering convention
------------------------
Keys "1".."9" in the JSON are the Anderson-Fouad / Sauer-Pai bus numbers
(1, 2, 3 = generator terminals of G1, G2, G3; 4..9 = 230 kV network with loads
at 5, 6, 8).  Internally the pandapower bus index equals bus number - 1, and the
bus ``name`` is the bus number as a string.

pandapower version used to generate the committed JSON: 3.5.6 (Python 3.11).

How to re-run
-------------
    python3 -m venv /tmp/ppvenv
    /tmp/ppvenv/bin/pip install pandapower
    /tmp/ppvenv/bin/python make_ieee9_pandapower.py

(use a throwaway venv; pandapower is not a dependency of zigrid).
"""

import json
import math
import os

import pandapower as pp

F_HZ = 60.0
S_BASE = 100.0
TOL_MVA = 1e-10

BUS_KV = {1: 16.5, 2: 18.0, 3: 13.8, 4: 230.0, 5: 230.0, 6: 230.0, 7: 230.0, 8: 230.0, 9: 230.0}

# (from, to, X pu on 100 MVA)
TRAFOS = [(1, 4, 0.0576), (2, 7, 0.0625), (3, 9, 0.0586)]

# (from, to, R pu, X pu, B total pu) on 100 MVA
LINES = [
    (4, 5, 0.0100, 0.0850, 0.176),
    (4, 6, 0.0170, 0.0920, 0.158),
    (5, 7, 0.0320, 0.1610, 0.306),
    (6, 9, 0.0390, 0.1700, 0.358),
    (7, 8, 0.0085, 0.0720, 0.149),
    (8, 9, 0.0119, 0.1008, 0.209),
]

LOADS = {5: (125.0, 50.0), 6: (90.0, 30.0), 8: (100.0, 35.0)}


def build_net():
    net = pp.create_empty_network(name="IEEE 9-bus (Anderson-Fouad numbering)", f_hz=F_HZ, sn_mva=S_BASE)
    idx = {}
    for b, kv in BUS_KV.items():
        idx[b] = pp.create_bus(net, vn_kv=kv, name=str(b), index=b - 1)

    for f, t, x in TRAFOS:
        pp.create_impedance(net, idx[f], idx[t], rft_pu=0.0, xft_pu=x, rtf_pu=0.0, xtf_pu=x,
                            sn_mva=S_BASE, gf_pu=0.0, bf_pu=0.0, gt_pu=0.0, bt_pu=0.0,
                            name=f"T{f}-{t}")

    for f, t, r, x, b in LINES:
        kv = BUS_KV[f]
        assert BUS_KV[t] == kv
        zb = kv ** 2 / S_BASE
        c_farad = b / (2.0 * math.pi * F_HZ * zb)
        pp.create_line_from_parameters(net, idx[f], idx[t], length_km=1.0,
                                       r_ohm_per_km=r * zb, x_ohm_per_km=x * zb,
                                       c_nf_per_km=c_farad * 1e9, g_us_per_km=0.0,
                                       max_i_ka=10.0, name=f"L{f}-{t}")

    for b, (p, q) in LOADS.items():
        pp.create_load(net, idx[b], p_mw=p, q_mvar=q, name=f"Load{b}")

    pp.create_ext_grid(net, idx[1], vm_pu=1.04, va_degree=0.0, name="G1")
    pp.create_gen(net, idx[2], p_mw=163.0, vm_pu=1.025, name="G2")
    pp.create_gen(net, idx[3], p_mw=85.0, vm_pu=1.025, name="G3")
    return net


def main():
    net = build_net()
    pp.runpp(net, algorithm="nr", calculate_voltage_angles=True, init="flat",
             tolerance_mva=TOL_MVA, max_iteration=50, voltage_depend_loads=False,
             enforce_q_lims=False, trafo_model="pi")
    assert net.converged

    # The transformer stand-ins must be lossless pure reactances.
    assert (net.res_impedance.pl_mw.abs() < 1e-9).all(), net.res_impedance

    buses = {}
    for b in BUS_KV:
        row = net.res_bus.loc[b - 1]
        buses[str(b)] = {"vm_pu": float(row.vm_pu), "va_degree": float(row.va_degree)}

    units = {
        "G1": {"bus": 1, "p_mw": float(net.res_ext_grid.p_mw.iloc[0]),
               "q_mvar": float(net.res_ext_grid.q_mvar.iloc[0])},
    }
    for name, bus in (("G2", 2), ("G3", 3)):
        g = net.gen.index[net.gen.name == name][0]
        units[name] = {"bus": bus, "p_mw": float(net.res_gen.p_mw.at[g]),
                       "q_mvar": float(net.res_gen.q_mvar.at[g])}

    losses = float(net.res_line.pl_mw.sum() + net.res_impedance.pl_mw.sum())

    out = {
        "description": ("IEEE 9-bus (WSCC 3-machine, Anderson-Fouad / Sauer-Pai bus numbering, "
                        "60 Hz, 100 MVA base) AC power flow computed with pandapower "
                        "(Newton-Raphson, flat start). Transformers are pure series reactances "
                        "(pp.create_impedance), lines are pi sections, loads constant power. "
                        "Bus keys are Anderson-Fouad bus numbers; angles in degrees relative to "
                        "bus 1; unit P/Q in generator convention; branch_losses_mw is the total "
                        "active loss of all lines and transformers."),
        "script": "make_ieee9_pandapower.py",
        "pandapower_version": pp.__version__,
        "tolerance_mva": TOL_MVA,
        "buses": buses,
        "units": units,
        "branch_losses_mw": losses,
    }
    path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "ieee9_pandapower.json")
    with open(path, "w") as fh:
        json.dump(out, fh, indent=2, sort_keys=True)
        fh.write("\n")
    print(f"wrote {path}")
    for b, v in buses.items():
        print(f"bus {b}: {v['vm_pu']:.6f} pu  {v['va_degree']:+.4f} deg")
    for n, u in units.items():
        print(f"{n}: {u['p_mw']:.4f} MW  {u['q_mvar']:.4f} Mvar")
    print(f"losses: {losses:.6f} MW")


if __name__ == "__main__":
    main()
