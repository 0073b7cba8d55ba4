"""The ``uncertainty_real`` table study: :func:`eyebench.study.uncertainty.run_real_table`."""

from eyebench.study.uncertainty import run_real_table as run_table

__all__ = ["run_table"]
