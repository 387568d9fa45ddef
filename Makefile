# The two commands: `make book` and `make test`. Both create the environment when it is missing.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed-stamp
# Every package at an exact version (`make lock` writes it from pyproject.toml's ranges).
LOCK   := requirements.lock
# uv installs the lock: it keeps a cache of its own, so a second environment takes seconds.
# Another uv may be named (`make UV=...`); otherwise this version is installed into the venv.
UV_VERSION := 0.13.15
UV     ?= $(BIN)/uv
UV_DEP := $(filter $(BIN)/uv,$(UV))
# Test workers (pytest-xdist): one more than the cores, since the browser, lab and grader tests
# spend much of their time waiting on their servers, kernels and time limits.
JOBS   ?= $(shell $(PYTHON) -c "import os; print((os.cpu_count() or 1) + 1)")
# Groups from tests/conftest.py, in its order (longest first).
PYTEST_PARALLEL := -n $(JOBS) --dist loadgroup --no-loadscope-reorder
# One BLAS thread per process, the tests' kernels and servers included: the workers already
# fill the cores, and on the course's small matrices OpenBLAS's extra threads mostly spin (the
# numeric and figure tests took a fifth more CPU time with them).
TEST_ENV := OPENBLAS_NUM_THREADS=1

.PHONY: help env lock lock-upgrade vendor book book-instructor test check test-lowest lint lab \
	bench clean

# Plain `make` says what there is to make (and makes nothing).
help:
	@echo "make book             build the static site into _build/html/ (creates .venv when missing)"
	@echo "make test             every test: library, figures, notebooks, grader, browser, JupyterLab"
	@echo "make check            lint and the fast tests, for the edit loop (about a minute)"
	@echo "make lab              the first chapter in JupyterLab, every figure live"
	@echo "make book-instructor  the book with the solutions, into _build/instructor/_build/html/"
	@echo "make test-lowest      the data and numeric tests with the lowest versions pyproject allows"
	@echo "make lint             ruff's checks and formatting"
	@echo "make bench            measurements against baselines, into benchmarks/results.md"
	@echo "make env              only the environment, .venv, from requirements.lock"
	@echo "make lock             requirements.lock again after a change to pyproject.toml"
	@echo "make lock-upgrade     requirements.lock with every package at its newest release"
	@echo "make vendor           MathJax for the site, and axe-core for the browser test, from npm"
	@echo "make clean            remove the builds, caches, what make vendor fetched and .venv-lowest"

$(BIN)/uv:
	@test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet uv==$(UV_VERSION)

# The lock's packages, then the course itself, editable and without resolving again. Compiled to
# bytecode as pip does (uv does not by default): where PYTHONDONTWRITEBYTECODE is set, as on these
# machines, every kernel, server and command would otherwise compile its imports anew (seconds).
$(STAMP): $(LOCK) pyproject.toml | $(UV_DEP)
	@test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(UV) pip install --quiet --compile-bytecode --python $(BIN)/python -r $(LOCK)
	$(UV) pip install --quiet --python $(BIN)/python --no-deps -e .
	@touch $@

env: $(STAMP)

# Refresh the lock after a change to the dependencies in pyproject.toml: versions already pinned
# stay where they still fit. `make lock-upgrade` moves every package to its newest release.
# Universal: one file for Linux, macOS and Windows, Python 3.11 and newer.
LOCK_FLAGS := --all-extras --universal --python-version 3.11 --custom-compile-command "make lock"
lock: | $(UV_DEP)
	$(UV) pip compile pyproject.toml $(LOCK_FLAGS) --quiet -o $(LOCK)

lock-upgrade: | $(UV_DEP)
	$(UV) pip compile pyproject.toml $(LOCK_FLAGS) --quiet --upgrade -o $(LOCK)

# MathJax (npm, pinned by book/package-lock.json) copied into the folder the site serves itself.
VENDOR := book/extra/vendor/mathjax/tex-mml-chtml.js
$(VENDOR): book/package.json book/package-lock.json scripts/vendor-assets
	bash scripts/vendor-assets
	@touch $@

vendor: $(VENDOR)

# The execution cache keys on notebook text only, but the figures are drawn by trajgen: when its
# code changes, the chapters are executed again.
FIGURE_CODE := $(shell find trajgen -name '*.py')
_build/.figure-code-stamp: $(FIGURE_CODE)
	rm -rf _build/.jupyter_cache
	@mkdir -p _build && touch $@

