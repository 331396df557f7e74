# Unit parameter sets of the IEEE 9-bus system, per unit on the 100 MVA system base.
# source: the stand-in for a unit until the machine models land: an ideal
#   three-phase EMF behind the machine's transient reactance X'd (the classical
#   model's internal impedance), Sauer & Pai 1998 table 7.3.
G1:
  source: {r_pu: 0.0, x_pu: 0.0608}
G2:
  source: {r_pu: 0.0, x_pu: 0.1198}
G3:
  source: {r_pu: 0.0, x_pu: 0.1813}
