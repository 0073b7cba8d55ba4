"""Tidy result tables: the column contract, validation, atomic I/O and provenance.

Every study returns a long table with one row per (study, sweep, x, method, variant, chunk,
trial, metric) and the columns of :data:`COLUMNS`. A failed method in a trial is a row with
``failed=True``, ``value=NaN`` and a ``reason``, never a dropped row.

Files are written atomically: to a temporary file in the destination directory, then
``os.replace``, so an interrupted job never leaves a half-written table that Snakemake would
take for a finished one. Each parquet file carries a provenance record (config hash, eyebench
version, dependency versions) in its schema metadata under the key ``eyebench_provenance``;
:func:`write_tidy` also writes it to a sidecar JSON.
"""

from __future__ import annotations

import hashlib
import json
import os
import platform
import tempfile
from collections.abc import Callable, Mapping
from importlib import metadata
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

import eyebench

#: Column name -> dtype of a tidy result table, in order.
COLUMNS: dict[str, str] = {
    "study": "str",
    "sweep": "str",
    "x": "float64",
    "method": "str",
    "variant": "str",
    "chunk": "int64",
    "trial": "int64",
    "metric": "str",
    "value": "float64",
    "failed": "bool",
    "reason": "str",
}

PROVENANCE_KEY = b"eyebench_provenance"
_DEPENDENCIES = (
    "numpy",
    "scipy",
    "pandas",
    "opencv-python-headless",
    "pytransform3d",
    "pyarrow",
    "matplotlib",
    "snakemake",
)


