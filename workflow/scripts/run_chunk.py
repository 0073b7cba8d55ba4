import sys

sm = snakemake  # noqa: F821  (injected by Snakemake's script directive)
sys.stderr = open(sm.log[0], "w")

from eyebench.study.runner import run_job_to_file  # noqa: E402

run_job_to_file(
    study=sm.wildcards.study,
    sweep=sm.wildcards.sweep,
    x=float(sm.wildcards.x),
    chunk=int(sm.wildcards.chunk),
    n_trials=sm.params.n_trials,
    seed=sm.params.seed,
    section=sm.params.section,
    config=sm.config,
    out=sm.output[0],
)
