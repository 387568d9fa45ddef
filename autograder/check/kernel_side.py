"""Code that runs inside the student's kernel: call the answers on cases, encode what comes back.

The grader injects this file's source text into the student's kernel and executes it in a private
namespace; the self-check (:mod:`autograder.check`) imports it. Both therefore call answers and
encode results in exactly the same way. It imports only the standard library and numpy, never the
rest of the package, and never compares anything: comparison happens outside the kernel.

Everything returned is plain JSON (dicts, lists, strings, numbers, ``NaN``/``Infinity`` tokens), so
nothing the student's code creates crosses into the grader as a Python object.
"""

import contextlib
import io
import json
import math
import re
import signal
import threading
import traceback

import numpy as np

#: Arrays larger than this are reported by shape only (a result, not a dump).
MAX_ELEMENTS = 100_000
#: Characters kept of anything the student's code prints while being graded, and of reprs.
MAX_TEXT = 2_000
_MAX_DEPTH = 20

# Bound once, when this code is executed: the grader executes it before any student cell runs,
# so what the student's code later patches (``json.dumps``, ``numpy.asarray``, ``signal``...)
# does not reach the calls below.
_ndarray, _generic, _np_array = np.ndarray, np.generic, np.array
_encode_str = json.encoder.encode_basestring_ascii
_signal, _setitimer, _ITIMER_REAL, _SIGALRM = (
    signal.signal,
    signal.setitimer,
    signal.ITIMER_REAL,
    signal.SIGALRM,
)
_main_thread, _current_thread = threading.main_thread, threading.current_thread
_float_repr, _int_repr = float.__repr__, int.__repr__


class CaseTimeout(BaseException):
    """Raised inside a call that exceeded its time limit (BaseException: ``except Exception``
    in student code does not swallow it)."""


def _text(value):
    """``value`` as an exact ``str`` (a student's ``str`` subclass comes out plain)."""
    if not issubclass(type(value), str):
        value = str(value)
    return str.__str__(value)


def _clip(text, limit=MAX_TEXT):
    text = _text(text)
    return (
        text if len(text) <= limit else text[:limit] + f"... [{len(text) - limit} more characters]"
    )


def _type_name(t):
    """``module.qualname`` of a type, read through ``type``'s own descriptors."""
    try:
        module = type.__dict__["__module__"].__get__(t)
        name = type.__dict__["__qualname__"].__get__(t)
        return _clip(f"{_text(module)}.{_text(name)}", 200)
    except BaseException:  # noqa: B036 - a class may make even its name raise
        return "object"


def encode(value, depth=0):
    """A JSON-compatible description of ``value``, made only of exact ``dict``, ``list``,
    ``str``, ``int``, ``float``, ``bool`` and ``None``.

    Numbers stay numbers (NaN and infinities included), lists and tuples become lists, numpy
    arrays become ``{"__ndarray__": nested list, "dtype", "shape"}``, anything else becomes
    ``{"__object__": type name, "repr": short repr}``. Dispatch is on the exact type
    (``type()``, which an object cannot fake), and subclasses of ``float``, ``int``, ``str``,
    ``list``, ``tuple`` or ``ndarray`` are read through the base type's own methods: whatever
    their ``__eq__``, ``__float__`` or ``__iter__`` say, what comes out is the plain value.
    """
    t = type(value)
    if depth > _MAX_DEPTH:
        return {"__object__": "too deeply nested", "repr": ""}
    if value is None or t is bool:
        return value
    if t is float:
        return value
    if t is int:
        return value if abs(value) < 2**53 else float(value)
    if t is str:
        return _clip(value)
    if issubclass(t, _ndarray):
        return _encode_array(_ndarray.view(value, _ndarray))
    if issubclass(t, _generic):  # numpy scalars: read through a 0-d array
        return _encode_scalar(_np_array(value).item(), depth)
    if issubclass(t, (bool, int, float, complex)):
        return _encode_scalar(value, depth)
    if issubclass(t, str):
        return _clip(str.__str__(value))
    if issubclass(t, (list, tuple)):
        items = list(list.__iter__(value) if issubclass(t, list) else tuple.__iter__(value))
        if len(items) > MAX_ELEMENTS:
            return {
                "__object__": _type_name(t) + " (too large)",
                "repr": f"length {len(items)}",
            }
        return [encode(v, depth + 1) for v in items]
    try:
        text = repr(value)
    except Exception as exc:  # a student's __repr__ may raise
        text = f"<repr raised {type(exc).__name__}>"
    return {"__object__": _type_name(t), "repr": _clip(text, 300)}


