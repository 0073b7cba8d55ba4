"""The computation paths of eyebench.paper's public functions, forced one at a time in tests.

``triangulate``, ``backproject`` ("corrected") and ``dlt_calibrate`` choose, by input and size,
the C kernel of :mod:`eyebench.paper._small`, the readable numpy forms of the equations, or the
numpy kernels of :mod:`eyebench.paper._kernels`. Tests run the same input on two paths and
compare them (tests/test_kernels_batched.py, tests/test_kernels_small.py).
"""

from __future__ import annotations

import contextlib

import pytest

from eyebench.paper import eye_in_hand, fixed

PATHS = ("readable", "fast", "c")


@contextlib.contextmanager
def on_path(which: str):
    """Force the public functions of eyebench.paper onto one path: "readable", "fast" or "c".

    "readable" and "fast" are the numpy paths (the C kernel off): the readable forms of the
    equations, or the numpy kernels of :mod:`eyebench.paper._kernels`; "c" is the C kernel of
    :mod:`eyebench.paper._small` at every size (for the inputs it takes: float64 C-ordered).
    """
    if which not in PATHS:
        raise ValueError(f"which: expected one of {PATHS}, got {which!r}")
    readable = which == "readable"
    c = which == "c"
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(fixed, "C_DLT_POINTS", 10**12 if c else -1)
        mp.setattr(fixed, "C_POINTS", 10**12 if c else -1)
        mp.setattr(eye_in_hand, "C_PIXELS", 10**12 if c else -1)
        mp.setattr(fixed, "SMALL_TRIALS", 10**12 if readable else 0)
        mp.setattr(fixed, "SMALL_POINTS", 10**12 if readable else -1)
        mp.setattr(eye_in_hand, "SMALL_PIXELS", 10**12 if readable else -1)
        yield


def readable(fn, *args, **kwargs):
    """``fn(*args, **kwargs)`` on the readable path of the equations."""
    with on_path("readable"):
        return fn(*args, **kwargs)


def fast(fn, *args, **kwargs):
    """``fn(*args, **kwargs)`` on the numpy kernels."""
    with on_path("fast"):
        return fn(*args, **kwargs)


def compiled(fn, *args, **kwargs):
    """``fn(*args, **kwargs)`` on the C kernel."""
    with on_path("c"):
        return fn(*args, **kwargs)
