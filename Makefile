# `make test` and `make demo` are all the set-up a fresh machine needs.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: test demo lint typecheck bench results clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

$(STAMP): $(BIN)/python pyproject.toml
	$(BIN)/python -m pip install --quiet -e ".[test,mujoco,ray]"
	touch $(STAMP)

lint: $(STAMP)
	$(BIN)/ruff check src tests

typecheck: $(STAMP)
	$(BIN)/mypy

test: $(STAMP) lint typecheck
	MUJOCO_GL=egl $(BIN)/python -m pytest -n 2

demo: $(STAMP)
	MUJOCO_GL=egl $(BIN)/freegait demo --out out/demo

bench: $(STAMP)
	MUJOCO_GL=egl $(BIN)/freegait bench --json out/bench.json

results: $(STAMP)
	MUJOCO_GL=egl $(BIN)/freegait results --out docs/results.md

clean:
	rm -rf $(VENV) out .pytest_cache
