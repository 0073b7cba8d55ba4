"""Tidy result tables: the column contract, validation, atomic I/O and provenance.

Every study returns a long table with one row per (study, sweep, x, method, variant, chunk,
trial, metric) and the columns of :data:`COLUMNS`. A failed method in a trial is a row with
``failed=True``, ``value=NaN`` and a ``reason``, never a dropped row.

Files are written atomically: to a temporary file in the destination directory, then
``os.replace``, so an interrupted job never leaves a half-written table that Snakemake would
take for a finished one. Each parquet file carries a provenance record (config hash, eyebench
version, dependency versions) in its schema metadata under the key ``eyebench_provenance``;
:func:`write_tidy` also writes it to a sidecar JSON.

A tidy file also has a checksum sidecar ``<file>.sha256`` (``sha256sum`` format), written
atomically after the parquet file; :func:`read_tidy` verifies it before parsing, because
parquet's own page checksums are optional and pyarrow neither writes nor verifies them, so a
flipped byte in a data page would otherwise be read without complaint. :func:`read_tidy` also
refuses files whose provenance records differ (results of different configs or code versions).
The config hash of a study's files covers only what determines them (:func:`config_scope`), so
that editing one study does not invalidate the unchanged files of the others.
"""

from __future__ import annotations

import functools
import hashlib
import json
import os
import platform
import tempfile
from collections.abc import Callable, Mapping, Sequence
from importlib import metadata
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

import eyebench
from eyebench._code import code_sha256, package_modules

if TYPE_CHECKING:
    import pandas as pd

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


def config_scope(config: Mapping, study: str, bootstrap: bool = False) -> dict:
    """The part of the config that determines the results of one study.

    A chunk of a study depends on the study's section and on ``base_seed`` (its seed); a summary
    table also on ``bootstrap``. Hashing this scope rather than the whole config keeps the
    provenance of one study's files unchanged when another study is edited (Snakemake does not
    rerun them, so they must still merge).

    Parameters
    ----------
    config : mapping
        The whole experiment config.
    study : str
        A key of ``config``.
    bootstrap : bool
        Include the ``bootstrap`` section.

    Returns
    -------
    dict
        ``{"base_seed": ..., study: section}`` (and ``"bootstrap"``).
    """
    if study not in config:
        raise ValueError(f"study: expected one of {sorted(config)}, got {study!r}")
    scope = {"base_seed": config["base_seed"], study: config[study]}
    if bootstrap:
        scope["bootstrap"] = config["bootstrap"]
    return scope


