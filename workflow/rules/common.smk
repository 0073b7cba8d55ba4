# Config validation, sweep targets and per-job seeds. The logic lives in
# eyebench.study.plan (tested); these are the named helpers the rules call.
from snakemake.utils import validate

from eyebench.study import plan

validate(config, "../schemas/config.schema.yaml")


wildcard_constraints:
    study="|".join(plan.MC_STUDIES),
    sweep="[a-z0-9_]+",
    x="[-+0-9.e]+|inf",
    chunk="[0-9]+",


def all_targets():
    """Every file of the study: tidy tables, summary tables, figures, findings."""
    return plan.final_targets(config)


def chunk_files(wildcards):
    """The chunk files of one study, merged into its tidy table."""
    return [job.path for job in plan.jobs(config, wildcards.study)]


def study_tables():
    """The per-study summary tables, in report order."""
    return [f"results/tables/{name}.csv" for name in plan.MC_STUDIES]


def job_of(wildcards):
    """The job (trial range and seed) a chunk rule runs."""
    return plan.find_job(
        config, wildcards.study, wildcards.sweep, wildcards.x, wildcards.chunk
    )


def job_seed(wildcards):
    """The job's seed: a hash of (base_seed, study, sweep, x, chunk)."""
    return job_of(wildcards).seed


def job_n_trials(wildcards):
    """Trials in this chunk (the last chunk may be shorter)."""
    return job_of(wildcards).n_trials


def study_section(wildcards):
    """The study's config section, passed whole to its run_chunk."""
    return config[wildcards.study]


def headline_conditions():
    """The representative condition of each study, for the headline table."""
    return {name: config[name]["headline"] for name in plan.MC_STUDIES}


def study_sweeps(wildcards):
    """The sweeps of one study, one figure each."""
    return list(config[wildcards.study]["sweeps"])
