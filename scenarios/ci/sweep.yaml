# The CI regression gate: short all-SG cases; `zigrid compare` checks their
# nadirs against baseline.parquet (made by `zigrid compare ... --update`).
name: ci
base: ../paper/sg3-loadstep.yaml
axes:
  event:
    loadstep:
      simulation: {t_end: 6.0}
    fault15ms:
      events: [{type: fault, line: "5-7", at: 1.0, duration: 0.015, resistance_ohm: 0.01, location: 0.5, reclose_after: 0.5}]
      simulation: {t_end: 4.0}
    trip-g3:
      events: [{type: unit_trip, unit: G3, at: 1.0}]
      simulation: {t_end: 6.0}
