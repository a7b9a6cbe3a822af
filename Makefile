# One-command entry points. Each target creates .venv and installs what it needs, at the
# exact versions of requirements/lock.txt (the tools that judge the code and a known-good
# set of the runtime dependencies); `make lock` refreshes that file.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
LOCK := requirements/lock.txt
STAMP := $(VENV)/.installed
TEST_STAMP := $(VENV)/.installed-test
# The work is many small matrices (3-30 states): a threaded BLAS only adds contention on
# them (a 6x6 solve is 2x slower with two threads on this 2-core machine).
ONE_THREAD := OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1 MKL_NUM_THREADS=1
# Every install is held to the lock; the editable install is built with the locked
# setuptools (no isolated build environment, which would take the newest one).
PIP := $(BIN)/python -m pip install --quiet --constraint $(LOCK)
# Two tiers (see the README's "Tests"): the fast one is every test not marked slow, the
# exhaustive one the rest. One file per worker at a time (--dist loadfile), so that a
# module's expensive fixtures are computed once; the files in the order of collection
# (tests/conftest.py puts the longest first), not pytest-xdist's default of the files
# with the most tests first, which left the longest single tests for last.
XDIST := -n 2 --dist loadfile --no-loadscope-reorder
PYTEST := $(ONE_THREAD) MPLBACKEND=Agg $(BIN)/python -m pytest -q $(XDIST) --durations=15

.PHONY: reproduce test test-exhaustive test-all check coverage docs lock bench clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --constraint $(LOCK) pip setuptools wheel

$(STAMP): pyproject.toml $(LOCK) | $(BIN)/python
	$(PIP) --no-build-isolation -e .
	touch $@

$(TEST_STAMP): pyproject.toml $(LOCK) | $(BIN)/python
	$(PIP) --no-build-isolation -e ".[test]"
	touch $@ $(STAMP)

reproduce: $(STAMP)
	$(ONE_THREAD) $(BIN)/sea-impedance reproduce --out results/

check: $(TEST_STAMP)
	$(BIN)/ruff check src tests benchmarks examples docs
	$(BIN)/mypy src

test: check
	$(PYTEST) -m "not slow"

test-exhaustive: $(TEST_STAMP)
	$(PYTEST) -m slow

# Both tiers, each test once: what CI runs.
test-all: test test-exhaustive

# Line coverage of each tier; the fast tier must cover at least 90 % of what both cover.
coverage: $(TEST_STAMP)
	$(ONE_THREAD) $(BIN)/python tests/coverage_tiers.py $(XDIST)

# Refresh the lock to the newest versions that fit pyproject.toml: a reviewed change.
lock: | $(BIN)/python
	$(PIP) uv
	$(BIN)/uv pip compile pyproject.toml requirements/tooling.in --extra test \
	    --python-version 3.11 --universal --fork-strategy fewest --upgrade \
	    --custom-compile-command "make lock" --quiet -o $(LOCK)

# The reference site and its gallery (every example script runs) into build/docs/html;
# any Sphinx warning fails the build.
docs: $(TEST_STAMP)
	$(ONE_THREAD) MPLBACKEND=Agg $(BIN)/sphinx-build -W --keep-going -q -b html docs build/docs/html

bench: $(TEST_STAMP)
	$(ONE_THREAD) $(BIN)/python benchmarks/run_all.py

clean:
	rm -rf $(VENV) results build
