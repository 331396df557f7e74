# IEEE 14-bus system as shipped with ANDES 2.0.0 (andes/cases/ieee14/): the power
# flow ieee14.raw (PSS/E v32, J. Conto) and the dynamic data ieee14.dyr (H. Cui for
# ANDES), read by zigrid's PSS/E reader. Sources, conversions and the substitutions
# below: docs/grids.md and README.md in this folder.
name: ieee14
psse:
  raw: ieee14.raw
  dyr: ieee14.dyr
  # models zigrid does not have, replaced as docs/grids.md states (the stabilisers
  # are dropped: their output is zero in steady state)
  dyr_substitute: {ESST3A: ieeet1, EXST1: ieeet1, IEEEG1: tgov1, ST2CUT: none, IEEEST: none}
