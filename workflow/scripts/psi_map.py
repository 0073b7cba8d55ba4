import sys

sm = snakemake  # noqa: F821  (injected by Snakemake's script directive)
sys.stderr = open(sm.log[0], "w")

from eyebench.study.psi_map import write_error_map  # noqa: E402

write_error_map(sm.params.section, sm.output.parquet, sm.output.csv, config=sm.config)
