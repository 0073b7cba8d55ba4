import sys

sm = snakemake  # noqa: F821  (injected by Snakemake's script directive)
sys.stderr = open(sm.log[0], "w")

from eyebench.study.aggregate import zhang_tables  # noqa: E402

zhang_tables(sm.output.csv, sm.output.html)
