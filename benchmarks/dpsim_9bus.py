"""The IEEE 9-bus with three synchronous generators in DPsim's EMT domain, 50 us, 10 s:
the DPsim side of the comparison in docs/benchmarks.md ("DPsim, same 9-bus").

The network is built from zigrid's own data (configs/grids/ieee9.yaml,
configs/units/ieee9.yaml), in SI units, as close as DPsim allows to the study of
``scenarios/paper/sg3-loadstep.yaml``:

- power flow: DPsim's own (SP domain, Newton-Raphson; G1 slack, G2/G3 PV), which
  initialises the EMT run (``SystemTopology.init_with_powerflow``);
- machines: ``emt.ph3.SynchronGenerator6bOrderVBR`` (DPsim's sixth-order model,
  Anderson-Fouad, voltage-behind-reactance interface) with zigrid's GENROU data on
  the 100 MVA system base (X_l as L0, R_a = 0, D = 0, no saturation);
- exciter: ``signal.ExciterDC1Simp`` (IEEE Type 1 without lead-lag: the same
  equations as zigrid's ieeet1, same data and saturation S_E = A exp(B |Efd|));
- governor: ``signal.TurbineGovernorType1`` with Ts = T1, T3/Tc = T2/T3 of TGOV1,
  unity reheat block; droop and limits converted from the machine rating to the
  100 MVA base (it is a torque, not a power, governor and its limit acts before the
  lag);
- lines: ``emt.ph3.PiLine``; transformers ``emt.ph3.Transformer`` (leakage only,
  plus DPsim's own small snubbers); loads ``emt.ph3.RXLoad``, constant impedance at
  the power-flow voltage as zigrid's; the load step +30 MW at buses 5, 6, 8 at
  t = 1 s as RXLoads behind ``emt.ph3.Switch``es.

DPsim's set-up is the fastest found here for this model: MNA solver, KLU with
partial refactorisation (``factorization_path``; the VBR machines change the system
matrix at every step, so it is refactorised at every step), no logger during the timed
runs, log level off. (SparseLU and DenseLU were slower, the fourth-order VBR machine
was not faster; docs/benchmarks.md.) The timed quantity is the simulation loop only:
``Simulation.start()`` (initialisation, scheduling, the first factorisation) is
excluded, then ``Simulation.next()`` is called for every step; the median of the runs
is reported, wall and CPU seconds. The timed case has no event, as bench.py's
``ieee9_3sg``; ``--load-step`` times the load-step study instead.

Run in an environment with dpsim (``pip install dpsim==1.4.0 pyyaml``):

    python benchmarks/dpsim_9bus.py [--repeats 3] [--json out.json]

With zigrid importable in the same interpreter, ``--compare`` interleaves the DPsim
runs with zigrid's ``ieee9_3sg`` runs and records both medians and their ratio
(benchmarks/dpsim_9bus.json). ``bench.py`` calls ``run_benchmark`` from here when
``import dpsim`` works.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path

# one core, as bench.py (the wheel links OpenMP; DPsim's default scheduler is sequential)
for _var in ("OMP_NUM_THREADS", "NUMBA_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

ROOT = Path(__file__).resolve().parent.parent
DT = 50e-6
T_SIM = 10.0
T_STEP = 1.0  # load step time (s), as sg3-loadstep.yaml
STEP_MW, STEP_MVAR = 30.0, 0.01


def _load_data():
    import yaml

    grid = yaml.safe_load((ROOT / "configs/grids/ieee9.yaml").read_text())
    units = yaml.safe_load((ROOT / "configs/units/ieee9.yaml").read_text())
    return grid, units


def dpsim_version() -> str:
    try:
        from importlib.metadata import version

        return version("dpsim")
    except Exception:  # pragma: no cover - a source build without metadata
        return "unknown"


def _power_flow(dpsimpy, grid, logdir: str):
    """DPsim's SP Newton-Raphson power flow of the same grid; returns its system."""
    f = grid["frequency_hz"]
    w = 2 * math.pi * f
    sb = grid["s_base_mva"] * 1e6
    vb = {b["id"]: b["v_base_kv"] * 1e3 for b in grid["buses"]}
    sp = dpsimpy.sp
    nodes = {i: sp.SimNode(f"BUS{i}", dpsimpy.PhaseType.Single) for i in vb}
    comps = []
    for k, t in enumerate(grid["transformers"]):
        hv, lv = (t["to"], t["from"]) if vb[t["to"]] >= vb[t["from"]] else (t["from"], t["to"])
        zb = vb[hv] ** 2 / sb
        tr = sp.ph1.Transformer(f"T{k}", dpsimpy.LogLevel.off)
        tr.set_parameters(vb[hv], vb[lv], sb, vb[hv] / vb[lv], 0.0, t["r_pu"] * zb, t["x_pu"] * zb / w)
        tr.set_base_voltage(vb[hv])
        tr.connect([nodes[hv], nodes[lv]])
        comps.append(tr)
    for k, ln in enumerate(grid["lines"]):
        zb = vb[ln["from"]] ** 2 / sb
        pl = sp.ph1.PiLine(f"L{k}", dpsimpy.LogLevel.off)
        pl.set_parameters(R=ln["r_pu"] * zb, L=ln["x_pu"] * zb / w, C=ln["b_pu"] / zb / w, G=1e-12)
        pl.set_base_voltage(vb[ln["from"]])
        pl.connect([nodes[ln["from"]], nodes[ln["to"]]])
        comps.append(pl)
    for ld in grid["loads"]:
        lo = sp.ph1.Load(f"LOAD{ld['bus']}", dpsimpy.LogLevel.off)
        lo.set_parameters(ld["p_mw"] * 1e6, ld["q_mvar"] * 1e6, vb[ld["bus"]])
        lo.modify_power_flow_bus_type(dpsimpy.PowerflowBusType.PQ)
        lo.connect([nodes[ld["bus"]]])
        comps.append(lo)
    for u in grid["units"]:
        g = sp.ph1.SynchronGenerator(u["name"], dpsimpy.LogLevel.off)
        bt = dpsimpy.PowerflowBusType.VD if u.get("slack") else dpsimpy.PowerflowBusType.PV
        g.set_parameters(rated_apparent_power=sb, rated_voltage=vb[u["bus"]],
                         set_point_active_power=u.get("p_mw", 0.0) * 1e6,
                         set_point_voltage=u["v_set_pu"] * vb[u["bus"]], powerflow_bus_type=bt)
        g.set_base_voltage(vb[u["bus"]])
        g.modify_power_flow_bus_type(bt)
        g.connect([nodes[u["bus"]]])
        comps.append(g)
    system = dpsimpy.SystemTopology(f, list(nodes.values()), comps)
    dpsimpy.Logger.set_log_dir(logdir)
    sim = dpsimpy.Simulation("ieee9_pf", dpsimpy.LogLevel.off)
    sim.set_system(system)
    sim.set_domain(dpsimpy.Domain.SP)
    sim.set_solver(dpsimpy.Solver.NRP)
    sim.set_solver_component_behaviour(dpsimpy.SolverBehaviour.Initialization)
    sim.set_time_step(0.1)
    sim.set_final_time(0.1)
    sim.run()
    vpf = {i: nodes[i].single_voltage() / vb[i] for i in vb}  # complex pu
    spf = {u["name"]: comps[-len(grid["units"]) + k].get_apparent_power() / sb
           for k, u in enumerate(grid["units"])}
    return system, vpf, spf


