# Jupyter Book 1.x configuration of the lesson "From waypoints to trajectories".
title: From waypoints to trajectories
author: The trajectory-generation course
copyright: "2026"
logo: ""
only_build_toc_files: true
bibtex_bibfiles:
  - references.bib

exclude_patterns: [.venv, .pytest_cache, .ruff_cache, .hypothesis, .git, test-artifacts, _build, build, tests, benchmarks, autograder, trajgen, .ci, scripts, README.md, "**.ipynb_checkpoints"]

execute:
  # Figures render as static HTML in the book (TRAJGEN_STATIC=1, set by `make book`).
  execute_notebooks: cache
  timeout: 300
  allow_errors: false

parse:
  myst_enable_extensions:
    - amsmath
    - colon_fence
    - dollarmath
    - substitution

sphinx:
  config:
    html_context:
      default_mode: light
    suppress_warnings: ["mystnb.unknown_mime_type"]