# One build at a time in this tree (flock); the stamp tells tests/test_book_browser.py the site
# is complete, warning-free and newer than its sources. --all re-reads every page (executions stay
# cached): an incremental build would not repeat the warnings of pages it does not re-read, and
# the html folder is written afresh so that no page left from an older toc is published.
JB_FLAGS := --warningiserror --nitpick --keep-going --all
book: $(STAMP) $(VENDOR) _build/.figure-code-stamp
	@mkdir -p _build
	flock _build/.book.lock sh -c 'rm -rf _build/html && \
		TRAJGEN_STATIC=1 $(BIN)/jupyter-book build . $(JB_FLAGS)'
	@touch _build/html/.book-stamp
	@echo "The book is built: open $(CURDIR)/_build/html/index.html"

# The instructor edition: the same book plus the solutions (a toc generated from _toc.yml).
book-instructor: $(STAMP) $(VENDOR) _build/.figure-code-stamp
	@mkdir -p _build
	$(BIN)/python scripts/instructor_toc.py _toc.yml _build/toc-instructor.yml
	flock _build/.book.lock sh -c 'rm -rf _build/instructor/_build/html && \
		TRAJGEN_STATIC=1 $(BIN)/jupyter-book build . \
		--toc _build/toc-instructor.yml --path-output _build/instructor $(JB_FLAGS)'
	@touch _build/instructor/_build/html/.book-stamp
	@echo "The instructor edition is built: open $(CURDIR)/_build/instructor/_build/html/index.html"

lint: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .

# tests/test_book_browser.py runs `make book` itself when _build/html is missing or stale.
# Chromium, when missing, is installed behind the first tests: the browser tests wait for it.
test: $(STAMP) lint
	@bash scripts/ensure-chromium --background
	$(TEST_ENV) $(BIN)/pytest tests chapters solutions exercises --nbval-lax $(PYTEST_PARALLEL)

# The edit loop: lint and the fast tests (no browser, no JupyterLab, no book build, no slow test).
check: $(STAMP) lint
	$(TEST_ENV) $(BIN)/pytest tests -m "not browser and not lab and not slow" $(PYTEST_PARALLEL)

# The data and numeric tests, and the drift check of the generated data, with the lowest versions
# pyproject.toml allows (its direct dependencies at their lower bounds): the ranges must be true.
LOWEST := .venv-lowest
LOWEST_TESTS := tests/test_polynomial.py tests/test_piecewise.py tests/test_flatness.py \
	tests/test_timescaling.py tests/test_optimization.py tests/test_tracking.py \
	tests/test_doctests.py tests/test_autograder_rational.py \
	tests/test_autograder_generate.py tests/test_autograder_compare.py tests/test_autograder_check.py
$(LOWEST)/.installed-stamp: pyproject.toml | $(UV_DEP)
	@test -x $(LOWEST)/bin/python || $(PYTHON) -m venv $(LOWEST)
	$(UV) pip install --quiet --compile-bytecode --python $(LOWEST)/bin/python \
		--resolution lowest-direct -e ".[test]"
	@touch $@

# Quiet about what the oldest releases say of their own dependencies: ipykernel 6.29's debugpy
# warns of frozen modules when nbval imports it, matplotlib 3.8 calls pyparsing's old names.
LOWEST_QUIET := PYDEVD_DISABLE_FILE_VALIDATION=1
LOWEST_FILTERS := -W "ignore:'parseString' deprecated:DeprecationWarning" \
	-W "ignore:'resetCache' deprecated:DeprecationWarning"
test-lowest: $(LOWEST)/.installed-stamp
	$(TEST_ENV) $(LOWEST)/bin/python -m autograder generate --check
	$(TEST_ENV) $(LOWEST_QUIET) $(LOWEST)/bin/pytest $(LOWEST_TESTS) $(PYTEST_PARALLEL) \
		$(LOWEST_FILTERS)

# Measurements against baselines run side by side; writes benchmarks/results.md.
bench: $(STAMP) $(VENDOR)
	$(BIN)/python -m benchmarks

# JupyterLab on the first chapter. As root (containers, cloud workspaces) Jupyter needs
# --allow-root; on Linux without a display there is no browser to start, so it prints the URL.
FIRST_CHAPTER := chapters/00_why_trajectories.ipynb
LAB_FLAGS := $(if $(filter 0,$(shell id -u)),--allow-root) \
	$(if $(filter Linux,$(shell uname -s)),$(if $(DISPLAY)$(WAYLAND_DISPLAY),,--no-browser))
lab: $(STAMP)
	@$(if $(findstring --no-browser,$(LAB_FLAGS)),echo "No display: open the URL below in a browser.")
	$(BIN)/jupyter lab --notebook-dir=$(CURDIR) --LabApp.default_url=/lab/tree/$(FIRST_CHAPTER) \
		$(LAB_FLAGS) $(LAB_ARGS)

clean:
	rm -rf _build build .pytest_cache .ruff_cache book/extra book/test-vendor book/node_modules \
		$(LOWEST)