def build(*, load_step: bool = True, t_sim: float = T_SIM, dt: float = DT, solver: str = "KLU",
          log: bool = False, logdir: str | None = None, refactor: str = "factorization_path",
          recompute: bool = True, controls: bool = True, order: str = "6b"):
    """The EMT simulation, not yet started. Returns (sim, info)."""
    import dpsim as dpsimpy

    grid, units = _load_data()
    logdir = logdir or tempfile.mkdtemp(prefix="dpsim9_")
    pf_sys, vpf, spf = _power_flow(dpsimpy, grid, logdir)
    f = grid["frequency_hz"]
    w = 2 * math.pi * f
    sb = grid["s_base_mva"] * 1e6
    vb = {b["id"]: b["v_base_kv"] * 1e3 for b in grid["buses"]}
    emt = dpsimpy.emt
    to3 = dpsimpy.Math.single_phase_parameter_to_three_phase
    nodes = {i: emt.SimNode(f"BUS{i}", dpsimpy.PhaseType.ABC) for i in vb}
    extra_nodes, comps, gens, switches = [], [], {}, []
    for k, t in enumerate(grid["transformers"]):
        hv, lv = (t["to"], t["from"]) if vb[t["to"]] >= vb[t["from"]] else (t["from"], t["to"])
        zb = vb[hv] ** 2 / sb
        tr = emt.ph3.Transformer(f"T{k}", f"T{k}", dpsimpy.LogLevel.off, t["r_pu"] > 0)
        tr.set_parameters(vb[hv], vb[lv], sb, vb[hv] / vb[lv], 0.0,
                          to3(t["r_pu"] * zb), to3(t["x_pu"] * zb / w))
        tr.connect([nodes[hv], nodes[lv]])
        comps.append(tr)
    for k, ln in enumerate(grid["lines"]):
        zb = vb[ln["from"]] ** 2 / sb
        pl = emt.ph3.PiLine(f"L{k}", dpsimpy.LogLevel.off)
        pl.set_parameters(to3(ln["r_pu"] * zb), to3(ln["x_pu"] * zb / w), to3(ln["b_pu"] / zb / w), to3(0.0))
        pl.connect([nodes[ln["from"]], nodes[ln["to"]]])
        comps.append(pl)

    def rxload(name, bus, p_mw, q_mvar):
        lo = emt.ph3.RXLoad(name, dpsimpy.LogLevel.off)
        # constant impedance at the power-flow voltage, as zigrid's ConstantImpedanceLoad
        lo.set_parameters(to3(p_mw * 1e6 / 3), to3(q_mvar * 1e6 / 3), abs(vpf[bus]) * vb[bus])
        return lo

    for ld in grid["loads"]:
        lo = rxload(f"LOAD{ld['bus']}", ld["bus"], ld["p_mw"], ld["q_mvar"])
        lo.connect([nodes[ld["bus"]]])
        comps.append(lo)
    if load_step:
        for bus in (5, 6, 8):
            n = emt.SimNode(f"STEP{bus}", dpsimpy.PhaseType.ABC)
            sw = emt.ph3.Switch(f"BRK_STEP{bus}", dpsimpy.LogLevel.off)
            sw.set_parameters(to3(1e9), to3(1e-3))
            sw.open()
            sw.connect([nodes[bus], n])
            lo = rxload(f"STEP{bus}", bus, STEP_MW, STEP_MVAR)
            lo.connect([n])
            extra_nodes.append(n)
            switches.append(sw)
            comps += [sw, lo]
    for u in grid["units"]:
        p = units[u["name"]]["sg"]
        m, ex, gv = p["machine"], p["exciter"], p["governor"]
        # zigrid's data are per unit on the 100 MVA system base: the machine's base here
        mp = dict(nom_power=sb, nom_voltage=vb[u["bus"]], nom_frequency=f, H=m["h_s"],
                  Ld=m["xd_pu"], Lq=m["xq_pu"], L0=m["xl_pu"], Ld_t=m["xd1_pu"], Lq_t=m["xq1_pu"],
                  Td0_t=m["td10_s"], Tq0_t=m["tq10_s"])
        if order == "6b":
            g = emt.ph3.SynchronGenerator6bOrderVBR(u["name"], dpsimpy.LogLevel.off)
            mp.update(Ld_s=m["xd2_pu"], Lq_s=m["xq2_pu"], Td0_s=m["td20_s"], Tq0_s=m["tq20_s"])
        else:  # "4": the two-axis model, for the cost of the subtransient states only
            g = emt.ph3.SynchronGenerator4OrderVBR(u["name"], dpsimpy.LogLevel.off)
        g.set_operational_parameters_per_unit(**mp)
        e = dpsimpy.signal.ExciterDC1Simp(f"EXC_{u['name']}")
        ep = dpsimpy.signal.ExciterDC1SimpParameters()
        ep.Ka, ep.Ta, ep.Kef, ep.Tef = ex["ka"], ex["ta_s"], ex["ke"], ex["te_s"]
        ep.Kf, ep.Tf, ep.Tr = ex["kf"], ex["tf_s"], ex["tr_s"]
        ep.Aef, ep.Bef = ex["saturation"]["a"], ex["saturation"]["b"]
        ep.MaxVa, ep.MinVa = ex["vr_max_pu"], ex["vr_min_pu"]
        e.set_parameters(ep)
        if controls:
            g.add_exciter(e)
        k = units[u["name"]]["rating_mva"] / grid["s_base_mva"]  # machine rating -> 100 MVA
        tg = dpsimpy.signal.TurbineGovernorType1(f"GOV_{u['name']}")
        tg.set_parameters(T3=gv["t2_s"], T4=1.0, T5=1.0, Tc=gv["t3_s"], Ts=gv["t1_s"], R=gv["r_pu"] / k,
                          Tmin=gv["v_min_pu"] * k, Tmax=gv["v_max_pu"] * k, OmRef=1.0)
        if controls:
            g.add_governor(tg)
        g.connect([nodes[u["bus"]]])
        gens[u["name"]] = g
        comps.append(g)
    system = dpsimpy.SystemTopology(f, list(nodes.values()) + extra_nodes, comps)
    system.init_with_powerflow(pf_sys, dpsimpy.Domain.EMT)

    name = "ieee9_emt"
    sim = dpsimpy.Simulation(name, dpsimpy.LogLevel.off)
    sim.set_system(system)
    sim.set_domain(dpsimpy.Domain.EMT)
    sim.set_solver(dpsimpy.Solver.MNA)
    sim.set_time_step(dt)
    sim.set_final_time(t_sim)
    sim.do_init_from_nodes_and_terminals(True)
    sim.do_system_matrix_recomputation(recompute)
    sim.set_direct_solver_implementation(getattr(dpsimpy.DirectLinearSolverImpl, solver))
    if solver == "KLU":
        cfg = dpsimpy.DirectLinearSolverConfiguration()
        cfg.set_partial_refactorization_method(getattr(dpsimpy.partial_refactorization_method, refactor))
        sim.set_direct_linear_solver_configuration(cfg)
    for sw in switches:
        sim.add_event(dpsimpy.event.SwitchEvent3Ph(T_STEP, sw, True))
    csv_path = None
    if log:
        lg = dpsimpy.Logger(name)
        for n, g in gens.items():
            lg.log_attribute(f"{n}.w_r", "w_r", g)
            lg.log_attribute(f"{n}.Vdq0", "Vdq0", g)
        sim.add_logger(lg)
        csv_path = os.path.join(logdir, name + ".csv")
    h = {n: units[n]["sg"]["machine"]["h_s"] for n in gens}
    return sim, {"csv": csv_path, "logdir": logdir, "vpf": vpf, "spf": spf, "h": h}


