# windftc: every target bootstraps .venv from nothing (Python 3.11, pip, venv, make).
PYTHON ?= python3.11
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.windftc-installed
PKGS   := windftc_interfaces windftc_plant windftc_faults windftc_control
# Our own DDS domain, loopback only: two runs on one machine never hear each other.
export RMW_IMPLEMENTATION ?= rmw_fastrtps_cpp
export ROS_AUTOMATIC_DISCOVERY_RANGE ?= LOCALHOST
export MPLBACKEND ?= Agg

.PHONY: demo test bench docs clean distclean browser

$(STAMP): requirements.txt constraints.txt pyproject.toml $(foreach p,$(PKGS),$(p)/setup.py)
	@command -v $(PYTHON) >/dev/null || { echo "need $(PYTHON) on PATH"; exit 1; }
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade "pip>=23" "setuptools>=68,<80" wheel
	$(PY) -m pip install --quiet -r requirements.txt -c constraints.txt
	$(PY) -m pip install --quiet --no-deps --no-build-isolation --config-settings editable_mode=compat $(foreach p,$(PKGS),-e ./$(p)) -e .
	$(PY) -c "import rclpy, windftc, windftc_plant, windftc_faults, windftc_control"
	touch $(STAMP)

venv: $(STAMP)

## main job: the thesis chapter-4 fault scenario through the node graph, recorded, reported
demo: $(STAMP)
	$(VENV)/bin/windftc run thesis_ch4 --report

## headless Chromium for the report's browser test (Debian's package; root installs it)
browser:
	@if command -v chromium >/dev/null || command -v chromium-browser >/dev/null; then :; \
	elif command -v apt-get >/dev/null && [ "$$(id -u)" = 0 ]; then \
	  echo "installing Debian's chromium for the browser test"; \
	  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null; \
	else echo "note: no chromium and no root apt-get: the browser test will be skipped"; fi

## the test suite (what .ci/run calls)
test: $(STAMP) browser
	$(VENV)/bin/lint-imports --no-cache
	ROS_DOMAIN_ID=$${ROS_DOMAIN_ID:-$$(( $$$$ % 80 + 20 ))} $(PY) -P -m pytest -q --durations=15 tests

## real-time factors and recorder throughput (prints numbers, asserts nothing)
bench: $(STAMP)
	ROS_DOMAIN_ID=$${ROS_DOMAIN_ID:-$$(( $$$$ % 80 + 20 ))} $(VENV)/bin/windftc bench

## regenerate docs/interfaces.md from the contract
docs: $(STAMP)
	$(PY) -m windftc.docgen > docs/interfaces.md

clean:
	rm -rf build install log .pytest_cache reports

distclean: clean
	rm -rf $(VENV)
