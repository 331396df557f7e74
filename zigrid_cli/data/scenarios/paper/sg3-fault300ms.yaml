# Paper, sec. IV-B: 300 ms fault (protection failure) mid-line 5-7, tripped, reclosed 0.5 s later.
# Finding to reproduce: the all-SG grid loses stability.
name: sg3-fault300ms
grid: ieee9
units:
  G1: {kind: sg}
  G2: {kind: sg}
  G3: {kind: sg}
events:
  - {type: fault, line: "5-7", at: 1.0, duration: 0.300, phases: abcg, resistance_ohm: 0.01,
     location: 0.5, reclose_after: 0.5}
simulation:
  t_end: 10.0
  dt: 50.0e-6
  output_rate_hz: 1000
