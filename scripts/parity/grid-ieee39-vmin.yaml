# Parity case (scripts/parity.py): ieee39 with the one override docs/grids.md names (G39's
# governor v_min 0), all machines (two-axis, IEEET1, TGOV1, placeholder classical plants):
# 500 MW at bus 16 at 0.5 s, trip of G38 at 1.0 s, 2 s.
name: grid-ieee39-vmin
grid: ieee39
units:
  G39: {kind: sg, params: {governor: {v_min_pu: 0.0}}}
events:
  - {type: load_step, bus: 16, at: 0.5, p_mw: 500.0}
  - {type: unit_trip, unit: G38, at: 1.0}
simulation: {t_end: 2.0, dt: 50.0e-6, output_rate_hz: 1000}
