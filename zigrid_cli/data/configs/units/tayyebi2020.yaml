# Unit parameter sets of the Tayyebi et al. (2020) benchmark (grid tayyebi2020), per
# unit on the 100 MVA system base, which is also every unit's rating. Source: the
# paper's public Simulink model, https://github.com/ATayebi/GridFormingConverters
# (commit ebc1613): droop.m / VSM.m (the converters, governor, base values) and
# droop_model.slx (the SM block "Synchronous Machine pu Fundamental", its ST1A
# exciter and governor). Conversions and differences: docs/benchmarks.md.

# --- The SM (node 1). Simscape salient-pole machine, fundamental parameters on
# 100 MVA, 13.8 kV, 50 Hz: Rs = 2.85e-3, Ll = 0.114, Lmd = 1.19, Lmq = 0.36;
# field Rf' = 5.79e-4, Llfd' = 0.114; dampers Rkd' = 1.17e-2, Llkd' = 0.182,
# Rkq1' = 1.97e-2, Llkq1' = 0.384; H = 3.7 s, F = 0, 20 pole pairs.
# Standard parameters by the classical conversion (Kundur sec. 4.2; w_b = 2 pi 50):
#   Xd = Ll + Lmd = 1.304              Xq = Ll + Lmq = 0.474
#   X'd = Ll + Lmd Llfd/(Lmd + Llfd) = 0.218034
#   X''d = Ll + 1/(1/Lmd + 1/Llfd + 1/Llkd) = 0.180195
#   X''q = Ll + Lmq Llkq/(Lmq + Llkq) = 0.299806      (model)
#   T'd0 = (Lmd + Llfd)/(w_b Rf) = 7.1688 s
#   T''d0 = (Llkd + Lmd Llfd/(Lmd + Llfd))/(w_b Rkd) = 0.077818 s
#   T''q0 = (Llkq + Lmq)/(w_b Rkq) = 0.120214 s
# Not expressible exactly:
# - zigrid's GENROU needs X''d = X''q (its EMT interface is one voltage behind
#   X''); xq2_pu is set to X''d = 0.180195 instead of the model's 0.299806.
# - The machine is salient-pole (no q-axis field winding): X'q = Xq, so the q-axis
#   transient state E'd stays 0 and T'q0 has no effect (1.0 s is a placeholder).
_machine: &machine {model: genrou, h_s: 3.7, d_pu: 0.0, ra_pu: 0.00285,
                    xd_pu: 1.304, xq_pu: 0.474, xd1_pu: 0.218034, xq1_pu: 0.474,
                    xd2_pu: 0.180195, xq2_pu: 0.180195, xl_pu: 0.114,
                    td10_s: 7.1688, tq10_s: 1.0, td20_s: 0.077818, tq20_s: 0.120214}
# The model's AVR is the Simscape ST1A (static exciter): Tr = 0.02 s,
# Ka = 210, Ta = 0.001 s, Tb = Tc = 0 (no lead-lag), Kf = 0.001, Tf = 1 s,
# VR in [-6.0, 6.43], VI and VA limits +-999 (inactive), Kc = 0.038, KLR = 1,
# ILR = 2; V_ref = 1 pu. zigrid has IEEE Type 1 only, used here as ST1A's nearest
# form: K_E = 1 with no saturation and a small T_E (0.001 s, ASSUMED: a static
# exciter has no rotating stage) make Efd follow V_R, the rate feedback Kf/Tf is the
# same block. Not modelled: ST1A's limits scale with the terminal voltage and Kc
# lowers the ceiling with field current; the field-current limiter (KLR, ILR); and
# the model's Generic Power System Stabilizer (K = 2.5, washout 2 s, lead-lags
# [0.1 0.002] and [6 0.54] s, output +-0.3 pu) on the ST1A's Vstab input - zigrid
# has no PSS.
_exciter: &exciter
  model: ieeet1
  ka: 210.0
  ta_s: 0.001
  ke: 1.0
  te_s: 0.001
  kf: 0.001
  tf_s: 1.0
  tr_s: 0.02
  vr_max_pu: 6.43
  vr_min_pu: -6.0
# Governor (droop_model.slx "Subsystem2" and "LTI System3"): P_m = 1/(1 + s tau_g)
# [P_set - (1/R)(w - 1)], tau_g = 5 s (droop.m), R = 1 % (droop_percentage = 1),
# on the machine's 100 MVA. As TGOV1: T1 = tau_g; T2 = T3 (1.0 s, ASSUMED: any equal
# pair cancels the turbine lead-lag); D_t = 0; the output is power (the Simscape
# machine takes P_m). The model has no valve limit: +-10 pu never binds here.
_governor: &governor
  model: tgov1
  r_pu: 0.01
  t1_s: 5.0
  t2_s: 1.0
  t3_s: 1.0
  dt_pu: 0.0
  v_max_pu: 10.0
  v_min_pu: -10.0
  output: power