def provenance(config: Mapping | None = None, code: str | Sequence[str] | None = None) -> dict:
    """Provenance record of a result file.

    Parameters
    ----------
    config : mapping or None
        The config the result was computed from; its hash is recorded.
    code : str or sequence of str or None
        The module(s) that computed the result; the hash of their source and of every eyebench
        module they import (:func:`eyebench._code.code_sha256`) is recorded. None: every module
        of the package.

    Returns
    -------
    dict
        ``config_sha256``, ``config_keys`` (the top-level keys hashed), ``eyebench_version``,
        ``code_sha256``, ``code_modules`` (the module names hashed), ``python``,
        ``dependencies`` (name -> version).
    """
    deps = {}
    for name in _DEPENDENCIES:
        try:
            deps[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            deps[name] = None
    modules = package_modules() if code is None else [code] if isinstance(code, str) else code
    return {
        "config_sha256": None if config is None else config_hash(config),
        "config_keys": None if config is None else sorted(config),
        "eyebench_version": eyebench.__version__,
        "code_sha256": code_sha256(modules),
        "code_modules": sorted(modules),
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
    import pandas as pd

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


def check_columns(columns: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
    """:func:`check_frame` for numpy columns (no pandas): the contract's columns, in order.

    Parameters
    ----------
    columns : mapping of str to array-like
        Column name -> array of length R.

    Returns
    -------
    dict of str to ndarray
        String columns as object arrays of ``str``, the others in their contract dtype.
    """
    missing = [c for c in COLUMNS if c not in columns]
    extra = [c for c in columns if c not in COLUMNS]
    if missing or extra:
        raise ValueError(f"tidy columns: missing {missing}, unexpected {extra}")
    out = {}
    for c, t in COLUMNS.items():
        arr = np.asarray(columns[c])
        out[c] = arr.astype(str).astype(object) if t == "str" else arr.astype(t)
    sizes = {arr.shape for arr in out.values()}
    if len(sizes) != 1 or len(next(iter(sizes))) != 1:
        raise ValueError(f"tidy columns: expected 1-D columns of one length, got shapes {sizes}")
    _check_failures(out["value"], out["failed"], out["reason"] != "")
    return out


def _check_failures(value: np.ndarray, failed: np.ndarray, has_reason: np.ndarray) -> None:
    if np.any(failed & np.isfinite(value)):
        raise ValueError("tidy frame: rows with failed=True must have value NaN")
    if np.any(~failed & ~np.isfinite(value)):
        raise ValueError("tidy frame: rows with a NaN value must have failed=True")
    if np.any(~failed & has_reason):
        raise ValueError("tidy frame: rows with failed=False must have an empty reason")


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
    import pandas as pd

    missing = [c for c in COLUMNS if c not in df.columns]
    if missing:
        raise ValueError(f"tidy frame: missing column(s) {missing}")
    extra = [c for c in df.columns if c not in COLUMNS]
    if extra:
        raise ValueError(f"tidy frame: unexpected column(s) {extra}")
    str_dtype = _str_dtype()
    cols, cast = {}, []
    for c, t in COLUMNS.items():
        col = df[c]
        if t == "str" and col.dtype == str_dtype and not col.isna().any():
            # already the contract's strings (as read from parquet): the same values and dtype
            # as the cast below gives, without turning every row into a Python object and back
            cols[c] = col.array
        else:
            cols[c] = col.astype(object if t == "str" else t).to_numpy()
            cast += [c] if t == "str" else []
    out = pd.DataFrame(cols)
    for c in cast:
        out[c] = out[c].astype(str)
    has_reason = (out["reason"] != "").to_numpy(dtype=bool)  # compared by arrow, no objects
    _check_failures(out["value"].to_numpy(), out["failed"].to_numpy(), has_reason)
    return out


@functools.cache
def _str_dtype():
    """The dtype :func:`check_frame` gives a string column (``astype(str)`` of objects)."""
    import pandas as pd

    return pd.Series(["a"], dtype=object).astype(str).dtype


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


#: pyarrow type of each contract dtype, for :func:`write_rows`.
_ARROW_TYPES = {
    "str": pa.string(),
    "float64": pa.float64(),
    "int64": pa.int64(),
    "bool": pa.bool_(),
}


def write_rows(columns: Mapping[str, np.ndarray], path: str | os.PathLike, prov: Mapping) -> None:
    """Write tidy columns (:func:`check_columns`) to parquet atomically, with pyarrow only.

    The chunk jobs' writer: no pandas import. :func:`read_tidy` reads the file as it reads one
    of :func:`write_tidy`.

    Parameters
    ----------
    columns : mapping of str to ndarray
    path : path-like
    prov : mapping
        Provenance record, stored under ``eyebench_provenance``.
    """
    columns = check_columns(columns)
    arrays = [arrow_column(columns[c], t) for c, t in COLUMNS.items()]
    table = pa.Table.from_arrays(arrays, names=list(COLUMNS))
    meta = {PROVENANCE_KEY: json.dumps(prov, sort_keys=True).encode("utf-8")}
    table = table.replace_schema_metadata(meta)
    atomic_write(Path(path), lambda tmp: pq.write_table(table, tmp))


def arrow_column(values: np.ndarray, kind: str) -> pa.Array:
    """One column of a contract dtype (:data:`COLUMNS`) as an arrow array, from its buffers.

    The same array as ``pa.array(values, type=...)``, without it: pyarrow's ``pa.array``
    imports pandas when pandas is installed (its pandas shim), some 0.4 s of every chunk job.

    Parameters
    ----------
    values : ndarray, shape (N,)
        As :func:`check_columns` returns them (strings as an object array of ``str``).
    kind : {"str", "float64", "int64", "bool"}
    """
    n = len(values)
    if kind == "str":
        data = [v.encode("utf-8") for v in values]
        offsets = np.zeros(n + 1, np.int32)
        lengths = np.fromiter(map(len, data), np.int64, count=n)
        if lengths.sum() > np.iinfo(np.int32).max:  # beyond a string array's 32-bit offsets
            return pa.array(values, type=pa.string())
        np.cumsum(lengths, out=offsets[1:], dtype=np.int32)
        buffers = [None, pa.py_buffer(offsets), pa.py_buffer(b"".join(data))]
        return pa.Array.from_buffers(pa.string(), n, buffers)
    if kind == "bool":  # arrow packs booleans in bits, least significant first
        bits = np.packbits(np.asarray(values, bool), bitorder="little")
        return pa.Array.from_buffers(pa.bool_(), n, [None, pa.py_buffer(bits)])
    arr = np.ascontiguousarray(values, dtype=kind)
    return pa.Array.from_buffers(_ARROW_TYPES[kind], n, [None, pa.py_buffer(arr)])


#: How floats are written to CSV: 17 significant digits, so that they round-trip.
CSV_FLOAT_FORMAT = "%.17g"


def _csv_fields(df: pd.DataFrame) -> list[list] | None:
    """The fields pandas' ``to_csv(index=False, float_format=CSV_FLOAT_FORMAT)`` hands to the
    csv module, column by column, or None for a frame with a column of another kind.

    float64 columns as ``CSV_FLOAT_FORMAT % value`` (NaN as ``""``), as pandas' float
    formatter does per value; integer and bool columns as Python ints and bools and string
    columns as their strings, which the csv module turns into text as it does for pandas.
    """
    import pandas as pd

    if not all(isinstance(c, str) for c in df.columns) or df.columns.has_duplicates:
        return None
    fmt = CSV_FLOAT_FORMAT
    out = []
    for name in df.columns:
        col = df[name]
        dtype = col.dtype
        if isinstance(dtype, np.dtype) and dtype == np.float64:
            values = col.to_numpy()
            # a column of few distinct values (x, most summary columns) formats each once;
            # distinct by their bits, so that -0.0 stays apart from 0.0
            codes, uniques = pd.factorize(values.view(np.int64))
            if 2 * len(uniques) < len(values):
                text = ["" if v != v else fmt % v for v in uniques.view(np.float64).tolist()]
                out.append(np.asarray(text, dtype=object)[codes].tolist())
            else:
                out.append(["" if v != v else fmt % v for v in values.tolist()])
        elif isinstance(dtype, np.dtype) and dtype.kind in "iub":
            out.append(col.to_numpy().tolist())
        elif pd.api.types.is_string_dtype(dtype) and not isinstance(dtype, np.dtype):
            if col.isna().any():
                return None
            codes, uniques = pd.factorize(col)
            out.append(np.asarray(list(uniques), dtype=object)[codes].tolist())
        elif dtype == np.dtype(object) and pd.api.types.infer_dtype(col, skipna=False) == "string":
            out.append(col.tolist())
        else:
            return None
    return out


def _write_csv_fields(df: pd.DataFrame, tmp: Path) -> None:
    """Write a frame as pandas' ``to_csv(tmp, index=False, float_format=CSV_FLOAT_FORMAT)``
    does, the same bytes (tests/test_study_tidy.py), about ten times faster: pandas formats
    every float through a Python lambda and a NaN test and hands the rows over one by one."""
    import csv

    fields = _csv_fields(df)
    if fields is None:
        df.to_csv(tmp, index=False, float_format=CSV_FLOAT_FORMAT)
        return
    # pandas' own writer: the csv module, its default dialect, os.linesep, UTF-8, newline=""
    with open(tmp, "w", encoding="utf-8", newline="") as fh:
        writer = csv.writer(fh, lineterminator=os.linesep, quoting=csv.QUOTE_MINIMAL)
        writer.writerow(list(df.columns))
        writer.writerows(zip(*fields, strict=True))


def write_csv(df: pd.DataFrame, path: str | os.PathLike) -> None:
    """Write a frame to CSV atomically (floats with 17 significant digits, so they round-trip).

    The bytes of pandas' ``df.to_csv(path, index=False, float_format="%.17g")``.

    Parameters
    ----------
    df : pandas.DataFrame
    path : path-like
    """
    atomic_write(Path(path), lambda tmp: _write_csv_fields(df, tmp))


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


def checksum_path(path: str | os.PathLike) -> Path:
    """``results/raw/.../chunk0.parquet`` -> ``results/raw/.../chunk0.parquet.sha256``."""
    path = Path(path)
    return path.with_name(path.name + ".sha256")


def file_sha256(path: str | os.PathLike) -> str:
    """SHA-256 of a file's bytes, 64 hex digits."""
    with open(path, "rb") as fh:
        return hashlib.file_digest(fh, "sha256").hexdigest()


def write_checksum(path: str | os.PathLike) -> None:
    """Write :func:`checksum_path` ``(path)`` atomically, in ``sha256sum`` format.

    Called after ``path`` is complete, so a checksum file always describes a whole file; an
    interruption between the two leaves a file without checksum, which reads as damaged.
    """
    path = Path(path)
    write_text(f"{file_sha256(path)}  {path.name}\n", checksum_path(path))


def checksum_problem(path: str | os.PathLike) -> str | None:
    """Why ``path`` fails its checksum, or None if it matches. Hashes only (no parsing).

    Parameters
    ----------
    path : path-like
        A file written with a checksum (:func:`write_checksum`).

    Returns
    -------
    str or None
        ``"missing"``, ``"no checksum file ..."``, ``"unreadable checksum file ..."`` or
        ``"checksum mismatch ..."``; None when the file is whole.
    """
    path = Path(path)
    side = checksum_path(path)
    if not path.exists():
        return "missing"
    if not side.exists():
        return f"no checksum file {side.name} (the write was interrupted or predates checksums)"
    fields = side.read_text(encoding="utf-8", errors="replace").split()
    if not fields or len(fields[0]) != 64:
        return f"unreadable checksum file {side.name}"
    actual = file_sha256(path)
    if actual != fields[0]:
        return (
            f"checksum mismatch (file {actual[:12]}..., {side.name} {fields[0][:12]}...): "
            "the file is truncated or corrupt"
        )
    return None


def verify_checksum(path: str | os.PathLike) -> None:
    """Raise ``ValueError`` naming ``path`` if it fails its checksum (:func:`checksum_problem`)."""
    problem = checksum_problem(path)
    if problem is not None:
        raise ValueError(
            f"{os.fspath(path)}: {problem}; run `python -m eyebench.workflow repair` (make report "
            "does), then rerun to rebuild it"
        )


def damaged(paths: list) -> list[tuple[str, str]]:
    """``(path, problem)`` of every existing file of ``paths`` that fails its checksum
    (:func:`checksum_problem`); missing files are skipped. Changes nothing."""
    out = []
    for path in paths:
        problem = checksum_problem(path)
        if problem is not None and problem != "missing":
            out.append((os.fspath(path), problem))
    return out


def discard_damaged(paths: list) -> list[tuple[str, str]]:
    """Delete every existing file of ``paths`` that fails its checksum; note why in its place.

    Missing files are skipped (they are simply not built yet). The checksum file of a deleted
    file is rewritten with ``damaged: <problem>``: the workflow lists checksum files as inputs of
    the rules that read the files, so that this change makes Snakemake rerun the reader and
    rebuild the deleted file in the next run (Snakemake does not recreate a missing
    intermediate file whose consumers are up to date). Run by ``python -m eyebench.workflow
    repair`` (which ``make report`` runs first), never while Snakemake reads the workflow.

    Parameters
    ----------
    paths : list of path-like

    Returns
    -------
    list of (str, str)
        ``(path, problem)`` of every deleted file.
    """
    out = damaged(paths)
    for path, problem in out:
        Path(path).unlink(missing_ok=True)
        write_text(f"damaged: {problem}\n", checksum_path(path))
    return out


def write_tidy(
    df: pd.DataFrame,
    parquet: str | os.PathLike,
    csv: str | os.PathLike | None = None,
    config: Mapping | None = None,
    sidecar: bool = True,
    prov: Mapping | None = None,
    code: str | Sequence[str] | None = None,
) -> None:
    """Validate and write a tidy table: parquet + checksum (+ CSV copy, sidecar provenance JSON).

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
    prov : mapping or None
        The provenance record to store, instead of a new one of ``config`` (a merged table
        keeps the record of its chunks).
    code : str or sequence of str or None
        The module(s) that computed the table, for a new record (see :func:`provenance`).
    """
    df = check_frame(df)
    if prov is None:
        prov = provenance(config, code)
    write_parquet(df, parquet, prov)
    write_checksum(parquet)
    if csv is not None:
        write_csv(df, csv)
    if sidecar:
        write_json(prov, sidecar_path(parquet))


def read_provenance(path: str | os.PathLike) -> dict | None:
    """The provenance record stored in a parquet file's metadata, or None if absent."""
    meta = pq.read_schema(path).metadata or {}
    raw = meta.get(PROVENANCE_KEY)
    return None if raw is None else json.loads(raw.decode("utf-8"))


def _differences(a: Mapping, b: Mapping, prefix: str = "") -> list[str]:
    """Dotted names of the fields in which two provenance records differ."""
    out = []
    for key in sorted(set(a) | set(b)):
        va, vb = a.get(key), b.get(key)
        if isinstance(va, Mapping) and isinstance(vb, Mapping):
            out += _differences(va, vb, f"{prefix}{key}.")
        elif va != vb:
            out.append(f"{prefix}{key} ({va!r} vs {vb!r})")
    return out


def read_tidy(
    paths: str | os.PathLike | list,
    expect_config_sha256: str | None = None,
    expect_code_sha256: str | None = None,
) -> pd.DataFrame:
    """Read, verify and concatenate tidy parquet files, validating the contract.

    Every file is checked against its checksum (:func:`verify_checksum`) before it is parsed,
    and every file's provenance record must be present and equal to the first file's: results
    of different configs or code versions are never mixed.

    Parameters
    ----------
    paths : path-like or list of path-like
    expect_config_sha256 : str or None
        If given, the ``config_sha256`` every file must carry (the hash of the config scope the
        caller is working with).
    expect_code_sha256 : str or None
        If given, the ``code_sha256`` every file must carry (the hash of the code that computes
        such files now, :func:`eyebench._code.code_sha256`).

    Returns
    -------
    pandas.DataFrame
        The rows (their common provenance record is :func:`read_provenance` of any file).

    Raises
    ------
    ValueError
        Naming the file: a checksum mismatch or missing checksum, a missing provenance record,
        a provenance field that differs from the first file's (or from
        ``expect_config_sha256`` / ``expect_code_sha256``), or a broken contract.
    """
    if isinstance(paths, str | os.PathLike):
        paths = [paths]
    if not paths:
        raise ValueError("paths: expected at least one parquet file")
    frames, first, first_path = [], None, None
    for path in paths:
        verify_checksum(path)
        table = pq.read_table(path)
        raw = (table.schema.metadata or {}).get(PROVENANCE_KEY)
        if raw is None:
            raise ValueError(f"{os.fspath(path)}: no provenance record in the parquet metadata")
        prov = json.loads(raw.decode("utf-8"))
        if first is None:
            first, first_path = prov, path
            if expect_config_sha256 is not None and prov["config_sha256"] != expect_config_sha256:
                raise ValueError(
                    f"{os.fspath(path)}: provenance field config_sha256 is "
                    f"{prov['config_sha256']!r}, the config gives {expect_config_sha256!r}: the "
                    "file was computed from another config; rebuild it (snakemake --forcerun)"
                )
            if expect_code_sha256 is not None and prov.get("code_sha256") != expect_code_sha256:
                raise ValueError(
                    f"{os.fspath(path)}: provenance field code_sha256 is "
                    f"{prov.get('code_sha256')!r}, the code now gives {expect_code_sha256!r}: "
                    "the file was computed by other code; rebuild it (rerun snakemake, which "
                    "rebuilds stale chunks, or snakemake --forcerun)"
                )
        else:
            diff = _differences(first, prov)
            if diff:
                raise ValueError(
                    f"{os.fspath(path)}: provenance differs from {os.fspath(first_path)} in "
                    f"{'; '.join(diff)}: results of different configs or code versions cannot be "
                    "mixed; rebuild them (snakemake --forcerun)"
                )
        frames.append(table.to_pandas())
    import pandas as pd

    return check_frame(pd.concat(frames, ignore_index=True))
