# Paper, sec. IV-D: islanding by opening lines 5-7 and 6-9 (the paper runs it with 3 IBR;
# here the all-SG column for comparison).
name: sg3-islanding
grid: ieee9
units:
  G1: {kind: sg}
  G2: {kind: sg}
  G3: {kind: sg}
events:
  - {type: line_open, line: "5-7", at: 1.0}
  - {type: line_open, line: "6-9", at: 1.0}
simulation:
  t_end: 10.0
  dt: 50.0e-6
  output_rate_hz: 1000
