# Tayyebi et al. 2020, the DC-limit case (the model's droop_with_current_limitation.m):
# base load 2.25 pu (grid-base2.25.yaml, made by scripts/tayyebi2020_constz.py --base 2.25;
# converters at ps = base/3 = 75 MW), a 0.9 pu step at node 7, and every converter's DC
# source limited: dc_link kind capacitor (unit file: C V_dc^2/S 0.096 s, tau_dc 0.05 s),
# source current in [-1.2, 1.2] pu (the model's i_ul = 1.15 S_b/V_dc plus its DC loss
# current 0.05 S_b/V_dc; zigrid has no DC loss conductance). DC regulation as the model's:
# k_dc = eta_1/(V_dc m_p) = 100 pu; for droop, VSM and dVOC the source also feeds the AC
# power forward (the model's K_p = 1/V_dc: k_ff 1), matching control does not (k_ff 0).
# sweep-dclimit.yaml varies the control and the SM's governor time constant.
name: tayyebi2020-dclimit
grid: grid-base2.25.yaml
units:
  G1: {kind: sg}
  G2: {kind: ibr, control: droop, params: {dc_link: {kind: capacitor, i_max_pu: 1.2, i_min_pu: -1.2, k_ff: 1.0, k_dc: 100.0}}}
  G3: {kind: ibr, control: droop, params: {dc_link: {kind: capacitor, i_max_pu: 1.2, i_min_pu: -1.2, k_ff: 1.0, k_dc: 100.0}}}
events:
  - {type: load_step, bus: 7, at: 1.0, p_mw: 90.0, q_mvar: 0.0}
simulation:
  t_end: 10.0
  inverter_model: averaged
  dt: 100.0e-6
  output_rate_hz: 1000
