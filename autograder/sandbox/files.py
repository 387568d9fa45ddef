"""What the kernel may read: the self-check's modules, copied into a folder of the kernel's own,
and a view of the file system without the checkout, the reference and the grader.

As root, the kernel runs in a mount namespace of its own (:mod:`.launch`) where the folders of
:func:`kernel_view` are hidden: nothing on disk changes, not even a mode. Where the grader cannot
make namespaces (a container without the capability), :func:`lock_private` takes "other"
permissions off the same files instead, which changes their modes; the results then say so.
"""

from __future__ import annotations

import ast
import contextlib
import functools
import importlib.machinery
import os
import shutil
import stat
import sys
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1]


def _is_checkout(root: Path) -> bool:
    """A source checkout, or the source folder of a Gradescope autograder."""
    return (root / "pyproject.toml").is_file() or (root / "run_autograder").is_file()


def _holding_checkouts(kept: list[str]) -> set[Path]:
    """The checkouts a kept folder (a real path) lies in, the interpreter's environment inside a
    clone: the rest of each is private too, even where the packages this interpreter imports
    come from another checkout (its editable install pointing elsewhere). Only the view hides
    them: the fallback without namespaces changes modes, which it does only in the checkout
    grading."""
    return {f for k in kept for f in Path(k).parents if _is_checkout(f)}


def _reference() -> Path:
    import trajgen

    return Path(trajgen.__file__).resolve().parent


#: The packages the kernel must not import: the reference implementation and the grader.
GUARDED = ("trajgen", "autograder")


def _importable() -> set[Path]:
    """Every folder of a :data:`GUARDED` package this interpreter can import, not only the one
    imported here: one per entry of ``sys.path``, and those of the other import finders (an
    editable install's, which may point at another checkout than the one grading). The
    kernel runs this interpreter, or one with a part of its path: it finds nothing else."""
    out = {PACKAGE, _reference()}
    finders = [f for f in sys.meta_path if f is not importlib.machinery.PathFinder]
    for name in GUARDED:
        specs = [importlib.machinery.PathFinder.find_spec(name, [e]) for e in sys.path if e]
        for finder in finders:
            with contextlib.suppress(Exception):  # a finder of a third party, whatever it does
                specs.append(finder.find_spec(name, None))
        for spec in specs:
            for folder in getattr(spec, "submodule_search_locations", None) or ():
                out.add(Path(folder).resolve())
    return out


#: Further folders the kernel's view hides: a batch puts its folder of submissions here (in each
#: worker), so that no kernel reads a classmate's notebook or results.
ALSO_HIDDEN: list[str] = []
#: Folders never hidden (whatever ALSO_HIDDEN says): the system the interpreter runs on.
_SYSTEM = ("/usr", "/lib", "/lib64", "/bin", "/etc")


def kernel_view(keep: list[str]) -> dict:
    """What the kernel's mount namespace hides, and what it keeps in sight inside that.

    Hidden: the ``autograder`` and ``trajgen`` packages wherever this interpreter could import
    them from (:func:`_importable`), the whole source checkout holding each (the folder with a
    ``pyproject.toml`` or a ``run_autograder``: solutions, git history, built books) and every
    checkout holding a kept folder (:func:`_holding_checkouts`), every folder on the way to a
    kept one that other users cannot pass through (``/root``, say, when the interpreter lives
    there), and the folders of :data:`ALSO_HIDDEN`; none that holds a system folder. Kept, at
    their own paths: ``keep`` (the interpreter's folders and the sandbox's own). Returns
    ``{"hide": [...], "keep": [...]}``, outermost first.
    """
    kept = sorted({os.path.realpath(k) for k in keep}, key=lambda p: (p.count("/"), p))
    hide = set(map(os.path.realpath, ALSO_HIDDEN))
    for package in _importable():
        hide.add(str(package))
        if _is_checkout(package.parent):
            hide.add(str(package.parent))
    hide |= set(map(str, _holding_checkouts(kept)))
    hide = {h for h in hide if not any(Path(s).is_relative_to(h) for s in _SYSTEM)}
    for k in kept:
        for folder in Path(k).parents:
            with contextlib.suppress(OSError):
                if not os.stat(folder).st_mode & stat.S_IXOTH:
                    hide.add(str(folder))
    return {"hide": sorted(hide, key=lambda p: (p.count("/"), p)), "keep": kept}


# --- Where namespaces cannot be made: modes -----------------------------------------------------


def private_paths(keep: list[str]) -> list[Path]:
    """What :func:`lock_private` takes "other" permissions off: the ``trajgen`` and
    ``autograder`` packages wherever they are installed; in a source checkout every entry of
    the checkout except those on the way to ``keep`` (the kernel's Python environment)."""
    out = [PACKAGE, _reference()]
    root = PACKAGE.parent
    if _is_checkout(root):
        needed = [Path(os.path.realpath(k)) for k in keep]
        for entry in root.iterdir():
            if not any(n == entry or entry in n.parents for n in needed):
                out.append(entry)
    return list(dict.fromkeys(out))


def lock_private(keep: list[str]) -> list[Path]:
    """Take every "other" permission off :func:`private_paths`; the checkout itself keeps only
    "other" execute when the environment lies inside it. Returns the paths changed.

    Only for a grader that cannot make namespaces: the modes stay changed."""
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
    st = source.stat()
    candidates = _import_candidates(source, where, st.st_mtime_ns, st.st_size)
    return [c for c in candidates if c.is_file() and c.resolve().is_relative_to(PACKAGE)]


@functools.cache
def _import_candidates(source: Path, where: Path, _mtime_ns: int, _size: int) -> tuple:
    """The files an import in ``source`` may name. Parsed once per version of the file (its
    time and size are the key): a batch starts a kernel per notebook, with the same package."""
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
            out += [target.with_suffix(".py"), target / "__init__.py"]
            if isinstance(node, ast.ImportFrom):  # the names may be submodules
                for a in node.names:
                    out += [target / f"{a.name}.py", target / a.name / "__init__.py"]
    return tuple(out)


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


def write_public_lib(dest: Path, group: int | None = None) -> None:
    """Copy :func:`kernel_sources` and the package's data (nothing named secret, private or
    hidden) to ``dest/autograder``.

    With ``group`` (the sandbox account's), the copy belongs to the grader and that group and
    is readable by it alone: private to the kernel, which cannot change it for the notebook's
    next run. Without, it is readable by all.
    """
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
    modes = (0o755, 0o644) if group is None else (0o750, 0o640)
    for dirpath, _, filenames in os.walk(dest):
        for path, mode in [(dirpath, modes[0])] + [
            (os.path.join(dirpath, n), modes[1]) for n in filenames
        ]:
            if group is not None:
                os.chown(path, os.getuid(), group)
            os.chmod(path, mode)
