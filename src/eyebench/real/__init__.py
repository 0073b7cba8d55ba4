"""Real data recorded by others: loaders and the leave-out protocols that run the paper's
methods on them (issue 11). The data sets ship inside the package (``eyebench/data/``)."""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from importlib.resources import files
from pathlib import Path

__all__ = ["DEFAULT_DIRS", "PACKAGE_PREFIX", "data_dirs"]

#: ``eyebench:<name>`` names a data set shipped inside the package, ``eyebench/data/<name>``,
#: found wherever the package is installed (a copied workflow, a user's own project).
PACKAGE_PREFIX = "eyebench:"

#: The default of ``real_data.<kind>``: the project's own copies.
DEFAULT_DIRS: dict[str, tuple[str, ...]] = {
    "eye_in_hand": ("eyebench:ali2019_kuka1",),
    "rig": ("eyebench:heikkila1997",),
    "stereo": ("eyebench:opencv_stereo",),
}


def data_dirs(config: Mapping, kind: str, root: str | os.PathLike = ".") -> list[Path]:
    """The data set directories of ``config["real_data"][kind]``.

    Parameters
    ----------
    config : mapping
        The experiment config (``real_data`` optional; default :data:`DEFAULT_DIRS`).
    kind : {"eye_in_hand", "rig", "stereo"}
    root : path-like
        What a relative directory is relative to (the project root, where Snakemake runs).

    Returns
    -------
    list of pathlib.Path
        ``eyebench:<name>`` resolved to the package's copy, relative paths under ``root``,
        absolute ones as given.

    Raises
    ------
    ValueError
        ``kind`` is unknown, ``real_data.<kind>`` is not a non-empty list of names, or an
        ``eyebench:`` name is malformed.
    """
    if kind not in DEFAULT_DIRS:
        raise ValueError(f"kind: expected one of {sorted(DEFAULT_DIRS)}, got {kind!r}")
    dirs = (config.get("real_data") or {}).get(kind)
    if dirs is None:
        dirs = DEFAULT_DIRS[kind]
    if (
        isinstance(dirs, str | os.PathLike)
        or not isinstance(dirs, Sequence)
        or not dirs
        or not all(isinstance(d, str | os.PathLike) and str(d) for d in dirs)
    ):
        raise ValueError(
            f"real_data.{kind}: expected a non-empty list of directories, got {dirs!r}"
        )
    out = []
    for d in map(str, dirs):
        if d.startswith(PACKAGE_PREFIX):
            name = d[len(PACKAGE_PREFIX) :]
            if not name or "/" in name or name in (".", ".."):
                raise ValueError(
                    f"real_data.{kind}: {d!r}: expected {PACKAGE_PREFIX}<name> of a data set "
                    "in eyebench/data"
                )
            out.append(Path(str(files("eyebench").joinpath("data", name))))
        else:
            out.append(Path(d) if Path(d).is_absolute() else Path(root) / d)
    return out
