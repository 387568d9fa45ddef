"""The one way results leave the student's kernel: JSON text behind a per-grading marker.

Before the notebook's first cell, a *prelude* runs in the kernel: it executes
:mod:`autograder.check.kernel_side` from source into a private namespace whose builtins are a copy
taken then, and keeps the kernel's output stream. Each grader cell then asks that private copy to
answer one question and to write ``marker + JSON`` on the kept stream. Whatever the notebook
later redefines (``print``, ``json.dumps``, ``numpy.allclose``, ``sys.stdout``, modules of this
package it imported) is not what the grader cell uses.

That is defence in depth only: code running in the kernel can in principle forge anything the
kernel prints. What it cannot do is change a verdict: the grader process parses the text with a
plain JSON parser (so no object crosses), checks that each answer has exactly the expected shape
(:func:`check_payload`), expects exactly one marked line per grader cell (a second one means the
notebook imitated the grader), and compares the values with the reference itself. A forged result
earns points only if it carries the right values, which is what the student had to compute.
"""

from __future__ import annotations

import json
import math
import secrets
from dataclasses import dataclass
from pathlib import Path

from ..check import kernel_side

KERNEL_SIDE_SOURCE = Path(kernel_side.__file__).read_text(encoding="utf-8")

#: Statuses a call may report, and the keys each must carry.
CALL_KEYS = {
    "ok": ({"status", "value", "printed"}, set()),
    "error": ({"status", "error"}, {"traceback", "printed"}),
    "timeout": ({"status", "error"}, {"traceback"}),
    "not_implemented": ({"status", "error"}, set()),
}
MAX_NAMES = 200


@dataclass(frozen=True)
class Channel:
    """The marker and the kernel-side module name of one grading (both unguessable)."""

    marker: str
    module: str

    @classmethod
    def new(cls) -> Channel:
        token = secrets.token_hex(16)
        return cls(f"@@autograder-{token}@@", f"_autograder_{token}")

    def prelude(self) -> str:
        """Source of the cell run before the notebook's cells."""
        return (
            "def __autograder_prelude():\n"
            "    import builtins, sys, types\n"
            "    ns = {'__builtins__': dict(vars(builtins))}\n"
            "    ns['__name__'] = 'autograder_kernel_side'\n"
            f"    exec(compile({KERNEL_SIDE_SOURCE!r}, '<autograder>', 'exec'), ns)\n"
            "    shell = get_ipython()\n"
            "    user_ns = shell.user_ns  # the notebook's globals (%reset clears it in place)\n"
            "    out = sys.stdout\n"
            "    write, flush = out.write, out.flush\n"
            "    set_parent = getattr(out, 'set_parent', None)\n"
            "    answer_question, dumps = ns['answer_question'], ns['dumps']\n"
            f"    marker = {self.marker!r}\n"
            "\n"
            "    def answer(spec):\n"
            "        text = marker + dumps(answer_question(user_ns, spec)) + '\\n'\n"
            "        if set_parent is not None:  # in case the notebook replaced sys.stdout\n"
            "            set_parent(shell.parent_header)\n"
            "        write(text)\n"
            "        flush()\n"
            "\n"
            f"    module = types.ModuleType({self.module!r})\n"
            "    module.answer = answer\n"
            f"    sys.modules[{self.module!r}] = module\n"
            "\n"
            "\n"
            "__autograder_prelude()\n"
            "del __autograder_prelude\n"
        )

    def grader_cell(self, spec: dict) -> str:
        """Source of the cell that answers one question (``spec`` holds JSON values only)."""
        literal = repr(_plain(spec))
        return f"__import__('sys').modules[{self.module!r}].answer({literal})\n"

    def read(self, lines: list[str], spec: dict) -> tuple[dict | None, str]:
        """The payload of one grader cell from its marked lines: ``(payload, problem)``.

        ``payload`` is None when there is none to score; ``problem`` is empty when nothing is
        wrong, else it says what was (and then the notebook tampered with the grading).
        """
        if not lines:
            return None, ""
        if len(lines) > 1:
            return None, (
                f"the grading output appeared {len(lines)} times: something in the notebook "
                "wrote imitation grading output"
            )
        try:
            payload = json.loads(lines[0])
        except (json.JSONDecodeError, RecursionError):
            return None, "the grading output is not valid JSON"
        problem = check_payload(payload, spec)
        return (None, problem) if problem else (payload, "")


