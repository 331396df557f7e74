# Parity case (scripts/parity.py): the built-in PSS/E grid ieee14, all machines (GENROU
# with saturation, ESST3A, EXST1, IEEEST, TGOV1): +50 % of the bus-9 load at 0.5 s, trip of
# G6 at 1.0 s (the events of tests/grid/test_psse_dynamics.py), 2 s.
name: grid-ieee14
grid: ieee14
events:
  - {type: load_step, bus: 9, at: 0.5, p_mw: 14.75, q_mvar: 8.3}
  - {type: unit_trip, unit: G6, at: 1.0}
simulation: {t_end: 2.0, dt: 50.0e-6, output_rate_hz: 1000}
