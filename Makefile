# Bootstrap: a fresh machine with only python3 needs nothing else.
#   make design   - the main job: design the worked example and the planar design case, write their reports
#   make test     - lint, type check and the default test suite
#   make test-slow - the slow tests (CI runs them too)
#   make dist-check - build wheel and sdist, install each in a clean venv, run tests there
#   make docs     - regenerate docs/case-file.md, study-file.md, json.md from the code
#   make lock     - move the pins: a fresh environment from pyproject.toml, frozen into
#                   constraints.txt (then `make clean test` and commit the file)
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
# pip itself is pinned here; every other package of the environment in constraints.txt
PIP := pip==26.3.1

.PHONY: venv design test test-slow lint bench reproduce docs clean lock dist-check

$(STAMP): pyproject.toml constraints.txt
	$(PY) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet '$(PIP)'
	$(BIN)/python -m pip install --quiet -c constraints.txt -e '.[dev]'
	touch $(STAMP)

venv: $(STAMP)

design: $(STAMP)
	$(BIN)/centripush report design/cases/worked-example.toml --out reports/worked-example
	$(BIN)/centripush report design/cases/planar/paper-robot-planar-design.toml --out reports/paper-robot-planar-design

lint: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .
	$(BIN)/python tools/typecheck.py

test: lint
	$(BIN)/python -m pytest -q

test-slow: $(STAMP)
	$(BIN)/python -m pytest -q -m slow; rc=$$?; [ $$rc -eq 0 ] || [ $$rc -eq 5 ]

reproduce: $(STAMP)
	$(BIN)/centripush reproduce --out reports/reproduction

dist-check: $(STAMP)
	$(BIN)/python tools/dist_check.py

docs: $(STAMP)
	$(BIN)/python -m centripush.design.docs

bench: $(STAMP)
	for f in benchmarks/bench_*.py; do $(BIN)/python $$f || exit 1; done

lock:
	rm -rf .venv-lock
	$(PY) -m venv .venv-lock
	.venv-lock/bin/python -m pip install --quiet --upgrade pip
	.venv-lock/bin/python -m pip install --quiet -e '.[dev]'
	{ sed -n '/^#/p' constraints.txt; .venv-lock/bin/python -m pip freeze --exclude-editable; } > constraints.txt.new
	mv constraints.txt.new constraints.txt
	rm -rf .venv-lock

clean:
	rm -rf $(VENV) .pytest_cache .mypy_cache .ruff_cache build
