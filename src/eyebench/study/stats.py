"""Summary statistics of Monte-Carlo errors: RMSE, mean, median, p95, max, bootstrap CIs.

The statistics are taken over the trials that did not fail; the failure rate is reported
separately, so that a method that fails is not credited with a small error. Confidence intervals
are percentile-bootstrap 95 % intervals from an explicit seeded generator; the maximum has no
interval (the bootstrap distribution of a sample maximum is degenerate).
"""

from __future__ import annotations

import numpy as np

STATISTICS = ("rmse", "mean", "median", "p95")


def _stats(values: np.ndarray) -> dict[str, np.ndarray]:
    """Statistics along the last axis."""
    return {
        "rmse": np.sqrt(np.mean(values**2, axis=-1)),
        "mean": np.mean(values, axis=-1),
        "median": np.median(values, axis=-1),
        "p95": np.percentile(values, 95.0, axis=-1),
    }


def _stats_by_selection(values: np.ndarray, overwrite: bool = False) -> dict[str, np.ndarray]:
    """:func:`_stats` of finite values without -0.0, for about half of numpy's work.

    ``np.median`` and ``np.percentile`` each partition the bootstrap's (B, N) sample at three or
    four indices at once, which costs numpy several times a partition at one index. This
    partitions once at the p95's lower neighbour ``lo``, takes its upper neighbour as the
    minimum above it, partitions the ``lo`` smallest values once more at the middle and takes
    the lower middle as a maximum: the same order statistics. Then numpy's own last steps on
    them: the median the mean of the middle one or two values, ``(a + b) / 2`` (``np.median``'s
    ``mean``), the p95 numpy's ``_lerp`` with numpy's virtual index ``(N - 1) * 0.95`` and its
    gamma, the ``t >= 0.5`` branch included (``np.percentile``, method "linear"). So the result
    is the same bit for bit (tests/test_study_stats.py). With NaN, or with both zeros, an order
    statistic need not be the same element, hence the preconditions.

    ``overwrite=True`` partitions ``values`` itself (a C-contiguous array the caller owns, such
    as the bootstrap's resamples), after the mean and the RMSE are taken (their sums depend on
    the order): the same partitions, without two copies of the sample.
    """
    n = values.shape[-1]
    if n < 3:  # the middle would lie above lo: numpy's path, as cheap at this size
        return _stats(values)
    virtual = (n - 1) * (95.0 / 100.0)  # numpy's virtual index, n - 2 < virtual < n - 1
    lo = int(np.floor(virtual))
    gamma = virtual - lo
    half = n // 2  # the (upper) middle; half <= lo for n >= 3
    rmse = np.sqrt(np.mean(values**2, axis=-1))
    mean = np.mean(values, axis=-1)
    if overwrite:  # np.partition is a copy, then this same in-place partition
        values.partition(lo, axis=-1)
        part = values
    else:
        part = np.partition(values, lo, axis=-1)
    a = part[..., lo]
    b = part[..., lo + 1 :].min(axis=-1)
    if half == lo:
        below = part
    elif overwrite:
        below = part[..., :lo]
        below.partition(half, axis=-1)
    else:
        below = np.partition(part[..., :lo], half, axis=-1)
    middle = a if half == lo else below[..., half]
    median = middle if n % 2 else (below[..., :half].max(axis=-1) + middle) / 2.0
    diff = b - a
    p95 = b - diff * (1.0 - gamma) if gamma >= 0.5 else a + diff * gamma
    return {"rmse": rmse, "mean": mean, "median": median, "p95": p95}


