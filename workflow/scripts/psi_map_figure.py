import sys

sm = snakemake  # noqa: F821  (injected by Snakemake's script directive)
sys.stderr = open(sm.log[0], "w")

from eyebench.study.figures import psi_map_figure  # noqa: E402

psi_map_figure(sm.input[0], sm.output[0])
