"""Speed of units in a substep (solver/substep.py): writes ``benchmarks/substep.json``
and ``docs/figures/bench-substep-scaling.png``.

The time loop only (building, the power flow and compiling excluded: each case runs
once briefly first), no event, one core, the minimum of the repeats (all kept):

- IEEE 9-bus, three switching grid-forming units (dynamic VSG, 5 kHz carrier, control
  sampled at half its period): every branch at 2 µs (single rate) against the units in
  a 2 µs substep of a 50 µs step; 1 s simulated, figures per 10 s; the two timed in
  turn (the machine's speed drifts) and each run also scaled to bench.py's 34 ns
  calibration;
- IEEE 39-bus, its ten generating units grid-forming (benchmarks/ieee39_gfm_switching.yaml):
  single rate at 2 µs with all ten switching, against the eight that have a step-up
  transformer of their own switching in 2 µs substeps of a 50 µs step (G31 shares its
  bus with a load, G39 has no transformer: they run the averaged bridge at the main
  step); and the cost per main step with 0, 2, 4, 6, 8 of the eight in the substep (the
  others averaged at the main step; 0.3 s each, the counts in turn five times): the
  scaling figure.

Run alone: ``python benchmarks/substep.py``; ``make bench`` runs it.
"""

from __future__ import annotations

import copy
import json
import time
from pathlib import Path

import sys

import yaml

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))  # bench.py's calibration
DOCS = HERE.parent / "docs" / "figures"
IEEE39 = HERE / "ieee39_gfm_switching.yaml"
SUB39 = ["G30", "G32", "G33", "G34", "G35", "G36", "G37", "G38"]


def _sim(doc: dict, t_sim: float):
    from zigrid_cli.schema.load import load_scenario
    from zigrid_cli.solver.study import prepare_study

    doc = copy.deepcopy(doc)
    doc["simulation"]["t_end"] = t_sim
    rs = load_scenario(HERE / "case.yaml", data=doc)
    sc = rs.scenario.simulation
    _, _, sim = prepare_study(rs.grid, rs.params, rs.kinds, rs.events, t_end=t_sim, dt=sc.dt,
                              record_every=max(1, int(round(1e-3 / sc.dt))), substep=rs.substep)
    return sim


def _once(doc: dict, t_sim: float) -> tuple[float, float]:
    from bench import calibration_ns

    sim = _sim(doc, t_sim)
    cal = calibration_ns()
    t0 = time.perf_counter()
    sim.advance_to(t_sim)
    wall = time.perf_counter() - t0
    assert sim.status == "running"
    return wall, cal


def _summary(doc: dict, t_sim: float, walls: list[float], cals: list[float]) -> dict:
    from bench import scaled_to_34ns

    wall = min(walls)
    dt = doc["simulation"]["dt"]
    steps = int(round(t_sim / dt))
    return {"dt_s": dt, "substep": doc["simulation"].get("substep"), "simulated_s": t_sim, "wall_s": wall,
            "wall_s_all": walls, "calibration_ns_all": cals, "scaled_to_34ns_s": scaled_to_34ns(walls, cals),
            "wall_s_per_10s": wall * 10.0 / t_sim, "us_per_main_step": wall / steps * 1e6,
            "real_time_factor": t_sim / wall}


def timed(doc: dict, t_sim: float, repeats: int) -> dict:
    _sim(doc, 2e-3).advance_to(2e-3)  # the compiled kernel loaded
    runs = [_once(doc, t_sim) for _ in range(repeats)]
    return _summary(doc, t_sim, [w for w, _ in runs], [c for _, c in runs])


def interleaved(a: dict, b: dict, t_sim: float, repeats: int) -> tuple[dict, dict]:
    """Two cases timed in turn, a b a b ...: on a shared machine whose speed drifts within
    minutes, their ratio is taken under the same conditions."""
    for doc in (a, b):
        _sim(doc, 2e-3).advance_to(2e-3)
    ra, rb = [], []
    for _ in range(repeats):
        ra.append(_once(a, t_sim))
        rb.append(_once(b, t_sim))
    return (_summary(a, t_sim, [w for w, _ in ra], [c for _, c in ra]),
            _summary(b, t_sim, [w for w, _ in rb], [c for _, c in rb]))


def ieee9(sub: bool) -> dict:
    from zigrid_cli.configs import scenario_path

    d = yaml.safe_load(scenario_path("paper/3ibr-switching-loadstep").read_text())
    d["events"] = []
    d["simulation"] = {"t_end": 1.0, "output_rate_hz": 1000, "inverter_model": "switching",
                       "dt": 50e-6 if sub else 2e-6}
    if sub:
        d["simulation"]["substep"] = {"dt": 2e-6, "units": ["G1", "G2", "G3"]}
    return d


