# GRASPER — `make demo` and `make test` do all set-up themselves.
SHELL   := /bin/bash
VENV    := .venv
PY      := $(VENV)/bin/python
SETUP   := scripts/setup --quiet
SWIPL    = $$(cat .local/swipl-path)
export VIRTUAL_ENV := $(CURDIR)/$(VENV)
export PYTHONDONTWRITEBYTECODE := 1
# SWI-Prolog's embedded Python adds the venv's site-packages but not the editable-install hook
export PYTHONPATH := $(CURDIR)

.PHONY: setup demo test plunit pytest bench repl lint clean help

help:            ## list the targets
	@grep -E '^[a-z]+:.*## ' $(MAKEFILE_LIST) | sed 's/:.*## /\t/'

setup:           ## SWI-Prolog >= 9.1.12 with janus, .venv with grasper (idempotent)
	@scripts/setup

demo: setup      ## fresh KB, 60 learning trials on the simulated workcell, recordings/demo.*
	@PATH="$$(dirname $(SWIPL)):$$PATH" $(VENV)/bin/grasper demo

test: setup      ## all plunit tests, then all pytest tests
	@$(MAKE) --no-print-directory plunit pytest

plunit:
	@PATH="$$(dirname $(SWIPL)):$$PATH" $(SWIPL) --on-error=status -g run -t "halt(1)" tests/plunit_runner.pl

pytest:
	@PATH="$$(dirname $(SWIPL)):$$PATH" $(VENV)/bin/pytest -q

bench: setup     ## timings and learning figures (table + recordings/bench.json)
	@PATH="$$(dirname $(SWIPL)):$$PATH" $(VENV)/bin/grasper bench

repl: setup      ## SWI-Prolog toplevel with the KB loaded, Python in-process
	@PATH="$$(dirname $(SWIPL)):$$PATH" $(VENV)/bin/grasper repl

lint: setup      ## ruff on grasper/ and tests/
	@$(VENV)/bin/ruff check grasper tests

clean:           ## remove build outputs (keeps kb/ and the SWI-Prolog build)
	rm -rf $(VENV) .pytest_cache .ruff_cache .hypothesis recordings/*.rrd recordings/*.json recordings/*.png recordings/*.xml
	find . -name __pycache__ -prune -exec rm -rf {} +
