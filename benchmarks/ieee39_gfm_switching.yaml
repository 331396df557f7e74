# IEEE 39-bus (built-in grid `ieee39`, ANDES 2.0.0's RAW) with all 10 synchronous
# generating units G30..G39 replaced by grid-forming inverters (the paper's dynamic VSG,
# inner control 'direct'), SWITCHING converter model (two-level PWM, 5 kHz carrier,
# control sampled at the default 'auto'), no events: a steady-state benchmark case.
# The RAW's 4 renewable plants (G2, G10, G20, G25) stay the shipped placeholder
# classical machines (not among the 10 generating units).
# configs/units/ieee39.yaml has no `ibr` sets: each unit gets one here.
# p_max_mw (= the inverter rating S_r) = q_max_mvar = the machine's MBASE, which is what
# zigrid's default_ibr would pick (max(MBASE, 1.25 P_dispatch) = MBASE for every unit),
# written out so the case does not depend on that rule; EXCEPT G31: its power-flow
# output is 572.9 MW + j847.2 Mvar (|S| = 1023 MVA) > its 836 MVA, which made the run
# warn (Q over rating, current 1.14 pu with no current limit): 1280 = 1.25 |S|.
# G39 (the RAW's slack, 41.4 MW + j289 Mvar of 1199 MVA) needs no change as an
# inverter (the machine's governor v_min issue does not apply); note it runs 3.5 %
# above its p_min_mw = 0.
# single-rate switching model: dt <= 1 / (20 f_sw) = 10 us.
name: ieee39-gfm-switching
grid: ieee39
units:
  G30: {kind: ibr, control: dynamic_vsg, params: {p_max_mw: 1040.0, q_max_mvar: 1040.0, inner: direct}}
  G31: {kind: ibr, control: dynamic_vsg, params: {p_max_mw: 1280.0, q_max_mvar: 1280.0, inner: direct}}
  G32: {kind: ibr, control: dynamic_vsg, params: {p_max_mw: 843.7, q_max_mvar: 843.7, inner: direct}}
  G33: {kind: ibr, control: dynamic_vsg, params: {p_max_mw: 1174.8, q_max_mvar: 1174.8, inner: direct}}
  G34: {kind: ibr, control: dynamic_vsg, params: {p_max_mw: 1080.2, q_max_mvar: 1080.2, inner: direct}}
  G35: {kind: ibr, control: dynamic_vsg, params: {p_max_mw: 1085.7, q_max_mvar: 1085.7, inner: direct}}
  G36: {kind: ibr, control: dynamic_vsg, params: {p_max_mw: 1025.2, q_max_mvar: 1025.2, inner: direct}}
  G37: {kind: ibr, control: dynamic_vsg, params: {p_max_mw: 970.2, q_max_mvar: 970.2, inner: direct}}
  G38: {kind: ibr, control: dynamic_vsg, params: {p_max_mw: 1684.1, q_max_mvar: 1684.1, inner: direct}}
  G39: {kind: ibr, control: dynamic_vsg, params: {p_max_mw: 1199.0, q_max_mvar: 1199.0, inner: direct}}
events: []
simulation: {t_end: 0.2, dt: 1.0e-05, output_rate_hz: 1000, inverter_model: switching}
