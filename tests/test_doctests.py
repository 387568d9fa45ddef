"""The Examples sections of the reference library run, and say what they show.

Every public function of the core modules carries an Examples section (numpydoc); this module
runs them all with :mod:`doctest`, so an example that stops being true fails the suite. The
examples assume ``import numpy as np`` and ``from trajgen import *``, as the package docstring
says.
"""

import ast
import doctest
import importlib
import inspect
import pkgutil
from pathlib import Path

import numpy as np
import pytest

import trajgen

#: The core's public modules; trajgen.optimization only re-exports the splines and the direct
#: method under chapter 7's name, so its examples are theirs.
CORE = sorted(
    name
    for _, name, is_pkg in pkgutil.iter_modules(trajgen.__path__, "trajgen.")
    if not is_pkg and not name.rpartition(".")[2].startswith("_") and name != "trajgen.optimization"
)
GLOBS = {"np": np, **{name: getattr(trajgen, name) for name in trajgen.__all__}}


@pytest.mark.parametrize("name", CORE)
def test_examples_run(name):
    module = importlib.import_module(name)
    result = doctest.testmod(
        module, extraglobs=GLOBS, optionflags=doctest.NORMALIZE_WHITESPACE | doctest.ELLIPSIS
    )
    assert result.failed == 0, f"{result.failed} of {result.attempted} examples failed in {name}"
    assert result.attempted > 0, f"{name} has no examples to run"


@pytest.mark.parametrize("name", CORE)
def test_every_public_function_has_examples(name):
    """Every module-level function whose name does not start with an underscore."""
    module = importlib.import_module(name)
    tree = ast.parse(Path(inspect.getfile(module)).read_text())
    missing = []
    for node in tree.body:
        if isinstance(node, ast.FunctionDef) and not node.name.startswith("_"):
            if "Examples" not in (ast.get_docstring(node) or ""):
                missing.append(node.name)
    assert not missing, f"{name}: no Examples section in {missing}"
