# Snakemake profile: run the study on a Slurm cluster through snakemake-executor-plugin-slurm
# (pinned in constraints.txt). Use it as
#     snakemake --configfile configs/default.yaml --profile profiles/slurm
# Resources (mem_mb, runtime, cpus_per_task) are declared per rule in workflow/rules; this file
# holds only how to talk to the cluster. What a site changes is marked SITE (docs/cluster.md).
executor: slurm
# jobs in the queue at once
jobs: 100
# seconds to wait for output files to appear on a shared file system
latency-wait: 60
# resubmit a failed job once (node failures, preemption)
retries: 1
printshellcmds: true
# Job status from squeue: it works without Slurm's accounting database, as long as finished
# jobs stay visible for MinJobAge >= 3 x the interval below (Slurm's default MinJobAge is 300 s).
# SITE: with slurmdbd accounting, `sacct` also reports why a job failed.
slurm-status-command: squeue
slurm-init-seconds-before-status-checks: 10
# SITE: the account to charge and, if not the cluster's default, the partition:
# default-resources:
#   slurm_account: "my_account"
#   slurm_partition: "cpu"
# SITE: on clusters without accounts (and in workflow/cluster/local_slurm.sh's test cluster)
# the executor's guess of an account finds nothing and proceeds without one.
