"""Helpers shared by the fixed-camera real-data studies (:mod:`eyebench.real.rig`,
:mod:`eyebench.real.stereo`): reading ``dataset.yaml``, the camera of a fitted lens model, the
rigid fit of a point set, and the summary with bootstrap intervals over folds or pairs.

The summary lives here, not in :mod:`eyebench.study.stats`, because a domain package never
imports the study layer; it resamples whole folds (or held-out pairs) with replacement, the
unit that the leave-out protocols make independent, and pools their values.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
import pandas as pd
import yaml
from scipy.spatial.transform import Rotation

from eyebench.baselines.backprojection import undistort_to_normalised

#: Statistics of every summary row; each but ``max`` has a bootstrap interval.
STATISTICS = ("mean", "median", "rmse", "p95")
#: Bootstrap resamples and confidence level of the summary intervals.
N_BOOT = 1000
LEVEL = 0.95


def dataset_yaml(directory, kind: str) -> tuple[Path, dict]:
    """The directory and the parsed ``dataset.yaml`` of a data set of ``kind``.

    Checks what every kind needs: the file exists and parses to a mapping, ``name`` is a
    non-empty string, ``kind`` equals ``kind``, ``image_size`` is two positive integers.

    Raises
    ------
    ValueError
        Naming the file and the key that is missing or wrong.
    """
    directory = Path(directory)
    path = directory / "dataset.yaml"
    if not directory.is_dir():
        raise ValueError(f"{directory}: no such data set directory")
    if not path.is_file():
        raise ValueError(f"{path}: missing (every data set directory has a dataset.yaml)")
    try:
        meta = yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        raise ValueError(f"{path}: not valid YAML ({exc})") from exc
    if not isinstance(meta, dict):
        raise ValueError(f"{path}: expected a mapping of keys, got {type(meta).__name__}")
    for key in ("name", "kind", "image_size"):
        if key not in meta:
            raise ValueError(f"{path}: key '{key}' is missing")
    if not isinstance(meta["name"], str) or not meta["name"].strip():
        raise ValueError(f"{path}: 'name' must be a non-empty string, got {meta['name']!r}")
    if meta["kind"] != kind:
        raise ValueError(f"{path}: 'kind' is {meta['kind']!r}, expected {kind!r}")
    meta["image_size"] = image_size(meta["image_size"], f"{path}: 'image_size'")
    return directory, meta


def image_size(value, where: str) -> tuple[int, int]:
    """(width, height) as two positive integers, or a ValueError naming ``where``."""
    ok = (
        isinstance(value, list | tuple)
        and len(value) == 2
        and all(isinstance(x, int) and not isinstance(x, bool) and x > 0 for x in value)
    )
    if not ok:
        raise ValueError(f"{where} must be [width, height], two positive integers, got {value!r}")
    return int(value[0]), int(value[1])


def file_in(directory: Path, meta: dict, key: str) -> Path:
    """The existing file that ``dataset.yaml`` names under ``key`` (relative to the directory)."""
    where = directory / "dataset.yaml"
    if key not in meta:
        raise ValueError(f"{where}: key '{key}' is missing")
    if not isinstance(meta[key], str) or not meta[key]:
        raise ValueError(f"{where}: '{key}' must be a file name, got {meta[key]!r}")
    path = directory / meta[key]
    if not path.is_file():
        raise ValueError(f"{path}: missing (named by '{key}' in {where})")
    return path


def outside_image(uv: np.ndarray, size: tuple[int, int]) -> np.ndarray:
    """Rows of ``uv`` (N, 2) outside ``0 <= u < width, 0 <= v < height`` (as scenes.in_view)."""
    return ~((uv[:, 0] >= 0) & (uv[:, 0] < size[0]) & (uv[:, 1] >= 0) & (uv[:, 1] < size[1]))


@dataclass(frozen=True, eq=False)
class LensCamera:
    """A linear camera ``P`` on ideal pixels, with an optional OpenCV lens model around it.

    Raw (measured) pixels and ideal pixels are related by OpenCV's model: ideal ``= K x`` for
    the normalised coordinates ``x`` of ``cv2.undistortPoints(raw, K, dist)``. Without a lens
    model (``K`` None) raw and ideal pixels are the same.

    Attributes
    ----------
    P : ndarray, shape (3, 4)
        Projection of base points to ideal pixels, any scale.
    K : ndarray, shape (3, 3), or None
        OpenCV camera matrix of the lens model, pixels (zero skew).
    dist : ndarray, shape (5,), or None
        OpenCV ``(k1, k2, p1, p2, k3)``.
    """

    P: np.ndarray
    K: np.ndarray | None = None
    dist: np.ndarray | None = None

    def ideal(self, uv: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Ideal pixels (N, 2) of raw pixels (N, 2) and the undistortion's convergence (N,)."""
        if self.K is None:
            return uv.copy(), np.ones(len(uv), bool)
        xy, ok = undistort_to_normalised(self.K, self.dist, uv)
        return xy @ self.K[:2, :2].T + self.K[:2, 2], ok

    def project(self, points: np.ndarray) -> np.ndarray:
        """Raw pixels (N, 2) of base points (N, 3), mm: P, then the lens model."""
        x = np.column_stack([points, np.ones(len(points))]) @ self.P.T
        ideal = x[:, :2] / x[:, 2:]
        if self.K is None:
            return ideal
        rays = np.linalg.solve(self.K, np.column_stack([ideal, np.ones(len(ideal))]).T).T
        return cv2.projectPoints(rays, np.zeros(3), np.zeros(3), self.K, self.dist)[0][:, 0, :]