def _encode_scalar(value, depth):
    t = type(value)
    if issubclass(t, complex):
        return {"__complex__": [complex.real.__get__(value), complex.imag.__get__(value)]}
    if issubclass(t, float):
        return float.__float__(value)
    if issubclass(t, int):  # bool included
        return encode(bool(int.__int__(value)) if issubclass(t, bool) else int.__int__(value))
    return encode(value, depth + 1)


def _encode_array(value):
    if value.size > MAX_ELEMENTS:
        return {"__object__": "numpy.ndarray (too large)", "repr": f"shape {value.shape}"}
    if value.dtype.kind not in "biuf":
        kind = f"numpy.ndarray of dtype {value.dtype}"
        return {"__object__": kind, "repr": _clip(repr(value), 300)}
    data = value.tolist() if value.dtype.kind == "b" else value.astype(float).tolist()
    return {"__ndarray__": data, "dtype": str(value.dtype), "shape": list(value.shape)}


def decode_args(args, array_args):
    """Arguments of a case: JSON values, with the listed positions turned into float arrays."""
    out = []
    for i, a in enumerate(args):
        out.append(_np_array(a, dtype=float) if i in array_args else a)
    return out


@contextlib.contextmanager
def time_limit(seconds):
    """Raise :class:`CaseTimeout` in the body after ``seconds`` (main thread only)."""
    usable = seconds and _current_thread() is _main_thread()
    if not usable:
        yield
        return

    def _alarm(signum, frame):
        raise CaseTimeout()

    previous = _signal(_SIGALRM, _alarm)
    _setitimer(_ITIMER_REAL, float(seconds))
    try:
        yield
    finally:
        _setitimer(_ITIMER_REAL, 0)
        _signal(_SIGALRM, previous)


def _exc_text(exc):
    try:
        return _text(exc)
    except BaseException:  # noqa: B036 - a student's __str__ may raise anything
        return "<the exception's text could not be read>"


def _student_traceback(exc):
    """The traceback without this module's own frame (the student's frames only)."""
    tb = exc.__traceback__
    if tb is not None and tb.tb_frame.f_code.co_filename == _THIS_FILE:
        tb = tb.tb_next
    try:
        text = "".join(traceback.format_exception(type(exc), exc, tb))
    except BaseException:  # noqa: B036
        text = "<the traceback could not be formatted>"
    # Cells are compiled to files named after the kernel's process id: name them alike, so the
    # same submission always gets the same report.
    return _clip(_CELL_FILE.sub('File "<notebook cell>"', text), 4000)


_CELL_FILE = re.compile(r'File "[^"]*ipykernel_\d+[/\\]\d+\.py"')


_THIS_FILE = (lambda: None).__code__.co_filename


def call_case(fn, args, timeout=10.0):
    """Call ``fn(*args)`` once: status, the encoded value or the error, and what it printed."""
    printed = io.StringIO()
    try:
        with contextlib.redirect_stdout(printed), contextlib.redirect_stderr(printed):
            with time_limit(timeout):
                value = fn(*args)
    except CaseTimeout as exc:  # its traceback shows the line that was running
        return {
            "status": "timeout",
            "error": f"did not return within {timeout:g} s",
            "traceback": _student_traceback(exc),
        }
    except NotImplementedError as exc:
        return {"status": "not_implemented", "error": _clip(_exc_text(exc), 500)}
    except KeyboardInterrupt:
        raise  # an interrupt stops the whole cell, not just this call
    except BaseException as exc:  # noqa: B036 - SystemExit etc. are results too
        return {
            "status": "error",
            "error": _clip(f"{_text(type(exc).__name__)}: {_exc_text(exc)}", 500),
            "traceback": _student_traceback(exc),
            "printed": _clip(printed.getvalue()),
        }
    try:
        encoded = encode(value)
    except BaseException:  # noqa: B036 - a hostile object must not stop grading
        encoded = {"__object__": _type_name(type(value)), "repr": "<could not be encoded>"}
    return {"status": "ok", "value": encoded, "printed": _clip(printed.getvalue())}


