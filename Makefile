# Two set-up-free entry points: `make book` (build the whole executed book) and `make test`.
# Both create .venv from environment.lock when it is missing, then do their job.

PYTHON      ?= python3
VENV        := .venv
BIN         := $(VENV)/bin
STAMP       := $(VENV)/.installed
THESIS_PROFILE ?= book
export THESIS_PROFILE

.PHONY: book test lint lock venv clean

venv: $(STAMP)

# The venv is (re)made only when it is missing or the lock changed since it was made.
$(STAMP): environment.lock pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade "pip>=24"
	$(BIN)/python -m pip install --quiet --require-virtualenv -r environment.lock
	$(BIN)/python -m pip install --quiet --no-deps --no-build-isolation -e .
	touch $(STAMP)

book: $(STAMP)
	$(BIN)/jupyter-book build . --config book/_config.yml --toc book/_toc.yml
	@echo "The book (profile $(THESIS_PROFILE)) is at $(CURDIR)/_build/html/index.html"

# ruff (configured in pyproject.toml: pyflakes, import order, line length 110, ruff's formatter) first.
lint: $(STAMP)
	$(BIN)/ruff check src tests benchmarks
	$(BIN)/ruff format --check --quiet src tests benchmarks

test: lint
	THESIS_PROFILE=smoke $(BIN)/python -m pytest

# Regenerate the exact pins from the ranges in pyproject.toml (pip-tools; see the design for why not uv).
lock: $(STAMP)
	$(BIN)/pip-compile --extra dev --strip-extras --allow-unsafe --no-emit-index-url \
		--no-emit-find-links -o environment.lock pyproject.toml

clean:
	rm -rf _build .cache