def rigid_fit_residuals(points: np.ndarray, model: np.ndarray) -> np.ndarray:
    """Distances (N,) from ``points`` to ``model`` (N, 3) after the best rigid motion.

    The least-squares rotation and translation (no scale) taking the model onto the points
    (Kabsch, ``scipy.spatial.transform.Rotation.align_vectors`` on the centred sets); the RMS
    of the result is the RMS of the rigid fit. Same units as the inputs.
    """
    a = points - points.mean(axis=0)
    b = model - model.mean(axis=0)
    rot, _ = Rotation.align_vectors(a, b)
    return np.linalg.norm(a - rot.apply(b), axis=1)


def plane_distances(points: np.ndarray) -> np.ndarray:
    """Distances (N,) of points (N, 3) from their least-squares plane (SVD of the centred set)."""
    c = points - points.mean(axis=0)
    normal = np.linalg.svd(c, full_matrices=False)[2][-1]
    return np.abs(c @ normal)


def _pooled_stats(x: np.ndarray) -> dict[str, np.ndarray]:
    """Statistics along the last axis of (B, M), NaN entries ignored (they pad the clusters).

    The quantiles are numpy's default (linear interpolation between order statistics), taken
    from each row sorted once with its NaNs last, which is many times faster than
    ``numpy.nanpercentile`` on the bootstrap's (1000, M) arrays.
    """
    x = np.atleast_2d(x)
    finite = np.isfinite(x)
    m = finite.sum(axis=-1)
    s = np.sort(np.where(finite, x, np.inf), axis=-1)
    zero = np.where(finite, x, 0.0)
    with np.errstate(all="ignore"):  # a resample of failed values only gives NaN
        out = {
            "mean": zero.sum(axis=-1) / m,
            "median": _sorted_quantile(s, m, 0.5),
            "rmse": np.sqrt((zero**2).sum(axis=-1) / m),
            "p95": _sorted_quantile(s, m, 0.95),
        }
    return out


def _sorted_quantile(s: np.ndarray, m: np.ndarray, q: float) -> np.ndarray:
    """The q-quantile of the first m[b] entries of each sorted row s[b] (NaN where m is 0)."""
    pos = q * np.maximum(m - 1, 0)
    lo = np.floor(pos).astype(int)
    hi = np.minimum(lo + 1, np.maximum(m - 1, 0))
    a = np.take_along_axis(s, lo[:, None], axis=-1)[:, 0]
    b = np.take_along_axis(s, hi[:, None], axis=-1)[:, 0]
    with np.errstate(all="ignore"):
        out = a + (pos - lo) * (b - a)
    return np.where(m > 0, out, np.nan)


