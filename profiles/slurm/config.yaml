# Snakemake profile: run the study on a Slurm cluster through snakemake-executor-plugin-slurm
# (pinned in constraints.txt). Use it as
#     snakemake --configfile configs/default.yaml --profile profiles/slurm
# Resources: every job asks for default-resources below (the merge asks for more memory in its
# rule). What a site changes is marked SITE (docs/cluster.md).
executor: slurm
# jobs in the queue at once
jobs: 100
# seconds to wait for output files to appear on a shared file system
latency-wait: 60
# resubmit a failed job once (node failures, preemption)
retries: 1
printshellcmds: true
# Monte-Carlo chunks take seconds to minutes, about as long as a Slurm job's start-up (queueing,
# and a Snakemake start on the node): one Slurm job runs 10 of them (and the psi map). The
# executor (2.8) runs a group's jobs one after the other (`--jobs 1` inside the job), so
# `cores: 1` makes Snakemake request one core for a group, its chunks' largest memory and the
# sum of their runtimes, instead of a core per chunk. Merges, tables, figures and findings are
# `localrules` (seconds each): they run on the submitting host (--local-cores).
# SITE: fewer, longer jobs with a larger count; 1 submits every chunk on its own.
groups:
  - mc_chunk=mc
  - table_psi_map=mc
group-components:
  - mc=10
# cores per cluster job (every rule of the study is single-threaded)
cores: 1
# Job status from squeue: it works without Slurm's accounting database, as long as finished
# jobs stay visible for MinJobAge >= 3 x the interval below (Slurm's default MinJobAge is 300 s).
# SITE: with slurmdbd accounting, `sacct` also reports why a job failed.
slurm-status-command: squeue
# first status check 10 s after a submission; the executor lengthens the interval by 10 s per
# check that finds no finished job (up to 180 s) and returns to 10 s when one finishes
slurm-init-seconds-before-status-checks: 10
# Every job is single-threaded; a chunk takes seconds to a minute.
# SITE: the account to charge and, if not the cluster's default, the partition:
#   slurm_account: "my_account"
#   slurm_partition: "cpu"
default-resources:
  mem_mb: 2000
  runtime: 30
# SITE: on clusters without accounts (and in workflow/cluster/local_slurm.sh's test cluster)
# the executor's guess of an account finds nothing and proceeds without one.
