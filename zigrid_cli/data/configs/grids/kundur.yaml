# Kundur's two-area system (modified, as distributed with ANDES 2.0.0,
# andes/cases/kundur/): kundur.raw (PSS/E v32) and kundur_full.dyr (here kundur.dyr),
# read by zigrid's PSS/E reader. Sources and conversions: docs/grids.md and
# README.md in this folder.
name: kundur
psse:
  raw: kundur.raw
  dyr: kundur.dyr
  # every record is native (GENROU, EXDC2, TGOV1): no dyr_substitute
