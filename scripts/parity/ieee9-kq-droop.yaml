# Q-V droop (k_q) on two inverters: G1 the dynamic VSG, G2 a VSM; G3 a machine.
# A load step with a reactive part at 0.5 s moves every unit's Q.
name: ieee9-kq-droop
grid: ieee9
units:
  G1: {kind: ibr, control: dynamic_vsg, params: {k_q: 0.05}}
  G2: {kind: ibr, control: vsm, params: {k_q: 0.03}}
  G3: {kind: sg}
events:
  - {type: load_step, bus: 5, at: 0.5, p_mw: 20, q_mvar: 30}
  - {type: load_step, bus: 8, at: 0.5, p_mw: 20, q_mvar: 20}
simulation: {t_end: 2.0, dt: 50.0e-6, output_rate_hz: 1000}
