import sys

sm = snakemake  # noqa: F821  (injected by Snakemake's script directive)
sys.stderr = open(sm.log[0], "w")

from eyebench.study.aggregate import headline  # noqa: E402

headline(list(sm.input.tables), sm.output.csv, sm.output.html, config=sm.config)
