"""The exercises: one module each, found by looking, not listed anywhere.

Every module of this package whose name does not start with ``_`` is an exercise and defines
``EXERCISE`` (an :class:`autograder.authoring.spec.Exercise`). So are the modules in the folders
named by the environment variable ``AUTOGRADER_EXERCISES`` (separated like ``PATH``), which join
this package: an exercise can be tried in a scratch course before it joins the course.

The exercise modules are imported in the student's kernel too (for the by-hand numbers and the
named mistakes), so they import nothing at their top that the kernel lacks; they reach the
reference implementation only through :func:`autograder.authoring.spec.reference`.
"""

from __future__ import annotations

import importlib
import os
import pkgutil
from collections.abc import Callable, Iterator, Mapping
from pathlib import Path

#: Environment variable naming extra folders of exercise modules.
ENV = "AUTOGRADER_EXERCISES"

HERE = Path(__file__).resolve().parent


def folders() -> list[Path]:
    """The folders exercise modules are found in: this package's, then those of :data:`ENV`."""
    extra = [Path(p).resolve() for p in os.environ.get(ENV, "").split(os.pathsep) if p.strip()]
    return [HERE, *extra]


def _modules() -> list:
    __path__[:] = [str(f) for f in folders()]  # extra folders join the package
    names = sorted({m.name for m in pkgutil.iter_modules(__path__) if not m.name.startswith("_")})
    return [importlib.import_module(f"{__name__}.{name}") for name in names]


def exercises() -> dict:
    """Exercise key -> :class:`~autograder.authoring.spec.Exercise`, in key order."""
    found: dict = {}
    for module in _modules():
        ex = getattr(module, "EXERCISE", None)
        if ex is None:
            raise ValueError(f"exercise module {module.__file__} defines no EXERCISE")
        if ex.key in found:
            raise ValueError(f"two exercise modules define exercise {ex.key!r}: {module.__file__}")
        found[ex.key] = ex
    return dict(sorted(found.items()))


def catalogue() -> dict:
    """Mistake key -> :class:`~autograder.check.misconceptions.Mistake`, over all exercises.

    A key stands for one mistake: two different mistakes with one key are refused."""
    out: dict = {}
    for ex in exercises().values():
        for m in ex.mistakes():
            if out.setdefault(m.key, m) is not m:
                raise ValueError(f"the mistake {m.key!r} is defined twice (exercise {ex.key})")
    return out


def module_files() -> list[Path]:
    """The files of the exercises: this package's (its ``__init__`` too), then the modules of
    the extra folders; for the copies of the grader (the kernel's, Gradescope's)."""
    files = sorted(HERE.glob("*.py"))
    for folder in folders()[1:]:
        files += sorted(p for p in folder.glob("*.py") if p.name != "__init__.py")
    return files


class _Live(Mapping):
    """A read-only mapping recomputed from the registry on each use (so a folder added to
    :data:`ENV` later is seen)."""

    def __init__(self, make: Callable[[], dict]):
        self._make = make

    def __getitem__(self, key):
        return self._make()[key]

    def __iter__(self) -> Iterator:
        return iter(self._make())

    def __len__(self) -> int:
        return len(self._make())


#: Exercise key -> Exercise.
EXERCISES: Mapping = _Live(exercises)
#: Mistake key -> Mistake.
CATALOGUE: Mapping = _Live(catalogue)
