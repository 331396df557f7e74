"""Cost per step against the size of the grid: writes ``benchmarks/grid_scaling.json``
and ``docs/figures/bench-grid-scaling.png``.

Every unit a synchronous machine (GENROU or two-axis, IEEE T1 or the documented
substitutes, TGOV1), no event, 50 µs, 2 s simulated, the time loop only (building
and the power flow excluded; the minimum of 3 runs, the machine being shared):
IEEE 9-bus, IEEE 14-bus, Kundur's two-area system, IEEE 39-bus, NPCC 140-bus
(48 machines), the WECC 179-bus PSS/E case (29 machines, 45 series capacitors), the
39-bus, NPCC and WECC with every line whose travel time is at
least one step as a Bergeron line (the network then splits at those lines into
smaller blocks, docs/method.md), and 2, 4 and 8 copies of the 39-bus tied in a
chain by Bergeron lines (``ieee39x<k>``: the size grows, the blocks do not). Where a block reaches network/factor.py's
``SPARSE_MIN_SIZE`` (NPCC) the grid is also run with the dense inverse only
(``<grid>-dense``) to show what the sparse LU saves. For each: nodes and branches
of the EMT network, the blocks of the solve after merging (how many of them
sparse), µs per step, real-time factor; and the exponent p of cost ~ nodes^p from
the 39-bus to each larger grid.

Run alone: ``python benchmarks/grid_scaling.py``; ``make bench`` runs it after
``bench.py``.
"""

from __future__ import annotations

import json
import math
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
DOCS = HERE.parent / "docs" / "figures"
DT, T_SIM, REPEATS = 50e-6, 2.0, 3
GRIDS = {"ieee9": {}, "ieee14": {}, "kundur": {},
         # the RAW's slack produces less than the spreadsheet's valve minimum (docs/grids.md)
         "ieee39": {"G39": {"kind": "sg", "params": {"governor": {"v_min_pu": 0.0}}}},
         "npcc": {},
         # the largest PSS/E case users bring that zigrid ships a check of (tests/grid/test_wecc_dynamics.py):
         # 179 buses, 29 machines, 45 series capacitors; its files under tests/ (wecc.yaml beside this script)
         "wecc": {}}
#: grids named by a file beside this script rather than built in
GRID_FILES = {"wecc": HERE / "wecc.yaml"}


def _case(grid: str, units: dict, bergeron: bool):
    from zigrid_cli.powerflow import solve_power_flow
    from zigrid_cli.schema.load import load_scenario
    from zigrid_cli.solver import Simulation
    from zigrid_cli.solver.grid_network import build_study_network

    where = str(GRID_FILES.get(grid, grid))
    doc = {"name": f"scale-{grid}", "grid": where, "units": units, "events": [],
           "simulation": {"t_end": T_SIM, "dt": DT, "output_rate_hz": 1000}}
    if bergeron:
        from zigrid_cli.grid import load_grid

        g = load_grid(where)
        w = 2 * math.pi * g.frequency_hz
        # (not the series capacitors, x < 0: a capacitor, no travel time)
        doc["lines"] = {ln.label: {"model": "bergeron"} for ln in g.lines
                        if ln.x_pu > 0 and math.sqrt(ln.x_pu * ln.b_pu) / w >= DT}
    here = HERE / f".scale-{grid}.yaml"
    rs = load_scenario(here, data=doc, lines=_no_lines())
    pf = solve_power_flow(rs.grid)
    st = build_study_network(rs.grid, pf, rs.params, {n: k for n, k in rs.kinds.items() if k != "sg"})

    def make(t_sim: float):
        return Simulation(st.net, DT, t_max=t_sim, record_every=20, units=st.units, s_base_mva=rs.grid.s_base_mva)

    return make, st.net, len(doc.get("lines", {}))


#: the replicated 39-bus: copies tied in a chain at bus 16 by a long line each
#: (~250 km of 345 kV: travel time 0.33 ms, a Bergeron line), so the network splits
#: into one block set per copy; the copies being identical, the ties carry no
#: active power and every copy has the 39-bus's own operating point
TIE = {"r_pu": 0.002, "x_pu": 0.03, "b_pu": 0.5, "model": "bergeron"}
COPIES = (2, 4, 8)


