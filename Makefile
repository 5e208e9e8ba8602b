# skyspec: two commands on a fresh machine: `make demo` and `make test`.
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP_MAIN := $(VENV)/.stamp-main
STAMP_DEV := $(VENV)/.stamp-dev

.PHONY: demo test bench train-translator clean

$(BIN)/python:
	$(PY) -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip

# torch is pinned to the CPU build on local disk: install it first so nothing pulls a CUDA build.
$(STAMP_MAIN): pyproject.toml | $(BIN)/python
	$(BIN)/pip install -q torch==2.13.0
	$(BIN)/pip install -q -e '.[all]'
	touch $@

$(STAMP_DEV): $(STAMP_MAIN)
	$(BIN)/pip install -q -e '.[dev]'
	touch $@

demo: $(STAMP_MAIN)
	$(BIN)/skyspec demo

test: $(STAMP_DEV)
	QT_QPA_PLATFORM=offscreen $(BIN)/python -m pytest -q

bench: $(STAMP_DEV)
	$(BIN)/python -m planner.bench --out docs/benchmarks.md

train-translator: $(STAMP_MAIN)
	nice -n 10 $(BIN)/python -m translator.train

clean:
	rm -rf $(VENV) build *.egg-info
