# The WECC 179-bus case for benchmarks/grid_scaling.py: ANDES 2.0.0's wecc/wecc.raw and
# wecc_full.dyr (copies in tests/grid/reference/andes_cases/, every model native)
name: wecc
psse:
  raw: ../tests/grid/reference/andes_cases/wecc.raw
  dyr: ../tests/grid/reference/andes_cases/wecc_full.dyr
