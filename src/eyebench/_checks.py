"""Input validation: every ``check_*`` returns a cleaned float64 array or raises ValueError.

Errors name the argument and what was wrong, e.g.
``ValueError("points: expected shape (N, 3), got (4, 2)")``.
"""

from __future__ import annotations

import math
import numbers

import cv2
import numpy as np

AXES = {"x": 0, "y": 1, "z": 2}
_FLOAT64 = np.dtype(np.float64)
# Arrays up to this size (and 2-D) are checked for finiteness by cv2.checkRange, whose fixed cost
# is a fraction of numpy's np.isfinite(...).all(); above it numpy's pass is the faster.
_SMALL_CHECK = 4096


def _as_float_array(a, name: str) -> np.ndarray:
    if type(a) is np.ndarray and a.dtype is _FLOAT64:  # the common case, without the checks
        return a.copy()
    try:
        arr = np.asarray(a)
    except Exception as exc:  # ragged lists and the like
        raise ValueError(f"{name}: cannot be read as a numeric array ({exc})") from exc
    if arr.dtype == object or not (
        np.issubdtype(arr.dtype, np.number) or np.issubdtype(arr.dtype, np.bool_)
    ):
        raise ValueError(f"{name}: expected a real numeric array, got dtype {arr.dtype}")
    if np.iscomplexobj(arr):
        raise ValueError(f"{name}: expected real numbers, got complex dtype {arr.dtype}")
    return np.array(arr, dtype=np.float64, copy=True)


def _all_finite(arr: np.ndarray) -> bool:
    if arr.ndim <= 2 and 0 < arr.size <= _SMALL_CHECK and arr.flags.c_contiguous:
        # checkRange accepts -DBL_MAX <= a < DBL_MAX: it also refuses the finite +DBL_MAX, so
        # numpy confirms a refusal (rare: a NaN, an infinity or DBL_MAX itself)
        return cv2.checkRange(arr)[0] or bool(np.isfinite(arr).all())
    return bool(np.isfinite(arr).all())


def check_finite(arr: np.ndarray, name: str) -> np.ndarray:
    if not _all_finite(arr):
        bad = int(np.size(arr) - np.count_nonzero(np.isfinite(arr)))
        raise ValueError(f"{name}: contains {bad} NaN or infinite value(s)")
    return arr


def check_array(
    a, name: str, shape: tuple, *, min_rows: int = 0, batch: bool = False
) -> np.ndarray:
    """Validate an array against ``shape`` where ``-1`` means any length.

    With ``batch=True`` any number of leading batch axes is accepted in front of ``shape``.
    """
    arr = _as_float_array(a, name)
    if batch:
        ok = arr.ndim >= len(shape)
        tail = arr.shape[arr.ndim - len(shape) :] if ok else ()
    else:
        ok = arr.ndim == len(shape)
        tail = arr.shape
    if ok:
        for s, t in zip(shape, tail, strict=True):
            if s != -1 and s != t:
                ok = False
    if not ok:
        want = "(" + ", ".join("N" if s == -1 else str(s) for s in shape) + ")"
        prefix = "(..., " + want[1:] if batch else want
        raise ValueError(f"{name}: expected shape {prefix}, got {arr.shape}")
    if min_rows and arr.shape[-len(shape)] < min_rows:
        raise ValueError(f"{name}: expected at least {min_rows} rows, got {arr.shape[-len(shape)]}")
    return check_finite(arr, name)


def check_points(points, name: str = "points", *, min_rows: int = 0, batch: bool = False):
    """Points of shape (N, 3) (or (..., N, 3) with ``batch``), float64, finite."""
    return check_array(points, name, (-1, 3), min_rows=min_rows, batch=batch)


def check_uv(uv, name: str = "uv", *, min_rows: int = 0, batch: bool = False):
    """Pixels of shape (N, 2) (or (..., N, 2) with ``batch``), float64, finite."""
    return check_array(uv, name, (-1, 2), min_rows=min_rows, batch=batch)


def check_matrix(m, name: str, shape: tuple[int, int]) -> np.ndarray:
    return check_array(m, name, shape)


def check_scalar(x, name: str, *, positive: bool = False, nonzero: bool = False) -> float:
    if type(x) is not float:  # a Python float, the common case, needs no type checks
        if isinstance(x, bool) or not isinstance(x, numbers.Real | np.number) or np.iscomplexobj(x):
            raise ValueError(f"{name}: expected a real number, got {type(x).__name__} {x!r}")
        x = float(x)
    if not math.isfinite(x):
        raise ValueError(f"{name}: expected a finite number, got {x}")
    if positive and x <= 0:
        raise ValueError(f"{name}: expected a positive number, got {x}")
    if nonzero and x == 0:
        raise ValueError(f"{name}: expected a non-zero number, got {x}")
    return x


def check_axis(axis) -> int:
    """'x' | 'y' | 'z' -> 0 | 1 | 2."""
    if not isinstance(axis, str) or axis.lower() not in AXES:
        raise ValueError(f"axis: expected one of 'x', 'y', 'z', got {axis!r}")
    return AXES[axis.lower()]


def check_values(value, n: int, name: str = "value") -> np.ndarray:
    """A scalar or an (N,) array of known coordinates, broadcast to (N,)."""
    arr = _as_float_array(value, name)
    if arr.ndim == 0:
        arr = np.full(n, float(arr))
    elif arr.shape != (n,):
        raise ValueError(f"{name}: expected a scalar or shape ({n},), got {arr.shape}")
    return check_finite(arr, name)


def check_same_rows(a: np.ndarray, b: np.ndarray, name_a: str, name_b: str) -> None:
    if a.shape[:-1] != b.shape[:-1]:
        raise ValueError(
            f"{name_a} and {name_b}: row counts differ, {a.shape[:-1]} against {b.shape[:-1]}"
        )


def check_choice(x, name: str, allowed) -> str:
    if x not in allowed:
        raise ValueError(f"{name}: expected one of {sorted(allowed)}, got {x!r}")
    return x
