# The CI regression gate: short cases of the all-SG and the inverter mixes;
# `zigrid compare` checks their nadirs and verdicts against baseline.parquet
# (made by `zigrid compare results/ci scenarios/ci/baseline.parquet --update`).
name: ci
base: ../paper/sg3-loadstep.yaml
axes:
  mix:
    3sg: {units: {G1: {kind: sg}, G2: {kind: sg}, G3: {kind: sg}}}
    1ibr2sg: {units: {G1: {kind: ibr, control: dynamic_vsg, params: {inner: direct}}, G2: {kind: sg}, G3: {kind: sg}}}
    3ibr: {units: {G1: {kind: ibr, control: dynamic_vsg, params: {inner: direct}}, G2: {kind: ibr, control: dynamic_vsg, params: {inner: direct}}, G3: {kind: ibr, control: dynamic_vsg, params: {inner: direct}}}}
    3ibr-cascaded: {units: {G1: {kind: ibr, control: dynamic_vsg, params: {inner: cascaded}}, G2: {kind: ibr, control: dynamic_vsg, params: {inner: cascaded}}, G3: {kind: ibr, control: dynamic_vsg, params: {inner: cascaded}}}}
  event:
    loadstep:
      simulation: {t_end: 8.0}
    fault15ms:
      events: [{type: fault, line: "5-7", at: 1.0, duration: 0.015, phases: abcg, resistance_ohm: 0.01, location: 0.5, reclose_after: 0.5}]
      simulation: {t_end: 8.0}
    trip-g3:  # not a paper event: a short trip case for the gate
      events: [{type: unit_trip, unit: G3, at: 1.0}]
      simulation: {t_end: 8.0}
