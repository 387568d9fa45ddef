"""Static scan of a submission's code cells for uses of the reference implementation
(``trajgen``) or of the grader's internals (``autograder`` other than the self-check).

Nothing is executed: cells are parsed (IPython magics translated first) and walked. Found are
``import`` and ``from ... import`` statements, ``__import__(...)``, ``importlib.import_module``
and its relatives, ``sys.modules[...]``, strings handed to ``exec``/``eval``/``compile`` (scanned
in turn), magics and shell commands naming the packages, and file operations on their paths.
Module names are recognised also when built from string pieces (``"traj" + "gen"``, f-strings,
``"".join``, a reversed string, ``bytes.fromhex(...).decode()``, a name assigned such a string).
A determined student can hide an import from any static scan; the sandbox is the other half:
when the grader runs as root, the kernel cannot read these packages at all.

:func:`attribute` then ties each finding to the questions it can serve, so that the grader can
either flag it or score those questions 0.
"""

from __future__ import annotations

import ast
import re
from dataclasses import dataclass

from .. import check as _self_check

FORBIDDEN = {"trajgen": "the reference implementation", "autograder": "the grader's internals"}
#: What exercise notebooks may import from the grader: the self-check's functions (not the
#: modules of its package, which the grader's own cells use).
ALLOWED = {"autograder.check": (*_self_check.__all__, "*")}
#: Path pieces whose appearance in a file operation or a shell command is a finding.
PATH_WORDS = ("trajgen", "autograder", "solutions")
_IMPORTERS = ("__import__", "import_module", "find_spec", "find_loader", "get_loader", "reload")
_EXECUTORS = {"exec", "eval", "compile", "run_cell", "run_code"}
_MAGICS = {"run_line_magic", "run_cell_magic", "system", "getoutput", "magic"}
_FILE_CALLS = {
    "open",
    "spec_from_file_location",
    "run_path",
    "run_module",
    "SourceFileLoader",
    "Path",
    "read_text",
    "read_bytes",
    "listdir",
    "scandir",
    "walk",
    "glob",
    "iglob",
    "copy",
    "copyfile",
    "copytree",
    "load_source",
}
_FALLBACK = re.compile(r"^\s*(?:import|from)\s+(trajgen|autograder(?:\.\w+)*)\b", re.MULTILINE)
_MAX_DEPTH = 5


@dataclass(frozen=True)
class Finding:
    """One use of a forbidden package.

    ``cell`` is the notebook cell's number (from 1, among all cells, as in the reports), ``line``
    the line in it, ``module`` the module or path named, ``names`` the names the statement binds,
    ``question`` the question id of the cell when it is an answer cell.
    """

    cell: int
    line: int
    module: str
    how: str
    code: str
    names: tuple[str, ...] = ()
    question: str = ""

    @property
    def package(self) -> str:
        return next((p for p in PATH_WORDS if p in self.module), self.module.split(".")[0])

    def describe(self) -> str:
        what = FORBIDDEN.get(self.package, "the grader's solutions")
        return f"cell {self.cell}, line {self.line}: `{self.code}` {self.how} {what}"

    def to_json(self) -> dict:
        return {
            "cell": self.cell,
            "line": self.line,
            "module": self.module,
            "how": self.how,
            "code": self.code,
            "names": list(self.names),
            "question": self.question,
        }


def forbidden(module: str, names=()) -> bool:
    """Whether importing ``module`` (names ``names`` from it) is forbidden in a submission."""
    module = module.strip()
    top = module.split(".")[0]
    if top not in FORBIDDEN:
        return False
    if module in ALLOWED:
        return not all(n in ALLOWED[module] for n in names)
    if module == "autograder" and names and all(f"autograder.{n}" in ALLOWED for n in names):
        return False
    return True


def _mentions_path(text: str) -> bool:
    return any(re.search(rf"(^|[/\\.\s'\"]){w}([/\\.\s'\"]|$)", text) for w in PATH_WORDS)


