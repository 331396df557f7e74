# Paper, sec. IV-A: +30 MW (+0.01 Mvar) at each of buses 5, 6, 8; all units synchronous.
# Finding to reproduce: the frequency drops and does not recover (no AGC).
name: sg3-loadstep
grid: ieee9
units:
  G1: {kind: sg}
  G2: {kind: sg}
  G3: {kind: sg}
events:
  - {type: load_step, bus: 5, at: 1.0, p_mw: 30, q_mvar: 0.01}
  - {type: load_step, bus: 6, at: 1.0, p_mw: 30, q_mvar: 0.01}
  - {type: load_step, bus: 8, at: 1.0, p_mw: 30, q_mvar: 0.01}
simulation:
  t_end: 10.0
  dt: 50.0e-6
  output_rate_hz: 1000
