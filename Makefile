# Two set-up commands: `make demo` (the main job) and `make test` (the whole CPU test suite).
# Each creates .venv if missing and installs gpucav into it (editable, with the test extra).
PYTHON ?= python3
VENV   ?= .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.gpucav-installed
DEMO_CASE ?= cleaning_demo
PYTEST_ARGS ?=

.PHONY: demo test test-all bench clean-runs

$(STAMP): pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -e '.[test]'
	touch $(STAMP)

demo: $(STAMP)
	$(VENV)/bin/gpucav run $(DEMO_CASE) --out runs/demo

test: $(STAMP)
	$(PY) -m pytest -q -m "not slow and not gpu" $(PYTEST_ARGS)

test-all: $(STAMP)
	$(PY) -m pytest -q $(PYTEST_ARGS)

bench: $(STAMP)
	$(VENV)/bin/gpucav bench fluid

clean-runs:
	rm -rf runs
