# rot_convert: one entry point for a fresh machine.
#   make run    create the venv, build with colcon, start converter + demo_source + monitor
#   make test   create the venv, build with colcon, run every test and linter
#   make test-fast   the ROS-free tests only (no DDS, no node process), on every core
#   make test-long   the long variants (soak, sweeps) that CI does not run
#   make bench  the core benchmark against scipy; make bench-node the node benchmark
#   make bench-bag  rot-convert bag against a rosbags copy (BAG_N messages, default 10^6)
SHELL := /bin/bash
PYTHON ?= python3
VENV ?= .venv
VPY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
# Every DDS participant we start stays on loopback; each run picks its own domain.
export ROS_AUTOMATIC_DISCOVERY_RANGE := LOCALHOST
RUN_DOMAIN ?= $(shell echo $$(( $$$$ % 90 + 5 )))
PYTEST_ARGS ?=

.PHONY: venv build run test test-fast test-long lint bench bench-node bench-bag clean

venv: $(STAMP)

$(STAMP): requirements.txt requirements-dev.txt
	$(PYTHON) -m venv $(VENV)
	$(VPY) -m pip install --quiet --upgrade pip
	$(VPY) -m pip install --quiet -r requirements-dev.txt
	touch $(VENV)/COLCON_IGNORE $@

build: $(STAMP)
	mkdir -p log
	source $(VENV)/bin/activate && colcon --log-base log build --base-paths . \
	  --build-base build --install-base install --event-handlers console_cohesion- \
	  > log/colcon-build.txt 2>&1 || { cat log/colcon-build.txt; exit 1; }

run: build
	ROS_DOMAIN_ID=$(RUN_DOMAIN) $(VPY) -m rot_convert.demo.run

test: build
	$(VPY) -m pytest $(PYTEST_ARGS)

# The loop to run after every change: what needs neither DDS nor the linters, on every core.
test-fast: build
	$(VPY) -m pytest -n auto -m "not long and not ros and not linter" $(PYTEST_ARGS)

# The long variants: 10^5-rotation sweeps, 10-minute soak, extended fuzzing.
test-long: build
	$(VPY) -m pytest -m long --timeout 3600 $(PYTEST_ARGS)

lint: $(STAMP)
	$(VPY) -m pytest test/test_lint.py

bench: build
	env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE $(VPY) bench/bench_core.py

bench-node: build
	$(VPY) bench/bench_node.py

BAG_N ?= 1000000
bench-bag: venv
	$(VPY) bench/bench_bag.py $(BAG_N)

clean:
	rm -rf build install log $(VENV)
