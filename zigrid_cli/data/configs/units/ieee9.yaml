# Unit parameter sets of the IEEE 9-bus system, per unit on the 100 MVA system base
# unless a field says otherwise. Sources:
# - machines: Sauer & Pai 1998, table 7.3 (two-axis data: H, Xd, X'd, Xq, X'q, Xl,
#   T'd0, T'q0). The subtransient data of the sixth-order model are typical values,
#   NOT published ones: X''d = X''q = Xl + 0.6 (X'd - Xl),
#   T''d0 = 0.03 s, T''q0 = 0.05 s; R_a = 0, D = 0.
# - exciters: IEEE Type 1, Sauer & Pai's data, with T_R = 0.02 s and the
#   saturation S_E = 0.0039 exp(1.555 Efd).
# - governors: TGOV1, per unit on the machine rating (247.5, 192, 128 MVA).
# - inverters (ibr): capacities from the paper's Table III (unit 1 150 MW / 200
#   Mvar, unit 2 250 / 300, unit 3 100 / 200); the active capacity is the unit's
#   rating for its per-unit data. Filter and control data are typical values
#   (not from the paper); see zigrid_cli/inverters.
# source: the stand-in for a unit when no machine model is asked for: an ideal
#   three-phase EMF behind X'd (the classical model's internal impedance).
_exciter: &exciter
  model: ieeet1
  ka: 20.0
  ta_s: 0.2
  ke: 1.0
  te_s: 0.314
  kf: 0.063
  tf_s: 0.35
  tr_s: 0.02
  vr_max_pu: 5.0
  vr_min_pu: -5.0
  saturation: {a: 0.0039, b: 1.555}
_governor: &governor
  model: tgov1
  r_pu: 0.05
  t1_s: 0.49
  t2_s: 2.1
  t3_s: 7.0
  dt_pu: 0.0
  v_max_pu: 1.2
  v_min_pu: 0.0

G1:
  ibr: {p_max_mw: 150.0, q_max_mvar: 200.0}
  rating_mva: 247.5
  source: {r_pu: 0.0, x_pu: 0.0608}
  sg:
    machine: {model: genrou, h_s: 23.64, d_pu: 0.0, ra_pu: 0.0, xd_pu: 0.1460, xq_pu: 0.0969,
              xd1_pu: 0.0608, xq1_pu: 0.0969, xd2_pu: 0.04992, xq2_pu: 0.04992, xl_pu: 0.0336,
              td10_s: 8.96, tq10_s: 0.310, td20_s: 0.03, tq20_s: 0.05}
    exciter: *exciter
    governor: *governor
G2:
  ibr: {p_max_mw: 250.0, q_max_mvar: 300.0}
  rating_mva: 192.0
  source: {r_pu: 0.0, x_pu: 0.1198}
  sg:
    machine: {model: genrou, h_s: 6.40, d_pu: 0.0, ra_pu: 0.0, xd_pu: 0.8958, xq_pu: 0.8645,
              xd1_pu: 0.1198, xq1_pu: 0.1969, xd2_pu: 0.09272, xq2_pu: 0.09272, xl_pu: 0.0521,
              td10_s: 6.00, tq10_s: 0.535, td20_s: 0.03, tq20_s: 0.05}
    exciter: *exciter
    governor: *governor
G3:
  ibr: {p_max_mw: 100.0, q_max_mvar: 200.0}
  rating_mva: 128.0
  source: {r_pu: 0.0, x_pu: 0.1813}
  sg:
    machine: {model: genrou, h_s: 3.01, d_pu: 0.0, ra_pu: 0.0, xd_pu: 1.3125, xq_pu: 1.2578,
              xd1_pu: 0.1813, xq1_pu: 0.2500, xd2_pu: 0.13846, xq2_pu: 0.13846, xl_pu: 0.0742,
              td10_s: 5.89, tq10_s: 0.600, td20_s: 0.03, tq20_s: 0.05}
    exciter: *exciter
    governor: *governor
