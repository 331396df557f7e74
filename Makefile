# zigrid: every target sets up its own virtual environment first, so on a fresh
# machine `make test` or `make demo` alone is enough.
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed

.PHONY: all setup test test-fast demo bench ci-compare report benchmark-tayyebi tuning validate clean

all: test

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --quiet --upgrade pip
	$(PY) -m pip install --quiet --quiet -e '.[test]'
	touch $(STAMP)

setup: $(STAMP)

# The whole suite, what CI runs (.ci/run): two processes, a file each at a time (its
# module fixtures shared): 6.3 min on 2 cores from an empty kernel cache (as in CI's
# fresh clone), 5.0 min with a warm one (both on cores shared with other jobs, load ~3)
test: $(STAMP)
	$(PY) -m pytest -q -n 2 --dist loadfile

# The edit-run loop: the suite less the tests marked slow (tests/conftest.py, SLOW: the
# sweeps, Dask, the ANDES comparisons, the long fault studies, the no-JIT parity). Timed
# with a warm kernel cache: 38-43 s on 2 cores. From an empty cache every kernel variant
# is compiled once (2.5-3 min of CPU): 84 s on 2 quiet cores, 4.6 min on cores shared
# with other jobs. The cache is per version of the code (zigrid_cli/_numba.py: named by
# a hash of every source file), so the first run after an edit under zigrid_cli/ is a
# cold one; after an edit of the tests only, a warm one.
test-fast: $(STAMP)
	$(PY) -m pytest -q -n 2 --dist loadfile -m "not slow"

# The main job: a paper scenario end to end (300 ms fault on line 5-7, all SG):
# results/sg3-fault300ms/ gets timeseries.parquet, metrics.json, plots/.
demo: $(STAMP)
	$(VENV)/bin/zigrid run scenarios/paper/sg3-fault300ms.yaml --out results/sg3-fault300ms; \
	  code=$$?; [ $$code -le 1 ] || exit $$code
	@echo "results in results/sg3-fault300ms/ (metrics.json, timeseries.parquet, plots/)"

# The CI regression gate: short cases of four mixes against the committed baseline,
# two-sided (examples/ci/zigrid-gate.yml runs the same two commands).
ci-compare: $(STAMP)
	$(VENV)/bin/zigrid sweep scenarios/ci/sweep.yaml --out results/ci --force --quiet
	$(VENV)/bin/zigrid compare results/ci scenarios/ci/baseline.parquet

report: $(STAMP)
	$(VENV)/bin/zigrid sweep scenarios/paper/matrix.yaml --out results/matrix --workers 2 --quiet
	$(PY) scripts/paper_report.py results/matrix

# docs/benchmarks.md, "Tayyebi et al. 2020: findings": the benchmark's sweep, its DC-limit
# case and the time-step check, then the page section and its figures
benchmark-tayyebi: $(STAMP)
	$(VENV)/bin/zigrid sweep scenarios/benchmarks/tayyebi2020/sweep.yaml --out results/tayyebi2020 --workers 2 --quiet; \
	  code=$$?; [ $$code -le 1 ] || exit $$code
	$(VENV)/bin/zigrid sweep scenarios/benchmarks/tayyebi2020/sweep-dclimit.yaml --out results/tayyebi2020-dclimit --workers 2 --quiet; \
	  code=$$?; [ $$code -le 1 ] || exit $$code
	$(VENV)/bin/zigrid sweep scenarios/benchmarks/tayyebi2020/sweep-halfstep.yaml --out results/tayyebi2020-halfstep --workers 2 --quiet
	$(PY) scripts/tayyebi2020_report.py results/tayyebi2020

tuning: $(STAMP)
	$(PY) scripts/vsg_tuning.py

# docs/validation.md: zigrid against pandapower, ANDES, closed forms and phasor calculations;
# the page states the commit (+dirty) and code hash it is made from: run it on a committed
# tree. 41 s from an empty kernel cache, 7 s warm; needs only the test install (pandapower
# and ANDES made the stored references in tests/*/reference/, and are not run)
validate: $(STAMP)
	$(PY) scripts/validation_report.py

bench: $(STAMP)
	$(PY) benchmarks/bench.py
	$(PY) benchmarks/grid_scaling.py
	$(PY) benchmarks/small_signal.py
	$(PY) benchmarks/substep.py

clean:
	rm -rf $(VENV) .pytest_cache
	find . -name __pycache__ -prune -exec rm -rf {} +
