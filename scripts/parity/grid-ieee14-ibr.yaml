# Parity case (scripts/parity.py): ieee14 with G2 an inverter (the paper's dynamic VSG,
# sized by default_ibr), the same events as grid-ieee14.yaml, 2 s.
name: grid-ieee14-ibr
grid: ieee14
units:
  G2: {kind: ibr, control: dynamic_vsg}
events:
  - {type: load_step, bus: 9, at: 0.5, p_mw: 14.75, q_mvar: 8.3}
  - {type: unit_trip, unit: G6, at: 1.0}
simulation: {t_end: 2.0, dt: 50.0e-6, output_rate_hz: 1000}
