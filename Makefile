# Quick start: `make demo` (set up and run the flagship scenario), `make test` (set up and run the tests).
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: demo test test-all lint typecheck bench clean

$(STAMP): pyproject.toml
	@test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test,dev,plot]'
	@touch $(STAMP)

demo: $(STAMP)
	$(BIN)/testbed run paper/tetra-motion --out runs/demo --force
	@echo "Open the recording with: $(BIN)/testbed view runs/demo"

test: $(STAMP)
	$(BIN)/python -m pytest -n 2 -q

test-all: $(STAMP)
	$(BIN)/python -m pytest -n 2 -q --runslow

lint: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/mypy

bench: $(STAMP)
	$(BIN)/python -m pip install --quiet -e '.[bench]'   # RotorPy, for the peer benchmark only
	$(BIN)/python -m bench

clean:
	rm -rf $(VENV) runs .pytest_cache
