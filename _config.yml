# Jupyter Book 1.x configuration of the lesson "From waypoints to trajectories".
#
# The built site must work with no network at all: every script, style and font comes from the
# site itself (MathJax is vendored by `make vendor` into book/extra/, served via html_extra_path),
# and book/offline_site.py drops what would otherwise be fetched from a CDN. Links to outside
# (launch buttons, the repository) are fine: they are followed only when a reader clicks.
title: From waypoints to trajectories
author: The trajectory-generation course
copyright: "2026"
logo: ""
only_build_toc_files: true
bibtex_bibfiles:
  - references.bib

exclude_patterns: [.venv, .venv-lowest, .pytest_cache, .ruff_cache, .hypothesis, .git, test-artifacts, _build, build, tests, benchmarks, autograder, trajgen, .ci, scripts, book, node_modules, README.md, "**.ipynb_checkpoints"]

execute:
  # Figures render as static HTML in the book (TRAJGEN_STATIC=1, set by `make book`).
  execute_notebooks: cache
  # One cache for the student and the instructor builds (relative to the repository root, where
  # `make` runs): the instructor build executes only the solutions.
  cache: _build/.jupyter_cache
  # Exercises are for students to run: their stubs raise NotImplementedError on purpose, so the
  # book shows them unexecuted. Solutions (instructor build only) are executed like chapters.
  exclude_patterns: ["exercises/*"]
  timeout: 300
  allow_errors: false

parse:
  myst_enable_extensions:
    - amsmath
    - colon_fence
    - dollarmath
    - substitution

# The repository button and the launch buttons (Binder, JupyterHub, Colab) appear only when the
# course has them: put the course's real repository in `repository.url` and a hub in
# `launch_buttons` (README, "Launch buttons"). Left empty, a chapter offers its download button
# and the introduction the clone instructions. book/offline_site.py fails the build on a
# placeholder address (example.org, ...) and shows the repository button when a URL is set.
repository:
  url: ""
  branch: main
  path_to_book: ""

launch_buttons:
  notebook_interface: jupyterlab
  binderhub_url: ""  # e.g. https://mybinder.org (needs a public repository)
  jupyterhub_url: ""  # your institution's JupyterHub
  colab_url: ""  # https://colab.research.google.com (needs a GitHub repository)
  # No thebe: it would load its JavaScript from a CDN and needs a live kernel.
  thebe: false

html:
  favicon: book/favicon.svg
  use_issues_button: false
  use_edit_page_button: false
  home_page_in_navbar: true

sphinx:
  local_extensions:
    offline_site: book/
    citations: book/
  config:
    # Two of the theme's components, made accessible (book/templates/).
    templates_path: [book/templates]
    html_context:
      default_mode: light
    # MathJax 3 from the site itself (copied from npm's mathjax by `make vendor`). Sphinx
    # prefixes a relative path with _static/, hence the "../".
    mathjax_path: ../vendor/mathjax/tex-mml-chtml.js
    html_extra_path: [book/extra]
    # The figures have a static form; no page needs the ipywidgets HTML manager or require.js.
    nb_ipywidgets_js: {}
    suppress_warnings: ["mystnb.unknown_mime_type"]
    # Headings down to ### get the ids JupyterLab gives them, so that a link such as
    # 06_time_scaling.ipynb#slowing-down-only-where-needed works in both.
    myst_heading_anchors: 3
    # Citations read "Lynch and Park (2017)" ({cite:t}) or "(Lynch and Park, 2017)" ({cite:p}),
    # and so do the bibliography's labels (book/citations.py).
    bibtex_reference_style: author_year_round
    bibtex_default_style: author_year
