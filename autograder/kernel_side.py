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


class CaseTimeout(BaseException):
    """Raised inside a call that exceeded its time limit (BaseException: ``except Exception``
    in student code does not swallow it)."""


def _clip(text, limit=MAX_TEXT):
    return (
        text if len(text) <= limit else text[:limit] + f"... [{len(text) - limit} more characters]"
    )


def encode(value, depth=0):
    """A JSON-compatible description of ``value``.

    Numbers stay numbers (NaN and infinities included), lists and tuples become lists, numpy
    arrays become ``{"__ndarray__": nested list, "dtype", "shape"}``, anything else becomes
    ``{"__object__": type name, "repr": short repr}``.
    """
    if depth > _MAX_DEPTH:
        return {"__object__": "too deeply nested", "repr": ""}
    if value is None or isinstance(value, bool | str):
        return value if not isinstance(value, str) else _clip(value)
    if isinstance(value, int | np.integer):
        v = int(value)
        return v if abs(v) < 2**53 else float(v)
    if isinstance(value, float | np.floating):
        return float(value)
    if isinstance(value, complex | np.complexfloating):
        return {"__complex__": [float(value.real), float(value.imag)]}
    if isinstance(value, np.bool_):
        return bool(value)
    if isinstance(value, np.ndarray):
        if value.size > MAX_ELEMENTS:
            return {"__object__": "numpy.ndarray (too large)", "repr": f"shape {value.shape}"}
        if value.dtype.kind not in "biuf":
            kind = f"numpy.ndarray of dtype {value.dtype}"
            return {"__object__": kind, "repr": _clip(repr(value), 300)}
        data = value.tolist() if value.dtype.kind == "b" else value.astype(float).tolist()
        return {"__ndarray__": data, "dtype": str(value.dtype), "shape": list(value.shape)}
    if isinstance(value, list | tuple):
        if len(value) > MAX_ELEMENTS:
            return {
                "__object__": type(value).__name__ + " (too large)",
                "repr": f"length {len(value)}",
            }
        return [encode(v, depth + 1) for v in value]
    kind = f"{type(value).__module__}.{type(value).__qualname__}"
    try:
        text = repr(value)
    except Exception as exc:  # a student's __repr__ may raise
        text = f"<repr raised {type(exc).__name__}>"
    return {"__object__": kind, "repr": _clip(text, 300)}


def decode_args(args, array_args):
    """Arguments of a case: JSON values, with the listed positions turned into float arrays."""
    out = []
    for i, a in enumerate(args):
        out.append(np.array(a, dtype=float) if i in array_args else a)
    return out


@contextlib.contextmanager
def time_limit(seconds):
    """Raise :class:`CaseTimeout` in the body after ``seconds`` (main thread only)."""
    usable = seconds and threading.current_thread() is threading.main_thread()
    if not usable:
        yield
        return

    def _alarm(signum, frame):
        raise CaseTimeout()

    previous = signal.signal(signal.SIGALRM, _alarm)
    signal.setitimer(signal.ITIMER_REAL, float(seconds))
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


def _student_traceback(exc):
    """The traceback without this module's own frame (the student's frames only)."""
    tb = exc.__traceback__
    if tb is not None and tb.tb_frame.f_code.co_filename == _THIS_FILE:
        tb = tb.tb_next
    text = "".join(traceback.format_exception(type(exc), exc, tb))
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
    except CaseTimeout:
        return {"status": "timeout", "error": f"did not return within {timeout:g} s"}
    except NotImplementedError as exc:
        return {"status": "not_implemented", "error": _clip(str(exc), 500)}
    except KeyboardInterrupt:
        raise  # an interrupt stops the whole cell, not just this call
    except BaseException as exc:  # noqa: B036 - SystemExit etc. are results too
        return {
            "status": "error",
            "error": _clip(f"{type(exc).__name__}: {exc}", 500),
            "traceback": _student_traceback(exc),
            "printed": _clip(printed.getvalue()),
        }
    try:
        encoded = encode(value)
    except BaseException as exc:  # noqa: B036 - a hostile object must not stop grading
        encoded = {"__object__": type(value).__name__, "repr": f"<could not encode: {exc!r}>"}
    return {"status": "ok", "value": encoded, "printed": _clip(printed.getvalue())}


def _user_names(namespace):
    """Names the notebook defined (for 'did you rename it?' messages)."""
    names = []
    for name, value in namespace.items():
        if name.startswith("_") or name in ("In", "Out", "exit", "quit", "get_ipython"):
            continue
        if type(value).__name__ == "module":
            continue
        names.append(name)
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
        out["status"], out["type"] = "not_callable", type(fn).__name__
        return out
    out["status"] = "ok"
    out["cases"] = run_cases(
        fn, spec["cases"], namespace, spec.get("isolate"), spec.get("timeout", 10.0)
    )
    return out


def dumps(payload):
    """JSON text of a payload (NaN and infinities as JSON's common extension tokens)."""
    return json.dumps(payload, allow_nan=True)
