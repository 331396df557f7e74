# Parity case (scripts/parity.py): kundur with G2 an inverter (dynamic VSG, sized by
# default_ibr): +5 % of the bus-7 load at 0.5 s, trip of G4 at 1.0 s, 2 s.
name: grid-kundur-ibr
grid: kundur
units:
  G2: {kind: ibr, control: dynamic_vsg}
events:
  - {type: load_step, bus: 7, at: 0.5, p_mw: 57.95, q_mvar: 0.01}
  - {type: unit_trip, unit: G4, at: 1.0}
simulation: {t_end: 2.0, dt: 50.0e-6, output_rate_hz: 1000}
