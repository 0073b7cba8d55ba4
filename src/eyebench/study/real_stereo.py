"""The ``real_stereo`` table study: its job is
:func:`eyebench.study.real_fixed.run_stereo_table`."""

from eyebench.study.real_fixed import run_stereo_table as run_table

__all__ = ["run_table"]
