# Parity case (scripts/parity.py): the built-in PSS/E grid npcc (140 buses, 48 machines,
# sparse LU, P < 0 loads as followers): 2000 MW at bus 78 at 0.5 s (the step of
# tests/grid/test_npcc_dynamics.py), 2 s.
name: grid-npcc
grid: npcc
events:
  - {type: load_step, bus: 78, at: 0.5, p_mw: 2000.0}
simulation: {t_end: 2.0, dt: 50.0e-6, output_rate_hz: 1000}
