# Paper, sec. IV: IBR at G1, SG at the others; event as in sg3-islanding.yaml.
# Written by scripts/make_paper_scenarios.py (edit that script, not this file).
# Inverters: the paper's dynamic VSG (docs/models.md defaults), switching converter (5 kHz carrier, control sampled at half its period) in a 2 us substep, the grid at 50 us (the paper's way; docs/substep.md),
# inner control 'direct' (the paper's: V_set and theta_set to the modulator).
name: 1ibr2sg-substep-islanding
grid: ieee9
units:
  G1:
    kind: ibr
    control: dynamic_vsg
    params: {inner: direct}
  G2: {kind: sg}
  G3: {kind: sg}
events:
- {type: line_open, line: 5-7, at: 1.0}
- {type: line_open, line: 6-9, at: 1.0}
simulation:
  t_end: 10.0
  dt: 5.0e-05
  output_rate_hz: 1000
  inverter_model: switching
  substep:
    dt: 2.0e-06
    units: [G1]
