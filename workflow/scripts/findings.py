import sys

sm = snakemake  # noqa: F821  (injected by Snakemake's script directive)
sys.stderr = open(sm.log[0], "w")

from eyebench.study.findings import write_findings  # noqa: E402

write_findings(
    list(sm.input.tables),
    sm.input.psi_map,
    sm.output.rst,
    sm.output.html,
    config=sm.config,
    sections=[sm.input.handeye],
    zhang=sm.input.zhang,
)
