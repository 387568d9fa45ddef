"""Promises the repository keeps: clean notebooks, chapter names, one-way and light imports."""

import ast
import functools
import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def tracked(pattern: str) -> list[Path]:
    out = subprocess.run(
        ["git", "ls-files", pattern], cwd=ROOT, capture_output=True, text=True, check=True
    ).stdout.split()
    return [ROOT / p for p in out]


def all_notebooks() -> list[Path]:
    found = {p for d in ("chapters", "exercises", "solutions") for p in (ROOT / d).glob("*.ipynb")}
    return sorted(found | {p for p in tracked("*.ipynb") if "tests/" not in str(p)})


@pytest.mark.parametrize("nb_path", all_notebooks(), ids=lambda p: str(p.relative_to(ROOT)))
def test_notebook_is_committed_clean_with_python3_kernel(nb_path):
    nb = json.loads(nb_path.read_text())
    assert nb["metadata"].get("kernelspec", {}).get("name") == "python3", "kernelspec python3"
    dirty = [
        i
        for i, c in enumerate(nb["cells"])
        if c["cell_type"] == "code" and (c.get("outputs") or c.get("execution_count"))
    ]
    assert not dirty, f"code cells with outputs or execution counts: {dirty}"


def test_chapters_are_named_and_numbered_in_the_lesson_order():
    names = sorted(p.name for p in (ROOT / "chapters").glob("*.ipynb"))
    assert names, "no chapters"
    for name in names:
        assert re.fullmatch(r"(0\d|10)_[a-z0-9_]+\.ipynb", name), name
    assert "02_polynomials.ipynb" in names


def test_every_chapter_is_in_the_table_of_contents():
    toc = (ROOT / "_toc.yml").read_text()
    for p in (ROOT / "chapters").glob("*.ipynb"):
        assert f"chapters/{p.stem}" in toc, f"{p.name} missing from _toc.yml"


def imports_of(path: Path) -> set[str]:
    return imports_of_node(ast.parse(path.read_text()), path)


def imports_of_node(tree: ast.AST, path: Path | None = None) -> set[str]:
    """The modules that ``tree`` imports (relative imports resolved against ``path``)."""
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:  # relative import: resolve against the package
                pkg = path.relative_to(ROOT).with_suffix("").parts[: -node.level]
                base = ".".join(pkg + ((base,) if base else ()))
            names.add(base)
    return names


CORE = [p for p in (ROOT / "trajgen").glob("*.py")]
WIDGET_MODELS = list((ROOT / "trajgen" / "widgets" / "models").glob("*.py"))


@pytest.mark.parametrize("path", CORE + WIDGET_MODELS, ids=lambda p: str(p.relative_to(ROOT)))
def test_core_and_models_never_import_plotting_or_widgets(path):
    bad = {
        n for n in imports_of(path) if n.split(".")[0] in {"matplotlib", "ipywidgets", "autograder"}
    }
    bad |= {n for n in imports_of(path) if n.startswith("trajgen.widgets") and path in CORE}
    assert not bad, f"{path.name} imports {sorted(bad)}"


@pytest.mark.parametrize(
    "path", sorted((ROOT / "trajgen").rglob("*.py")), ids=lambda p: str(p.relative_to(ROOT))
)
def test_trajgen_never_imports_the_grader(path):
    assert not {n for n in imports_of(path) if n.split(".")[0] == "autograder"}


#: Scipy's subpackages that take a kernel or the grader's command about half a second to load.
HEAVY = ("scipy.optimize", "scipy.integrate", "scipy.interpolate", "scipy.linalg")


def test_the_scipy_the_core_imports_when_called_is_what_it_lists():
    """The grader's batch imports ``trajgen.SCIPY_SUBPACKAGES`` before it forks its workers."""
    import trajgen

    called = set()
    for path in CORE:
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.FunctionDef):
                called |= {n for n in imports_of_node(node, path) if n.startswith("scipy")}
    assert called == set(trajgen.SCIPY_SUBPACKAGES)


@pytest.mark.parametrize("module", ["trajgen", "trajgen.widgets", "autograder.cli"])
def test_importing_the_course_loads_scipy_only_when_a_function_needs_it(module):
    """Every kernel of a chapter and every grading command imports these; the functions that
    need scipy import it themselves (trajgen/__init__.py)."""
    code = f"import sys, {module}; print(sorted(m for m in {HEAVY!r} if m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]", f"import {module} loads {out.stdout.strip()}"


def test_plain_make_lists_every_target_and_makes_nothing():
    text = (ROOT / "Makefile").read_text(encoding="utf8")
    phony = re.search(r"^\.PHONY:(.*?)(?<!\\)\n", text, re.S | re.M).group(1).replace("\\", " ")
    # As typed in a shell, not as a sub-make of `make check` (which would add its own lines).
    env = {k: v for k, v in os.environ.items() if k not in ("MAKEFLAGS", "MFLAGS", "MAKELEVEL")}
    run = functools.partial(subprocess.run, cwd=ROOT, env=env, capture_output=True, text=True)
    proc = run(["make", "-n"])
    assert proc.returncode == 0 and all(ln.startswith("echo ") for ln in proc.stdout.splitlines())
    shown = run(["make", "-s"]).stdout
    listed = {ln.split()[1] for ln in shown.splitlines() if ln.startswith("make ")}
    assert listed == set(phony.split()) - {"help"}
