import sys

sm = snakemake  # noqa: F821  (injected by Snakemake's script directive)
sys.stderr = open(sm.log[0], "w")

from eyebench.study.figures import scene_figure  # noqa: E402

scene_figure(sm.output[0], seed=sm.params.seed)
