"""A real non-coplanar calibration rig seen in one image: the paper's section 3 on real pixels.

Data: a directory with a ``dataset.yaml`` of ``kind: rig`` (format in docs/real-data.md, e.g.
the shipped ``eyebench/data/heikkila1997``): known 3D points of the rig (mm), their measured
pixels, and the unit normal of the face each point lies on. :func:`load_rig` reads and
validates it.

Protocol (:func:`run_rig`), k-fold cross-validation over the points (seeded folds, default
k = :data:`K_FOLDS`): each method calibrates the camera on the training points; the held-out
points are then

- reprojected, ``reproj_px``: the distance of each held-out point's predicted pixel (through
  the method's lens model, if it has one) from its measured pixel;
- located from the one image with their known coordinate (section 3.2: each point's
  coordinate along its face normal, Z on the face Z = 0 and X on the face X = 0.069 mm of
  Heikkilä's rig), ``loc_err_mm``: the distance of the located point from the known one.

Per fold also ``train_rms_px``, the RMS reprojection error on the training points (the
calibration's own residual). Methods (:data:`RIG_METHODS`, label ``(method, variant)``):

- ``paper_dlt`` (:func:`eyebench.paper.dlt_calibrate`, eq. 3-1, a34 = 1), ``dlt_normalized``
  and ``dlt_gold_standard`` (:mod:`eyebench.baselines`), variant ``raw``: on the measured
  pixels, no lens model (the paper has none);
- the same three, variant ``undistorted``: on pixels undistorted by the training fold's own
  OpenCV calibration (:data:`UNDISTORT_MODEL`, k1 k2); held-out pixels are undistorted by that
  same model and reprojections distorted back. The difference from ``raw`` is what the missing
  lens model costs the paper's method on real data;
- ``opencv`` (:func:`eyebench.baselines.calibrate_opencv`; for a non-coplanar rig it starts
  from the normalised DLT's K with ``CALIB_USE_INTRINSIC_GUESS``), variant the distortion
  model: ``none``, ``k1k2``, ``k1k2p1p2k3``.

Every method locates through its own camera: pixels made ideal by its lens model, then the
paper's linear solve :func:`eyebench.paper.locate_with_known` with its P (for OpenCV
``P = K [R | t]``; that is :func:`eyebench.baselines.backproject_opencv`'s computation).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
import pandas as pd
import scipy.io

from eyebench import baselines, paper
from eyebench.baselines import projection_from_calibration
from eyebench.real._fixed import (
    LEVEL,
    N_BOOT,
    LensCamera,
    dataset_yaml,
    file_in,
    outside_image,
    summary_table,
)

__all__ = [
    "K_FOLDS",
    "RIG_METHODS",
    "RIG_METRICS",
    "UNDISTORT_MODEL",
    "RigData",
    "load_rig",
    "rig_folds",
    "rig_summary",
    "run_rig",
]

#: Default number of folds of the cross-validation over points.
K_FOLDS = 5
#: OpenCV distortion model whose training-fold calibration undistorts the pixels of the DLTs'
#: ``undistorted`` variant.
UNDISTORT_MODEL = "k1k2"
#: The metrics of the tidy table, with their units.
RIG_METRICS = {"reproj_px": "px", "loc_err_mm": "mm", "train_rms_px": "px"}
#: Columns of the tidy table of :func:`run_rig`.
TIDY_COLUMNS = [
    "dataset",
    "method",
    "variant",
    "fold",
    "point",
    "metric",
    "unit",
    "value",
    "failed",
    "reason",
]
#: Tolerance on the unit, axis-aligned face normals (absolute, per component).
NORMAL_TOL = 1e-6
AXIS_NAMES = "xyz"


@dataclass(frozen=True, eq=False)
class RigData:
    """One image of a non-coplanar rig with known points.

    Attributes
    ----------
    name : str
        The data set's ``name`` (``dataset.yaml``).
    directory : Path
    image_size : (int, int)
        (width, height), pixels.
    points : ndarray, shape (N, 3), mm
        Known rig points (rig frame).
    uv : ndarray, shape (N, 2), pixels
        Their measured images.
    known_axis : ndarray of int, shape (N,)
        Axis (0, 1, 2 for x, y, z) of each point's face normal: the coordinate known when the
        point is located from the image (section 3.2).
    """

    name: str
    directory: Path
    image_size: tuple[int, int]
    points: np.ndarray
    uv: np.ndarray
    known_axis: np.ndarray


def _read_table(path: Path, meta: dict, key: str, where: Path) -> np.ndarray:
    """The array named by ``meta[key]``: a variable of a .mat file or a whole text table."""
    if path.suffix.lower() == ".mat":
        if key not in meta or not isinstance(meta[key], str):
            raise ValueError(f"{where}: key '{key}' (the variable in {path.name}) is missing")
        try:
            mat = scipy.io.loadmat(path)
        except Exception as exc:  # scipy raises several types for unreadable files
            raise ValueError(f"{path}: cannot be read as a MATLAB file ({exc})") from exc
        if meta[key] not in mat:
            names = sorted(k for k in mat if not k.startswith("__"))
            raise ValueError(f"{path}: no variable '{meta[key]}' (it holds {names})")
        try:
            return np.asarray(mat[meta[key]], dtype=np.float64)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"{path}: variable '{meta[key]}' is not numeric ({exc})") from exc
    try:
        return np.atleast_2d(
            np.loadtxt(
                path, delimiter="," if path.suffix == ".csv" else None, comments="#", ndmin=2
            )
        )
    except ValueError as exc:
        raise ValueError(f"{path}: cannot be read as a numeric table ({exc})") from exc


def _bad_rows(mask: np.ndarray) -> str:
    rows = (np.flatnonzero(mask) + 1).tolist()
    more = f" and {len(rows) - 5} more" if len(rows) > 5 else ""
    return f"row{'s' if len(rows) > 1 else ''} {', '.join(map(str, rows[:5]))}{more}"


def load_rig(directory) -> RigData:
    """Read and validate a rig data set (``kind: rig``, format in docs/real-data.md).

    ``dataset.yaml`` keys: ``name``, ``kind: rig``, ``image_size: [width, height]``,
    ``points`` (a MATLAB file with the variable ``variable``, or a text table: ``.csv``
    comma-separated, otherwise whitespace), one row per point ``X, Y, Z (mm), u, v (px)``; and
    ``normals``, the variable of the same file (or, for a text table, the columns 6..8) holding
    each point's unit face normal, parallel to a rig axis.

    Parameters
    ----------
    directory : str or Path

    Returns
    -------
    RigData

    Raises
    ------
    ValueError
        Naming the file, and the (1-based) row where the data is wrong: a missing file, key or
        variable, a wrong shape, fewer than 6 points, a NaN or infinite entry, a pixel outside
        the image, a normal that is not a unit vector along an axis.
    """
    directory, meta = dataset_yaml(directory, "rig")
    where = directory / "dataset.yaml"
    path = file_in(directory, meta, "points")
    text = path.suffix.lower() != ".mat"
    table = _read_table(path, meta, "variable", where)
    cols = 8 if text else 5
    label = path.name if text else f"{path.name} variable '{meta['variable']}'"
    if table.ndim != 2 or table.shape[1] != cols:
        raise ValueError(
            f"{path}: {label} has shape {table.shape}, expected (N, {cols}): "
            + ("X, Y, Z, u, v, nx, ny, nz" if text else "X, Y, Z (mm), u, v (px)")
        )
    if text:
        table, normals, nlabel = table[:, :5], table[:, 5:], f"{path.name} columns 6..8"
    else:
        if "normals" not in meta:
            raise ValueError(
                f"{where}: key 'normals' is missing (the variable of each point's face normal, "
                "which gives the coordinate known in section 3.2)"
            )
        normals = _read_table(path, meta, "normals", where)
        nlabel = f"{path.name} variable '{meta['normals']}'"
        if normals.shape != (table.shape[0], 3):
            raise ValueError(
                f"{path}: {nlabel} has shape {normals.shape}, expected ({table.shape[0]}, 3)"
            )
    if table.shape[0] < paper.fixed.MIN_DLT_POINTS:
        raise ValueError(f"{path}: {label} has {table.shape[0]} points, the DLT needs at least 6")
    bad = ~np.isfinite(table).all(axis=1)
    if bad.any():
        raise ValueError(f"{path}: {label}, {_bad_rows(bad)}: NaN or infinite entry")
    bad = ~np.isfinite(normals).all(axis=1)
    if bad.any():
        raise ValueError(f"{path}: {nlabel}, {_bad_rows(bad)}: NaN or infinite entry")
    size = meta["image_size"]
    bad = outside_image(table[:, 3:], size)
    if bad.any():
        i = np.flatnonzero(bad)[0]
        raise ValueError(
            f"{path}: {label}, {_bad_rows(bad)}: pixel outside the {size[0]} x {size[1]} image "
            f"(row {i + 1}: u = {table[i, 3]:g}, v = {table[i, 4]:g})"
        )
    axis = np.argmax(np.abs(normals), axis=1)
    along = np.abs(normals[np.arange(len(axis)), axis])
    off = np.abs(normals).sum(axis=1) - along
    bad = (np.abs(along - 1.0) > NORMAL_TOL) | (off > NORMAL_TOL)
    if bad.any():
        raise ValueError(
            f"{path}: {nlabel}, {_bad_rows(bad)}: a face normal must be a unit vector along "
            "x, y or z"
        )
    return RigData(
        name=meta["name"],
        directory=directory,
        image_size=size,
        points=np.ascontiguousarray(table[:, :3]),
        uv=np.ascontiguousarray(table[:, 3:]),
        known_axis=axis,
    )


def rig_folds(n: int, k: int, rng: np.random.Generator) -> list[np.ndarray]:
    """The held-out point indices of each of ``k`` folds: a random partition of ``range(n)``.

    Fold sizes differ by at most one (``numpy.array_split`` of a permutation drawn by ``rng``);
    each index is held out exactly once.
    """
    if not (isinstance(k, int) and 2 <= k <= n):
        raise ValueError(f"k: expected an integer between 2 and the {n} points, got {k!r}")
    return [np.sort(f) for f in np.array_split(rng.permutation(n), k)]


# --- the methods: (points (N, 3), uv (N, 2), image_size) -> LensCamera --------------------------


def _linear(dlt: Callable) -> Callable:
    def fit(points, uv, size):
        return LensCamera(P=dlt(points, uv))

    return fit


def _opencv_camera(points, uv, size, model) -> LensCamera:
    res = baselines.calibrate_opencv([points], [uv], size, model)
    P = projection_from_calibration(res.K, res.rvecs[0], res.tvecs[0])
    return LensCamera(P=P, K=res.K, dist=res.dist)


def _opencv(model: str) -> Callable:
    def fit(points, uv, size):
        return _opencv_camera(points, uv, size, model)

    return fit


def _undistorted(dlt: Callable) -> Callable:
    def fit(points, uv, size):
        lens = _opencv_camera(points, uv, size, UNDISTORT_MODEL)
        ideal, ok = lens.ideal(uv)
        if not ok.all():
            raise RuntimeError(
                f"cv2.undistortPoints did not converge for {int((~ok).sum())} training points"
            )
        return LensCamera(P=dlt(points[ok], ideal[ok]), K=lens.K, dist=lens.dist)

    return fit


_DLTS = {
    "paper_dlt": paper.dlt_calibrate,
    "dlt_normalized": baselines.dlt_normalized,
    "dlt_gold_standard": baselines.dlt_gold_standard,
}
#: ``(method, variant) -> fit(points, uv, image_size) -> LensCamera``, in table order.
RIG_METHODS: dict[tuple[str, str], Callable] = {
    **{(m, "raw"): _linear(f) for m, f in _DLTS.items()},
    **{(m, "undistorted"): _undistorted(f) for m, f in _DLTS.items()},
    **{("opencv", model): _opencv(model) for model in baselines.DISTORTION_MODELS},
}


def _locate(cam: LensCamera, uv, points, axes) -> tuple[np.ndarray, np.ndarray]:
    """Located points (N, 3) and success (N,): ideal pixels, then section 3.2 per known axis."""
    ideal, ok = cam.ideal(uv)
    out = np.full((len(uv), 3), np.nan)
    for k in np.unique(axes):
        rows = np.flatnonzero(axes == k)
        X, good = paper.locate_with_known(
            cam.P,
            np.where(ok[rows, None], ideal[rows], 0.0),
            AXIS_NAMES[k],
            points[rows, k],
            errors="mask",
        )
        out[rows] = X
        ok[rows] &= good
    return out, ok


def _reproject(cam: LensCamera, points, uv) -> np.ndarray:
    with np.errstate(all="ignore"):  # a point on the principal plane gives inf, a failure
        return np.linalg.norm(cam.project(points) - uv, axis=1)


def _fold_rows(data: RigData, fold: int, test: np.ndarray, method, variant, fit) -> list[dict]:
    train = np.setdiff1d(np.arange(len(data.points)), test)
    base = {"dataset": data.name, "method": method, "variant": variant, "fold": fold}
    try:
        cam = fit(data.points[train], data.uv[train], data.image_size)
    except (ValueError, RuntimeError, cv2.error) as exc:  # DegenerateGeometryError is a ValueError
        reason = f"{type(exc).__name__}: {exc}"
        rows = [{**base, "point": -1, "metric": "train_rms_px"}]
        for metric in ("reproj_px", "loc_err_mm"):
            rows += [{**base, "point": int(i), "metric": metric} for i in test]
        return [{**r, "value": np.nan, "failed": True, "reason": reason} for r in rows]
    e_train = _reproject(cam, data.points[train], data.uv[train])
    e_test = _reproject(cam, data.points[test], data.uv[test])
    located, ok = _locate(cam, data.uv[test], data.points[test], data.known_axis[test])
    e_loc = np.linalg.norm(located - data.points[test], axis=1)
    rms = float(np.sqrt(np.mean(e_train**2)))
    rows = [
        {
            **base,
            "point": -1,
            "metric": "train_rms_px",
            "value": rms,
            "failed": not np.isfinite(rms),
            "reason": "" if np.isfinite(rms) else "training reprojection not finite",
        }
    ]
    for metric, values, good in (
        ("reproj_px", e_test, np.isfinite(e_test)),
        ("loc_err_mm", e_loc, ok & np.isfinite(e_loc)),
    ):
        why = "" if metric == "reproj_px" else "locate_with_known or undistortion failed"
        rows += [
            {
                **base,
                "point": int(i),
                "metric": metric,
                "value": float(v) if g else np.nan,
                "failed": not g,
                "reason": "" if g else why or "reprojection not finite",
            }
            for i, v, g in zip(test, values, good, strict=True)
        ]
    return rows


def run_rig(
    data: RigData,
    k: int = K_FOLDS,
    seed: int = 0,
    methods: dict[tuple[str, str], Callable] | None = None,
) -> pd.DataFrame:
    """The k-fold cross-validation of every method on one rig data set.

    Parameters
    ----------
    data : RigData
    k : int
        Number of folds, 2 <= k <= N.
    seed : int
        Seed of the fold partition (``numpy.random.default_rng(seed)``).
    methods : dict, optional
        ``(method, variant) -> fit``; default :data:`RIG_METHODS`.

    Returns
    -------
    pandas.DataFrame
        Tidy: one row per (method, variant, fold, point, metric) with ``dataset, method,
        variant, fold, point, metric, unit, value, failed, reason``; ``point`` is the 0-based row of
        the data (-1 for ``train_rms_px``, one per fold); values px or mm (:data:`RIG_METRICS`),
        NaN where failed, ``reason`` the cause.
    """
    methods = RIG_METHODS if methods is None else methods
    folds = rig_folds(len(data.points), k, np.random.default_rng(seed))
    rows = []
    for (method, variant), fit in methods.items():
        for fold, test in enumerate(folds):
            rows += _fold_rows(data, fold, test, method, variant, fit)
    df = pd.DataFrame(rows, columns=[c for c in TIDY_COLUMNS if c != "unit"])
    df.insert(TIDY_COLUMNS.index("unit"), "unit", df["metric"].map(RIG_METRICS))
    return df


def rig_summary(
    tidy: pd.DataFrame, seed: int = 0, n_boot: int = N_BOOT, level: float = LEVEL
) -> pd.DataFrame:
    """The ``real_rig`` table: one row per (dataset, method, variant, metric).

    Statistics over the pooled values (held-out points, or folds for ``train_rms_px``) with
    percentile-bootstrap intervals (``n_boot`` resamples, confidence ``level``) that resample
    whole folds
    (:func:`eyebench.real._fixed.summary_table`; ``rmse`` of ``reproj_px`` is the held-out
    reprojection RMS).
    """
    return summary_table(tidy, "fold", np.random.default_rng(seed), n_boot, level)
