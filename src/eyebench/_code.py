"""The code version of a result: a hash of the eyebench source a module runs.

``eyebench.__version__`` changes only at a release, so it cannot tell results of different code
apart during development. :func:`code_sha256` hashes the source of a module and of every eyebench
module it imports, directly or not (found statically, from the ``import`` statements of the
source, so nothing is executed), after parsing: a change of a docstring, a comment or the layout
changes no hash, a change of code does. A compiled module (``eyebench.paper._small``) counts by
its C source, ``_small.c`` beside where its ``.py`` would be, byte for byte (its comments too).
The provenance of every result file records the hash of the code that computed it
(:func:`eyebench.study.tidy.provenance`), so that results of different code are never merged and
the workflow rebuilds the stale ones (:func:`eyebench.study.plan.discard_stale_intermediates`).
"""

from __future__ import annotations

import ast
import functools
import hashlib
import os
from collections.abc import Sequence
from pathlib import Path

#: The root of the eyebench package (the folder of ``eyebench/__init__.py``).
PACKAGE_ROOT = Path(__file__).resolve().parent
PACKAGE = "eyebench"


def module_file(name: str, root: Path = PACKAGE_ROOT) -> Path | None:
    """The source file of module ``name`` (``eyebench.x.y``) under ``root``, or None.

    Parameters
    ----------
    name : str
        Dotted module name starting with ``eyebench``.
    root : path
        Folder of the package ``eyebench``.

    Returns
    -------
    Path or None
        ``root/x/y.py``, ``root/x/y/__init__.py`` or, for a compiled module, its C source
        ``root/x/y.c``; None if none exists.
    """
    parts = name.split(".")
    if parts[0] != PACKAGE:
        return None
    base = root.joinpath(*parts[1:])
    for path in (base.with_suffix(".py"), base / "__init__.py", base.with_suffix(".c")):
        if path.is_file():
            return path
    return None


def _imports(name: str, path: Path) -> frozenset[str]:
    """Names of the eyebench modules whose import the source of ``name`` may trigger.

    For ``from a.b import c`` both ``a.b`` and ``a.b.c`` are candidates (``c`` may be a module
    or a name); candidates that are not modules are dropped by the caller. Relative imports
    are resolved against ``name``. Parsed once per file version (the workflow asks for the
    closure of every job's modules while it builds the DAG).
    """
    return _parsed_imports(name, str(path), path.stat().st_mtime_ns)


@functools.cache
def _parsed_imports(name: str, path_text: str, mtime_ns: int) -> frozenset[str]:
    path = Path(path_text)
    if path.suffix == ".c":  # a compiled module imports no eyebench module
        return frozenset()
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            out.add(mod)
            out.update(f"{mod}.{alias.name}" for alias in node.names)
    return frozenset(m for m in out if m == PACKAGE or m.startswith(PACKAGE + "."))


def module_closure(name: str, root: Path = PACKAGE_ROOT) -> list[str]:
    """The eyebench modules that importing ``name`` imports, ``name`` and its packages included.

    Parameters
    ----------
    name : str
        Dotted module name starting with ``eyebench``.
    root : path
        Folder of the package ``eyebench``.

    Returns
    -------
    list of str
        Sorted module names.

    Raises
    ------
    ValueError
        If ``name`` is not a module of the package.
    """
    if module_file(name, root) is None:
        raise ValueError(f"module: {name!r} is not a module of the package at {root}")
    seen: set[str] = set()
    todo = [name]
    while todo:
        mod = todo.pop()
        if mod in seen:
            continue
        path = module_file(mod, root)
        if path is None:
            continue
        seen.add(mod)
        parts = mod.split(".")
        # importing a.b.c runs a/__init__ and a/b/__init__ first
        todo += [".".join(parts[:i]) for i in range(1, len(parts))]
        todo += sorted(_imports(mod, path))
    return sorted(seen)


def package_modules(root: Path = PACKAGE_ROOT) -> list[str]:
    """Every module of the package under ``root`` (its C sources included), sorted names."""
    root = Path(root).resolve()
    out = []
    for path in [*root.rglob("*.py"), *root.rglob("*.c")]:
        parts = list(path.relative_to(root).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out.append(".".join([PACKAGE, *parts]))
    return sorted(out)


class _StripDocstrings(ast.NodeTransformer):
    """Remove the docstrings of modules, classes and functions."""

    def _strip(self, node):
        self.generic_visit(node)
        body = node.body
        if (
            body
            and isinstance(body[0], ast.Expr)
            and isinstance(body[0].value, ast.Constant)
            and isinstance(body[0].value.value, str)
        ):
            node.body = body[1:] or [ast.Pass()]
        return node

    visit_Module = visit_ClassDef = visit_FunctionDef = visit_AsyncFunctionDef = _strip


def source_digest(path: Path) -> str:
    """SHA-256 of a source file's syntax tree without docstrings, comments or layout.

    A C source (``.c``) is hashed as it is, byte for byte.
    """
    path = Path(path)
    return _source_digest(str(path), path.stat().st_mtime_ns)


@functools.cache
def _source_digest(path: str, mtime_ns: int) -> str:
    text = Path(path).read_text(encoding="utf-8")
    if path.endswith(".c"):
        return hashlib.sha256(text.encode("utf-8")).hexdigest()
    tree = _StripDocstrings().visit(ast.parse(text, filename=path))
    return hashlib.sha256(ast.dump(tree).encode("utf-8")).hexdigest()


def code_sha256(names: str | Sequence[str] = PACKAGE, root: Path = PACKAGE_ROOT) -> str:
    """SHA-256 of the code that modules ``names`` run (closure and digests of their source).

    Parameters
    ----------
    names : str or sequence of str
        Dotted module name(s), e.g. ``"eyebench.study.dlt"``; ``"eyebench"`` alone covers only
        the package's ``__init__`` and what it imports.
    root : path
        Folder of the package ``eyebench``.

    Returns
    -------
    str
        64 hex digits. The files are reread when their modification time changes.
    """
    root = Path(root).resolve()
    names = [names] if isinstance(names, str) else list(names)
    if not names:
        raise ValueError("names: expected at least one module name")
    return _code_sha256(tuple(names), root, source_stamp(root))


def source_stamp(root: Path = PACKAGE_ROOT) -> tuple:
    """``(folder, name, mtime_ns, size)`` of every source and extension file under ``root``.

    A change of any (an edit, a new or deleted module, a rebuilt extension) changes the stamp:
    the cached hashes are recomputed, and the job server (:mod:`eyebench.jobserver`) stops.
    """
    out = []
    for folder, _, files in os.walk(root):
        for name in files:
            if name.endswith((".py", ".c", ".so")):
                st = os.stat(os.path.join(folder, name))
                out.append((folder, name, st.st_mtime_ns, st.st_size))
    return tuple(sorted(out))


@functools.lru_cache(maxsize=4096)
def _code_sha256(names: tuple[str, ...], root: Path, stamp: tuple) -> str:
    # cached per source stamp: the workflow asks for the hash of every job's modules while it
    # builds the DAG (about 100 calls over the same files; 14 ms each without the cache)
    modules = sorted({mod for name in names for mod in module_closure(name, root)})
    digest = hashlib.sha256()
    for mod in modules:
        digest.update(f"{mod}\0{source_digest(module_file(mod, root))}\n".encode())
    return digest.hexdigest()
