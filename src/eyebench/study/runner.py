"""Run one Monte-Carlo job of a registered study and write its chunk file.

The study's ``run_chunk`` is its registry entry's (:mod:`eyebench.study.registry`); this module
checks that the rows keep the tidy contract and writes them with their provenance.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Mapping

import numpy as np
import pandas as pd

from eyebench.study import registry
from eyebench.study.plan import MC_STUDIES, chunk_code_modules
from eyebench.study.seeds import canonical_x
from eyebench.study.tidy import check_frame, config_scope, write_tidy

log = logging.getLogger("eyebench.study")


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
    if study not in MC_STUDIES:
        raise ValueError(f"study: expected one of {list(MC_STUDIES)}, got {study!r}")
    if sweep not in section["sweeps"]:
        raise ValueError(f"sweep: expected one of {sorted(section['sweeps'])}, got {sweep!r}")
    entry = registry.study(study)
    df = check_frame(entry.run_chunk(section, sweep, float(x), int(chunk), int(n_trials), rng))
    ids = {"study": study, "sweep": sweep, "chunk": int(chunk)}
    for col, want in ids.items():
        if not (df[col] == want).all():
            raise ValueError(f"{study}.run_chunk: column {col!r} is not {want!r} in every row")
    if not (df["x"].map(canonical_x) == canonical_x(x)).all():
        raise ValueError(f"{study}.run_chunk: column 'x' is not {x!r} in every row")
    return df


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
    df = run_job(study, sweep, x, chunk, n_trials, np.random.default_rng(seed), section)
    # the scope of what was run: base_seed and this section (== config[study] in the workflow)
    scope = config_scope({"base_seed": config["base_seed"], study: section}, study)
    write_tidy(df, out, config=scope, sidecar=False, code=chunk_code_modules(study))
    n_failed = int(df["failed"].sum())
    log.info(
        "%s/%s/%s/chunk%d: %d trials, %d rows (%d failed) in %.2f s",
        study,
        sweep,
        canonical_x(x),
        chunk,
        n_trials,
        len(df),
        n_failed,
        time.perf_counter() - start,
    )
