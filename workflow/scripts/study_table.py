import sys

sm = snakemake  # noqa: F821  (injected by Snakemake's script directive)
sys.stderr = open(sm.log[0], "w")

from eyebench.study.aggregate import study_tables  # noqa: E402

study_tables(sm.input[0], sm.output.csv, sm.output.html, config=sm.config)
