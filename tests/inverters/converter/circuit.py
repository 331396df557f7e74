"""One inverter against a stiff source: the circuit the converter tests share.

Bus 1 (1 kV): the inverter G1 (100 MW rating, 80 MW dispatch) with its filter;
a 0.1 pu transformer (or, with ``tie="line"``, a line with 0.05 pu of charging
that can be opened) to bus 2, where G2 is an ideal EMF behind 0.0001 pu (the
slack). The tie is a realistic grid impedance: with the filter capacitor it puts
the filter's resonance near 1 kHz, well below the carrier (a stiffer tie would
put an undamped resonance among the PWM's sidebands, which no model that leaves
edges inside the step can follow). The inverter runs open loop: the dynamic VSG inside its limits with
α_min = 0 holds its angle, and with the voltage PI's gains at zero its voltage set
point stays where the start put it, so the modulating voltages are the rated-
frequency sinusoid ``V_set cos(w t + θ − 2πk/3)``, sampled and held at the carrier's
valleys and peaks. What the tests compare therefore comes from the converter
model and the network alone.
"""

from __future__ import annotations

import math

import numpy as np

from zigrid_cli.grid.model import Grid
from zigrid_cli.grid.units import SourceParams, UnitParams
from zigrid_cli.inverters import layout as L
from zigrid_cli.inverters.controls.dynamic_vsg import DynamicVsgParams
from zigrid_cli.inverters.converter import ConverterParams
from zigrid_cli.inverters.dc_link import DcLinkParams
from zigrid_cli.inverters.unit import FilterParams, IbrParams
from zigrid_cli.solver.study import run_study

F1 = 60.0
W = 2 * math.pi * F1


def grid(p_mw: float = 80.0, load_mw: float = 0.0, tie: str = "transformer") -> Grid:
    loads = [{"bus": 1, "p_mw": load_mw, "q_mvar": 0.0}] if load_mw else []
    link = {"from": 1, "to": 2, "r_pu": 0.0, "x_pu": 0.1}
    return Grid.model_validate({
        "loads": loads, "lines": [{**link, "b_pu": 0.05}] if tie == "line" else [],
        "transformers": [link] if tie == "transformer" else [],
        "name": "inverter-stiff", "frequency_hz": F1, "s_base_mva": 100.0,
        "buses": [{"id": 1, "v_base_kv": 1.0}, {"id": 2, "v_base_kv": 1.0}],
        "units": [{"name": "G1", "bus": 1, "p_mw": p_mw, "v_set_pu": 1.0, "rating_mva": 100.0},
                  {"name": "G2", "bus": 2, "slack": True, "v_set_pu": 1.0, "rating_mva": 1000.0}],
    })


def params(model: str = "switching", f_sw_hz: float = 5000.0, *, b_pu: float = 0.05, r_pu: float = 0.002,
           x_pu: float = 0.15, t_dead_s: float = 0.0, edges: str = "exact", sampling: str = "half_carrier",
           v_dc_pu: float = 3.0, dc_link: DcLinkParams | None = None, open_loop: bool = True) -> dict[str, UnitParams]:
    conv = ConverterParams(model=model, f_sw_hz=f_sw_hz, t_dead_s=t_dead_s, pwm_edges=edges,
                           control_sampling=sampling, v_dc_pu=v_dc_pu)
    ibr = IbrParams(p_max_mw=100.0, p_min_mw=0.0, q_max_mvar=100.0, filter=FilterParams(r_pu=r_pu, x_pu=x_pu, b_pu=b_pu),
                    c_p=0.0 if open_loop else 0.2, c_i=0.0 if open_loop else 20.0, converter=conv,
                    dc_link=dc_link or DcLinkParams(),
                    control=DynamicVsgParams(alpha_min=0.0))
    return {"G1": UnitParams(rating_mva=100.0, source=SourceParams(x_pu=0.1), ibr=ibr),
            "G2": UnitParams(rating_mva=1000.0, source=SourceParams(x_pu=0.0001))}


def run(dt: float, t_end: float, p: dict[str, UnitParams], events=(), p_mw: float = 80.0, capture_cycles: int = 6,
        load_mw: float = 0.0, output_dt: float = 1e-4, tie: str = "transformer"):
    return run_study(grid(p_mw, load_mw, tie), p, {"G1": "ibr", "G2": "source"}, list(events), t_end=t_end, dt=dt,
                     output_dt=max(dt, output_dt), capture_cycles=capture_cycles)


def bridge_current(res) -> tuple[np.ndarray, np.ndarray]:
    """(t, i) at every step of the capture window: the three bridge currents out of
    the legs, system pu."""
    t, x = res.sim.captured()
    return t, -x[:, 3:6]


def held_references(res, t_k: np.ndarray) -> np.ndarray:
    """The modulating voltages (n x 3, pu) the regular-sampled modulator holds from
    each sampling instant ``t_k`` on, recomputed here from the modulator's definition:
    the space vector V_set ∠ (w t + θ) at the middle of the hold interval."""
    sim = res.sim
    vset = sim.inverter_alg("G1", L.VSET)[-1]
    theta = sim.inverter_alg("G1", L.THSET)[-1]
    ts = sim.iv.Q[0, L.TS]
    ang = W * (t_k + 0.5 * ts) + theta
    return np.column_stack([vset * np.cos(ang - 2 * math.pi * k / 3) for k in range(3)])