def fold(node: ast.AST, consts: dict[str, str]) -> str | None:
    """The string ``node`` evaluates to when that is plain from the code, else None."""
    if isinstance(node, ast.Constant) and isinstance(node.value, str):
        return node.value
    if isinstance(node, ast.Constant) and isinstance(node.value, bytes):
        return node.value.decode("latin-1")
    if isinstance(node, ast.Name):
        return consts.get(node.id)
    if isinstance(node, ast.JoinedStr):
        parts = []
        for v in node.values:
            if isinstance(v, ast.FormattedValue):
                v = v.value
            part = fold(v, consts)
            if part is None:
                return None
            parts.append(part)
        return "".join(parts)
    if isinstance(node, ast.BinOp) and isinstance(node.op, ast.Add):
        left, right = fold(node.left, consts), fold(node.right, consts)
        return None if left is None or right is None else left + right
    if isinstance(node, ast.Subscript) and isinstance(node.slice, ast.Slice):
        base = fold(node.value, consts)
        s = node.slice
        bounds = [None if b is None else _int(b) for b in (s.lower, s.upper, s.step)]
        if base is None or any(b is False for b in bounds):
            return None
        return base[slice(*bounds)]
    if isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute):
        attr, obj = node.func.attr, node.func.value
        seq = node.args[0] if len(node.args) == 1 else None
        if attr == "join" and isinstance(seq, ast.List | ast.Tuple):
            sep = fold(obj, consts)
            items = [fold(e, consts) for e in seq.elts]
            if sep is not None and None not in items:
                return sep.join(items)
        if attr in ("decode", "lower", "strip") and not node.args:
            base = fold(obj, consts)
            # Bytes are folded to text already, so ``decode`` keeps the text as it is.
            return None if base is None else base if attr == "decode" else getattr(base, attr)()
        if attr == "fromhex" and len(node.args) == 1:
            text = fold(node.args[0], consts)
            try:
                return None if text is None else bytes.fromhex(text).decode("latin-1")
            except ValueError:
                return None
    return None


def _int(node):
    if isinstance(node, ast.Constant) and isinstance(node.value, int):
        return node.value
    if (
        isinstance(node, ast.UnaryOp)
        and isinstance(node.op, ast.USub)
        and isinstance(node.operand, ast.Constant)
    ):
        return -node.operand.value
    return False


def _dotted(node: ast.AST) -> str:
    if isinstance(node, ast.Name):
        return node.id
    if isinstance(node, ast.Attribute):
        return f"{_dotted(node.value)}.{node.attr}"
    if isinstance(node, ast.Call):
        return _dotted(node.func) + "()"
    return ""


def _targets(node) -> tuple[str, ...]:
    out = []
    for t in getattr(node, "targets", [getattr(node, "target", None)]):
        for n in ast.walk(t) if t is not None else ():
            if isinstance(n, ast.Name):
                out.append(n.id)
    return tuple(out)


def _is_importer(node: ast.AST, consts) -> bool:
    """``getattr(x, "__import__")``, ``builtins.__import__``, ``importlib.import_module``..."""
    if isinstance(node, ast.Call) and _dotted(node.func).endswith("getattr") and node.args[1:]:
        return "import" in (fold(node.args[1], consts) or "")
    return _dotted(node).rsplit(".", 1)[-1] in _IMPORTERS


class _Visitor(ast.NodeVisitor):
    def __init__(self, cell: int, source: str, question: str, consts, depth: int, line0: int):
        self.cell, self.lines, self.question = cell, source.splitlines(), question
        self.consts, self.depth, self.line0 = consts, depth, line0
        self.aliases = consts.get(_ALIASES, set())
        self.found: list[Finding] = []
        self.bind: tuple[str, ...] = ()

    def add(self, node, module: str, how: str, names=()):
        line = self.line0 + getattr(node, "lineno", 1)
        text = self.lines[node.lineno - 1].strip() if 0 < node.lineno <= len(self.lines) else ""
        code = text if len(text) <= 80 else text[:77] + "..."
        self.found.append(
            Finding(self.cell, line, module, how, code, tuple(names) or self.bind, self.question)
        )

    def visit_Import(self, node):
        for a in node.names:
            if forbidden(a.name):
                self.add(node, a.name, "imports", (a.asname or a.name.split(".")[0],))

    def visit_ImportFrom(self, node):
        if node.level:
            return
        names = [a.name for a in node.names]
        if forbidden(node.module or "", names):
            self.add(node, node.module or "", "imports", [a.asname or a.name for a in node.names])

    def visit_Assign(self, node):
        self.bind = _targets(node)
        self.generic_visit(node)
        self.bind = ()

    visit_AnnAssign = visit_AugAssign = visit_NamedExpr = visit_Assign

    def visit_Subscript(self, node):
        if _dotted(node.value).endswith("modules"):
            key = fold(node.slice, self.consts)
            if key and forbidden(key):
                self.add(node, key, "takes, from sys.modules,")
        self.generic_visit(node)

    def visit_Call(self, node):
        name = _dotted(node.func)
        last = name.rsplit(".", 1)[-1]
        if (isinstance(node.func, ast.Call) and _is_importer(node.func, self.consts)) or (
            name in self.aliases  # f = getattr(builtins, "__import__"); f("trajgen")
        ):
            last = "__import__"
        args = [fold(a, self.consts) for a in node.args]
        args += [fold(k.value, self.consts) for k in node.keywords]
        first = args[0] if args else None
        if last in _IMPORTERS and first and forbidden(first):
            self.add(node, first, f"imports, through {last},")
        elif last in _EXECUTORS and first:
            self._nested(node, first)
        elif last in _MAGICS:
            text = " ".join(a for a in args if a)
            if _mentions_path(text) or _FALLBACK.search(text):
                self.add(node, _word(text), "runs a command on")
        elif last in _FILE_CALLS:
            path = next((a for a in args if a and _mentions_path(a)), None)
            if path:
                self.add(node, path, "reads the files of")
        self.generic_visit(node)

    def _nested(self, node, text: str):
        if self.depth >= _MAX_DEPTH:
            return
        inner = _scan_source(
            self.cell, text, self.question, self.consts, self.depth + 1, node.lineno - 1
        )
        for f in inner:
            line = self.line0 + node.lineno  # the line of the exec call
            outer = (
                self.lines[node.lineno - 1].strip()[:80] if node.lineno <= len(self.lines) else ""
            )
            how = f.how if f.how.startswith("runs a string") else "runs a string that " + f.how
            self.found.append(
                Finding(
                    f.cell, line, f.module, how, outer or f.code, f.names or self.bind, f.question
                )
            )


