# The two commands of the README: `make run` (set up, then the main job) and `make test`.
VENV ?= .venv
PY := $(VENV)/bin/python
# torch is pinned to the CPU wheel: an unpinned torch pulls a multi-gigabyte CUDA build.
TORCH ?= torch==2.13.0

$(VENV)/.installed: pyproject.toml
	python3 -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet $(TORCH)
	$(PY) -m pip install --quiet -e '.[test]'
	touch $@

.PHONY: install run test world bench
install: $(VENV)/.installed

run: install
	$(VENV)/bin/cogmap-pipeline $(ARGS)

test: install
	$(VENV)/bin/pytest -q -n auto

world: install
	$(VENV)/bin/cogmap-world

bench: install
	$(PY) benchmarks/datagen.py
