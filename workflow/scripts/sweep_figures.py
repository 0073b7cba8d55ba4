import sys

sm = snakemake  # noqa: F821  (injected by Snakemake's script directive)
sys.stderr = open(sm.log[0], "w")

from eyebench.study.figures import sweep_figures  # noqa: E402

sweep_figures(sm.input[0], sm.params.sweeps, sm.output[0])