def _user_names(namespace):
    """Names the notebook defined (for 'did you rename it?' messages)."""
    names = []
    for name, value in namespace.items():
        if name.startswith("_") or name in ("In", "Out", "exit", "quit", "get_ipython"):
            continue
        if type(value).__name__ == "module":
            continue
        names.append(_clip(name, 200))
    return sorted(names)[:200]


_MISSING = object()


@contextlib.contextmanager
def isolated(namespace, sources):
    """Bind reference versions of earlier answers in ``namespace`` for the duration.

    ``sources`` maps a name to source text (numpy only) defining a function of that name. A
    function under test that calls, say, ``flat_to_state_input`` then gets a correct one, so that
    one mistake costs points in one question only. The student's own objects are put back.
    """
    saved = {}
    try:
        for name, src in sources.items():
            ns = {"np": np, "math": math}
            exec(compile(src, f"<reference {name}>", "exec"), ns)
            saved[name] = namespace.get(name, _MISSING)
            namespace[name] = ns[name]
        yield
    finally:
        for name, old in saved.items():
            if old is _MISSING:
                namespace.pop(name, None)
            else:
                namespace[name] = old


def run_cases(fn, cases, namespace, isolate=None, timeout=10.0):
    """:func:`call_case` on every case (``{"args", "array_args"}``), references swapped in."""
    with isolated(namespace, isolate or {}):
        return [
            call_case(fn, decode_args(c["args"], c.get("array_args", [])), timeout) for c in cases
        ]


def answer_question(namespace, spec):
    """Evaluate one question's answer in ``namespace`` (the notebook's globals).

    Parameters
    ----------
    namespace : dict
        The student's global namespace.
    spec : dict
        ``{"qid", "kind": "function" | "value", "names": [...], "cases": [{"args", "array_args"}],
        "isolate": {name: source}, "timeout": seconds}``.

    Returns
    -------
    dict
        JSON-compatible: per name whether it exists, and per case the outcome of the call.
    """
    out = {"qid": spec["qid"], "kind": spec["kind"], "defined": _user_names(namespace)}
    if spec["kind"] == "value":
        out["values"] = {
            name: {"status": "ok", "value": encode(namespace[name])}
            if name in namespace
            else {"status": "missing"}
            for name in spec["names"]
        }
        return out
    name = spec["names"][0]
    if name not in namespace:
        out["status"] = "missing"
        return out
    fn = namespace[name]
    if not callable(fn):
        out["status"], out["type"] = "not_callable", _type_name(type(fn))
        return out
    out["status"] = "ok"
    out["cases"] = run_cases(
        fn, spec["cases"], namespace, spec.get("isolate"), spec.get("timeout", 10.0)
    )
    return out


def dumps(payload):
    """JSON text of a payload: exact JSON types only (``TypeError`` for anything else); NaN and
    infinities as JSON's common extension tokens."""
    out = []
    _write(payload, out, 0)
    return "".join(out)


def _write(v, out, depth):
    t = type(v)
    if depth > 4 * _MAX_DEPTH:
        raise TypeError("payload nested too deeply")
    if v is None:
        out.append("null")
    elif t is bool:
        out.append("true" if v else "false")
    elif t is int:
        out.append(_int_repr(v))
    elif t is float:
        if v != v:
            out.append("NaN")
        elif v in (math.inf, -math.inf):
            out.append("Infinity" if v > 0 else "-Infinity")
        else:
            out.append(_float_repr(v))
    elif t is str:
        out.append(_encode_str(v))
    elif t is list:
        out.append("[")
        for i, item in enumerate(v):
            if i:
                out.append(",")
            _write(item, out, depth + 1)
        out.append("]")
    elif t is dict:
        out.append("{")
        for i, (key, item) in enumerate(v.items()):
            if type(key) is not str:
                raise TypeError(f"payload key of type {type(key).__name__}")
            if i:
                out.append(",")
            out.append(_encode_str(key))
            out.append(":")
            _write(item, out, depth + 1)
        out.append("}")
    else:
        raise TypeError(f"not a JSON value: {t.__name__}")