def _plain(value):
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        raise ValueError(f"`spec` must hold finite numbers; got {value!r}")
    return value


def check_payload(payload, spec: dict) -> str:
    """What is wrong with ``payload`` as the answer to ``spec`` ("" when nothing is)."""
    if not isinstance(payload, dict):
        return "the grading output is not a JSON object"
    if payload.get("qid") != spec["qid"] or payload.get("kind") != spec["kind"]:
        return "the grading output is for another question"
    defined = payload.get("defined")
    if not isinstance(defined, list) or len(defined) > MAX_NAMES:
        return "the grading output has no list of defined names"
    if not all(isinstance(n, str) for n in defined):
        return "the grading output's defined names are not all text"
    if spec["kind"] == "value":
        return _check_values(payload, spec)
    status = payload.get("status")
    if status in ("missing", "not_callable"):
        extra = set(payload) - {"qid", "kind", "defined", "status", "type"}
        return f"the grading output has unexpected fields {sorted(extra)}" if extra else ""
    if status != "ok":
        return f"the grading output has an unknown status {status!r}"
    cases = payload.get("cases")
    if not isinstance(cases, list) or len(cases) != len(spec.get("cases", [])):
        return "the grading output does not have one result per case"
    for i, call in enumerate(cases):
        problem = _check_call(call)
        if problem:
            return f"result {i + 1} of the grading output: {problem}"
    return ""


def _check_values(payload, spec) -> str:
    values = payload.get("values")
    if not isinstance(values, dict) or set(values) != set(spec["names"]):
        return "the grading output does not have exactly the expected names"
    for name, entry in values.items():
        if not isinstance(entry, dict):
            return f"the grading output's entry for {name} is not an object"
        if entry.get("status") == "missing" and set(entry) == {"status"}:
            continue
        if entry.get("status") != "ok" or set(entry) != {"status", "value"}:
            return f"the grading output's entry for {name} is malformed"
        problem = check_value(entry["value"])
        if problem:
            return f"{name}: {problem}"
    return ""


def _check_call(call) -> str:
    if not isinstance(call, dict) or call.get("status") not in CALL_KEYS:
        return "not a call result"
    required, optional = CALL_KEYS[call["status"]]
    keys = set(call)
    if not required <= keys or keys - required - optional:
        return "fields are not those of a call result"
    for key in keys - {"value"}:
        if key != "status" and not isinstance(call[key], str):
            return f"{key} is not text"
    return check_value(call["value"]) if "value" in call else ""


def check_value(value, depth: int = 0) -> str:
    """What is wrong with ``value`` as an encoded value (see ``kernel_side.encode``)."""
    if depth > 25:
        return "nested too deeply"
    if value is None or isinstance(value, bool | int | float | str):
        return ""
    if isinstance(value, list):
        for v in value:
            problem = check_value(v, depth + 1)
            if problem:
                return problem
        return ""
    if not isinstance(value, dict):
        return "not an encoded value"
    keys = set(value)
    if keys == {"__ndarray__", "dtype", "shape"}:
        return _check_array(value)
    if keys == {"__complex__"}:
        parts = value["__complex__"]
        ok = isinstance(parts, list) and len(parts) == 2
        return "" if ok and all(_is_number(p) for p in parts) else "a malformed complex number"
    if keys == {"__object__", "repr"}:
        ok = isinstance(value["__object__"], str) and isinstance(value["repr"], str)
        return "" if ok else "a malformed object description"
    return "an object that is not an encoded value"


def _is_number(x) -> bool:
    return isinstance(x, int | float) and not isinstance(x, bool)


def _check_array(value) -> str:
    shape, dtype = value["shape"], value["dtype"]
    if not isinstance(dtype, str) or not isinstance(shape, list):
        return "a malformed array"
    if not all(isinstance(n, int) and not isinstance(n, bool) and n >= 0 for n in shape):
        return "a malformed array shape"
    if len(shape) > 32 or math.prod(shape) > kernel_side.MAX_ELEMENTS:
        return "an array larger than allowed"
    leaf = (lambda x: isinstance(x, bool)) if dtype == "bool" else _is_number

    def fits(data, dims) -> bool:
        if not dims:
            return leaf(data)
        return (
            isinstance(data, list) and len(data) == dims[0] and all(fits(d, dims[1:]) for d in data)
        )

    return "" if fits(value["__ndarray__"], shape) else "array data that does not match its shape"
