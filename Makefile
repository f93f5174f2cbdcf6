# Quick start: `make demo` (set up and run the flagship scenario), `make test` (set up and run the tests).
# Each target installs only what it needs: the demo the package alone, the tests the test and plot
# extras, lint the dev extra (ruff, mypy). `.venv/.installed` is everything (test, dev, plot).
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
BASE   := $(VENV)/.installed-base
TESTS  := $(VENV)/.installed-test
DEV    := $(VENV)/.installed-dev
STAMP  := $(VENV)/.installed

.PHONY: demo test test-all lint typecheck bench clean

$(BASE): pyproject.toml
	@test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e .
	@touch $(BASE)

$(TESTS): $(BASE)
	$(BIN)/python -m pip install --quiet -e '.[test,plot]'
	@touch $(TESTS)

$(DEV): $(BASE)
	$(BIN)/python -m pip install --quiet -e '.[dev]'
	@touch $(DEV)

$(STAMP): $(TESTS) $(DEV)
	@touch $(STAMP)

demo: $(BASE)
	$(BIN)/testbed run paper/tetra-motion --out runs/demo --force
	@echo "Open the recording with: $(BIN)/testbed view runs/demo"

test: $(TESTS)
	$(BIN)/python -m pytest -n 2 -q

test-all: $(TESTS)
	$(BIN)/python -m pytest -n 2 -q --runslow

lint: $(DEV)
	$(BIN)/ruff check .
	$(BIN)/mypy

bench: $(BASE)
	$(BIN)/python -m pip install --quiet -e '.[bench]'   # RotorPy, for the peer benchmark only
	$(BIN)/python -m bench

clean:
	rm -rf $(VENV) runs .pytest_cache
