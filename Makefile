# The two commands: `make book` and `make test`. Both create the environment when it is missing.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed-stamp

.PHONY: env book test lint lab clean

$(STAMP): pyproject.toml
	@test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e ".[book,test,lab]"
	@touch $@

env: $(STAMP)

book: $(STAMP)
	TRAJGEN_STATIC=1 $(BIN)/jupyter-book build . --warningiserror --nitpick --keep-going
	@echo "The book is built: open $(CURDIR)/_build/html/index.html"

lint: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .

test: $(STAMP) lint
	@bash scripts/ensure-chromium
	$(BIN)/pytest tests chapters solutions exercises --nbval-lax

lab: $(STAMP)
	$(BIN)/jupyter lab --notebook-dir=$(CURDIR)

clean:
	rm -rf _build build .pytest_cache .ruff_cache
