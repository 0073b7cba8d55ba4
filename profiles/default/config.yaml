# Workflow profile, picked up automatically by Snakemake for this workflow. Execution settings
# only (the experiment lives in configs/): the greedy scheduler, because the ILP scheduler's
# per-round solve costs more than it saves for ~200 short single-core jobs.
scheduler: greedy