# --- The converters (nodes 2 and 3): one aggregate of n = 200 modules, 100 MVA,
# 1 kV (droop.m). Filter, per phase on the 1 kV side (droop.m): R_f = 0.001/n ohm,
# L_f = 200e-6/n H, C_f = 300e-6 n F; Z_b = (1 kV)^2/100 MVA = 0.01 ohm:
#   r = 5e-6/0.01 = 0.0005, x = w_b L_f/Z_b = 0.031416, b = w_b C_f Z_b = 0.188496.
# The control values for the controls zigrid has today:
# - droop: m_p = 2 pi 0.5 rad/s per S_b (0.5 Hz per pu) -> 0.5/50 = 0.01 pu/pu;
#   power filter w_f = 2 pi 5 rad/s -> tau_pf = 1/w_f = 0.031831 s.
# - VSM (VSM.m): D_p = 1/(m_p w_b), J = D_p tau_f, tau_f = 0.02 s. In zigrid's
#   per-unit form 2H dw/dt = P_ref - P - D w: D = D_p w_b^2/S_b = 1/m_p = 100,
#   2H = J w_b^2/S_b = D tau_f = 2 s, H = 1.0 s. A unit file holds one control
#   block (a scenario's other control starts from that control's defaults), so the
#   VSM values are the "_vsm" set below, for a scenario's params:.
# - DC side (for dc_link kind: capacitor; the default stays ideal, as zigrid's
#   controls today): C_dc = 0.008 n F at V_dc = 3 sqrt(2/3) 1 kV = 2449.5 V ->
#   C V_dc^2/S_b = 0.096 s; tau_dc = 0.05 s; source limit 1.15 S_b/V_dc (droop.m
#   i_ul = 1.15 S_b/V_dc + the DC loss current; zigrid has no DC loss conductance,
#   the model's R_dc draws 5 % of S_b at V_dc). The model's DC regulation gains
#   (k_dc = eta_1/(V_dc m_p) = 1/m_p = 100 pu in zigrid's per unit, K_p = 1/V_dc: k_ff 1,
#   K_r) are set per control in scenarios/benchmarks/tayyebi2020/ (matching: k_ff 0);
#   the DC loss conductance G_dc is left out (docs/models.md, matching control).
# - matching (matching.m): k_theta = eta_1 V_dc,n / w_b = 1 (the zigrid default, w = 1 pu at
#   the nominal DC voltage).
# - dVOC (dVOC.m): eta = m_p V_m^2 -> eta = m_p = 0.01 pu/pu in zigrid's per unit (the
#   control's default); the model's alpha = 0.1 V_m^2 (SI) has no per-unit counterpart
#   (controls/dvoc.py): zigrid's alpha = 10 (its default, Q-V slope 5 %).
# - AC current limit (droop_with_current_limitation.m): 1.2 pu of S_b/V_m, the
#   current_limit.i_max_pu below; its mode stays zigrid's default for inner: direct
#   (none, the model's base cases) unless a scenario sets one.
# - Not taken from the model: its AC-voltage PI (kp 0.001, ki 0.5; VSM.m ki 0.0021,
#   in volts) and its cascaded loops (Kp_v 0.52, Ki_v 232.2, Kp_i 0.7389,
#   Ki_i 0.00595, module-level SI) act on other structures than zigrid's c_p, c_i and
#   cascaded block; zigrid's defaults stay. The measurement filter tau_m is zigrid's
#   (the model measures P instantaneously). q_max_mvar = the 100 MVA rating
#   (ASSUMED: the model states no reactive limit; reported only).
_ibr: &ibr
  p_max_mw: 100.0
  q_max_mvar: 100.0
  filter: {r_pu: 0.0005, x_pu: 0.031416, b_pu: 0.188496}
  dc_link: {kind: ideal, c_dc_s: 0.096, tau_dc_s: 0.05, i_max_pu: 1.15, i_min_pu: -1.15}
  control: {control: droop, m_p: 0.01, tau_pf_s: 0.031831}
  current_limit: {i_max_pu: 1.2}
_vsm: {control: vsm, h_s: 1.0, d_pu: 100.0}

G1:
  rating_mva: 100.0
  source: {r_pu: 0.0, x_pu: 0.218034}   # stand-in: EMF behind X'd
  sg:
    machine: *machine
    exciter: *exciter
    governor: *governor
# kind: sg at nodes 2 and 3 is the paper's all-machine grid. The repository has no
# model of it; the machines are ASSUMED identical to the SM at node 1 (same data).
G2:
  rating_mva: 100.0
  source: {r_pu: 0.0, x_pu: 0.218034}
  ibr: *ibr
  sg:
    machine: *machine
    exciter: *exciter
    governor: *governor
G3:
  rating_mva: 100.0
  source: {r_pu: 0.0, x_pu: 0.218034}
  ibr: *ibr
  sg:
    machine: *machine
    exciter: *exciter
    governor: *governor
