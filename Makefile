# The two commands of the README: `make run` (set up, then the main job) and `make test`.
VENV ?= .venv
PY := $(VENV)/bin/python
# torch is pinned to the CPU wheel: an unpinned torch pulls a multi-gigabyte CUDA build.
TORCH ?= torch==2.13.0

# make run installs what the package needs; make test adds the tests' own packages (pytest,
# and the notebook's kernel), in one pip call. pip compiles every module as it installs: where
# PYTHONDONTWRITEBYTECODE is set no process would keep what it compiled (docs/run_time.md).
define setup
	python3 -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet $(TORCH) -e '$(1)'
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
