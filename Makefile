# The two commands: `make book` and `make test`. Both create the environment when it is missing.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed-stamp

.PHONY: env vendor book book-instructor test lint lab bench clean

$(STAMP): pyproject.toml
	@test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e ".[book,test,lab]"
	@touch $@

env: $(STAMP)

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
test: $(STAMP) lint
	@bash scripts/ensure-chromium
	$(BIN)/pytest tests chapters solutions exercises --nbval-lax

# Measurements against baselines run side by side; writes benchmarks/results.md.
bench: $(STAMP) $(VENDOR)
	$(BIN)/python -m benchmarks

lab: $(STAMP)
	$(BIN)/jupyter lab --notebook-dir=$(CURDIR)

clean:
	rm -rf _build build .pytest_cache .ruff_cache book/extra book/node_modules
