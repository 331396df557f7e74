# The time-step check of the Tayyebi et al. 2020 benchmark: cases of sweep.yaml (same
# patches) at half its 100 us step; scripts/tayyebi2020_report.py compares their nadir
# and RoCoF with the sweep's (docs/benchmarks.md, "Time step").
name: tayyebi2020-halfstep
base: base.yaml
axes:
  case:
    sg-0.9pu:
      units: {G2: {kind: sg}, G3: {kind: sg}}
      events: [{type: load_step, bus: 7, at: 1.0, p_mw: 90.0, q_mvar: 0.0}]
    droop-0.9pu:
      events: [{type: load_step, bus: 7, at: 1.0, p_mw: 90.0, q_mvar: 0.0}]
    vsm-0.9pu:
      units:
        G2: {kind: ibr, control: vsm, params: {h_s: 1.0, d_pu: 100.0}}
        G3: {kind: ibr, control: vsm, params: {h_s: 1.0, d_pu: 100.0}}
      events: [{type: load_step, bus: 7, at: 1.0, p_mw: 90.0, q_mvar: 0.0}]
    dvoc-0.9pu:
      units: {G2: {kind: ibr, control: dvoc}, G3: {kind: ibr, control: dvoc}}
      events: [{type: load_step, bus: 7, at: 1.0, p_mw: 90.0, q_mvar: 0.0}]
  dt:
    50us: {simulation: {dt: 5.0e-5}}
