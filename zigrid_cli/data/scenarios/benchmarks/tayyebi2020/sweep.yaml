# The Tayyebi et al. 2020 benchmark as a sweep (docs/benchmarks.md, "Tayyebi et al. 2020:
# findings", made from this sweep by scripts/tayyebi2020_report.py: `make benchmark-tayyebi`).
# The control of the converters G2 and G3 times the size of the load step at node 7.
# G1 is always the SM. Every control's data are the unit file's
# (configs/units/tayyebi2020.yaml) or, where it has none, as commented here.
name: tayyebi2020
base: base.yaml
axes:
  control:
    # the paper's all-machine grid: G2 and G3 as machines (the SM's data, unit file)
    sg: {units: {G2: {kind: sg}, G3: {kind: sg}}}
    # m_p 0.01 pu/pu, tau_pf 0.031831 s (unit file, from the model's droop.m)
    droop: {units: {G2: {kind: ibr, control: droop}, G3: {kind: ibr, control: droop}}}
    # the unit file's "_vsm" set (the model's VSM.m: D = 1/m_p = 100, 2H = D tau_f, tau_f 0.02 s)
    vsm:
      units:
        G2: {kind: ibr, control: vsm, params: {h_s: 1.0, d_pu: 100.0}}
        G3: {kind: ibr, control: vsm, params: {h_s: 1.0, d_pu: 100.0}}
    # k_theta 1 (the control's default = the model's eta_1 = w_b / V_dc,n, docs/models.md);
    # the DC link a capacitor (unit file: C V_dc^2/S 0.096 s, tau_dc 0.05 s, source limit
    # +-1.15 pu) regulated as in the model (matching.m): k_ff 0 (no feed-forward of the
    # AC power) and k_dc = 1/m_p = 100 pu (docs/models.md, "Matching control"), which makes
    # the unit's equivalent droop m_p,eq = 1/(100 - p_dc,0) ~ 0.0101, the droop's m_p.
    matching:
      units:
        G2: {kind: ibr, control: matching, params: {dc_link: {kind: capacitor, k_ff: 0.0, k_dc: 100.0}}}
        G3: {kind: ibr, control: matching, params: {dc_link: {kind: capacitor, k_ff: 0.0, k_dc: 100.0}}}
    # eta 0.01 (= m_p of the model's dVOC.m, the control's default) and alpha 10 pu (the
    # control's default; the model's alpha = 0.1 V_m^2 is an SI number with no per-unit
    # counterpart, docs/models.md "dVOC")
    dvoc: {units: {G2: {kind: ibr, control: dvoc}, G3: {kind: ibr, control: dvoc}}}
    # not one of the paper's five grids: the droop that is the VSM above without its inertia
    # as such (m_p = 1/D = 0.01, power filter tau_pf = 2H/D = 0.02 s, the model's VSM.m
    # tau_f), for the check "VSM differs from droop only through its inertia"
    droop-vsmeq: {units: {G2: {kind: ibr, control: droop, params: {m_p: 0.01, tau_pf_s: 0.02}}, G3: {kind: ibr, control: droop, params: {m_p: 0.01, tau_pf_s: 0.02}}}}
  step:
    # 0.2, 0.4, 0.6, 0.9 pu on 100 MVA at node 7, at 1 s
    0.2pu: {events: [{type: load_step, bus: 7, at: 1.0, p_mw: 20.0, q_mvar: 0.0}]}
    0.4pu: {events: [{type: load_step, bus: 7, at: 1.0, p_mw: 40.0, q_mvar: 0.0}]}
    0.6pu: {events: [{type: load_step, bus: 7, at: 1.0, p_mw: 60.0, q_mvar: 0.0}]}
    0.9pu: {events: [{type: load_step, bus: 7, at: 1.0, p_mw: 90.0, q_mvar: 0.0}]}
