"""Errors that real code meets for a known reason, each explained in a sentence and a hint.

Code written for older releases of numpy and scipy fails under current ones in a few well-known
ways: a name the library removed (``scipy.integrate.cumtrapz``, ``np.math``, ``np.float``), or a
one-element array where numpy now wants a number. :func:`explain` turns the exception's type and
message into the reason and the way out; the grader shows it with the cell and the line that
raised, the self-check under the failing case. Nothing here names an exercise.

Standard library only: the self-check imports this module in the student's kernel.
"""

from __future__ import annotations

import re
from dataclasses import dataclass


@dataclass(frozen=True)
class Removed:
    """A name a library removed: ``module.name`` is gone since ``release``; ``use`` instead."""

    module: str
    name: str
    release: str
    use: str

    @property
    def spelled(self) -> str:
        """How code usually spells it (``np.math``, ``scipy.integrate.cumtrapz``)."""
        return f"{'np' if self.module == 'numpy' else self.module}.{self.name}"

    @property
    def text(self) -> str:
        return f"`{self.spelled}` no longer exists: {self.release}. Hint: use {self.use}."


_ALIAS = "NumPy 1.24 removed this alias of a Python type"
_NP2 = "NumPy 2.0 removed it"

#: Removed names real submissions still use, with what replaces them.
REMOVED = (
    Removed(
        "scipy.integrate",
        "cumtrapz",
        "SciPy 1.14 removed it",
        "scipy.integrate.cumulative_trapezoid, which takes the same arguments (pass initial=0 "
        "for a result as long as its input)",
    ),
    Removed("scipy.integrate", "trapz", "SciPy 1.14 removed it", "scipy.integrate.trapezoid"),
    Removed("scipy.integrate", "simps", "SciPy 1.14 removed it", "scipy.integrate.simpson"),
    Removed(
        "numpy",
        "math",
        "NumPy 2.0 removed it (it was the standard library's math module)",
        "numpy's own functions (np.sqrt, np.arctan2, np.pi), which also take whole arrays, or "
        "`import math` for single numbers",
    ),
    Removed("numpy", "float", _ALIAS, "float, or np.float64"),
    Removed("numpy", "int", _ALIAS, "int, or np.int64"),
    Removed("numpy", "complex", _ALIAS, "complex, or np.complex128"),
    Removed("numpy", "object", _ALIAS, "object"),
    Removed("numpy", "str", _ALIAS, "str"),
    Removed("numpy", "float_", _NP2, "np.float64"),
    Removed("numpy", "complex_", _NP2, "np.complex128"),
    Removed("numpy", "NaN", _NP2, "np.nan"),
    Removed("numpy", "Inf", _NP2, "np.inf"),
    Removed("numpy", "Infinity", _NP2, "np.inf"),
    Removed("numpy", "infty", _NP2, "np.inf"),
    Removed("numpy", "PINF", _NP2, "np.inf"),
    Removed("numpy", "NINF", _NP2, "-np.inf"),
    Removed("numpy", "product", _NP2, "np.prod"),
    Removed("numpy", "cumproduct", _NP2, "np.cumprod"),
    Removed("numpy", "alltrue", _NP2, "np.all"),
    Removed("numpy", "sometrue", _NP2, "np.any"),
    Removed("numpy", "round_", _NP2, "np.round"),
    Removed("numpy", "asfarray", _NP2, "np.asarray(x, dtype=float)"),
    Removed(
        "numpy",
        "trapz",
        "NumPy 2.0 renamed it and current releases dropped the old name",
        "np.trapezoid",
    ),
)


@dataclass(frozen=True)
class Known:
    """An error whose message tells its usual reason: ``ename`` and a ``pattern`` of its
    message, the reason in one sentence and a hint."""

    key: str
    ename: str
    pattern: str
    message: str
    hint: str

    @property
    def text(self) -> str:
        return f"{self.message} Hint: {self.hint}"


KNOWN = (
    Known(
        "array-into-element",
        "ValueError",
        r"setting an array element with a sequence",
        "A value stored into one element of an array (x[i] = ...) was itself an array: NumPy 2 "
        "no longer turns a one-element array into a number there.",
        "store a number (value.item(), or value[0]); better, compute the whole array at once, "
        "without the loop.",
    ),
    Known(
        "array-to-number",
        "TypeError",
        r"only (0-dimensional|length-1|size-1) arrays can be converted to Python scalars",
        "A function that takes one number (math.sqrt, math.atan2, float) was given an array; "
        "NumPy 2 refuses even a one-element one.",
        "use numpy's own functions (np.sqrt, np.arctan2), which take whole arrays, or pass a "
        "number (value.item()).",
    ),
)

_FROM = re.compile(r"cannot import name '(?P<name>[\w.]+)' from '(?P<module>[\w.]+)'")
_NO_MODULE = re.compile(r"No module named '(?P<module>[\w.]+)'")
_NO_ATTR = re.compile(r"module '(?P<module>[\w.]+)' has no attribute '(?P<name>\w+)'")
_NP_SAYS = re.compile(r"`np\.(?P<name>\w+)` was (removed|a deprecated alias)")


def failed_import(ename: str, evalue: str) -> tuple[str, str] | None:
    """``(module, name)`` of an import that failed (``name`` empty for a missing module), from
    the exception's type and message; None when it is not a failed import."""
    if ename not in ("ImportError", "ModuleNotFoundError"):
        return None
    m = _FROM.search(evalue)
    if m:
        return m["module"], m["name"]
    m = _NO_MODULE.search(evalue)
    return (m["module"], "") if m else None


def missing_attribute(ename: str, evalue: str) -> tuple[str, str] | None:
    """``(module, name)`` of an attribute a module does not have, or None."""
    if ename != "AttributeError":
        return None
    m = _NO_ATTR.search(evalue)
    if m:
        return m["module"], m["name"]
    m = _NP_SAYS.search(evalue)
    return ("numpy", m["name"]) if m else None


def removed(module: str, name: str) -> Removed | None:
    """The entry of :data:`REMOVED` for ``module.name`` (``np`` as ``numpy``), or None."""
    module = "numpy" if module == "np" else module
    for r in REMOVED:
        if (r.module, r.name) == (module, name):
            return r
    return None


def explain(ename: str, evalue: str) -> str:
    """The known reason of an exception and a hint (``"... Hint: ..."``), or ``""``."""
    where = failed_import(ename, evalue) or missing_attribute(ename, evalue)
    if where:
        r = removed(*where)
        return r.text if r else ""
    for k in KNOWN:
        if ename == k.ename and re.search(k.pattern, evalue):
            return k.text
    return ""
