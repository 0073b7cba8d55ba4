# Workflow profile, picked up automatically by Snakemake for this workflow. Execution settings
# only (the experiment lives in configs/): the greedy scheduler, because the ILP scheduler's
# per-round solve costs more than it saves for ~200 short single-core jobs.
scheduler: greedy
# Every rule's run block only hands its job to the job server (or a Python process of its own):
# in a thread of this process, instead of a Snakemake process per job.
force-use-threads: true
# Every file is written atomically (eyebench.study.tidy.atomic_write), so redoing a job that was
# interrupted is safe: a plain restart after Ctrl-C or a kill continues instead of stopping with
# IncompleteFilesException. (After a SIGKILL, `snakemake --unlock` first releases the lock.)
rerun-incomplete: true
# Resources of every job (each is single-threaded; the merge asks for more memory in its rule).
default-resources:
  mem_mb: 2000
  runtime: 30
