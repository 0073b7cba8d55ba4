"""Scratch copies of the workflow (and of the package source) for tests and benchmarks.

The tests and ``make bench`` run Snakemake in a temporary copy of the workflow, never in the
user's project folder: the workflow reads and writes ``results/`` relative to its working
directory. This module owns what such a copy holds (:data:`WORKFLOW_FILES`), how the package
source is snapshotted for runs that must import one fixed version of it (``PYTHONPATH``), and
which ``snakemake`` runs.
"""

from __future__ import annotations

import os
import shutil
import sys
from pathlib import Path

#: The source checkout: ``<root>/src/eyebench/_workspace.py`` (an editable install).
PROJECT_ROOT = Path(__file__).resolve().parents[2]
#: The package folder (``src/eyebench``).
PACKAGE_DIR = Path(__file__).resolve().parent
#: Files and folders of the workflow that a copy holds (those that exist are copied).
WORKFLOW_FILES = ("Snakefile", "workflow", "configs", "report", "profiles")
_IGNORE = ("__pycache__", ".snakemake", "*.pyc")


def copy_workflow(dest: Path, root: Path | None = None) -> Path:
    """Copy the workflow (:data:`WORKFLOW_FILES` under ``root``) into ``dest``.

    Parameters
    ----------
    dest : path
        Destination folder; created if missing. Its ``results/`` is the copy's.
    root : path, optional
        The project folder holding ``Snakefile``; default :data:`PROJECT_ROOT`.

    Returns
    -------
    pathlib.Path
        ``dest``.
    """
    root = PROJECT_ROOT if root is None else Path(root)
    dest = Path(dest)
    dest.mkdir(parents=True, exist_ok=True)
    for name in WORKFLOW_FILES:
        src = root / name
        if src.is_dir():
            shutil.copytree(src, dest / name, ignore=shutil.ignore_patterns(*_IGNORE))
        elif src.is_file():
            shutil.copy2(src, dest / name)
    return dest


def copy_package(dest: Path, *, data: bool = True) -> Path:
    """Copy the source of the running ``eyebench`` package to ``dest/eyebench``.

    A run whose environment has ``PYTHONPATH=dest`` (see :func:`source_env`) imports this copy,
    for the Snakemake process and every job it starts: an edit of the copy is an edit of the
    code the run executes, and an edit of ``src/`` during the run does not reach it.

    Parameters
    ----------
    dest : path
        The folder to put on ``PYTHONPATH``.
    data : bool
        Copy the bundled data sets (``eyebench/data``) too.

    Returns
    -------
    pathlib.Path
        ``dest/eyebench``.
    """
    ignore = (*_IGNORE, "data") if not data else _IGNORE
    target = Path(dest) / "eyebench"
    shutil.copytree(PACKAGE_DIR, target, ignore=shutil.ignore_patterns(*ignore))
    return target


def source_env(dest: Path) -> dict[str, str]:
    """The current environment with ``PYTHONPATH=dest`` (a folder of :func:`copy_package`)."""
    return {**os.environ, "PYTHONPATH": str(dest)}


def snakemake_executable() -> str:
    """The ``snakemake`` of the running interpreter's environment (or the one on ``PATH``)."""
    local = Path(sys.executable).with_name("snakemake")
    return str(local) if local.exists() else "snakemake"
