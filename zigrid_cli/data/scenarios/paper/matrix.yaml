# The study matrix of the paper (sec. IV; docs/paper-reproduction.md): four unit mixes times
# five events. The inverters run the paper's dynamic VSG (docs/models.md defaults) with
# the averaged converter and inner control 'direct' (the paper's); the extra mixes
# 3ibr-cascaded and 3ibr-limited run the same with the cascaded, current-limited inner control
# and with 'direct' plus a current limit; the -switching
# mixes run the paper's inverter mixes with the switching converter at 5 us, the -substep mixes
# the same switching units in a 2 us substep of a 50 us grid step (the paper's way). The single files
# <mix>-<event>.yaml hold the same cells (scripts/make_paper_scenarios.py).
# docs/paper-reproduction.md is made from this sweep: `make report`.
name: matrix
base: sg3-loadstep.yaml
axes:
  mix:
    3sg: {units: {G1: {kind: sg}, G2: {kind: sg}, G3: {kind: sg}}}
    1ibr2sg: {units: {G1: {kind: ibr, control: dynamic_vsg, params: {inner: direct}}, G2: {kind: sg}, G3: {kind: sg}}}
    2ibr1sg: {units: {G1: {kind: ibr, control: dynamic_vsg, params: {inner: direct}}, G2: {kind: ibr, control: dynamic_vsg, params: {inner: direct}}, G3: {kind: sg}}}
    3ibr: {units: {G1: {kind: ibr, control: dynamic_vsg, params: {inner: direct}}, G2: {kind: ibr, control: dynamic_vsg, params: {inner: direct}}, G3: {kind: ibr, control: dynamic_vsg, params: {inner: direct}}}}
    # not a mix of the paper: its 3 IBR with the current-limited inner control instead
    3ibr-cascaded: {units: {G1: {kind: ibr, control: dynamic_vsg, params: {inner: cascaded}}, G2: {kind: ibr, control: dynamic_vsg, params: {inner: cascaded}}, G3: {kind: ibr, control: dynamic_vsg, params: {inner: cascaded}}}}
    # not a mix of the paper: its 3 IBR, inner control 'direct' (the paper's) with the circular current limit
    # at 1.2 pu (inverters/current_limit.py: the bridge follows the clipped current while the limit acts)
    3ibr-limited: {units: {G1: {kind: ibr, control: dynamic_vsg, params: {inner: direct, current_limit: {mode: circular}}}, G2: {kind: ibr, control: dynamic_vsg, params: {inner: direct, current_limit: {mode: circular}}}, G3: {kind: ibr, control: dynamic_vsg, params: {inner: direct, current_limit: {mode: circular}}}}}
    # not mixes of the paper: grid-following units in place of its grid-forming ones (a third would
    # leave nothing to follow); docs/models.md, "Grid-following inverter"
    1gfl2sg: {units: {G1: {kind: ibr, control: grid_following}, G2: {kind: sg}, G3: {kind: sg}}}
    2gfl1sg: {units: {G1: {kind: ibr, control: grid_following}, G2: {kind: ibr, control: grid_following}, G3: {kind: sg}}}
    # not a mix of the paper: its 3 SG with under-frequency load shedding (the ERCOT scheme at every
    # load bus; docs/protection.md)
    3sg-ufls: {units: {G1: {kind: sg}, G2: {kind: sg}, G3: {kind: sg}}, protection: {load_shedding: {scheme: ercot_ufls}}}
    # the paper's mixes with the switching converter (5 kHz carrier, control sampled at half its period), at 5 us
    1ibr2sg-switching: {units: {G1: {kind: ibr, control: dynamic_vsg, params: {inner: direct}}, G2: {kind: sg}, G3: {kind: sg}}, simulation: {inverter_model: switching, dt: 5.0e-6}}
    2ibr1sg-switching: {units: {G1: {kind: ibr, control: dynamic_vsg, params: {inner: direct}}, G2: {kind: ibr, control: dynamic_vsg, params: {inner: direct}}, G3: {kind: sg}}, simulation: {inverter_model: switching, dt: 5.0e-6}}
    3ibr-switching: {units: {G1: {kind: ibr, control: dynamic_vsg, params: {inner: direct}}, G2: {kind: ibr, control: dynamic_vsg, params: {inner: direct}}, G3: {kind: ibr, control: dynamic_vsg, params: {inner: direct}}}, simulation: {inverter_model: switching, dt: 5.0e-6}}
    # the same, the paper's way (its RTDS runs): the switching units in a 2 us substep, the grid at 50 us
    # (docs/substep.md)
    1ibr2sg-substep: {units: {G1: {kind: ibr, control: dynamic_vsg, params: {inner: direct}}, G2: {kind: sg}, G3: {kind: sg}}, simulation: {inverter_model: switching, dt: 50.0e-6, substep: {dt: 2.0e-6, units: [G1]}}}
    2ibr1sg-substep: {units: {G1: {kind: ibr, control: dynamic_vsg, params: {inner: direct}}, G2: {kind: ibr, control: dynamic_vsg, params: {inner: direct}}, G3: {kind: sg}}, simulation: {inverter_model: switching, dt: 50.0e-6, substep: {dt: 2.0e-6, units: [G1, G2]}}}
    3ibr-substep: {units: {G1: {kind: ibr, control: dynamic_vsg, params: {inner: direct}}, G2: {kind: ibr, control: dynamic_vsg, params: {inner: direct}}, G3: {kind: ibr, control: dynamic_vsg, params: {inner: direct}}}, simulation: {inverter_model: switching, dt: 50.0e-6, substep: {dt: 2.0e-6, units: [G1, G2, G3]}}}
  event:
    loadstep:
      events:
        - {type: load_step, bus: 5, at: 1.0, p_mw: 30, q_mvar: 0.01}
        - {type: load_step, bus: 6, at: 1.0, p_mw: 30, q_mvar: 0.01}
        - {type: load_step, bus: 8, at: 1.0, p_mw: 30, q_mvar: 0.01}
    fault15ms:
      events: [{type: fault, line: "5-7", at: 1.0, duration: 0.015, phases: abcg, resistance_ohm: 0.01, location: 0.5, reclose_after: 0.5}]
    fault300ms:
      events: [{type: fault, line: "5-7", at: 1.0, duration: 0.300, phases: abcg, resistance_ohm: 0.01, location: 0.5, reclose_after: 0.5}]
    trip-g1:
      events: [{type: unit_trip, unit: G1, at: 1.0}]
      simulation: {t_end: 20.0}
    islanding:
      events: [{type: line_open, line: "5-7", at: 1.0}, {type: line_open, line: "6-9", at: 1.0}]