def _replicated(copies: int):
    """The IEEE 39-bus ``copies`` times (buses numbered 1000 c + n, units G30_c, ...):
    copy 0 keeps the slack, the others' slack unit produces what it produced in
    the single 39-bus's power flow."""
    from zigrid_cli.grid.model import Grid
    from zigrid_cli.powerflow import solve_power_flow
    from zigrid_cli.schema.load import load_scenario

    doc = {"name": "scale-ieee39", "grid": "ieee39", "units": GRIDS["ieee39"], "events": [],
           "simulation": {"t_end": T_SIM, "dt": DT, "output_rate_hz": 1000}}
    rs = load_scenario(HERE / ".scale-ieee39.yaml", data=doc, lines=_no_lines())
    one = rs.grid.model_dump(by_alias=True, exclude_none=True)
    pf = solve_power_flow(rs.grid)
    out = {k: v for k, v in one.items() if not isinstance(v, list)}
    out["name"] = f"ieee39x{copies}"
    for key in ("buses", "lines", "transformers", "loads", "units"):
        out[key] = []
    params = {}
    for c in range(copies):
        off = 1000 * c
        for b in one["buses"]:
            out["buses"].append({**b, "id": b["id"] + off})
        for key in ("lines", "transformers"):
            for br in one[key]:
                item = {**br, "from": br["from"] + off, "to": br["to"] + off}
                if "name" in item:
                    item["name"] = f"{item['name']}_{c}"
                out[key].append(item)
        for ld in one["loads"]:
            out["loads"].append({**ld, "bus": ld["bus"] + off, **({"name": f"{ld['name']}_{c}"} if "name" in ld else {})})
        for u in one["units"]:
            item = {**u, "name": f"{u['name']}_{c}", "bus": u["bus"] + off}
            if u.get("slack") and c > 0:
                item["slack"] = False
                item["p_mw"] = pf.unit_s[u["name"]].real * rs.grid.s_base_mva
            out["units"].append(item)
            params[item["name"]] = rs.params[u["name"]]
        if c > 0:
            out["lines"].append({"from": 16 + off - 1000, "to": 16 + off, **TIE, "name": f"tie{c}"})
    return Grid.model_validate(out), params, copies - 1


def _replicated_case(copies: int):
    from zigrid_cli.powerflow import solve_power_flow
    from zigrid_cli.solver import Simulation
    from zigrid_cli.solver.grid_network import build_study_network

    grid, params, n_berg = _replicated(copies)
    pf = solve_power_flow(grid)
    st = build_study_network(grid, pf, params, {})

    def make(t_sim: float):
        return Simulation(st.net, DT, t_max=t_sim, record_every=20, units=st.units, s_base_mva=grid.s_base_mva)

    return make, st.net, n_berg


def scaled_to_34ns(walls: list[float], cals: list[float]) -> float:
    from bench import scaled_to_34ns as scaled  # beside this script

    return scaled(walls, cals)


def calibration_ns() -> float:
    from bench import calibration_ns as cal  # beside this script

    return cal()


def _no_lines():
    from zigrid_cli.io.yaml_loader import LineMap

    return LineMap({})


def measure(grid: str, units: dict, bergeron: bool = False, dense_only: bool = False, copies: int = 1) -> dict:
    from zigrid_cli.network import factor

    make, net, n_berg = _replicated_case(copies) if copies > 1 else _case(grid, units, bergeron)
    keep = factor.SPARSE_MIN_SIZE
    if dense_only:
        factor.SPARSE_MIN_SIZE = 10**9
    try:
        make(1e-3).advance_to(1e-3)  # the compiled kernel loaded
        walls, cals = [], []
        for _ in range(REPEATS):
            sim = make(T_SIM)
            cals.append(calibration_ns())
            t0 = time.perf_counter()
            sim.advance_to(T_SIM)
            walls.append(time.perf_counter() - t0)
            assert sim.status == "running", (grid, sim.status)
    finally:
        factor.SPARSE_MIN_SIZE = keep
    blocks = sim.factor.block_sizes()
    sparse_blocks = sum(int(sim.factor.set_ptr[u + 1] - sim.factor.set_ptr[u])
                        for u in range(sim.factor.n_inverses) if sim.factor.sparse[u])
    wall = min(walls)
    steps = int(round(T_SIM / DT))
    # nodes: the grid's (three per bus and the lines' ends); matrix_nodes: those the solve
    # sees (the buses of machines folded with their transformers left out, network/merge.py)
    return {"nodes": int(net.n_nodes), "matrix_nodes": int(sum(blocks)), "branches": int(len(net.kind)),
            "blocks": len(blocks), "units": len(sim.units),
            "bergeron_lines": n_berg, "largest_block": max(blocks) if blocks else None,
            "sparse_blocks": sparse_blocks, "solve": "dense only" if dense_only else "dense/sparse by size",
            "wall_s": wall, "wall_s_all": walls, "us_per_step": wall / steps * 1e6, "real_time_factor": T_SIM / wall,
            "calibration_ns_all": cals,
            "scaled_to_34ns_us_per_step": scaled_to_34ns(walls, cals) / steps * 1e6}


#: the figure compared across grids: each grid's best run scaled by the calibration
#: taken just before it (the machine's speed drifts between two grids' runs by more
#: than the raw figures of two small grids differ; docs/benchmarks.md)
COST = "scaled_to_34ns_us_per_step"


def exponents(res: dict) -> dict:
    """p in cost ~ nodes^p from the 39-bus to each larger grid (1: linear), from the
    calibrated cost per step."""
    base = res["ieee39"]
    return {k: math.log(v[COST] / base[COST]) / math.log(v["nodes"] / base["nodes"])
            for k, v in res.items() if v["nodes"] > base["nodes"] and not k.endswith("-dense")}


