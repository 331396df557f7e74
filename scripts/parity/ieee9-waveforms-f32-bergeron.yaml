# Parity case (scripts/parity.py): waveforms.parquet at 10 kHz in float32, a few channels
# (glob patterns); lines 5-7 and 6-9 as Bergeron travelling-wave models; G1, G2 cascaded
# inverters with the switching converter at 10 us, G3 a machine; a 100 ms bolted
# three-phase fault at bus 8 at 0.3 s; 0.8 s.
name: ieee9-waveforms-f32-bergeron
grid: ieee9
units:
  G1: {kind: ibr, control: dynamic_vsg, params: {inner: cascaded}}
  G2: {kind: ibr, control: vsm, params: {inner: cascaded}}
  G3: {kind: sg}
lines:
  5-7: {model: bergeron}
  6-9: {model: bergeron}
events:
  - {type: fault, bus: 8, at: 0.3, duration: 0.1, phases: abcg, resistance_ohm: 0.01}
simulation:
  t_end: 0.8
  dt: 10.0e-6
  inverter_model: switching
  output_rate_hz: 1000
  waveforms: true
  waveform_rate_hz: 10000
  waveform_dtype: float32
  waveform_channels: [bus7_v*, bus8_v*, G1_i*, G3_i*]
