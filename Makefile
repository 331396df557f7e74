# zigrid: every target sets up its own virtual environment first, so on a fresh
# machine `make test` or `make demo` alone is enough.
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed

.PHONY: all setup test demo bench clean

all: test

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[test]'
	touch $(STAMP)

setup: $(STAMP)

test: $(STAMP)
	$(PY) -m pytest -q

# The main job: until the scenario runner exists, the 9-bus network core from its
# power flow, showing that the EMT run stays on it.
demo: $(STAMP)
	$(VENV)/bin/zigrid steady-state ieee9 --t-end 1.0 --dt 50e-6

bench: $(STAMP)
	$(PY) benchmarks/bench.py

clean:
	rm -rf $(VENV) .pytest_cache
	find . -name __pycache__ -prune -exec rm -rf {} +