def timed_loop(sim, t_sim: float = T_SIM, dt: float = DT) -> tuple[float, float, float]:
    """(start_s, loop_s, loop_cpu_s): ``Simulation.start()`` and the stepping loop,
    wall seconds, and the loop's CPU seconds (this process)."""
    t0 = time.perf_counter()
    sim.start()
    t1, c1 = time.perf_counter(), time.process_time()
    nxt = sim.next
    for _ in range(int(round(t_sim / dt))):
        nxt()
    t2, c2 = time.perf_counter(), time.process_time()
    sim.stop()
    return t1 - t0, t2 - t1, c2 - c1


def _read_csv(path: str) -> dict[str, list[float]]:
    with open(path, newline="") as fh:
        rd = csv.reader(fh)
        head = [h.strip() for h in next(rd)]
        cols = {h: [] for h in head}
        for row in rd:
            for h, v in zip(head, row):
                cols[h].append(float(v))
    return cols


def check_run(load_step: bool, t_sim: float = T_SIM) -> dict:
    """A logged run: frequency and terminal-voltage excursions (steady state), or the
    frequency nadir of the load step (inertia-weighted mean of the three speeds)."""
    sim, info = build(load_step=load_step, t_sim=t_sim, log=True)
    sim.run()
    c = _read_csv(info["csv"])
    shutil.rmtree(info["logdir"], ignore_errors=True)
    names = list(info["h"])
    htot = sum(info["h"].values())
    n = len(c["time"])
    f0 = 60.0
    coi = [f0 * sum(info["h"][g] * c[f"{g}.w_r"][k] for g in names) / htot for k in range(n)]
    out = {"simulated_s": t_sim}
    if not load_step:
        dw = max(abs(c[f"{g}.w_r"][k] - 1.0) for g in names for k in range(n))
        dv = 0.0
        for g in names:
            vm = [math.hypot(c[f"{g}.Vdq0_0"][k], c[f"{g}.Vdq0_1"][k]) for k in range(n)]
            v0 = vm[0]
            dv = max(dv, max(abs(x - v0) for x in vm))
        out.update({"max_abs_speed_dev_pu": dw, "max_abs_freq_dev_hz": dw * f0,
                    "max_abs_terminal_v_dev_pu": dv})
    else:
        k = min(range(n), key=lambda i: coi[i])
        out.update({"coi_freq_nadir_hz": coi[k], "t_nadir_s": c["time"][k], "coi_freq_final_hz": coi[-1],
                    "unit_freq_nadir_hz": {g: f0 * min(c[f"{g}.w_r"]) for g in names}})
    return out


