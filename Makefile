# Two commands do everything on a fresh machine: `make run` and `make test`.
SHELL := /bin/bash
VENV ?= .venv
PY := $(VENV)/bin/python
PIP := $(PY) -m pip
# Bottom to top (docs/architecture.md): each package imports only those before it.
PKGS := auv_vehicles auv_graph auv_plant_sim auv_reference auv_rnf_controller auv_bag auv_experiments auv_bringup
STAMP := $(VENV)/.setup-stamp
# colcon in a venv of its own (its pytest plugins stay out of the project's test run).
COLCON_VENV := $(VENV)/colcon
COLCON_STAMP := $(COLCON_VENV)/.setup-stamp
# The ROS wheels find their libraries and packages through the venv prefix.
export AMENT_PREFIX_PATH := $(abspath $(VENV))
export PATH := $(abspath $(VENV))/bin:$(PATH)
export PYTHONDONTWRITEBYTECODE := 1
RUN_ARGS ?=
# The report test renders report.html in Debian's Chromium (a system package, not a PyPI one).
CHROMIUM ?= /usr/bin/chromium
export AUV_CHROMIUM := $(CHROMIUM)
SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)

.PHONY: test-slow setup test lint browser run bench mutation clean

setup: $(STAMP)

$(COLCON_STAMP):
	test -x $(COLCON_VENV)/bin/python || python3 -m venv $(COLCON_VENV)
	$(COLCON_VENV)/bin/python -m pip install -q --disable-pip-version-check colcon-common-extensions setuptools
	touch $(COLCON_STAMP)

$(STAMP): requirements.txt $(foreach p,$(PKGS),src/$(p)/setup.py) tools/ament_prefix.py
	test -x $(PY) || python3 -m venv $(VENV)
	$(PIP) install -q --disable-pip-version-check -r requirements.txt
	$(PIP) install -q --disable-pip-version-check $(foreach p,$(PKGS),-e src/$(p))
	$(PY) tools/ament_prefix.py --prefix $(VENV) $(foreach p,$(PKGS),src/$(p))
	touch $(STAMP)

# Chromium for tests/test_report_html.py, installed with apt when it is missing (as root, else sudo).
browser:
	@test -x $(CHROMIUM) || { echo "installing chromium with apt (the report test renders report.html in it)"; \
	  $(SUDO) apt-get update -qq && $(SUDO) apt-get install -y -qq chromium; }
	@test -x $(CHROMIUM) || { echo "no Chromium at $(CHROMIUM): apt-get install -y chromium"; exit 1; }

lint: setup
	$(VENV)/bin/ruff check src tests benchmarks tools

# The DDS integration tests (marker `ros`: real nodes as processes, each file on its own
# ROS_DOMAIN_IDs, with wall-clock deadlines) two files at a time, then the ones whose checks are
# wall-clock timing (marker `solo`) one at a time; beside them, at nice 19, the unit, property and
# offline tests on every core, in the CPU the DDS tests leave idle (tools/test_stages.sh,
# docs/testing.md). Each stage prints its slowest tests: where make test's time goes.
test: setup lint browser $(COLCON_STAMP)
	tools/test_stages.sh $(PY)

# Studies kept as tests (marker `slow`: minutes each, e.g. the 6-DOF identification): not in `make test`.
test-slow: setup
	$(PY) -m pytest -q -m slow tests

run: setup
	$(VENV)/bin/auv run-paper $(RUN_ARGS)

mutation: setup
	$(PY) tools/mutation.py --docs --markdown runs/mutation/summary.md

bench: setup
	for b in benchmarks/*.py; do $(PY) $$b || exit 1; done

clean:
	rm -rf $(VENV) runs .pytest_cache .ruff_cache
