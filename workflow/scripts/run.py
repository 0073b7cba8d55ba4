"""The script of every rule: the job's function in eyebench.workflow (tested there)."""

from eyebench.workflow import run

run(snakemake)  # noqa: F821  (injected by Snakemake's script directive)
