# Two commands for a newcomer: `make run` (the browser app) and `make test` (the whole suite).
# Both create .venv and install what they need; re-running them is cheap.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
# extra pip options for the torch step only (e.g. a CPU wheel index on machines without one locally)
TORCH_PIP_ARGS ?=

.PHONY: run test lint bench browser clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	# torch first, pinned to the CPU build that lies on this machine's disk.
	$(BIN)/pip install $(TORCH_PIP_ARGS) "torch==2.13.0"
	$(BIN)/pip install -e ".[test]"
	touch $(STAMP)

# Chromium for the browser tests comes from Debian (Playwright's own download does not work here).
browser:
	@command -v chromium >/dev/null 2>&1 || { \
	  if [ "$$(id -u)" = 0 ]; then apt-get update && apt-get install -y chromium; \
	  else sudo apt-get update && sudo apt-get install -y chromium; fi; }

run: $(STAMP)
	$(BIN)/vrcatch-web serve

test: $(STAMP) browser
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .
	$(BIN)/python -m pytest -q

lint: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .

bench: $(STAMP)
	# renderers.py is not a benchmark: the latency benchmarks import it.
	for f in benchmarks/*.py; do [ $$f = benchmarks/renderers.py ] || $(BIN)/python $$f || exit 1; done

clean:
	rm -rf $(VENV) .pytest_cache .ruff_cache
