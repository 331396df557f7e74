# Tayyebi et al. 2020, the DC-limit case (base-dclimit.yaml): the converters' control
# times the SM's governor (tau_g 5 s as the model, or 1 s: the paper's remedy).
# Findings checked by scripts/tayyebi2020_report.py (docs/benchmarks.md).
name: tayyebi2020-dclimit
base: base-dclimit.yaml
axes:
  control:
    droop: {}
    vsm:
      units:
        G2: {control: vsm, params: {h_s: 1.0, d_pu: 100.0}}
        G3: {control: vsm, params: {h_s: 1.0, d_pu: 100.0}}
    matching:
      units:
        G2: {control: matching, params: {dc_link: {k_ff: 0.0}}}
        G3: {control: matching, params: {dc_link: {k_ff: 0.0}}}
    dvoc:
      units:
        G2: {control: dvoc}
        G3: {control: dvoc}
  governor:
    tau5s: {}
    tau1s: {units: {G1: {params: {governor: {t1_s: 1.0}}}}}
