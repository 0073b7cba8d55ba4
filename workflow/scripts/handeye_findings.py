import sys

sm = snakemake  # noqa: F821  (injected by Snakemake's script directive)
sys.stderr = open(sm.log[0], "w")

from eyebench.handeye.report import write_findings  # noqa: E402

write_findings(sm.input[0], sm.output[0], sm.params.nominal)
