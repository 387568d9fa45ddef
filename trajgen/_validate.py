"""Argument checks shared by the public functions.

Every message names the argument, states the requirement and shows the value, so that a
student reading a traceback knows what to change.
"""

from __future__ import annotations

import numbers

import numpy as np


def real(name: str, value) -> float:
    """Return ``value`` as a finite float, or raise naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real | np.floating | np.integer):
        raise TypeError(f"`{name}` must be a real number; got {type(value).__name__} {value!r}")
    value = float(value)
    if not np.isfinite(value):
        raise ValueError(f"`{name}` must be finite; got {value}")
    return value


def positive(name: str, value) -> float:
    """Return ``value`` as a float that is finite and > 0."""
    value = real(name, value)
    if value <= 0:
        raise ValueError(f"`{name}` must be positive; got {value}")
    return value


def nonnegative(name: str, value) -> float:
    value = real(name, value)
    if value < 0:
        raise ValueError(f"`{name}` must be >= 0; got {value}")
    return value


def integer(name: str, value, minimum: int | None = None) -> int:
    """Return ``value`` as an int (not a bool), at least ``minimum`` when one is given."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise TypeError(f"`{name}` must be an integer; got {type(value).__name__} {value!r}")
    value = int(value)
    if minimum is not None and value < minimum:
        raise ValueError(f"`{name}` must be >= {minimum}; got {value}")
    return value


def finite_array(name: str, value, *, ndim: int | None = None, shape=None) -> np.ndarray:
    """Return ``value`` as a float array whose entries are all finite.

    ``shape`` may contain ``None`` for a free dimension.
    """
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"`{name}` must be an array of numbers; got {value!r}") from None
    if ndim is not None and arr.ndim != ndim:
        raise ValueError(f"`{name}` must be {ndim}-dimensional; got shape {arr.shape}")
    if shape is not None:
        if arr.ndim != len(shape) or any(
            s is not None and s != a for s, a in zip(shape, arr.shape)
        ):
            want = "(" + ", ".join("n" if s is None else str(s) for s in shape) + ")"
            raise ValueError(f"`{name}` must have shape {want}; got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"`{name}` must contain only finite numbers; got {arr.tolist()}")
    return arr


def choice(name: str, value, options) -> str:
    if value not in options:
        raise ValueError(f"`{name}` must be one of {sorted(options)}; got {value!r}")
    return value
