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
    # droop with the plain AC current limit (circular, 1.2 pu: the model's
    # droop_with_current_limitation.m limits the AC current at 1.2 pu); the paper finds it does not
    # save the DC link. kp_i 0.4: the limited bridge's current loop at 4000 rad/s with this filter
    # (x_f 0.0314 pu; zigrid's default 1.06 is for x_f 0.1)
    droop-aclimit:
      units:
        G2: {control: droop, params: {current_limit: {mode: circular, i_max_pu: 1.2}, cascaded: {kp_i: 0.4}}}
        G3: {control: droop, params: {current_limit: {mode: circular, i_max_pu: 1.2}, cascaded: {kp_i: 0.4}}}
  governor:
    tau5s: {}
    tau1s: {units: {G1: {params: {governor: {t1_s: 1.0}}}}}
