# Current limit mode per_axis: G1 (direct inner control) and G2 (cascaded) inverters with
# the paper's dynamic VSG, G3 a machine. A 150 ms bolted three-phase fault at bus 4
# (G1's step-up transformer) and a 100 ms bolted bcg fault at bus 7 (G2's) drive both to
# their limit. G1 with the reactive priority (K-factor 2).
name: ieee9-limit-per-axis
grid: ieee9
units:
  G1: {kind: ibr, control: dynamic_vsg, params: {inner: direct, current_limit: {mode: per_axis, k_factor: 2.0}}}
  G2: {kind: ibr, control: dynamic_vsg, params: {inner: cascaded, current_limit: {mode: per_axis}}}
  G3: {kind: sg}
events:
  - {type: fault, bus: 4, at: 0.5, duration: 0.15, phases: abcg, resistance_ohm: 0.01}
  - {type: fault, bus: 7, at: 1.2, duration: 0.10, phases: bcg, resistance_ohm: 0.01}
simulation: {t_end: 2.5, dt: 50.0e-6, output_rate_hz: 1000}