def _word(text: str) -> str:
    return next((w for w in PATH_WORDS if w in text), text[:40])


def _python(source: str) -> str:
    """Cell source as Python: IPython magics and shell escapes become calls."""
    try:
        from IPython.core.inputtransformer2 import TransformerManager

        return TransformerManager().transform_cell(source)
    except Exception:  # IPython missing or the cell too broken to transform
        return source


def _parse(source: str):
    try:
        return ast.parse(_python(source))
    except (SyntaxError, ValueError, RecursionError, MemoryError):
        return None


def _scan_source(cell, source, question, consts, depth=0, line0=0) -> list[Finding]:
    tree = _parse(source)
    if tree is None:  # not Python: fall back to a line match
        lines = source.splitlines()
        return [
            Finding(
                cell,
                line0 + source[: m.start()].count("\n") + 1,
                m.group(1),
                "imports",
                lines[source[: m.start()].count("\n")].strip()[:80],
                (),
                question,
            )
            for m in _FALLBACK.finditer(source)
            if forbidden(m.group(1))
        ]
    visitor = _Visitor(cell, source, question, consts, depth, line0)
    visitor.visit(tree)
    return visitor.found


#: Key of the names bound to an importer (``f = getattr(builtins, "__import__")``) in the
#: table of constants.
_ALIASES = "\0aliases"


def _constants(trees) -> dict:
    """Names assigned a plain string anywhere in the notebook (later assignments win), and the
    names bound to an import function."""
    consts: dict = {}
    aliases: set[str] = set()
    for _ in range(3):  # strings built from other names
        for tree in trees:
            for node in ast.walk(tree):
                if isinstance(node, ast.Assign) and len(node.targets) == 1:
                    target = node.targets[0]
                    if isinstance(target, ast.Name):
                        value = fold(node.value, consts)
                        if value is not None:
                            consts[target.id] = value
                        elif _is_importer(node.value, consts):
                            aliases.add(target.id)
    consts[_ALIASES] = aliases
    return consts


def _question_of(metadata) -> str:
    meta = metadata.get("trajgen", {}) if isinstance(metadata, dict) else {}
    q = meta.get("question", "") if isinstance(meta, dict) else ""
    return q if isinstance(q, str) else ""


def scan_cells(cells) -> list[Finding]:
    """Findings in ``cells``: ``(number, source, metadata)`` of each code cell, in order."""
    trees = [t for t in (_parse(src) for _, src, _ in cells) if t is not None]
    consts = _constants(trees)
    found = []
    for number, src, meta in cells:
        found += _scan_source(number, src, _question_of(meta), consts)
    return found


def _defined_and_used(source: str) -> tuple[set[str], set[str]]:
    tree = _parse(source)
    if tree is None:
        return set(), set()
    defined = set()
    for node in tree.body:
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef):
            defined.add(node.name)
        elif isinstance(node, ast.Assign | ast.AnnAssign | ast.AugAssign):
            defined.update(_targets(node))
        elif isinstance(node, ast.ImportFrom | ast.Import):
            defined.update((a.asname or a.name).split(".")[0] for a in node.names)
    used = {n.id for n in ast.walk(tree) if isinstance(n, ast.Name)}
    return defined, used


def attribute(findings: list[Finding], cells, questions) -> dict[int, set[str] | None]:
    """The questions each finding can serve: index of the finding -> question ids.

    A finding serves a question when it is in that question's answer cell, when it binds one of
    the question's names, or when a cell defining one of those names uses a name it binds.
    ``None`` means it could not be tied to any question (then it may serve all of them).
    """
    info = []
    for _, src, meta in cells:
        defined, used = _defined_and_used(src)
        q = _question_of(meta)
        info.append((q, defined, used))
    out: dict[int, set[str] | None] = {}
    for k, f in enumerate(findings):
        qids = {f.question} if f.question else set()
        bound = set(f.names)
        for q in questions:
            names = set(q.names)
            if names & bound:
                qids.add(q.qid)
            for cell_q, defined, used in info:
                if (cell_q == q.qid or defined & names) and used & bound:
                    qids.add(q.qid)
        out[k] = qids or None
    return out
