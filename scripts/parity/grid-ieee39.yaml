# Parity case (scripts/parity.py): the built-in grid ieee39 as it ships, all machines.
# Known to FAIL at initialisation (exit 1): the RAW's slack G39 (41 MW) is below the
# TGOV1N minimum valve position of the unit data (docs/grids.md); the failure itself is
# what must stay the same. grid-ieee39-vmin.yaml is the runnable case.
name: grid-ieee39
grid: ieee39
events:
  - {type: load_step, bus: 16, at: 0.5, p_mw: 500.0}
simulation: {t_end: 2.0, dt: 50.0e-6, output_rate_hz: 1000}
