import sys

sm = snakemake  # noqa: F821  (injected by Snakemake's script directive)
sys.stderr = open(sm.log[0], "w")

from eyebench.study.aggregate import merge_chunks  # noqa: E402

merge_chunks(list(sm.input), sm.output.parquet, sm.output.csv, config=sm.config)
