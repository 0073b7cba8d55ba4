"""The plan of the experiment: which jobs exist, their files, trial counts and seeds.

The Snakemake workflow (``workflow/rules/common.smk``) calls these helpers; they live here so
that they can be imported and tested. A Monte-Carlo job is one ``(study, sweep, x, chunk)``;
its file is :func:`chunk_path` and its seed :func:`eyebench.study.seeds.job_seed`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

from eyebench.study.seeds import canonical_x, job_seed

#: Monte-Carlo studies, in report order; each is a module ``eyebench.study.<name>``.
MC_STUDIES = ("eye_in_hand", "dlt", "locate", "triangulation", "handeye")
#: Studies drawn by the generic sweep figures (handeye has figures of its own).
GENERIC_FIGURE_STUDIES = ("eye_in_hand", "dlt", "locate", "triangulation")


@dataclass(frozen=True)
class Job:
    """One Monte-Carlo chunk job."""

    study: str
    sweep: str
    x: float
    chunk: int
    n_trials: int
    first_trial: int
    seed: int

    @property
    def path(self) -> str:
        return chunk_path(self.study, self.sweep, self.x, self.chunk)


def chunk_path(study: str, sweep: str, x: float, chunk: int) -> str:
    """``results/raw/<study>/<sweep>/<x>/chunk<k>.parquet`` with ``x`` in canonical text."""
    return f"results/raw/{study}/{sweep}/{canonical_x(x)}/chunk{int(chunk)}.parquet"


def trials_per_chunk(section: Mapping) -> int:
    """Trials in every chunk but possibly the last: ``ceil(trials / chunks)``."""
    return math.ceil(int(section["trials"]) / int(section["chunks"]))


def chunk_trials(section: Mapping, chunk: int) -> tuple[int, int]:
    """``(first_trial, n_trials)`` of chunk ``chunk`` of a study section.

    Parameters
    ----------
    section : mapping
        The study's config section (``trials``, ``chunks``).
    chunk : int
        Chunk index in ``[0, chunks)``.

    Returns
    -------
    tuple of int
    """
    trials, chunks = int(section["trials"]), int(section["chunks"])
    if not 0 <= chunk < chunks:
        raise ValueError(f"chunk: expected an index in [0, {chunks}), got {chunk}")
    tpc = trials_per_chunk(section)
    first = chunk * tpc
    return first, max(0, min(tpc, trials - first))


def jobs(config: Mapping, study: str | None = None) -> list[Job]:
    """All Monte-Carlo jobs of the config (or of one study).

    Parameters
    ----------
    config : mapping
        The validated experiment config.
    study : str or None
        Restrict to one study.

    Returns
    -------
    list of Job
    """
    out = []
    for name in MC_STUDIES if study is None else (study,):
        section = config[name]
        for sweep, values in section["sweeps"].items():
            for x in values:
                for chunk in range(int(section["chunks"])):
                    first, n = chunk_trials(section, chunk)
                    if n == 0:
                        continue
                    seed = job_seed(int(config["base_seed"]), name, sweep, float(x), chunk)
                    out.append(Job(name, sweep, float(x), chunk, n, first, seed))
    return out


def find_job(config: Mapping, study: str, sweep: str, x: str | float, chunk: int | str) -> Job:
    """The job with this identity (``x`` as text or float), or ValueError."""
    xc = canonical_x(float(x))
    for job in jobs(config, study):
        if job.sweep == sweep and canonical_x(job.x) == xc and job.chunk == int(chunk):
            return job
    raise ValueError(f"no job {study}/{sweep}/{x}/chunk{chunk} in the config")


def sweep_figures(config: Mapping) -> list[str]:
    """One figure directory per study: ``results/figures/<study>/<sweep>.png`` per sweep."""
    return [f"results/figures/{name}" for name in GENERIC_FIGURE_STUDIES]


def final_targets(config: Mapping) -> list[str]:
    """Every file the workflow's ``rule all`` asks for."""
    targets = []
    for name in MC_STUDIES:
        targets += [
            f"results/tidy/{name}.parquet",
            f"results/tables/{name}.csv",
            f"results/tables/{name}.html",
        ]
    targets += [
        "results/tidy/psi_map.parquet",
        "results/tables/headline.csv",
        "results/tables/headline.html",
        "results/tables/zhang.csv",
        "results/tables/zhang.html",
        "results/figures/psi_map.png",
        "results/figures/printed_vs_corrected.png",
        "results/figures/scene3d.png",
        "results/findings.rst",
        "results/findings.html",
        "results/tables/handeye_budget.csv",
        "results/tables/handeye_budget.html",
        "results/figures/handeye_budget.png",
        "results/figures/handeye_methods",
        "results/handeye_findings.rst",
    ]
    targets += sweep_figures(config)
    return targets