def summarize_clusters(
    values: list[np.ndarray],
    rng: np.random.Generator,
    n_boot: int = N_BOOT,
    level: float = LEVEL,
) -> dict[str, float]:
    """Statistics of pooled values with percentile-bootstrap intervals over clusters.

    Parameters
    ----------
    values : list of ndarray, shape (n_c,)
        The values of each cluster (a fold, a held-out pair); NaN marks a failed value.
    rng : numpy.random.Generator
        Generator of the resamples: ``n_boot`` draws of as many clusters as there are, with
        replacement, whose values are pooled.
    n_boot : int
        Number of resamples (0: no intervals).
    level : float
        Confidence level of the percentile intervals, in (0, 1).

    Returns
    -------
    dict
        ``n`` (values), ``n_failed`` (NaN values), ``failure_rate``, ``n_clusters``, ``mean``,
        ``median``, ``rmse``, ``p95``, ``max`` over the values that did not fail, and
        ``<stat>_lo``, ``<stat>_hi`` for all but ``max``; NaN where
        undefined.
    """
    if not 0.0 < level < 1.0:
        raise ValueError(f"level: expected a number in (0, 1), got {level}")
    if not (isinstance(n_boot, int) and n_boot >= 0):
        raise ValueError(f"n_boot: expected a non-negative integer, got {n_boot!r}")
    n_c = len(values)
    width = max((len(v) for v in values), default=0)
    padded = np.full((n_c, width), np.nan)
    for i, v in enumerate(values):
        padded[i, : len(v)] = v
    n = int(sum(len(v) for v in values))
    n_failed = n - int(np.isfinite(padded).sum())
    out: dict[str, float] = {
        "n": n,
        "n_failed": n_failed,
        "failure_rate": n_failed / n if n else np.nan,
        "n_clusters": n_c,
    }
    good = padded[np.isfinite(padded)]
    if good.size == 0:
        out.update({s: np.nan for s in STATISTICS}, max=np.nan)
        out.update({f"{s}_{e}": np.nan for s in STATISTICS for e in ("lo", "hi")})
        return out
    out.update({s: float(v[0]) for s, v in _pooled_stats(good).items()})
    out["max"] = float(good.max())
    if n_boot == 0:
        out.update({f"{s}_{e}": np.nan for s in STATISTICS for e in ("lo", "hi")})
        return out
    draws = rng.integers(0, n_c, size=(n_boot, n_c))
    boot = _pooled_stats(padded[draws].reshape(n_boot, -1))
    alpha = 100.0 * (1.0 - level) / 2.0
    for s in STATISTICS:
        finite = boot[s][np.isfinite(boot[s])]
        lo, hi = np.percentile(finite, [alpha, 100.0 - alpha]) if finite.size else (np.nan,) * 2
        out[f"{s}_lo"], out[f"{s}_hi"] = float(lo), float(hi)
    return out


#: Columns of a summary table, in order (``n_clusters`` is renamed by the caller).
SUMMARY_KEYS = ("dataset", "method", "variant", "metric")


def summary_table(
    tidy: pd.DataFrame,
    cluster: str,
    rng: np.random.Generator,
    n_boot: int = N_BOOT,
    level: float = LEVEL,
) -> pd.DataFrame:
    """One row per (dataset, method, variant, metric) of a tidy table.

    Parameters
    ----------
    tidy : pandas.DataFrame
        Columns ``dataset, method, variant, metric, value, failed`` and ``cluster``, optionally
        ``unit`` (one per metric, carried into the result).
    cluster : str
        The column whose values are resampled as units ("fold", "pair"); the count of its
        distinct values is the column ``n_<cluster>s`` of the result.
    rng : numpy.random.Generator
    n_boot, level : int, float
        Bootstrap resamples and confidence level (:func:`summarize_clusters`).

    Returns
    -------
    pandas.DataFrame
        ``dataset, method, variant, metric, [unit,] n, n_failed, failure_rate, n_<cluster>s, mean,
        median, rmse, p95, max``, the ``_lo``/``_hi`` bounds and ``top_reason`` (the most
        frequent reason of the failed values, "" if none), in the order of first appearance in
        ``tidy``.
    """
    rows = []
    for key, group in tidy.groupby(list(SUMMARY_KEYS), sort=False):
        values = group["value"].to_numpy(float).copy()
        values[group["failed"].to_numpy(bool)] = np.nan
        per = [values[idx] for idx in group.groupby(cluster, sort=False).indices.values()]
        stats = summarize_clusters(per, rng, n_boot, level)
        stats[f"n_{cluster}s"] = stats.pop("n_clusters")
        unit = {"unit": group["unit"].iloc[0]} if "unit" in group else {}
        reasons = group.loc[group["failed"].to_numpy(bool), "reason"]
        stats["top_reason"] = str(reasons.mode().iloc[0]) if len(reasons) else ""
        rows.append({**dict(zip(SUMMARY_KEYS, key, strict=True)), **unit, **stats})
    return pd.DataFrame(rows)
