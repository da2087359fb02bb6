# Two set-up-free entry points: `make book` (build the whole executed book) and `make test`.
# Both create .venv from environment.lock when it is missing, then do their job.

# The lock pins packages for Python 3.11: use python3.11, else python3 if it is 3.11 (or PYTHON=...).
IS_311      := import sys; sys.exit(sys.version_info[:2] != (3, 11))
ifeq ($(origin PYTHON),undefined)
PYTHON      := $(shell for p in python3.11 python3; do $$p -c '$(IS_311)' 2>/dev/null && { echo $$p; break; }; done)
endif
VENV        := .venv
BIN         := $(VENV)/bin
STAMP       := $(VENV)/.installed
THESIS_PROFILE ?= book
export THESIS_PROFILE
# An extra package index for the install, empty by default (the public index alone). For PyTorch's
# CPU-only wheels: make book TORCH_INDEX=https://download.pytorch.org/whl/cpu (the lock's torch==2.13.0
# matches the index's 2.13.0+cpu: PEP 440 ignores a local label the pin does not name).
TORCH_INDEX ?=

.PHONY: book part run lab serve test lint lock venv clean clean-cache

venv: $(STAMP)

# The venv is (re)made only when it is missing or the lock changed since it was made. A venv of another
# Python, or one whose last install did not finish, is made again from scratch.
$(STAMP): environment.lock pyproject.toml
	@if [ -e $(VENV) ] && ! { $(BIN)/python -c '$(IS_311)' && $(BIN)/python -m pip --version; } >/dev/null 2>&1; then \
		echo "$(VENV) is not a working Python 3.11 venv: making it again"; rm -rf $(VENV); fi
	@if [ ! -e $(VENV) ] && { [ -z "$(PYTHON)" ] || ! $(PYTHON) -c '$(IS_311)' 2>/dev/null; }; then \
		echo "error: this project needs Python 3.11 (environment.lock pins packages for it), and" \
			"$(if $(PYTHON),'$(PYTHON)' is not 3.11,neither python3.11 nor python3 is 3.11)." >&2; \
		echo "Install Python 3.11 (e.g. 'apt-get install python3.11 python3.11-venv', or pyenv)," \
			"then run make again, or point make at it: make PYTHON=/path/to/python3.11 test" >&2; \
		exit 1; fi
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade "pip>=24"
	$(BIN)/python -m pip install --quiet --require-virtualenv $(if $(TORCH_INDEX),--extra-index-url $(TORCH_INDEX)) \
		-r environment.lock
	$(BIN)/python -m pip install --quiet --no-deps --no-build-isolation -e .
	touch $(STAMP)

# The experiments run first, here in the terminal where their progress bars show (each Part's
# independent runs side by side, with an ETA); the pages then execute from the cache.
book: $(STAMP)
	$(BIN)/python -m thesis_lib precompute
	$(BIN)/jupyter-book build . --config book/_config.yml --toc book/_toc.yml
	@echo "The book (profile $(THESIS_PROFILE)) is at $(CURDIR)/_build/html/index.html"

# One Part with the Background and the results overview: make part PART=pvf (or navigation, highway).
# It builds into _build/part-PART, apart from the whole book's pages; the results cache is shared.
PARTS := background pvf navigation highway
part: $(STAMP)
	@case " $(PARTS) " in *" $(PART) "*) ;; *) echo "error: name a Part: make part PART=<one of: $(PARTS)>" >&2; exit 1;; esac
	$(BIN)/python -m thesis_lib precompute --part $(PART)
	mkdir -p _build/part-$(PART)
	$(BIN)/python -c 'import sys, yaml; from thesis_lib import book; \
		yaml.safe_dump(book.part_toc(yaml.safe_load(open("book/_toc.yml")), sys.argv[1:]), sys.stdout, sort_keys=False)' \
		background $(PART) > _build/part-$(PART)/_toc.yml
	THESIS_PARTS=background,$(PART) $(BIN)/jupyter-book build . --config book/_config.yml \
		--toc _build/part-$(PART)/_toc.yml --path-output _build/part-$(PART)
	@echo "$(PART) (profile $(THESIS_PROFILE)) is at $(CURDIR)/_build/part-$(PART)/_build/html/index.html"

# Re-execute one notebook as a reader would: make run NB=notebooks/pvf/goal_transfer.md [THESIS_PROFILE=smoke];
# the executed notebook, outputs included, is written under _build/executed/.
run: $(STAMP)
	@test -n "$(NB)" || { echo "error: name a notebook: make run NB=notebooks/pvf/goal_transfer.md" >&2; exit 1; }
	$(BIN)/python -m thesis_lib execute $(NB)

# JupyterLab in the repository, on this machine only: the MyST pages under notebooks/ open as notebooks
# (jupytext); Jupyter prints the address with its token. LAB_PORT=8888 by default; Ctrl-C stops it.
LAB_PORT ?= 8888
lab: $(STAMP)
	@echo "Starting JupyterLab on http://127.0.0.1:$(LAB_PORT)/lab (open a page under notebooks/; Ctrl-C stops it)"
	$(BIN)/jupyter lab --no-browser --ip 127.0.0.1 --port $(LAB_PORT) --ServerApp.root_dir=$(CURDIR) \
		$(if $(filter 0,$(shell id -u)),--allow-root)

# Serve the built HTML on this machine only (PORT=8000 by default); Ctrl-C stops it.
PORT ?= 8000
serve: $(STAMP)
	@test -f _build/html/index.html || { echo "error: no book in _build/html yet: run make book first" >&2; exit 1; }
	@echo "The book is served at http://127.0.0.1:$(PORT)/ (Ctrl-C stops it)"
	$(BIN)/python -m http.server $(PORT) --bind 127.0.0.1 --directory _build/html

# ruff (configured in pyproject.toml: pyflakes, import order, line length 110, ruff's formatter) first.
lint: $(STAMP)
	$(BIN)/ruff check src tests benchmarks
	$(BIN)/ruff format --check --quiet src tests benchmarks

test: lint
	THESIS_PROFILE=smoke $(BIN)/python -m pytest

# Regenerate the exact pins from the ranges in pyproject.toml (pip-tools; see the design for why not uv),
# then strip any local version label pip-compile wrote (torch==2.13.0+cpu where a local wheel was seen):
# the public index hosts no such version, and the bare pin matches the local wheel too.
lock: $(STAMP)
	$(BIN)/pip-compile --extra book --extra lab --extra cluster --extra dev --strip-extras --allow-unsafe --no-emit-index-url \
		--no-emit-find-links -o environment.lock pyproject.toml
	sed -i -E 's/^([A-Za-z0-9_.-]+==[^+[:space:];]+)\+[A-Za-z0-9.]+/\1/' environment.lock

# The HTML only: executed notebooks (_build/.jupyter_cache) and results (.cache) stay.
clean:
	rm -rf _build/html _build/.doctrees

# The results and the executed notebooks: the next build is cold.
clean-cache:
	rm -rf .cache _build/.jupyter_cache
