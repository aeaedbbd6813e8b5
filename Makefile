# The two commands of the README: `make run` (set up, then the main job) and `make test`.
VENV ?= .venv
PY := $(VENV)/bin/python
# torch is pinned to the CPU wheel: an unpinned torch pulls a multi-gigabyte CUDA build.
TORCH ?= torch==2.13.0

# make run installs what the package needs; make test adds the tests' own packages, in one pip
# call. Where PYTHONDONTWRITEBYTECODE is set no process keeps what it compiles, so every module is
# compiled once here, on every core (pip would compile them one at a time: docs/run_time.md),
# less the packages' own tests, which nothing imports. A file that does not compile under this
# Python (one of torch's, for 3.12) is skipped, as pip skips it.
define setup
	python3 -m venv $(VENV)
	$(PY) -m pip install --quiet --disable-pip-version-check --no-compile $(TORCH) -e '$(1)'
	$(PY) -m compileall -qq -j 0 -x '/tests/' cogmap \
	    $$($(PY) -c 'import sysconfig; print(sysconfig.get_path("purelib"))') || true
endef

$(VENV)/.installed: pyproject.toml
	$(call setup,.)
	touch $@

$(VENV)/.installed-test: pyproject.toml
	$(call setup,.[test])
	touch $(VENV)/.installed $@

.PHONY: install install-test run test world bench
install: $(VENV)/.installed
install-test: $(VENV)/.installed-test

run: install
	$(VENV)/bin/cogmap-pipeline $(ARGS)

test: install-test
	$(VENV)/bin/pytest -q -n auto

world: install
	$(VENV)/bin/cogmap-world

bench: install
	$(PY) benchmarks/datagen.py
