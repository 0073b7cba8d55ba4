"""The handeye study (eye-in-hand end to end); the code lives in :mod:`eyebench.handeye.study`."""

from eyebench.handeye.study import run_chunk

__all__ = ["run_chunk"]
