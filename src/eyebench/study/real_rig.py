"""The ``real_rig`` table study: its job is :func:`eyebench.study.real_fixed.run_rig_table`."""

from eyebench.study.real_fixed import run_rig_table as run_table

__all__ = ["run_table"]
