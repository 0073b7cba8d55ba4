"""Real stereo pairs of a chessboard: the paper's two-image triangulation (3-2) on real images.

Data: a directory with a ``dataset.yaml`` of ``kind: stereo`` (format in docs/real-data.md, e.g.
the shipped ``eyebench/data/opencv_stereo``): a board of ``cols x rows`` inner corners and
either an image list (left, right, left, right, ...) whose corners :func:`load_stereo` detects,
or a corners file with the corners already measured. Lengths are in the board's unit (the
square's length is ``square``; OpenCV's sample does not record it, so there it is 1 square).

Corner detection (:func:`detect_corners`): ``cv2.findChessboardCorners`` with OpenCV's default
flags (adaptive threshold, normalised image), then ``cv2.cornerSubPix`` with a half-window of
:data:`SUBPIX_WINDOW` = 5 px (an 11 x 11 window), no dead zone, and OpenCV's sample criteria
(30 iterations or a step below 0.01 px). The window must hold one corner only: the smallest
square in OpenCV's pairs spans 19 px, and the sample's own half-window of 11 px (23 x 23) drags
corners next to the board's edge by up to 6.6 px and doubles the calibration RMS (0.42 px
against 0.20 px for the left camera on all 13 pairs). Every image's board must be found.

Protocol (:func:`run_stereo`), leave one pair out: for each pair i, the cameras are calibrated
on the other pairs, and pair i's corners are triangulated. Cameras (:data:`STEREO_CAMERAS`,
the ``variant`` of the table):

- ``stereo_calibrate``: each camera by :func:`eyebench.baselines.calibrate_opencv`
  (:data:`DISTORTION`, k1 k2), then the pair's R, T by ``cv2.stereoCalibrate`` with the
  intrinsics fixed; ``P1 = K1 [I | 0]``, ``P2 = K2 [R | T]`` in the left camera's frame, on
  pixels undistorted by each camera's model. OpenCV's stereo pipeline.
- ``paper_dlt``: the paper's whole section 3 as written. The other pairs' board corners, placed
  in the left camera's frame by the left calibration's board poses, pooled (a non-coplanar set
  of known points), give each camera's P by the paper's DLT (3-1) on the raw pixels (the paper
  has no lens model). The frame's origin is moved to the pooled points' centroid (axes
  unchanged): the left camera's centre, the frame's own origin, lies on its principal plane,
  where a34 = 1 is impossible.
- ``paper_dlt_undistorted``: the same on pixels undistorted by the training calibrations.

Triangulators (:data:`STEREO_TRIANGULATORS`, the ``method`` of the table; any callable
``(P1, P2, uv1, uv2, errors="mask") -> (points, ok)`` can be added with one line): the paper's
eq. (3-2) :func:`eyebench.paper.triangulate`, ``cv2.triangulatePoints``, the midpoint and
Hartley-Sturm's optimal method, Lee & Civera's mid2 and wmid2, Lindstrom's niter2
(:mod:`eyebench.baselines`) and mrcal's own three routines.

Metrics per held-out pair, in the board's unit (there is no other ground truth): ``grid_fit``,
each corner's distance from the known grid after the best rigid motion (its RMS over the corners
is the RMS of the rigid fit); ``spacing_err``, ``|d - square|`` for the distance d of each pair
of neighbouring corners; ``planarity``, each corner's distance from the triangulated corners'
least-squares plane; and ``train_rms_px``, the calibration's RMS reprojection error on the
training pairs (stereoCalibrate's RMS; for the DLTs, over both cameras' pooled points).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
import pandas as pd

from eyebench import baselines, paper, scenes
from eyebench.baselines import mrcal_triangulation
from eyebench.real._fixed import (
    LEVEL,
    N_BOOT,
    LensCamera,
    dataset_yaml,
    file_in,
    outside_image,
    plane_distances,
    rigid_fit_residuals,
    summary_table,
)

__all__ = [
    "DISTORTION",
    "STEREO_CAMERAS",
    "STEREO_METRICS",
    "STEREO_TRIANGULATORS",
    "SUBPIX_WINDOW",
    "StereoData",
    "check_stereo",
    "detect_corners",
    "load_stereo",
    "run_stereo",
    "stereo_summary",
]

#: Half-width of cornerSubPix's search window, px (see the module docstring).
SUBPIX_WINDOW = 5
SUBPIX_CRITERIA = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_COUNT, 30, 0.01)
CHESSBOARD_FLAGS = cv2.CALIB_CB_ADAPTIVE_THRESH | cv2.CALIB_CB_NORMALIZE_IMAGE
#: OpenCV distortion model of each camera's calibration.
DISTORTION = "k1k2"
STEREO_CRITERIA = (cv2.TERM_CRITERIA_COUNT + cv2.TERM_CRITERIA_EPS, 100, 1e-12)
#: Metrics of the tidy table: the board's unit, or pixels.
STEREO_METRICS = ("grid_fit", "spacing_err", "planarity", "train_rms_px")
CORNER_COLUMNS = ["pair", "camera", "corner", "u", "v"]


@dataclass(frozen=True, eq=False)
class StereoData:
    """Chessboard corners seen by two cameras in several pairs.

    Attributes
    ----------
    name : str
    directory : Path
    image_size : (int, int)
        (width, height), pixels, of both cameras.
    rows, cols : int
        Inner corners per column and per row (OpenCV's pattern size is ``(cols, rows)``).
    square : float
        Edge of a square, in ``unit``.
    unit : str
        Unit of every length of the study ("square" when the square's length is unknown).
    pairs : list of str
        Name of each pair (the left image's file stem, or the corners file's ``pair``).
    left, right : ndarray, shape (P, rows * cols, 2), pixels
        Corners of each pair, in the order of :func:`eyebench.scenes.chessboard` (column index
        fastest), the same board corner in both images.
    """

    name: str
    directory: Path
    image_size: tuple[int, int]
    rows: int
    cols: int
    square: float
    unit: str
    pairs: list[str]
    left: np.ndarray
    right: np.ndarray

    @property
    def grid(self) -> np.ndarray:
        """The board's corners in its own frame, shape (rows * cols, 3), in ``unit``."""
        return scenes.chessboard(self.rows, self.cols, self.square)


def _board(meta: dict, where: Path) -> tuple[int, int, float, str]:
    board = meta.get("board")
    if not isinstance(board, dict):
        raise ValueError(
            f"{where}: key 'board' is missing or not a mapping "
            "(expected board: {cols: <int>, rows: <int>, square: <length>, unit: <name>})"
        )
    for key in ("cols", "rows"):
        v = board.get(key)
        if not (isinstance(v, int) and not isinstance(v, bool) and v >= 2):
            raise ValueError(f"{where}: board '{key}' must be an integer >= 2, got {v!r}")
    square = board.get("square")
    if not (
        isinstance(square, int | float)
        and not isinstance(square, bool)
        and square > 0
        and np.isfinite(square)
    ):
        raise ValueError(f"{where}: board 'square' must be a positive length, got {square!r}")
    unit = board.get("unit", "square")
    if not isinstance(unit, str) or not unit:
        raise ValueError(f"{where}: board 'unit' must be a non-empty string, got {unit!r}")
    return board["rows"], board["cols"], float(square), unit


def _image_list(directory: Path, meta: dict, where: Path) -> list[tuple[Path, Path]]:
    """(left, right) image paths from ``pairs``: an OpenCV image-list file or a YAML list."""
    spec = meta["pairs"]
    if isinstance(spec, str):
        path = file_in(directory, meta, "pairs")
        fs = cv2.FileStorage(str(path), cv2.FILE_STORAGE_READ)
        node = fs.getNode("imagelist") if fs.isOpened() else None
        if node is None or node.empty() or not node.isSeq():
            raise ValueError(f"{path}: expected an OpenCV file with a sequence 'imagelist'")
        names = [node.at(i).string() for i in range(node.size())]
        source = path
    elif isinstance(spec, list):
        names = [x for pair in spec for x in (pair if isinstance(pair, list) else [pair])]
        source = where
    else:
        raise ValueError(f"{where}: 'pairs' must be a file name or a list, got {spec!r}")
    if any(not isinstance(n, str) or not n for n in names):
        raise ValueError(f"{source}: every entry must be an image file name, got {names!r}")
    if len(names) % 2 or not names:
        raise ValueError(
            f"{source}: {len(names)} images, expected a non-zero even count "
            "(left, right, left, right, ...)"
        )
    pairs = []
    for i in range(0, len(names), 2):
        paths = (directory / names[i], directory / names[i + 1])
        for side, p, e in zip(("left", "right"), paths, (i, i + 1), strict=True):
            if not p.is_file():
                raise ValueError(
                    f"{source}: entry {e + 1} ({side} image of pair {i // 2 + 1}), {p}: missing"
                )
        pairs.append(paths)
    return pairs


def _read_image(path: Path, size: tuple[int, int]) -> np.ndarray:
    """The grey image at ``path``, checked to be readable and of ``size`` (width, height)."""
    image = cv2.imread(str(path), cv2.IMREAD_GRAYSCALE)
    if image is None:
        raise ValueError(f"{path}: cannot be read as an image")
    if (image.shape[1], image.shape[0]) != tuple(size):
        raise ValueError(
            f"{path}: image is {image.shape[1]} x {image.shape[0]}, dataset.yaml says "
            f"{size[0]} x {size[1]}"
        )
    return image


def detect_corners(
    path: Path, cols: int, rows: int, size: tuple[int, int], window: int = SUBPIX_WINDOW
) -> np.ndarray:
    """Chessboard corners of one image, shape (rows * cols, 2), pixels (column index fastest).

    ``cv2.findChessboardCorners`` (flags :data:`CHESSBOARD_FLAGS`), then ``cv2.cornerSubPix``
    (half-window ``window`` px, criteria :data:`SUBPIX_CRITERIA`).

    Raises
    ------
    ValueError
        The image cannot be read, has another size than ``size``, or the board is not found.
    """
    image = _read_image(path, size)
    found, corners = cv2.findChessboardCorners(image, (cols, rows), flags=CHESSBOARD_FLAGS)
    if not found:
        raise ValueError(f"{path}: chessboard of {cols} x {rows} inner corners not found")
    corners = cv2.cornerSubPix(
        image, corners.reshape(-1, 1, 2), (window, window), (-1, -1), SUBPIX_CRITERIA
    )
    return corners.reshape(-1, 2).astype(np.float64)


def _corners_file(path: Path, n: int, size) -> tuple[list[str], np.ndarray, np.ndarray]:
    """Pairs and (P, n, 2) corners from a CSV ``pair, camera, corner, u, v``."""
    try:
        # as text, so that a message quotes the file's own entry
        df = pd.read_csv(path, dtype=str, keep_default_na=False)
    except (ValueError, pd.errors.ParserError) as exc:
        raise ValueError(f"{path}: cannot be read as CSV ({exc})") from exc
    if list(df.columns) != CORNER_COLUMNS:
        raise ValueError(f"{path}: expected the columns {CORNER_COLUMNS}, got {list(df.columns)}")

    def line(i) -> int:  # the file's line of data row i (line 1 is the header)
        return int(i) + 2

    for col in ("corner", "u", "v"):
        num = pd.to_numeric(df[col], errors="coerce")
        bad = ~np.isfinite(num.to_numpy(float))
        if bad.any():
            i = np.flatnonzero(bad)[0]
            raise ValueError(f"{path}: line {line(i)}: '{col}' is {df[col].iloc[i]!r}, not finite")
        df[col + "_text"], df[col] = df[col], num
    bad = ~df["camera"].isin(["left", "right"])
    if bad.any():
        i = np.flatnonzero(bad)[0]
        raise ValueError(
            f"{path}: line {line(i)}: camera {df['camera'].iloc[i]!r}, expected 'left' or 'right'"
        )
    bad = (df["corner"] != df["corner"].round()) | (df["corner"] < 0) | (df["corner"] >= n)
    if bad.any():
        i = np.flatnonzero(bad)[0]
        raise ValueError(
            f"{path}: line {line(i)}: corner {df['corner_text'].iloc[i]}, expected an "
            f"integer in 0..{n - 1}"
        )
    uv = df[["u", "v"]].to_numpy(float)
    bad = outside_image(uv, size)
    if bad.any():
        i = np.flatnonzero(bad)[0]
        raise ValueError(
            f"{path}: line {line(i)}: pixel ({uv[i, 0]:g}, {uv[i, 1]:g}) outside "
            f"the {size[0]} x {size[1]} image"
        )
    dup = df.duplicated(["pair", "camera", "corner"])
    if dup.any():
        i = np.flatnonzero(dup)[0]
        raise ValueError(
            f"{path}: line {line(i)}: corner {int(df['corner'].iloc[i])} of "
            f"{df['camera'].iloc[i]} in pair {df['pair'].iloc[i]!r} repeated"
        )
    pairs = list(dict.fromkeys(df["pair"]))
    out = {cam: np.full((len(pairs), n, 2), np.nan) for cam in ("left", "right")}
    index = {p: k for k, p in enumerate(pairs)}
    for (pair, cam), g in df.groupby(["pair", "camera"], sort=False):
        out[cam][index[pair], g["corner"].to_numpy(int)] = g[["u", "v"]].to_numpy(float)
    for cam in ("left", "right"):
        missing = np.isnan(out[cam][:, :, 0])
        if missing.any():
            k, c = np.argwhere(missing)[0]
            raise ValueError(
                f"{path}: pair {pairs[k]!r}, {cam} camera: corner {c} is missing "
                f"(every pair needs all {n} corners in both images)"
            )
    return pairs, out["left"], out["right"]


def load_stereo(directory, window: int = SUBPIX_WINDOW) -> StereoData:
    """Read and validate a stereo data set (``kind: stereo``, format in docs/real-data.md).

    ``dataset.yaml`` keys: ``name``, ``kind: stereo``, ``image_size: [width, height]``,
    ``board: {cols, rows, square, unit}`` and exactly one of ``pairs`` (an OpenCV image list
    file with a sequence ``imagelist`` of left, right, left, right, ... file names, or a YAML
    list of ``[left, right]``), whose corners are detected (:func:`detect_corners`), or
    ``corners``, a CSV file with the header ``pair,camera,corner,u,v`` (``camera`` left or
    right, ``corner`` 0-based in board order, pixels), for corners measured elsewhere.

    Parameters
    ----------
    directory : str or Path
    window : int
        cornerSubPix half-window, px.

    Returns
    -------
    StereoData

    Raises
    ------
    ValueError
        Naming the file and entry (or line): a missing file or key, an odd image count, a
        missing or unreadable image, a board not found, a corners file with a NaN, a pixel
        outside the image, a missing or repeated corner; fewer than 3 pairs (leave one out
        calibrates on at least two).
    """
    spec = _spec(directory)
    directory, meta, (rows, cols, square, unit), size, source = spec
    if isinstance(source, tuple):
        names, left, right = source
    else:
        names = [lp.stem for lp, _ in source]
        left = np.stack([detect_corners(lp, cols, rows, size, window) for lp, _ in source])
        right = np.stack([detect_corners(rp, cols, rows, size, window) for _, rp in source])
    return StereoData(meta["name"], directory, size, rows, cols, square, unit, names, left, right)


def _spec(directory):
    """``(directory, meta, board, image_size, source)``: every check but corner detection.

    ``source`` is the list of (left, right) image paths, or ``(names, left, right)`` read from
    a corners file.
    """
    directory, meta = dataset_yaml(directory, "stereo")
    where = directory / "dataset.yaml"
    board = _board(meta, where)
    rows, cols = board[0], board[1]
    size = meta["image_size"]
    if ("pairs" in meta) == ("corners" in meta):
        raise ValueError(f"{where}: give exactly one of 'pairs' (images) and 'corners' (a CSV)")
    if "corners" in meta:
        source = _corners_file(file_in(directory, meta, "corners"), rows * cols, size)
        n_pairs = len(source[0])
    else:
        source = _image_list(directory, meta, where)
        n_pairs = len(source)
    if n_pairs < 3:
        raise ValueError(f"{where}: {n_pairs} pairs, leave-one-out needs at least 3")
    return directory, meta, board, size, source


def check_stereo(directory) -> None:
    """Every check of :func:`load_stereo` but the corner detection itself (which takes about
    20 ms an image): dataset.yaml, the board, the image list or corners file, and that every
    image can be read and has the declared size. Cheap enough to run before any job.

    Raises
    ------
    ValueError
        As :func:`load_stereo`, except for a board not found.
    """
    _, _, _, size, source = _spec(directory)
    if isinstance(source, tuple):
        return
    for pair in source:
        for path in pair:
            _read_image(path, size)


# --- cameras: (data, train, calibrations) -> (LensCamera left, LensCamera right, RMS px) -------


def calibrations(data: StereoData, train: np.ndarray) -> tuple:
    """Both cameras' :func:`eyebench.baselines.calibrate_opencv` (:data:`DISTORTION`) on the
    training pairs: ``(left, right)`` CalibrationResult, computed once per held-out pair and
    shared by every camera variant."""
    grid = data.grid
    return tuple(
        baselines.calibrate_opencv(
            [grid] * len(train), list(views[train]), data.image_size, DISTORTION
        )
        for views in (data.left, data.right)
    )


def _stereo_calibrate(data: StereoData, train: np.ndarray, calib: tuple):
    cl, cr = calib
    rms, *_, R, T, _, _ = cv2.stereoCalibrate(
        [data.grid] * len(train),
        list(data.left[train]),
        list(data.right[train]),
        cl.K,
        cl.dist,
        cr.K,
        cr.dist,
        data.image_size,
        flags=cv2.CALIB_FIX_INTRINSIC,
        criteria=STEREO_CRITERIA,
    )
    P1 = cl.K @ np.eye(3, 4)
    P2 = cr.K @ np.column_stack([R, np.ravel(T)])
    return LensCamera(P1, cl.K, cl.dist), LensCamera(P2, cr.K, cr.dist), float(rms)


def _pooled_corners(data: StereoData, train: np.ndarray, left_cal) -> np.ndarray:
    """Training corners in the left camera's frame moved to their centroid, shape (T N, 3)."""
    grid = data.grid
    pts = np.concatenate(
        [
            grid @ cv2.Rodrigues(r)[0].T + t
            for r, t in zip(left_cal.rvecs, left_cal.tvecs, strict=True)
        ]
    )
    return pts - pts.mean(axis=0)


def _paper_dlt(undistort: bool) -> Callable:
    def cameras(data: StereoData, train: np.ndarray, calib: tuple):
        cl, cr = calib
        X = _pooled_corners(data, train, cl)
        cams, errors = [], []
        for cal, views in ((cl, data.left), (cr, data.right)):
            lens = (
                LensCamera(np.eye(3, 4), cal.K, cal.dist) if undistort else LensCamera(np.eye(3, 4))
            )
            uv = np.concatenate(list(views[train]))
            ideal, ok = lens.ideal(uv)
            if not ok.all():
                raise RuntimeError("cv2.undistortPoints did not converge on training corners")
            cam = LensCamera(paper.dlt_calibrate(X, ideal), lens.K, lens.dist)
            cams.append(cam)
            errors.append(np.linalg.norm(cam.project(X) - uv, axis=1))
        return cams[0], cams[1], float(np.sqrt(np.mean(np.concatenate(errors) ** 2)))

    return cameras


#: ``variant -> cameras(data, train, calib) -> (left LensCamera, right LensCamera, training RMS
#: px)``; ``train`` the training pairs' indices, ``calib`` their :func:`calibrations`.
STEREO_CAMERAS: dict[str, Callable] = {
    "stereo_calibrate": _stereo_calibrate,
    "paper_dlt": _paper_dlt(undistort=False),
    "paper_dlt_undistorted": _paper_dlt(undistort=True),
}
#: ``method -> triangulate(P1, P2, uv1, uv2, errors="mask") -> (points (N, 3), ok (N,))``.
STEREO_TRIANGULATORS: dict[str, Callable] = {
    "paper_3_2": paper.triangulate,
    "opencv": baselines.triangulate_opencv,
    "midpoint": baselines.triangulate_midpoint,
    "optimal": baselines.triangulate_optimal,
    # the field's best (issue 13): Lee & Civera 2019, Lindstrom 2010, and mrcal's own routines
    "mid2": baselines.triangulate_mid2,
    "wmid2": baselines.triangulate_wmid2,
    "lindstrom": baselines.triangulate_lindstrom,
    "mrcal/mid2": mrcal_triangulation.triangulate_mrcal_mid2,
    "mrcal/wmid2": mrcal_triangulation.triangulate_mrcal_wmid2,
    "mrcal/lindstrom": mrcal_triangulation.triangulate_mrcal_lindstrom,
}


def _edges(rows: int, cols: int) -> np.ndarray:
    """Index pairs (E, 2) of neighbouring corners (along rows, then along columns)."""
    idx = np.arange(rows * cols).reshape(rows, cols)
    return np.vstack(
        [
            np.column_stack([idx[:, :-1].ravel(), idx[:, 1:].ravel()]),
            np.column_stack([idx[:-1, :].ravel(), idx[1:, :].ravel()]),
        ]
    )


def grid_metrics(X: np.ndarray, ok: np.ndarray, data: StereoData) -> dict[str, np.ndarray]:
    """``grid_fit``, ``planarity`` (per corner) and ``spacing_err`` (per edge); NaN where a
    corner failed (the fits use the corners that did not)."""
    n = len(X)
    fit = np.full(n, np.nan)
    flat = np.full(n, np.nan)
    if ok.sum() >= 3:
        fit[ok] = rigid_fit_residuals(X[ok], data.grid[ok])
        flat[ok] = plane_distances(X[ok])
    e = _edges(data.rows, data.cols)
    spacing = np.abs(np.linalg.norm(X[e[:, 0]] - X[e[:, 1]], axis=1) - data.square)
    spacing[~(ok[e[:, 0]] & ok[e[:, 1]])] = np.nan
    return {"grid_fit": fit, "spacing_err": spacing, "planarity": flat}


def _failed_rows(base: dict, n: int, n_edges: int, method: str, reason: str, metrics) -> list:
    sizes = {"grid_fit": n, "planarity": n, "spacing_err": n_edges, "train_rms_px": 1}
    return [
        {
            **base,
            "method": method,
            "metric": m,
            "item": j if m != "train_rms_px" else -1,
            "value": np.nan,
            "failed": True,
            "reason": reason,
        }
        for m in metrics
        for j in range(sizes[m])
    ]


def _reason(exc: Exception) -> str:
    return f"{type(exc).__name__}: {exc}"


# DegenerateGeometryError is a ValueError; calibrate_opencv raises RuntimeError
_FAILURES = (ValueError, RuntimeError, cv2.error)


def _pair_rows(data, i, cameras, triangulators) -> list[dict]:
    """Tidy rows of held-out pair ``i``: every camera variant, every triangulator."""
    train = np.setdiff1d(np.arange(len(data.pairs)), [i])
    n, n_edges = data.rows * data.cols, len(_edges(data.rows, data.cols))
    try:
        calib = calibrations(data, train)
    except _FAILURES as exc:
        calib = exc
    rows = []
    for variant, fit in cameras.items():
        base = {"dataset": data.name, "variant": variant, "pair": data.pairs[i]}
        try:
            if isinstance(calib, Exception):
                raise calib
            cam1, cam2, rms = fit(data, train, calib)
            uv1, ok1 = cam1.ideal(data.left[i])
            uv2, ok2 = cam2.ideal(data.right[i])
        except _FAILURES as exc:
            for m in triangulators:
                rows += _failed_rows(base, n, n_edges, m, _reason(exc), STEREO_METRICS)
            continue
        for method, tri in triangulators.items():
            rows.append(
                {
                    **base,
                    "method": method,
                    "metric": "train_rms_px",
                    "item": -1,
                    "value": rms,
                    "failed": False,
                    "reason": "",
                }
            )
            try:
                X, ok = tri(cam1.P, cam2.P, uv1, uv2, errors="mask")
            except _FAILURES as exc:
                rows += _failed_rows(base, n, n_edges, method, _reason(exc), STEREO_METRICS[:3])
                continue
            ok = ok & ok1 & ok2
            for metric, values in grid_metrics(X, ok, data).items():
                rows += [
                    {
                        **base,
                        "method": method,
                        "metric": metric,
                        "item": j,
                        "value": float(v),
                        "failed": not np.isfinite(v),
                        "reason": "" if np.isfinite(v) else "triangulation or undistortion failed",
                    }
                    for j, v in enumerate(values)
                ]
    return rows


def run_stereo(
    data: StereoData,
    cameras: dict[str, Callable] | None = None,
    triangulators: dict[str, Callable] | None = None,
) -> pd.DataFrame:
    """Leave one pair out: every camera variant and triangulator on every held-out pair.

    Parameters
    ----------
    data : StereoData
    cameras : dict, optional
        ``variant -> cameras(data, train, calib)``; default :data:`STEREO_CAMERAS`.
    triangulators : dict, optional
        ``method -> triangulate``; default :data:`STEREO_TRIANGULATORS`.

    Returns
    -------
    pandas.DataFrame
        Tidy: one row per (variant, method, pair, item, metric) with ``dataset, method,
        variant, pair, item, metric, unit, value, failed, reason``; ``item`` is the corner (0-based,
        board order) or the edge of :func:`grid_metrics`, -1 for ``train_rms_px``; lengths in
        the board's unit, NaN where failed.
    """
    cameras = STEREO_CAMERAS if cameras is None else cameras
    triangulators = STEREO_TRIANGULATORS if triangulators is None else triangulators
    rows = []
    for i in range(len(data.pairs)):
        rows += _pair_rows(data, i, cameras, triangulators)
    cols = ["dataset", "method", "variant", "pair", "item", "metric", "value", "failed", "reason"]
    order = {v: k for k, v in enumerate(cameras)}
    df = pd.DataFrame(rows, columns=cols)
    df.insert(6, "unit", np.where(df["metric"] == "train_rms_px", "px", data.unit))
    # variant-major order, as the tables read; the sort is stable, so pairs stay in order
    return df.sort_values("variant", key=lambda c: c.map(order), kind="stable").reset_index(
        drop=True
    )


def stereo_summary(
    tidy: pd.DataFrame, seed: int = 0, n_boot: int = N_BOOT, level: float = LEVEL
) -> pd.DataFrame:
    """The ``real_stereo`` table: one row per (dataset, method, variant, metric), statistics
    over the pooled corners (edges, pairs) with percentile-bootstrap intervals (``n_boot``
    resamples, confidence ``level``) that resample whole held-out pairs."""
    return summary_table(tidy, "pair", np.random.default_rng(seed), n_boot, level)
