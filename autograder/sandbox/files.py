"""What the kernel may read: the reference and the grader are made private, and the self-check's
modules are copied for the kernel into a directory of its own."""

from __future__ import annotations

import ast
import contextlib
import os
import shutil
import stat
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1]


def _is_checkout(root: Path) -> bool:
    """A source checkout, or the source folder of a Gradescope autograder."""
    return (root / "pyproject.toml").is_file() or (root / "run_autograder").is_file()


def private_paths(keep: list[str]) -> list[Path]:
    """What the sandbox user must not read.

    The ``trajgen`` and ``autograder`` packages wherever they are installed; in a source
    checkout (the folder holding this package, with a ``pyproject.toml`` or a
    ``run_autograder``) every entry of the
    checkout except those on the way to ``keep`` (the kernel's Python environment).
    """
    import trajgen

    out = [PACKAGE, Path(trajgen.__file__).resolve().parent]
    root = PACKAGE.parent
    if _is_checkout(root):
        needed = [Path(os.path.realpath(k)) for k in keep]
        for entry in root.iterdir():
            if not any(n == entry or entry in n.parents for n in needed):
                out.append(entry)
    return list(dict.fromkeys(out))


def lock_private(keep: list[str]) -> list[Path]:
    """Take every "other" permission off :func:`private_paths`; the checkout itself keeps only
    "other" execute when the environment lies inside it. Returns the paths changed."""
    changed = []
    targets = [(p, 0) for p in private_paths(keep)]
    root = PACKAGE.parent
    if _is_checkout(root):
        inside = any(Path(os.path.realpath(k)).is_relative_to(root) for k in keep)
        targets.append((root, stat.S_IXOTH if inside else 0))
    for path, allowed in targets:
        with contextlib.suppress(OSError):
            st = os.lstat(path)
            if stat.S_ISLNK(st.st_mode):
                continue
            mode = stat.S_IMODE(st.st_mode)
            new = (mode & ~0o007) | allowed
            if new != mode:
                os.chmod(path, new)
                changed.append(path)
    return changed


# --- What the kernel may import: the self-check and the exercises ------------------------------

#: Subpackages copied whole into the kernel's library: the self-check, which runs in the student's
#: kernel, and the exercise modules it reads the by-hand numbers and the named mistakes from.
KERNEL_PACKAGES = ("check", "exercises")


def _imported_files(source: Path, where: Path) -> list[Path]:
    """Files of this package that the module ``source`` imports (read, not run), the module
    standing at ``where`` in the package."""
    out = []
    for node in ast.walk(ast.parse(source.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom) and node.level:
            base = where.parent
            for _ in range(node.level - 1):
                base = base.parent
            modules = [node.module or ""]
        elif isinstance(node, ast.ImportFrom | ast.Import):
            names = (
                [node.module] if isinstance(node, ast.ImportFrom) else [a.name for a in node.names]
            )
            modules = [n for n in names if (n or "").split(".")[0] == PACKAGE.name]
            base = PACKAGE.parent
        else:
            continue
        for module in modules:
            target = base.joinpath(*[p for p in module.split(".") if p])
            candidates = [target.with_suffix(".py"), target / "__init__.py"]
            if isinstance(node, ast.ImportFrom):  # the names may be submodules
                for a in node.names:
                    candidates += [target / f"{a.name}.py", target / a.name / "__init__.py"]
            out += [c for c in candidates if c.is_file() and c.resolve().is_relative_to(PACKAGE)]
    return out


def kernel_sources() -> dict[str, Path]:
    """What the student's kernel gets: file name in the package -> file. The packages of
    :data:`KERNEL_PACKAGES` whole (with the exercise modules of extra folders), the modules of
    this package they import, and the ``__init__.py`` of every package on the way."""
    from ..exercises import module_files

    todo = [(p, p) for name in KERNEL_PACKAGES for p in sorted((PACKAGE / name).rglob("*.py"))]
    todo += [(p, PACKAGE / "exercises" / p.name) for p in module_files()]
    out: dict[str, Path] = {}
    while todo:
        source, where = todo.pop()
        rel = where.resolve().relative_to(PACKAGE).as_posix()
        if rel in out:
            continue
        out[rel] = source
        todo += [(f, f) for f in _imported_files(source, where.resolve())]
        todo += [(PACKAGE / d / "__init__.py",) * 2 for d in Path(rel).parents]
    return dict(sorted(out.items()))


def public_modules() -> list[str]:
    """The file names of :func:`kernel_sources`, relative to the package."""
    return list(kernel_sources())


def write_public_lib(dest: Path) -> None:
    """Copy :func:`kernel_sources` and the package's data (nothing named secret, private or
    hidden) to ``dest/autograder``, readable by all."""
    pkg = dest / "autograder"
    for rel, source in kernel_sources().items():
        target = pkg / rel
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(source, target)
    data = PACKAGE / "data"
    if data.is_dir():
        for f in data.iterdir():
            if f.is_file() and not any(w in f.name for w in ("secret", "private", "hidden")):
                (pkg / "data").mkdir(parents=True, exist_ok=True)
                shutil.copyfile(f, pkg / "data" / f.name)
    for dirpath, _, filenames in os.walk(dest):
        os.chmod(dirpath, 0o755)
        for name in filenames:
            os.chmod(os.path.join(dirpath, name), 0o644)
