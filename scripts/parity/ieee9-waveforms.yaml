# Parity case (scripts/parity.py): waveforms.parquet at every step (float64, every bus
# voltage and unit current): G1 a dynamic-VSG inverter, G2, G3 machines; a 50 ms bolted
# bcg fault on line 5-7 at 0.3 s, reclosed 0.3 s after it clears; 1 s.
name: ieee9-waveforms
grid: ieee9
units:
  G1: {kind: ibr, control: dynamic_vsg, params: {inner: direct}}
  G2: {kind: sg}
  G3: {kind: sg}
events:
  - {type: fault, line: "5-7", at: 0.3, duration: 0.05, phases: bcg, resistance_ohm: 0.01, location: 0.5, reclose_after: 0.3}
simulation: {t_end: 1.0, dt: 50.0e-6, output_rate_hz: 1000, waveforms: true}
