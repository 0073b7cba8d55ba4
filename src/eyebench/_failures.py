"""Per-point failures: raise with the cause, or mask the failed rows (``errors="mask"``).

Also guards against numerical overflow: a row whose result is not finite although no
geometric check failed is a failure ("result not finite"), never silent garbage.
"""

from __future__ import annotations

import functools
from collections.abc import Callable

import numpy as np

from eyebench._checks import _all_finite
from eyebench._errors import DegenerateGeometryError

ERRORS = ("raise", "mask")


def quiet_numerics(func):
    """Run ``func`` with numpy's floating-point warnings off; its results are checked instead."""

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        with np.errstate(all="ignore"):
            return func(*args, **kwargs)

    return wrapper


def finish(result: np.ndarray, errors: str, checks: list[tuple[np.ndarray, str]]):
    """Apply the failure policy to a (N, ...) result (raise, or mask the failed rows).

    Parameters
    ----------
    result : ndarray, shape (N, ...)
    errors : "raise" | "mask"
    checks : list of (bad, message)
        ``bad`` a boolean (N,) array of rows failing that check, ``message`` its cause.

    Returns
    -------
    result, or (result, ok) with failed rows NaN when ``errors == "mask"``.

    The finiteness of the rows is checked column by column, which numpy does several times
    faster than ``np.all(np.isfinite(flat), axis=1)`` along a short axis.
    """
    n = result.shape[0]
    failed = np.zeros(n, bool)
    for bad, _ in checks:
        failed |= bad
    if _all_finite(result):
        overflow = np.zeros(n, bool)
    else:
        flat = result.reshape(n, int(np.prod(result.shape[1:])))
        finite = np.ones(n, bool)
        for j in range(flat.shape[1]):
            finite &= np.isfinite(flat[:, j])
        overflow = ~failed & ~finite
        failed |= overflow
    checks = [*checks, (overflow, "result not finite (coordinates too large or too small)")]
    if errors == "raise":
        if not np.count_nonzero(failed):
            return result
        for bad, message in checks:
            if np.count_nonzero(bad):
                idx = np.flatnonzero(bad)
                raise DegenerateGeometryError(
                    f"{message} ({idx.size} of {n} points, first at index {idx[0]})"
                )
        return result
    result = result.copy()
    result[failed] = np.nan
    return result, ~failed


def finish_lazy(result: np.ndarray, errors: str, failed: np.ndarray, checks: Callable[[], list]):
    """:func:`finish` given the union of the failures; the per-cause masks only when needed.

    The row-wise finiteness check is skipped when every entry is finite (one flat pass).
    """
    if _all_finite(result):
        if errors == "raise" and not np.count_nonzero(failed):
            return result
        if errors == "mask":
            result = result.copy()
            result[failed] = np.nan
            return result, ~failed
    return finish(result, errors, checks())
