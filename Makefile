# `make test` and `make demo` are all the set-up a fresh machine needs.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: test demo lint typecheck bench results clean system-packages

#: Debian packages some tests use (the web view in a real browser, the viewer under Xvfb).
SYSTEM_PACKAGES := chromium xvfb

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

$(STAMP): $(BIN)/python pyproject.toml
	$(BIN)/python -m pip install --quiet -e ".[test,mujoco,ray,gym]"
	touch $(STAMP)

lint: $(STAMP)
	$(BIN)/ruff check src tests

# Installs SYSTEM_PACKAGES with apt-get once (as root); elsewhere says which tests will skip.
system-packages:
	@if command -v chromium >/dev/null 2>&1 && command -v Xvfb >/dev/null 2>&1; then :; \
	elif ! command -v apt-get >/dev/null 2>&1; then \
	  echo "make: no apt-get here: the browser and Xvfb tests will be skipped (they need: $(SYSTEM_PACKAGES))"; \
	elif [ "$$(id -u)" != 0 ]; then \
	  echo "make: not root: the browser and Xvfb tests will be skipped unless $(SYSTEM_PACKAGES) are installed"; \
	else \
	  echo "make: installing $(SYSTEM_PACKAGES) with apt-get"; \
	  (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $(SYSTEM_PACKAGES)) >/dev/null 2>&1 \
	    || echo "make: apt-get install $(SYSTEM_PACKAGES) failed: the browser and Xvfb tests will be skipped"; \
	fi

typecheck: $(STAMP)
	$(BIN)/mypy

test: $(STAMP) lint typecheck system-packages
	MUJOCO_GL=egl $(BIN)/python -m pytest -n 2

demo: $(STAMP)
	MUJOCO_GL=egl $(BIN)/freegait demo --out out/demo

bench: $(STAMP)
	MUJOCO_GL=egl $(BIN)/freegait bench --json out/bench.json

results: $(STAMP)
	MUJOCO_GL=egl $(BIN)/freegait results --out docs/results.md

clean:
	rm -rf $(VENV) out .pytest_cache
