# Parity case (scripts/parity.py): the built-in PSS/E grid kundur (4 GENROU, EXDC2, TGOV1),
# all machines: +5 % of the bus-7 load at 0.5 s, a 100 ms bolted fault at bus 8 at 1.0 s, 2.5 s.
name: grid-kundur
grid: kundur
events:
  - {type: load_step, bus: 7, at: 0.5, p_mw: 57.95, q_mvar: 0.01}
  - {type: fault, bus: 8, at: 1.0, duration: 0.1, phases: abcg, resistance_ohm: 0.01}
simulation: {t_end: 2.5, dt: 50.0e-6, output_rate_hz: 1000}
