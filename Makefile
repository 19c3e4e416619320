# Set-up is part of every target: a fresh clone needs only `make demo` or `make test`.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed-stamp
# The design's top-level folders, installed as hzdwalk.<folder> (pyproject.toml).
PACKAGES := biped robot hzd optim viz urdf

.PHONY: demo test lint bench clean browser

$(STAMP): pyproject.toml
	@echo "make: creating the Python environment $(VENV) (once per clone) ..."
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	@echo "make: installing hzdwalk and its dependencies into $(VENV) (about a minute) ..."
	$(BIN)/python -m pip install --quiet -e '.[viz,dist,dev]'
	touch $(STAMP)
	@echo "make: environment ready"

demo: $(STAMP)
	@echo "make: running the demo (biped demo): the bundled robot, 20 gaits, figures ..."
	$(BIN)/biped demo

# The browser test renders the playback HTML in Debian's chromium: install it when absent.
browser:
	@command -v chromium >/dev/null 2>&1 || { apt-get update -qq && \
		DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null; } || \
		echo "warning: could not install chromium (needs root); the browser test is skipped"

# Two test processes (pytest-xdist): most tests use one core, the long ones their own two
# workers; see docs/results.md, Performance.
test: $(STAMP) browser
	$(BIN)/python -m pytest -q -n 2 --dist worksteal

lint: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .
	rm -rf build/typecheck && mkdir -p build/typecheck/hzdwalk
	for p in $(PACKAGES); do ln -s ../../../$$p build/typecheck/hzdwalk/$$p; done
	$(BIN)/mypy $(foreach p,$(PACKAGES),-p hzdwalk.$(p))
	$(BIN)/mypy examples

bench: $(STAMP)
	$(BIN)/python benchmarks/bench_evaluation.py
	$(BIN)/python benchmarks/bench_optimization.py --pattern-search

clean:
	rm -rf $(VENV) build *.egg-info .pytest_cache .mypy_cache .ruff_cache
