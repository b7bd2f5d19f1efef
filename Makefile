# fracnet — build, test and run targets.
#
#   make install   venv + pinned packages + the fracnet package with its LAMMPS plugin
#                  (editable, built by scikit-build-core in build/; `pip install .` makes a wheel)
#   make demo      small two-flaw injection case (case A scaled), figures in demo_out/
#   make test      C++ kernel tests and the Python/LAMMPS test suite
#   make validate  virtual laboratory, report in docs/validation.md (QUICK=1: minutes)
#   make validate-hydraulics  hydraulic-fracture validation of the fluid model (Sneddon,
#                  toughness, breakdown, KGD, viscous case, coupling): docs/hydraulics.md
#   make cases     the cases A, B, C x specimens 0-2 x 3 seeds, $(NP) runs at a time + summary
#                  (out/cases/summary.md; resumes) + the ensemble report (fracnet case report:
#                  docs/cases.md, docs/img/cases); QUICK=1: specimen 0, 0.02 s (out/cases-quick/)
#   make bench     performance tables and bench/results.json (about 10 min; FULL=1: case A
#                  to the end instead, BENCH_ARGS="--only fluid_cost --reps 5" and so on)
#   make fuzz      seeded fuzz suite over every input (docs/fuzz.md; SEED=n, report in
#                  fuzz_out/report.json); its fast subset runs in make test
#   make lint      ruff (check, format --check), clang-format --dry-run on the C++, mypy
#   make format    applies ruff format and clang-format (what lint checks)
#
# Every target installs what it needs; re-running is cheap (stamps, incremental cmake).

SHELL   := /bin/bash
PYTHON  ?= python3
VENV    ?= .venv
BIN     := $(abspath $(VENV))/bin
PY      := $(BIN)/python
BUILD   ?= build
NP      ?= 2
JOBS    ?= 2

# `lmp`, `mpirun` and `fracnet` of the venv come first for every recipe.
export PATH := $(BIN):$(PATH)

PLUGIN  := python/fracnet/_plugin/fracnetplugin.so
CPP_FILES := $(wildcard src_fix/*.cpp src_fix/*.h tests/cpp/*.cpp tests/cpp/*.h)
CPP_SRC := $(CPP_FILES) src_fix/CMakeLists.txt tests/cpp/CMakeLists.txt
PY_LINT := python tests postprocess

.PHONY: install plugin demo test test-cpp test-py lint format bench validate validate-hydraulics cases fuzz clean

install: $(VENV)/.deps-stamp $(PLUGIN)

$(PY):
	$(PYTHON) -m venv $(VENV)

$(VENV)/.deps-stamp: requirements.txt | $(PY)
	$(PY) -m pip install -q -r requirements.txt
	touch $@

$(VENV)/.dev-stamp: requirements-dev.txt $(VENV)/.deps-stamp
	$(PY) -m pip install -q -r requirements-dev.txt
	touch $@

# The plugin and the package in one step: an editable install through the package's build
# backend (scikit-build-core, pyproject.toml), which runs src_fix/CMakeLists.txt in $(BUILD)
# -- the same tree every time, so a rebuild compiles only what changed -- and registers the
# `lammps.plugins` entry point and the `fracnet` command.  `pip install .` builds the same
# plugin into a wheel.  Unix Makefiles: the generator $(BUILD) has always had.
$(PLUGIN): pyproject.toml $(CPP_SRC) $(VENV)/.deps-stamp
	CMAKE_GENERATOR="Unix Makefiles" CMAKE_BUILD_PARALLEL_LEVEL=$(JOBS) \
	  $(PY) -m pip install -q --no-deps --no-build-isolation -C build-dir=$(BUILD) -e .
	@touch $(PLUGIN)

plugin: $(PLUGIN)

test: test-cpp test-py

test-cpp: install
	ctest --test-dir $(BUILD) --output-on-failure --no-tests=error

test-py: install
	$(PY) -m pytest -q tests

# Style and types; every step runs (a failure is reported at the end), so one run shows all.
# The C++ style is .clang-format (LAMMPS's settings), the mypy level [tool.mypy] in
# pyproject.toml.
lint: install $(VENV)/.dev-stamp
	@rc=0; \
	$(BIN)/ruff check $(PY_LINT) || rc=1; \
	$(BIN)/ruff format --check $(PY_LINT) || rc=1; \
	$(BIN)/clang-format --dry-run --Werror $(CPP_FILES) || rc=1; \
	$(BIN)/mypy || rc=1; \
	exit $$rc

format: $(VENV)/.dev-stamp
	$(BIN)/ruff format $(PY_LINT)
	$(BIN)/clang-format -i $(CPP_FILES)

demo: install
	$(PY) -m fracnet.cli demo --out demo_out

SEED ?= 0
fuzz: install
	nice -n 10 $(PY) tests/fuzz/run_fuzz.py --seed $(SEED) --report fuzz_out/report.json

bench: install
	$(PY) -m fracnet.bench $(if $(FULL),--full) $(BENCH_ARGS)

# The virtual laboratory on specimen ensembles, time-step and quasi-static checks and
# permeability; writes docs/validation.md and docs/img/validation/ (docs/lab.md).
# QUICK=1: small specimens, few seeds, fast rates (minutes).  $(NP) runs at a time, one MPI
# rank each; VALIDATE_ARGS="--skip elastic" or "--only lab" and so on for a subset,
# VALIDATE_ARGS="--report-only" re-renders the report from validate_out/ (runs nothing);
# RESUME=1 goes on after an interruption (runs recorded in validate_out/ are reused).
validate: install
	$(PY) -m fracnet.lab.validate $(if $(filter 1 yes true,$(QUICK)),--quick) $(if $(filter 1 yes true,$(RESUME)),--resume) --np 1 --jobs $(NP) $(VALIDATE_ARGS) --out validate_out

# The hydraulic-fracture campaign (docs/hydraulics.md); finished runs in the work directory
# are reused, so an interrupted campaign resumes.  QUICK=1: 10 x 10 cm specimens.
validate-hydraulics: install
	$(PY) -m fracnet.hydrofrac $(if $(filter 1 yes true,$(QUICK)),--quick --out validate_out/hydraulics-quick --docs validate_out/hydraulics-quick/docs,--out validate_out/hydraulics) --np $(NP)

CASES_FLAGS := $(if $(filter 1 yes true,$(QUICK)),--quick)

cases: install
	$(PY) -m fracnet.cli case run A B C --np 1 --jobs $(NP) $(CASES_FLAGS) $(CASES_ARGS)

clean:
	rm -rf $(BUILD) python/fracnet/_plugin demo_out validate_out fuzz_out .pytest_cache
