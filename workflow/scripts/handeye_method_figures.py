import sys

sm = snakemake  # noqa: F821  (injected by Snakemake's script directive)
sys.stderr = open(sm.log[0], "w")

from eyebench.handeye.report import write_method_figures  # noqa: E402

write_method_figures(sm.input[0], sm.output[0])
