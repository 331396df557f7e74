# Paper, sec. IV-B: 15 ms three-phase-to-ground fault mid-line 5-7, line tripped, reclosed 0.5 s later.
# Finding to reproduce: stable; speeds settle in about 9 s; P surges to ~400 MW, Q to ~800 Mvar.
name: sg3-fault15ms
grid: ieee9
units:
  G1: {kind: sg}
  G2: {kind: sg}
  G3: {kind: sg}
events:
  - {type: fault, line: "5-7", at: 1.0, duration: 0.015, phases: abcg, resistance_ohm: 0.01,
     location: 0.5, reclose_after: 0.5}
simulation:
  t_end: 10.0
  dt: 50.0e-6
  output_rate_hz: 1000
