import sys

sm = snakemake  # noqa: F821  (injected by Snakemake's script directive)
sys.stderr = open(sm.log[0], "w")

from eyebench.study.figures import printed_vs_corrected  # noqa: E402

printed_vs_corrected(sm.input[0], sm.output[0])