MODEL = ("EMT; 3 x emt.ph3.SynchronGenerator6bOrderVBR + ExciterDC1Simp + TurbineGovernorType1; "
         "PiLine, Transformer, RXLoad (constant Z); initialised from DPsim's NRP power flow")


def run_benchmark(repeats: int = 3, solver: str = "KLU", refactor: str = "factorization_path",
                  checks: bool = True, load_step: bool = False) -> dict:
    """The DPsim figure for bench.py: median loop wall time over ``repeats`` fresh
    simulations of 10 s at 50 us (no event by default, as bench.py's ``ieee9_3sg``)."""
    starts, loops, cpus = [], [], []
    for _ in range(repeats):
        sim, _info = build(load_step=load_step, solver=solver, refactor=refactor)
        s, w, c = timed_loop(sim)
        shutil.rmtree(_info["logdir"], ignore_errors=True)
        starts.append(s)
        loops.append(w)
        cpus.append(c)
    wall = statistics.median(loops)
    steps = int(round(T_SIM / DT))
    res = {
        "dpsim_version": dpsim_version(),
        "model": MODEL + ("; load step +3 x 30 MW at 1 s" if load_step else "; no event"),
        "solver": f"MNA, {solver}" + (f" ({refactor})" if solver == "KLU" else "")
                  + ", system matrix recomputed every step (the VBR machines need it), no logger",
        "dt_s": DT,
        "simulated_s": T_SIM,
        "steps": steps,
        "wall_s": wall,
        "wall_s_all": loops,
        "cpu_s_all": cpus,
        "start_s_all": starts,
        "us_per_step": wall / steps * 1e6,
        "real_time_factor": T_SIM / wall,
    }
    if checks:
        res["check_steady_state"] = check_run(load_step=False)
        res["check_load_step"] = check_run(load_step=True)
    return res


