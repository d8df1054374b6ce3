# snake_dqn: every target creates .venv/ on its own, so a fresh clone needs nothing else.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: help install test test-slow lint bench-step clean

help:  ## list the targets
	@grep -E '^[a-zA-Z0-9_-]+:.*## ' $(MAKEFILE_LIST) | awk 'BEGIN {FS = ":.*## "}; {printf "  %-18s %s\n", $$1, $$2}'

install: $(STAMP)  ## create .venv/ and install snake_dqn with its dev tools (no-op when up to date)

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	# The CPU wheel first: a looser torch requirement would pull a multi-GB CUDA build.
	$(BIN)/python -m pip install --quiet torch==2.13.0
	$(BIN)/python -m pip install --quiet -e '.[dev]'
	touch $(STAMP)

test: install  ## run the fast test suite
	$(BIN)/python -m pytest

test-slow: install  ## run only the slow tests
	$(BIN)/python -m pytest -m slow

lint: install  ## ruff check and format check
	$(BIN)/ruff check snake_dqn tests experiments
	$(BIN)/ruff format --check snake_dqn tests experiments

bench-step: install  ## time the exact reconstruction step against odeint and solve_ivp
	$(BIN)/python experiments/bench_step.py

clean:  ## remove the virtual environment and caches
	rm -rf $(VENV) .pytest_cache .ruff_cache
