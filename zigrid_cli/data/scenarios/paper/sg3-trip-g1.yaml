# Paper, sec. IV-C: trip of unit 1; all units synchronous.
# Finding to reproduce: the frequency falls to about 57.5 Hz and keeps oscillating.
name: sg3-trip-g1
grid: ieee9
units:
  G1: {kind: sg}
  G2: {kind: sg}
  G3: {kind: sg}
events:
  - {type: unit_trip, unit: G1, at: 1.0}
simulation:
  t_end: 20.0
  dt: 50.0e-6
  output_rate_hz: 1000
