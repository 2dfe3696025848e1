# Two commands do everything on a fresh machine: `make run` and `make test`.
# Each bootstraps the local venv (.venv) when it is missing or out of date.
PYTHON ?= python3.11
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: run rig test lint bench venv clean

$(STAMP): pyproject.toml
	@command -v $(PYTHON) >/dev/null 2>&1 || { echo "error: $(PYTHON) not found (Python 3.11 or 3.12 is required: make PYTHON=python3.12 ... for 3.12)"; exit 1; }
	@test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[dev]'
	@touch $(STAMP)

venv: $(STAMP)

# The default scenario: the thesis's mu-transition on the Haldex layout with the haldex ECU
# strategy, plant + ECU + recorder in lockstep over ROS 2, recorded to bags/.
run: $(STAMP)
	$(BIN)/awd run mu_transition --layout haldex --ecu haldex --baseline fwd

# The differential test rig on the thesis's layouts, beside the thesis's figures.
rig: $(STAMP)
	$(BIN)/awd rig --thesis

# ruff, the layer contract (pyproject.toml [tool.importlinter]), then the tests (they include
# the golden KPI check, tests/test_check.py), then the golden check again for CI systems: its
# JUnit report in build/junit-golden.xml (about 7 s)
test: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/lint-imports --no-cache
	$(BIN)/python -m pytest -q
	$(BIN)/awd check config/golden/strategies.yaml --junit build/junit-golden.xml

lint: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/lint-imports --no-cache

bench: $(STAMP)
	$(BIN)/python -m pip install --quiet -e '.[bench]'
	$(BIN)/python bench/bench_driveline.py
	$(BIN)/python bench/bench_vehicle.py
	$(BIN)/python bench/bench_closed_loop.py
	$(BIN)/python bench/bench_analysis.py
	$(BIN)/python bench/bench_sweep.py

clean:
	rm -rf $(VENV) .pytest_cache .ruff_cache
