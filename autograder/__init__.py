"""Graded exercises for the lesson: generator, kernel runner, checks and reports.

``python -m autograder generate`` writes ``exercises/`` from ``solutions/``;
``python -m autograder grade NOTEBOOK [--json results.json]`` grades one notebook.
Students' notebooks import only :mod:`autograder.check`, which runs without the reference
implementation, and so do the exercise modules it reads (:mod:`autograder.exercises`); the rest
may use the reference. How to add an exercise: ``autograder/README.md``. Kept free of imports so
that the self-check loads fast and alone.
"""
