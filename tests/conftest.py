"""Shared fixtures. Figures render off-screen; nothing here needs a display."""

import os

import matplotlib

matplotlib.use("Agg")
os.environ.pop("TRAJGEN_STATIC", None)  # tests see the live (widget) form unless they ask
