# OrbitDeck: `make run` starts the dashboard, `make test` runs the test suite.
# Both create the virtual environment .venv on first use and install the pinned packages.
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: setup run test bench report clean

$(STAMP): backend/pyproject.toml
	test -x $(BIN)/python || $(PY) -m venv $(VENV)  # an existing venv is kept (re-creating it with another python breaks it)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e "backend[test]"
	$(BIN)/orbitdeck warmup
	touch $(STAMP)

setup: $(STAMP)

run: $(STAMP)
	$(BIN)/orbitdeck serve --host 127.0.0.1 --port 8000

# PATH is the system's only: a test that needs a tool found on PATH (rather than the venv's
# interpreter, `python -m …`) fails here as it would on a fresh machine.
test: $(STAMP)
	env PATH=/usr/bin:/bin $(BIN)/python -m pytest -q tests

bench: $(STAMP)
	$(BIN)/python benchmarks/run_all.py

report: $(STAMP)
	$(BIN)/orbitdeck report all

clean:
	rm -rf $(VENV)
