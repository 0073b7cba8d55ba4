"""Run one Monte-Carlo job of a registered study and write its chunk file.

The study's ``run_rows`` is its registry entry's (:mod:`eyebench.study.registry`); this module
checks that the rows keep the tidy contract and writes them with their provenance, with numpy
and pyarrow only (a chunk job does not import pandas).
"""

from __future__ import annotations

import logging
import time
from collections.abc import Mapping
from typing import TYPE_CHECKING

import numpy as np

from eyebench.study import registry
from eyebench.study.plan import MC_STUDIES, chunk_code_modules
from eyebench.study.seeds import canonical_x
from eyebench.study.tidy import (
    check_frame,
    config_scope,
    provenance,
    write_checksum,
    write_rows,
)

if TYPE_CHECKING:
    import pandas as pd

log = logging.getLogger("eyebench.study")


def _check_ids(study: str, sweep: str, x: float, chunk: int, cols) -> None:
    """Raise if the rows of a chunk do not all carry its identity."""
    for col, want in {"study": study, "sweep": sweep, "chunk": int(chunk)}.items():
        if not all(v == want for v in cols[col]):
            raise ValueError(f"{study}.run_chunk: column {col!r} is not {want!r} in every row")
    if not all(canonical_x(v) == canonical_x(x) for v in set(cols["x"].tolist())):
        raise ValueError(f"{study}.run_chunk: column 'x' is not {x!r} in every row")


def _rows(study: str, sweep: str, x: float, chunk: int, n_trials: int, rng, section: Mapping):
    if study not in MC_STUDIES:
        raise ValueError(f"study: expected one of {list(MC_STUDIES)}, got {study!r}")
    if sweep not in section["sweeps"]:
        raise ValueError(f"sweep: expected one of {sorted(section['sweeps'])}, got {sweep!r}")
    rows = registry.study(study).run_rows(section, sweep, float(x), int(chunk), int(n_trials), rng)
    cols = rows.columns()
    _check_ids(study, sweep, x, chunk, cols)
    return rows, cols


def run_job(
    study: str,
    sweep: str,
    x: float,
    chunk: int,
    n_trials: int,
    rng: np.random.Generator,
    section: Mapping,
) -> pd.DataFrame:
    """Run one chunk of a study and check that the result keeps the contract.

    Parameters
    ----------
    study : str
        One of :data:`eyebench.study.plan.MC_STUDIES`.
    sweep : str
        Swept parameter (a key of ``section["sweeps"]``).
    x : float
        Its value.
    chunk : int
        Chunk index.
    n_trials : int
        Trials in this chunk.
    rng : numpy.random.Generator
        The job's generator (seeded by :func:`eyebench.study.seeds.job_seed`).
    section : mapping
        The study's config section.

    Returns
    -------
    pandas.DataFrame
        Tidy rows of the chunk.
    """
    rows, _ = _rows(study, sweep, x, chunk, n_trials, rng, section)
    return check_frame(rows.frame())


def run_job_to_file(
    study: str,
    sweep: str,
    x: float,
    chunk: int,
    n_trials: int,
    seed: int,
    section: Mapping,
    config: Mapping,
    out: str,
) -> None:
    """Run one chunk with ``default_rng(seed)`` and write it atomically to ``out`` (parquet).

    Parameters
    ----------
    study, sweep, x, chunk, n_trials, section
        As :func:`run_job`.
    seed : int
        The job seed.
    config : mapping
        The whole experiment config; the hash of the study's scope of it
        (:func:`eyebench.study.tidy.config_scope`: ``base_seed`` and the study's section) goes
        into the provenance.
    out : str
        Destination parquet file (its checksum goes to ``out + ".sha256"``).
    """
    logging.basicConfig(level=logging.INFO, format="%(asctime)s %(name)s %(message)s")
    start = time.perf_counter()
    _, cols = _rows(study, sweep, x, chunk, n_trials, np.random.default_rng(seed), section)
    # the scope of what was run: base_seed and this section (== config[study] in the workflow)
    scope = config_scope({"base_seed": config["base_seed"], study: section}, study)
    write_rows(cols, out, provenance(scope, chunk_code_modules(study)))
    write_checksum(out)
    n_failed = int(cols["failed"].sum())
    log.info(
        "%s/%s/%s/chunk%d: %d trials, %d rows (%d failed) in %.2f s",
        study,
        sweep,
        canonical_x(x),
        chunk,
        n_trials,
        len(cols["value"]),
        n_failed,
        time.perf_counter() - start,
    )