def summarize(
    values,
    failed,
    rng: np.random.Generator,
    n_boot: int = 1000,
    level: float = 0.95,
    max_boot_elements: int = 4_000_000,
) -> dict[str, float]:
    """Summary of one error sample with bootstrap confidence intervals.

    Parameters
    ----------
    values : array-like, shape (N,)
        Per-trial errors (e.g. mm or px); NaN where the trial failed.
    failed : array-like of bool, shape (N,)
        Failure flag per trial.
    rng : numpy.random.Generator
        Generator of the bootstrap resamples.
    n_boot : int
        Number of bootstrap resamples (0 for no intervals).
    level : float
        Confidence level of the intervals, in (0, 1).
    max_boot_elements : int
        Resamples are drawn in blocks of at most this many elements, to bound memory.

    Returns
    -------
    dict
        ``n``, ``n_failed``, ``failure_rate``, ``rmse``, ``mean``, ``median``, ``p95``, ``max``
        and ``<stat>_lo``, ``<stat>_hi`` for every statistic but ``max``; NaN where undefined
        (no successful trial).
    """
    values = np.asarray(values, dtype=np.float64).ravel()
    failed = np.asarray(failed, dtype=bool).ravel()
    if values.shape != failed.shape:
        raise ValueError(f"values and failed: shapes differ, {values.shape} against {failed.shape}")
    if not 0.0 < level < 1.0:
        raise ValueError(f"level: expected a number in (0, 1), got {level}")
    if n_boot < 0:
        raise ValueError(f"n_boot: expected a non-negative integer, got {n_boot}")
    ok = ~failed & np.isfinite(values)
    good = values[ok]
    n = int(values.size)
    out: dict[str, float] = {
        "n": n,
        "n_failed": int(n - good.size),
        "failure_rate": float(n - good.size) / n if n else np.nan,
    }
    nan_all = {s: np.nan for s in STATISTICS}
    if good.size == 0:
        out.update(nan_all)
        out["max"] = np.nan
        for s in STATISTICS:
            out[f"{s}_lo"] = out[f"{s}_hi"] = np.nan
        return out
    point = _stats(good)
    out.update({s: float(v) for s, v in point.items()})
    out["max"] = float(np.max(good))
    if n_boot == 0:
        for s in STATISTICS:
            out[f"{s}_lo"] = out[f"{s}_hi"] = np.nan
        return out
    # -0.0 next to 0.0 may swap places between partitions: numpy's own two then
    signed_zeros = bool(np.any(np.signbit(good) & (good == 0.0)))
    block = max(1, max_boot_elements // good.size)
    boots: dict[str, list[np.ndarray]] = {s: [] for s in STATISTICS}
    done = 0
    while done < n_boot:
        b = min(block, n_boot - done)
        sample = good[rng.integers(0, good.size, size=(b, good.size))]
        # the resamples are this function's own: partitioned in place
        stats = _stats(sample) if signed_zeros else _stats_by_selection(sample, overwrite=True)
        for s, v in stats.items():
            boots[s].append(v)
        done += b
    alpha = 100.0 * (1.0 - level) / 2.0
    for s in STATISTICS:
        lo, hi = np.percentile(np.concatenate(boots[s]), [alpha, 100.0 - alpha])
        out[f"{s}_lo"] = float(lo)
        out[f"{s}_hi"] = float(hi)
    return out


def rms(values, axis: int = -1) -> np.ndarray:
    """Root mean square along an axis, ignoring nothing (NaN propagates).

    Parameters
    ----------
    values : array-like
    axis : int

    Returns
    -------
    numpy.ndarray
    """
    values = np.asarray(values, dtype=np.float64)
    return np.sqrt(np.mean(values**2, axis=axis))


def crlb_efficiency(crlb_rmse: float, rmse: float) -> float:
    """RMSE over its Cramer-Rao bound, ``rmse / crlb_rmse`` (as :func:`eyebench.bounds.efficiency`).

    1 for an efficient estimator, above 1 otherwise (below 1 only by Monte-Carlo error, or a
    biased estimator, or noise outside the bound's model).

    Parameters
    ----------
    crlb_rmse : float
        Root of the mean CRLB trace over the same points and trials, same unit as ``rmse``.
    rmse : float
        Achieved RMSE.

    Returns
    -------
    float
        NaN when either input is NaN or the bound is 0.
    """
    if not (np.isfinite(crlb_rmse) and np.isfinite(rmse)) or crlb_rmse == 0.0:
        return np.nan
    return float(rmse / crlb_rmse)
