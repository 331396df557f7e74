# Tayyebi et al. 2020 (IEEE JESTPE 8(2)), the load-step benchmark (docs/benchmarks.md):
# grid tayyebi2020 (50 Hz, 100 MVA; SM G1 at node 1, converters G2, G3 at nodes 2, 3,
# base load 2 pu constant impedance at nodes 5, 7, 9). This base is the droop case with
# the 0.2 pu step; sweep.yaml varies the control of G2 and G3 and the step size.
# The load step is a constant-impedance load switched in at node 7 (P at node 7's
# power-flow voltage, 1.0107 pu: the model's step, given at nominal voltage, draws
# 2.1 % more).
name: tayyebi2020
grid: tayyebi2020
units:
  G1: {kind: sg}
  # droop m_p 0.01 pu/pu (0.5 Hz per pu), tau_pf 0.031831 s: the unit file's control
  G2: {kind: ibr, control: droop}
  G3: {kind: ibr, control: droop}
events:
  - {type: load_step, bus: 7, at: 1.0, p_mw: 20.0, q_mvar: 0.0}
simulation:
  t_end: 10.0
  # averaged converter (the model's converters are averaged too); the step is checked
  # against half of it in docs/benchmarks.md ("time step")
  inverter_model: averaged
  dt: 100.0e-6
  output_rate_hz: 1000