def figure(res: dict) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.0, 4.6))
    pi = sorted(((k, v) for k, v in res.items() if "-" not in k and "x" not in k[5:]), key=lambda kv: kv[1]["nodes"])
    ax.plot([v["nodes"] for _, v in pi], [v[COST] for _, v in pi], "o-",
            label="pi lines (sparse LU for blocks >= 128 nodes)")
    # the small grids sit close together: their names alternate below-right and above-left
    for j, (k, v) in enumerate(pi):
        ax.annotate(k, (v["nodes"], v[COST]), textcoords="offset points",
                    xytext=(6, -11) if j % 2 == 0 else (-8, 6), ha="left" if j % 2 == 0 else "right", fontsize=8)
    berg = sorted(((k, v) for k, v in res.items() if k.endswith("-bergeron")), key=lambda kv: kv[1]["nodes"])
    if berg:
        ax.plot([v["nodes"] for _, v in berg], [v[COST] for _, v in berg], "s", color="C3",
                label="Bergeron lines (" + ", ".join(k[:-9] for k, _ in berg) + ")")
    rep = sorted(((k, v) for k, v in res.items() if k.startswith("ieee39x")), key=lambda kv: kv[1]["nodes"])
    if rep:
        ax.plot([res["ieee39"]["nodes"]] + [v["nodes"] for _, v in rep],
                [res["ieee39"][COST]] + [v[COST] for _, v in rep], "^-", color="C2",
                label="ieee39 x " + ", ".join(k[7:] for k, _ in rep) + ", copies tied by Bergeron lines")
    dense = [(k, v) for k, v in res.items() if k.endswith("-dense")]
    if dense:
        ax.plot([v["nodes"] for _, v in dense], [v[COST] for _, v in dense], "x", color="k", ms=8,
                label="dense block inverses only (" + ", ".join(k[:-6] for k, _ in dense) + ")")
    # linear in nodes through the 39-bus point: the reference for "at most linear"
    if "ieee39" in res:
        r = res["ieee39"]
        xs = [min(v["nodes"] for v in res.values()), max(v["nodes"] for v in res.values())]
        ax.plot(xs, [r[COST] * x / r["nodes"] for x in xs], ":", color="0.5",
                label="linear in nodes through ieee39 (slope 1)")
    # log-log: the grids span 27 to 936 nodes, and cost linear in nodes is a line of slope 1
    from matplotlib.ticker import FixedLocator, NullLocator, StrMethodFormatter

    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlim(18, 1200)  # room left of the smallest grid for its neighbour's label
    for axis, ticks in ((ax.xaxis, [20, 50, 100, 200, 500, 1000]), (ax.yaxis, [0.5, 1, 2, 5, 10, 20, 50])):
        axis.set_major_locator(FixedLocator(ticks))
        axis.set_major_formatter(StrMethodFormatter("{x:g}"))
        axis.set_minor_locator(NullLocator())
    ax.set_xlabel("EMT network nodes (three phases)")
    ax.set_ylabel("µs per step, scaled to the 34 ns calibration")
    ax.set_title("Cost per step against grid size, all units synchronous machines (log-log)", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper left")
    fig.tight_layout()
    DOCS.mkdir(parents=True, exist_ok=True)
    out = DOCS / "bench-grid-scaling.png"
    fig.savefig(out, dpi=110, metadata={"Software": None})
    plt.close(fig)
    return out


def main() -> None:
    res = {g: measure(g, u) for g, u in GRIDS.items()}
    res["ieee39-bergeron"] = measure("ieee39", GRIDS["ieee39"], bergeron=True)
    res["npcc-bergeron"] = measure("npcc", GRIDS["npcc"], bergeron=True)
    res["wecc-bergeron"] = measure("wecc", GRIDS["wecc"], bergeron=True)
    for c in COPIES:
        res[f"ieee39x{c}"] = measure("ieee39", GRIDS["ieee39"], copies=c)
    for k in list(res):  # the grids with a sparse block, again with dense inverses only
        if res[k]["sparse_blocks"]:
            g = k.split("-")[0]
            res[f"{k}-dense"] = measure(g, GRIDS[g], bergeron=k.endswith("bergeron"), dense_only=True)
    out = HERE / "grid_scaling.json"
    tmp = out.with_suffix(".tmp")
    tmp.write_text(json.dumps({"dt_s": DT, "simulated_s": T_SIM, "grids": res, "exponents": exponents(res),
                               "targets": {"ieee39 real_time_factor at 50 us": 20.0,
                                           "exponent of scaled_to_34ns_us_per_step in nodes from ieee39": 1.0}}, indent=2) + "\n")
    tmp.replace(out)
    print(json.dumps(res, indent=2))
    print(f"wrote {out} and {figure(res)}")


if __name__ == "__main__":
    import sys

    if "--plot-only" in sys.argv:  # redraw the figure from the last grid_scaling.json
        print(figure(json.loads((HERE / "grid_scaling.json").read_text())["grids"]))
    else:
        main()