def config_hash(config: Mapping) -> str:
    """SHA-256 of the canonical JSON text of a config (sorted keys).

    Parameters
    ----------
    config : mapping
        The experiment config (JSON-serialisable).

    Returns
    -------
    str
        64 hex digits.
    """
    text = json.dumps(config, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def provenance(config: Mapping | None = None) -> dict:
    """Provenance record of a result file.

    Parameters
    ----------
    config : mapping or None
        The config the result was computed from; its hash is recorded.

    Returns
    -------
    dict
        ``config_sha256``, ``eyebench_version``, ``python``, ``dependencies`` (name -> version).
    """
    deps = {}
    for name in _DEPENDENCIES:
        try:
            deps[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            deps[name] = None
    return {
        "config_sha256": None if config is None else config_hash(config),
        "eyebench_version": eyebench.__version__,
        "python": platform.python_version(),
        "dependencies": deps,
    }


def make_frame(rows: Mapping[str, object]) -> pd.DataFrame:
    """Build a tidy frame from column arrays, broadcasting scalars, with the contract dtypes.

    Parameters
    ----------
    rows : mapping
        Column name -> scalar or array of length R. ``failed`` and ``reason`` default to
        ``value`` being NaN and ``""``.

    Returns
    -------
    pandas.DataFrame, shape (R, 11)
    """
    rows = dict(rows)
    value = np.asarray(rows["value"], dtype=np.float64)
    n = value.shape[0] if value.ndim else 1
    rows.setdefault("failed", ~np.isfinite(value))
    rows.setdefault("reason", "")
    data = {}
    for col in COLUMNS:
        if col not in rows:
            raise ValueError(f"rows: missing column {col!r}")
        arr = np.asarray(rows[col])
        if arr.ndim == 0:
            arr = np.full(n, arr.item())
        data[col] = arr
    return check_frame(pd.DataFrame(data))


def check_frame(df: pd.DataFrame) -> pd.DataFrame:
    """Validate a tidy frame against the contract and return it with the contract dtypes.

    Raises ``ValueError`` naming the offending column when a column is missing, a failed row has
    a finite value, or a non-failed row has a NaN value or a reason.

    Parameters
    ----------
    df : pandas.DataFrame
        A tidy result table.

    Returns
    -------
    pandas.DataFrame
        Columns in the order of :data:`COLUMNS`, cast to the contract dtypes.
    """
    missing = [c for c in COLUMNS if c not in df.columns]
    if missing:
        raise ValueError(f"tidy frame: missing column(s) {missing}")
    extra = [c for c in df.columns if c not in COLUMNS]
    if extra:
        raise ValueError(f"tidy frame: unexpected column(s) {extra}")
    out = pd.DataFrame(
        {c: df[c].astype(object if t == "str" else t).to_numpy() for c, t in COLUMNS.items()}
    )
    for c, t in COLUMNS.items():
        if t == "str":
            out[c] = out[c].astype(str)
    value = out["value"].to_numpy()
    failed = out["failed"].to_numpy()
    if np.any(failed & np.isfinite(value)):
        raise ValueError("tidy frame: rows with failed=True must have value NaN")
    if np.any(~failed & ~np.isfinite(value)):
        raise ValueError("tidy frame: rows with a NaN value must have failed=True")
    if np.any(~failed & (out["reason"].to_numpy() != "")):
        raise ValueError("tidy frame: rows with failed=False must have an empty reason")
    return out


def atomic_write(path: Path, write: Callable[[Path], None]) -> None:
    """Call ``write(tmp)`` on a temporary file next to ``path``, then ``os.replace`` it.

    The temporary file is in the destination directory so that the replace is atomic (same
    file system); it is removed if ``write`` raises.
    """
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    os.close(fd)
    try:
        write(Path(tmp))
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_parquet(df: pd.DataFrame, path: str | os.PathLike, prov: Mapping | None) -> None:
    """Write a frame to parquet atomically, provenance in the schema metadata.

    Parameters
    ----------
    df : pandas.DataFrame
        Any frame (tidy or aggregated).
    path : path-like
        Destination ``.parquet`` file.
    prov : mapping or None
        Provenance record (see :func:`provenance`), stored under ``eyebench_provenance``.
    """
    table = pa.Table.from_pandas(df, preserve_index=False)
    if prov is not None:
        meta = dict(table.schema.metadata or {})
        meta[PROVENANCE_KEY] = json.dumps(prov, sort_keys=True).encode("utf-8")
        table = table.replace_schema_metadata(meta)
    atomic_write(Path(path), lambda tmp: pq.write_table(table, tmp))


def write_csv(df: pd.DataFrame, path: str | os.PathLike) -> None:
    """Write a frame to CSV atomically (floats with 17 significant digits, so they round-trip).

    Parameters
    ----------
    df : pandas.DataFrame
    path : path-like
    """
    atomic_write(Path(path), lambda tmp: df.to_csv(tmp, index=False, float_format="%.17g"))


def write_text(text: str, path: str | os.PathLike) -> None:
    """Write a text file atomically (UTF-8)."""
    atomic_write(Path(path), lambda tmp: tmp.write_text(text, encoding="utf-8"))


def write_json(obj: object, path: str | os.PathLike) -> None:
    """Write JSON atomically, sorted keys, indented."""
    write_text(json.dumps(obj, sort_keys=True, indent=2, default=str) + "\n", path)


def sidecar_path(path: str | os.PathLike) -> Path:
    """``results/tidy/x.parquet`` -> ``results/tidy/x.provenance.json``."""
    path = Path(path)
    return path.with_name(path.stem + ".provenance.json")


def write_tidy(
    df: pd.DataFrame,
    parquet: str | os.PathLike,
    csv: str | os.PathLike | None = None,
    config: Mapping | None = None,
    sidecar: bool = True,
) -> None:
    """Validate and write a tidy table: parquet (+ CSV copy) + sidecar provenance JSON.

    Parameters
    ----------
    df : pandas.DataFrame
        Tidy result table (see :func:`check_frame`).
    parquet : path-like
        Destination parquet file.
    csv : path-like or None
        Destination CSV copy, or None for none.
    config : mapping or None
        The config the table was computed from (its hash goes into the provenance).
    sidecar : bool
        Also write the provenance to :func:`sidecar_path` ``(parquet)``.
    """
    df = check_frame(df)
    prov = provenance(config)
    write_parquet(df, parquet, prov)
    if csv is not None:
        write_csv(df, csv)
    if sidecar:
        write_json(prov, sidecar_path(parquet))


def read_provenance(path: str | os.PathLike) -> dict | None:
    """The provenance record stored in a parquet file's metadata, or None if absent."""
    meta = pq.read_schema(path).metadata or {}
    raw = meta.get(PROVENANCE_KEY)
    return None if raw is None else json.loads(raw.decode("utf-8"))


def read_tidy(paths: str | os.PathLike | list) -> pd.DataFrame:
    """Read and concatenate tidy parquet files, validating the contract.

    Parameters
    ----------
    paths : path-like or list of path-like

    Returns
    -------
    pandas.DataFrame
    """
    if isinstance(paths, str | os.PathLike):
        paths = [paths]
    frames = [pd.read_parquet(p) for p in paths]
    if not frames:
        raise ValueError("paths: expected at least one parquet file")
    return check_frame(pd.concat(frames, ignore_index=True))
