# Every target makes its own virtual environment: a fresh clone needs only `make demo` and `make test`.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
OUT ?= out
# the test suite's processes (pytest-xdist; a test file to each, so its fixtures are made once)
TEST_WORKERS ?= 2

.PHONY: demo test bench lint clean browser fem-libs cc

$(VENV)/bin/python:
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip

# Reinstall when the project metadata changes; the stamp records which extras are in.
# gmsh's wheel links a few X and GL libraries; install Debian's where they are missing.
FEM_LIBS := libglu1-mesa libxft2 libxinerama1 libxcursor1
fem-libs:
	@missing=$$(for p in $(FEM_LIBS); do dpkg -s $$p >/dev/null 2>&1 || echo $$p; done); \
	if [ -n "$$missing" ]; then \
	  if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then \
	    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $$missing; \
	  else echo "gmsh needs: $$missing (install them with your package manager)"; fi; \
	fi

# `mixervib fmu` and the native time-response loop build with the system's C compiler: Debian's gcc where
# there is none (the FMU tests skip, saying why, where it cannot be installed)
cc:
	@command -v cc >/dev/null 2>&1 || command -v gcc >/dev/null 2>&1 || \
	  { [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1 && \
	    (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq gcc libc6-dev) \
	    >/dev/null 2>&1; } || echo "no C compiler could be installed: mixervib fmu will refuse"

# `mixervib warm` compiles the nonlinear integrators' kernels into numba's cache once, so
# that no test (nor a first run) waits half a minute for them.
$(VENV)/.installed-test: pyproject.toml | $(VENV)/bin/python fem-libs cc
	$(PY) -m pip install --quiet -e ".[test]"
	$(VENV)/bin/mixervib warm
	touch $@

$(VENV)/.installed: pyproject.toml | $(VENV)/bin/python fem-libs cc
	$(PY) -m pip install --quiet -e ".[all]"
	$(VENV)/bin/mixervib warm
	touch $@

demo: $(VENV)/.installed
	MPLBACKEND=Agg $(VENV)/bin/mixervib demo --preset paper --out $(OUT)

# Headless Chromium (Debian's) for the report's browser test; the test skips, saying why,
# where it cannot be installed (no root, no registry).
browser:
	@command -v chromium >/dev/null 2>&1 || command -v chromium-browser >/dev/null 2>&1 || \
	  { [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1 && \
	    (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium) \
	    >/dev/null 2>&1; } || echo "chromium could not be installed: the browser test will be skipped"

test: $(VENV)/.installed-test browser
	$(PY) -m ruff check .
	$(VENV)/bin/lint-imports
	MPLBACKEND=Agg $(PY) -m pytest -q --durations=15 -n $(TEST_WORKERS) --dist loadfile

bench: $(VENV)/.installed-test
	MPLBACKEND=Agg $(PY) benchmarks/run.py --out $(OUT)/bench.json

lint: $(VENV)/.installed-test
	$(PY) -m ruff check .
	$(VENV)/bin/lint-imports

clean:
	rm -rf $(VENV) $(OUT) build src/*.egg-info .pytest_cache .hypothesis
