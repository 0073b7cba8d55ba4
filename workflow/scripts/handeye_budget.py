import sys

sm = snakemake  # noqa: F821  (injected by Snakemake's script directive)
sys.stderr = open(sm.log[0], "w")

from eyebench.handeye.report import write_budget  # noqa: E402

write_budget(sm.input[0], sm.output.csv, sm.output.html, sm.output.png)