def ieee39(n_sub: int | None) -> dict:
    """All ten switching at 2 µs (``n_sub`` None), or ``n_sub`` of SUB39 switching in the
    substep and the other grid-forming units averaged at 50 µs."""
    d = yaml.safe_load(IEEE39.read_text())
    if n_sub is None:
        d["simulation"] = dict(d["simulation"], dt=2e-6)
        return d
    d["simulation"] = dict(d["simulation"], dt=50e-6, inverter_model="averaged")
    fast = SUB39[:n_sub]
    for name in fast:
        d["units"][name]["params"]["converter"] = {"model": "switching"}
    if fast:
        d["simulation"]["substep"] = {"dt": 2e-6, "units": fast}
    return d


def figure(scaling: list[dict], out: Path) -> None:
    """µs per main step against the units in the substep: each run's time scaled to
    bench.py's 34 ns calibration (the median), and the fastest run as measured."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = [r["n_substep_units"] for r in scaling]
    steps = [r["simulated_s"] / r["dt_s"] for r in scaling]
    scaled = [r["scaled_to_34ns_s"] / k * 1e6 for r, k in zip(scaling, steps)]
    raw = [r["us_per_main_step"] for r in scaling]
    fig, ax = plt.subplots(figsize=(6.0, 3.6), dpi=120)
    ax.plot(n, scaled, "o-", color="C0", label="scaled to the 34 ns calibration")
    ax.plot(n, raw, "s--", color="C0", alpha=0.45, label="as measured (fastest run)")
    ax.axhline(50.0, color="0.5", ls=":", lw=1)
    ax.text(0.5 * (n[0] + n[-1]), 51.0, "real time", color="0.4", fontsize=8, ha="center", va="bottom")
    ax.set_xlabel("switching units in 2 µs substeps (IEEE 39-bus)")
    ax.set_ylabel("µs per 50 µs main step")
    ax.set_title("Cost of a main step against the units in the substep", fontsize=10)
    ax.set_ylim(0, max(60.0, 1.1 * max(raw)))
    ax.legend(fontsize=8, loc="upper left")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, metadata={"Software": None})
    plt.close(fig)


def main() -> None:
    res: dict = {}
    single, multi = interleaved(ieee9(False), ieee9(True), 1.0, 5)
    res["ieee9_3ibr_switching"] = {"single_rate_2us": single, "substep_2us_in_50us": multi,
                                   "speedup": single["wall_s"] / multi["wall_s"]}
    s39 = timed(ieee39(None), 0.2, 3)
    m39 = timed(ieee39(len(SUB39)), 1.0, 3)
    res["ieee39_gfm"] = {"single_rate_2us_10_switching": s39, "substep_2us_in_50us_8_switching": m39,
                         "speedup": s39["us_per_main_step"] * 25 / m39["us_per_main_step"]}
    counts = (0, 2, 4, 6, 8)
    for n in counts:
        _sim(ieee39(n), 2e-3).advance_to(2e-3)
    runs: dict[int, list] = {n: [] for n in counts}
    for _ in range(5):  # round robin: a slow spell of the machine then touches every count alike
        for n in counts:
            runs[n].append(_once(ieee39(n), 0.3))
    scaling = [{"n_substep_units": n, **_summary(ieee39(n), 0.3, [w for w, _ in runs[n]], [c for _, c in runs[n]])}
               for n in counts]
    res["ieee39_scaling"] = scaling
    res["targets"] = {"ieee9_3ibr substep wall_s for 10 s at most": 1.25,
                      "ieee9_3ibr speedup over single rate at least": 2.5,
                      "ieee39 substep real_time_factor at least": 1.0}
    res["calibration_ns"] = multi["calibration_ns_all"]
    res["met"] = {"ieee9 10 s under 1.25 s (scaled to 34 ns)": multi["scaled_to_34ns_s"] * 10.0 / 1.0 <= 1.25,
                  "ieee9 speedup 2.5": res["ieee9_3ibr_switching"]["speedup"] >= 2.5,
                  "ieee39 real time": m39["real_time_factor"] >= 1.0}
    figure(scaling, DOCS / "bench-substep-scaling.png")
    out = HERE / "substep.json"
    out.write_text(json.dumps(res, indent=2) + "\n")
    print(json.dumps({k: v for k, v in res.items() if k != "ieee39_scaling"}, indent=2))
    for r in scaling:
        print(r["n_substep_units"], f"{r['us_per_main_step']:.2f} us/main step")


if __name__ == "__main__":
    if "--figure" in sys.argv:  # redraw from substep.json
        figure(json.loads((HERE / "substep.json").read_text())["ieee39_scaling"], DOCS / "bench-substep-scaling.png")
    else:
        main()
