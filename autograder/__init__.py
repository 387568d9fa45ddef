"""Graded exercises for the lesson: generator, kernel runner, checks and reports.

``python -m autograder generate`` writes ``exercises/`` from ``solutions/``;
``python -m autograder grade NOTEBOOK [--json results.json]`` grades one notebook.
Students' notebooks import only :mod:`autograder.check`, which does not need the reference
implementation; everything else here may use it. Kept free of imports so that the self-check
loads fast and alone.
"""
