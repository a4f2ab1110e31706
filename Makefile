# The two README commands: `make demo` and `make test`.  Both set up a fresh
# Debian 12 machine (as root) on the first run and are fast afterwards.
#
# One CMake tree serves everything: the editable install builds the module
# trainbridge._core in scikit-build-core's tree (build/<wheel tag>, named in
# build/core-tree); `make test` builds the GoogleTest programs in that same tree
# and runs ctest there, `make bench` adds the benchmark programs.  The core
# library is compiled once.  The build prints ninja's progress, [done/total].
SHELL := /bin/bash
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
APT_PACKAGES := build-essential cmake ninja-build pkg-config python3-venv python3-dev libeigen3-dev libsuitesparse-dev \
	libopenblas-dev libspectra-dev libgtest-dev libbenchmark-dev udunits-bin netcdf-bin \
	chromium chromium-driver poppler-utils
# Written by CMakeLists.txt at configure time: the directory of the one build tree.
CORE_TREE_FILE := build/core-tree
# Safe threading for CHOLMOD/OpenMP/OpenBLAS on small machines (docs/threading in README).
export OPENBLAS_NUM_THREADS ?= 1
export OMP_THREAD_LIMIT ?= $(shell nproc)

# What the build tree holds besides the module: the tests for the test targets,
# the benchmarks for `make bench` only.
# A tree that has the tests keeps them (they are up to date; dropping them would reconfigure).
BUILD_TESTS ?= $(if $(shell grep -s 'TRAINBRIDGE_BUILD_TESTS:BOOL=ON' "$$(cat $(CORE_TREE_FILE) 2>/dev/null)/CMakeCache.txt"),ON,OFF)
BUILD_BENCH ?= OFF
# The developer build: warnings in trainbridge's own code are errors (cmake/TrainbridgeWarnings.cmake).
# Every build of this Makefile is one, so the one tree is configured once with it and the core is
# compiled once; `make WERROR=OFF ...` for a compiler newer than Debian 12's that warns of more.
WERROR ?= ON
test test-cpp test-python: BUILD_TESTS := ON
bench: BUILD_TESTS := ON
bench: BUILD_BENCH := ON

.PHONY: demo test test-cpp test-python test-quick lint setup system-packages venv deps install bench stubs clean

DEMO_SCENARIO := examples/scenarios/box_girder_ice3.toml

demo: install
	mkdir -p build/demo
	$(VENV)/bin/trainbridge info $(DEMO_SCENARIO)
	$(VENV)/bin/trainbridge run $(DEMO_SCENARIO) --speed 300 -o build/demo/box_girder_ice3_300kmh.nc --check
	$(VENV)/bin/trainbridge plot build/demo/box_girder_ice3_300kmh.nc -o build/demo/figures
	@echo "The command is $(VENV)/bin/trainbridge (or 'source $(VENV)/bin/activate', then trainbridge)."

test: lint test-cpp test-python

setup: install

system-packages:
	@missing=""; for p in $(APT_PACKAGES); do \
	  dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "install ok installed" || missing="$$missing $$p"; \
	done; \
	if [ -n "$$missing" ]; then \
	  echo "installing Debian packages:$$missing"; \
	  apt-get update -q && DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends $$missing; \
	fi

$(VENV)/.created: | system-packages
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --upgrade "pip>=23.1" "scikit-build-core>=1.0" "pybind11>=3.0" numpy scipy
	touch $@

venv: system-packages $(VENV)/.created

# The Python dependencies (and the test extra) once, again only when pyproject.toml changes (pip
# lists what it collects and installs: minutes on a fresh machine);
# the editable install below then builds the core without resolving them again.
$(VENV)/.deps: pyproject.toml | venv
	@echo "installing the Python dependencies of pyproject.toml (with the [test] extra)"
	$(PY) -c 'import tomllib; p = tomllib.load(open("pyproject.toml", "rb"))["project"]; \
	  print("\n".join(p["dependencies"] + p["optional-dependencies"]["test"]))' > $(VENV)/requirements.txt
	$(PY) -m pip install -r $(VENV)/requirements.txt
	touch $@

deps: $(VENV)/.deps

# pip -v shows the build as it goes (CMake's configure, then ninja's [done/total] lines);
# the first build of the core takes minutes, a rebuild after a change seconds.
install: deps
	@echo "building the C++ core and installing trainbridge in editable mode (tests $(BUILD_TESTS), benchmarks $(BUILD_BENCH), warnings as errors $(WERROR))"
	$(PY) -m pip install -v --no-deps --no-build-isolation -e . \
	  --config-settings=cmake.define.TRAINBRIDGE_BUILD_TESTS=$(BUILD_TESTS) \
	  --config-settings=cmake.define.TRAINBRIDGE_BUILD_BENCH=$(BUILD_BENCH) \
	  --config-settings=cmake.define.TRAINBRIDGE_WERROR=$(WERROR) \
	  2>&1 | grep --line-buffered -vE '^(Looking in |  Checking if build backend|  changing mode of )' ; \
	  exit $${PIPESTATUS[0]}

test-cpp: install
	ctest --test-dir "$$(cat $(CORE_TREE_FILE))" --output-on-failure

test-python: install
	$(PY) -m pytest

# The Python tests without those marked slow (README, "Tests")
test-quick: install
	$(PY) -m pytest -m "not slow"

# Style and types (configured in pyproject.toml): ruff over the Python trees, mypy on the typed
# public modules that [tool.mypy] lists.
lint: deps
	$(VENV)/bin/ruff check python tests examples bench docs
	$(VENV)/bin/mypy

bench: install
	TRAINBRIDGE_BENCH_DIR="$$(cat $(CORE_TREE_FILE))/bench/cpp" $(PY) bench/run_benchmarks.py

# Type stubs of the compiled core (python/trainbridge/_core/*.pyi) from the freshly built module;
# run after changing cpp/bindings and commit them (tests/test_stubs.py compares).
stubs: install
	rm -f python/trainbridge/_core/*.pyi
	$(PY) -m pybind11_stubgen --exit-code trainbridge._core -o python

clean:
	rm -rf build $(VENV)