def compare(repeats: int = 3) -> dict:
    """DPsim against zigrid's ``ieee9_3sg`` case (bench.py), the runs interleaved so
    that both see the same machine load: medians, their ratio, and bench.py's
    calibration before and after. Needs zigrid importable beside dpsim."""
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    import bench

    cal0 = bench.calibration_ns()
    bench.ieee9_sg_case(DT, 1e-3).advance_to(1e-3)  # load zigrid's compiled kernel
    z_wall, z_cpu, d_runs = [], [], []
    for _ in range(repeats):
        sim = bench.ieee9_sg_case(DT, T_SIM)
        t0, c0 = time.perf_counter(), time.process_time()
        sim.advance_to(T_SIM)
        z_wall.append(time.perf_counter() - t0)
        z_cpu.append(time.process_time() - c0)
        d_runs.append(run_benchmark(repeats=1, checks=False))
    d = d_runs[0]
    d.update(wall_s_all=[r["wall_s"] for r in d_runs], cpu_s_all=[r["cpu_s_all"][0] for r in d_runs],
             start_s_all=[r["start_s_all"][0] for r in d_runs])
    d["wall_s"] = statistics.median(d["wall_s_all"])
    d["us_per_step"] = d["wall_s"] / d["steps"] * 1e6
    d["real_time_factor"] = T_SIM / d["wall_s"]
    zw = statistics.median(z_wall)
    import numba
    import platform

    return {
        "machine": {"date_utc": time.strftime("%Y-%m-%d %H:%M", time.gmtime()), "python": platform.python_version(),
                    "numba": numba.__version__, "cpu": platform.processor() or platform.machine(),
                    "cores_available": os.cpu_count(), "OMP_NUM_THREADS": os.environ.get("OMP_NUM_THREADS")},
        "dpsim": d,
        "zigrid_ieee9_3sg": {"description": "bench.py ieee9_3sg: 3 GENROU + IEEE T1 + TGOV1, no event, "
                                            "output at 1 kHz", "wall_s": zw, "wall_s_all": z_wall,
                             "cpu_s_all": z_cpu, "real_time_factor": T_SIM / zw},
        "ratio_dpsim_to_zigrid_wall": d["wall_s"] / zw,
        "ratio_dpsim_to_zigrid_cpu": statistics.median(d["cpu_s_all"]) / statistics.median(z_cpu),
        "calibration_ns_before_after": [cal0, bench.calibration_ns()],
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--solver", default="KLU", choices=["KLU", "SparseLU", "DenseLU"])
    ap.add_argument("--refactor", default="factorization_path",
                    choices=["no_partial_refactorization", "factorization_path", "refactorization_restart"])
    ap.add_argument("--load-step", action="store_true", help="time the load-step study instead")
    ap.add_argument("--no-checks", action="store_true")
    ap.add_argument("--compare", action="store_true",
                    help="interleave with zigrid's ieee9_3sg runs (zigrid importable beside dpsim)")
    ap.add_argument("--json", type=Path)
    a = ap.parse_args()
    if a.compare:
        res = compare(a.repeats)
        if not a.no_checks:
            res["dpsim"]["check_steady_state"] = check_run(load_step=False)
            res["dpsim"]["check_load_step"] = check_run(load_step=True)
    else:
        res = run_benchmark(a.repeats, a.solver, a.refactor, not a.no_checks, a.load_step)
    txt = json.dumps(res, indent=2)
    if a.json:
        a.json.write_text(txt + "\n")
    print(txt)


if __name__ == "__main__":
    sys.exit(main())
