"""Eye-in-hand calibration data on disk: the directory format, its loader and its writer.

A data set is a directory with three files (``docs/real-data.md``, "Eye-in-hand data sets",
is the specification; ``eyebench/data/ali2019_kuka1/`` is an example):

``dataset.yaml``
    ``name`` (the label in the tables), ``kind: eye_in_hand``, ``image_size: [width,
    height]`` (px), ``board: {cols, rows, square_mm}`` (inner corners of the chessboard and
    the edge of a square), and optionally ``poses`` and ``corners`` (the two file names,
    default ``RobotPosesVec.txt`` and ``corners.csv``), ``pose_unit`` (``m``, the default, or
    ``mm``) and ``image_distance_mm`` (the paper's image distance f, see
    :data:`DEFAULT_IMAGE_DISTANCE_MM`). Any other key is an error (a misspelt key would
    otherwise be ignored silently).
``RobotPosesVec.txt``
    One line per view: the 16 entries, row by row, of the 4x4 pose of the robot's **gripper
    (tool flange) in its base frame**, ``p_base = T p_gripper`` (OpenCV's ``gripper2base``),
    translation in ``pose_unit``. Blank lines are skipped; line ``k`` (counting the skipped
    ones too) is named in errors.
``corners.csv``
    One row per detected chessboard corner, columns ``view`` (0-based line of the poses file
    among its non-blank lines), ``row`` (0 .. rows-1), ``col`` (0 .. cols-1), ``u``, ``v``
    (px, OpenCV convention: the centre of the top-left pixel is (0, 0), u to the right, v
    down, so the image covers ``-0.5 <= u <= width - 0.5``); optional ``image`` (a file
    name, informative) and ``corner`` (if given it must be ``row * cols + col``). Corner
    ``(row, col)`` is the board point ``(col * square_mm, row * square_mm, 0)`` mm of the
    board frame; a view may list a subset of the corners (at least :data:`MIN_CORNERS`).

:func:`load_eye_in_hand` checks all of it before anything is computed and raises
``ValueError`` naming the file and line: a missing file or key, a pose count that does not
match the views of ``corners.csv``, a corner outside the image or the board, a repeated
corner, a non-number or NaN, a pose that is not a rigid transform. A rotation part is
accepted when ``|R^T R - I| <= ROTATION_TOL`` (text with six or more decimals passes) and
then replaced by the nearest rotation (``scipy.spatial.transform.Rotation.from_matrix``), so
that the later chains are rotations to 1e-15. Poses are returned in mm.

:func:`write_eye_in_hand` writes the same format (poses with 17 significant digits), for the
tests' synthetic data and for converting one's own data.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
import yaml
from scipy.spatial.transform import Rotation

from eyebench._checks import check_array

__all__ = [
    "DEFAULT_IMAGE_DISTANCE_MM",
    "KIND",
    "MIN_CORNERS",
    "ROTATION_TOL",
    "EyeInHandData",
    "load_eye_in_hand",
    "write_eye_in_hand",
]

KIND = "eye_in_hand"
#: Image distance f (mm) used to split the calibrated ``fx`` into the paper's ``Ku f`` when
#: ``dataset.yaml`` gives none. Only the products ``Ku f``, ``Kv f`` are observable, and
#: only the printed formula depends on f itself (its image point lies f from the lens);
#: 10 mm is the order of the lenses of such cameras (the KUKA camera's fx = 2059 px is a
#: 12 mm lens on 5.86 um pixels, or 10 mm on 4.8 um).
DEFAULT_IMAGE_DISTANCE_MM = 10.0
#: Largest accepted ``|R^T R - I|`` of a pose's rotation part as written in the file.
ROTATION_TOL = 1e-5
#: Largest accepted deviation of a pose's last row from (0, 0, 0, 1).
LAST_ROW_TOL = 1e-9
#: Fewest corners a view may have (a planar pose needs 4 points; 6 leave a residual).
MIN_CORNERS = 6
#: Fewest views: leave-one-view-out needs 3 poses (2 motions) for the hand-eye methods.
MIN_VIEWS = 4

_UNITS = {"m": 1000.0, "mm": 1.0}
_KEYS = {
    "name",
    "kind",
    "image_size",
    "board",
    "poses",
    "corners",
    "pose_unit",
    "image_distance_mm",
}
_BOARD_KEYS = {"cols", "rows", "square_mm"}
_REQUIRED_COLUMNS = ("view", "row", "col", "u", "v")


@dataclass(frozen=True, eq=False)
class EyeInHandData:
    """An eye-in-hand calibration data set (see the module docstring for the format).

    Attributes
    ----------
    name : str
        The data set's label (``name`` in ``dataset.yaml``).
    directory : pathlib.Path
    image_size : (int, int)
        (width, height), px.
    rows, cols : int
        Inner corners of the chessboard.
    square_mm : float, mm
    flange2base : ndarray, shape (V, 4, 4), mm
        Gripper (flange) pose in the robot base frame per view, rotations exact.
    corner_ids : tuple of V ndarray of int, shape (N_v,)
        Per view, the detected corners as indices ``row * cols + col`` into
        :attr:`board_points`.
    uv : tuple of V ndarray, shape (N_v, 2), px
        Their pixels (OpenCV convention).
    images : tuple of V str
        Image file name per view ("" when ``corners.csv`` has no ``image`` column).
    image_distance_mm : float, mm
        The paper's f for the split ``fx = Ku f`` (:data:`DEFAULT_IMAGE_DISTANCE_MM`).
    """

    name: str
    directory: Path
    image_size: tuple[int, int]
    rows: int
    cols: int
    square_mm: float
    flange2base: np.ndarray
    corner_ids: tuple[np.ndarray, ...]
    uv: tuple[np.ndarray, ...]
    images: tuple[str, ...]
    image_distance_mm: float = DEFAULT_IMAGE_DISTANCE_MM

    @property
    def n_views(self) -> int:
        return int(self.flange2base.shape[0])

    @property
    def board_points(self) -> np.ndarray:
        """All board corners in the board frame, shape (rows * cols, 3), mm, index
        ``row * cols + col``: ``(col * square_mm, row * square_mm, 0)``."""
        r, c = np.divmod(np.arange(self.rows * self.cols), self.cols)
        return np.column_stack([c * self.square_mm, r * self.square_mm, np.zeros(r.size)])

    def view_points(self, i: int) -> tuple[np.ndarray, np.ndarray]:
        """Board points (N_v, 3) mm and their pixels (N_v, 2) px of view ``i``."""
        return self.board_points[self.corner_ids[i]], self.uv[i]


def _fail(path: Path, where: str, what: str) -> ValueError:
    return ValueError(f"{path}: {where}{': ' if where else ''}{what}")


def _positive_int(value, path: Path, key: str) -> int:
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < 1:
        raise _fail(path, f"key {key!r}", f"expected a positive integer, got {value!r}")
    return int(value)


def _positive_float(value, path: Path, key: str) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not value > 0:
        raise _fail(path, f"key {key!r}", f"expected a positive number, got {value!r}")
    if not math.isfinite(value):
        raise _fail(path, f"key {key!r}", f"expected a finite number, got {value!r}")
    return float(value)


def _read_yaml(directory: Path) -> dict:
    path = directory / "dataset.yaml"
    if not directory.is_dir():
        raise ValueError(f"{directory}: not a directory (expected an eye-in-hand data set)")
    if not path.is_file():
        raise _fail(path, "", "file missing (every data set directory needs a dataset.yaml)")
    try:
        meta = yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        raise _fail(path, "", f"not valid YAML ({exc})") from exc
    if not isinstance(meta, dict):
        raise _fail(path, "", f"expected a mapping of keys, got {type(meta).__name__}")
    unknown = sorted(set(meta) - _KEYS)
    if unknown:
        raise _fail(path, "", f"unknown key(s) {unknown}; allowed: {sorted(_KEYS)}")
    for key in ("name", "kind", "image_size", "board"):
        if key not in meta:
            raise _fail(path, "", f"key {key!r} missing")
    if not isinstance(meta["name"], str) or not meta["name"].strip():
        raise _fail(path, "key 'name'", f"expected a non-empty string, got {meta['name']!r}")
    if meta["kind"] != KIND:
        raise _fail(path, "key 'kind'", f"expected {KIND!r}, got {meta['kind']!r}")
    size = meta["image_size"]
    if not isinstance(size, list | tuple) or len(size) != 2:
        raise _fail(path, "key 'image_size'", f"expected [width, height], got {size!r}")
    meta["image_size"] = tuple(_positive_int(s, path, "image_size") for s in size)
    board = meta["board"]
    if not isinstance(board, dict):
        raise _fail(path, "key 'board'", f"expected {{cols, rows, square_mm}}, got {board!r}")
    for key in sorted(_BOARD_KEYS):
        if key not in board:
            raise _fail(path, "key 'board'", f"{key!r} missing (board size: cols, rows, square_mm)")
    unknown = sorted(set(board) - _BOARD_KEYS)
    if unknown:
        raise _fail(path, "key 'board'", f"unknown key(s) {unknown}")
    meta["cols"] = _positive_int(board["cols"], path, "board.cols")
    meta["rows"] = _positive_int(board["rows"], path, "board.rows")
    if meta["cols"] < 2 or meta["rows"] < 2:
        raise _fail(path, "key 'board'", f"expected at least 2 x 2 corners, got {board}")
    meta["square_mm"] = _positive_float(board["square_mm"], path, "board.square_mm")
    unit = meta.get("pose_unit", "m")
    if unit not in _UNITS:
        raise _fail(path, "key 'pose_unit'", f"expected one of {sorted(_UNITS)}, got {unit!r}")
    meta["pose_unit"] = unit
    f = meta.get("image_distance_mm", DEFAULT_IMAGE_DISTANCE_MM)
    meta["image_distance_mm"] = _positive_float(f, path, "image_distance_mm")
    for key, default in (("poses", "RobotPosesVec.txt"), ("corners", "corners.csv")):
        name = meta.get(key, default)
        if not isinstance(name, str) or not name:
            raise _fail(path, f"key {key!r}", f"expected a file name, got {name!r}")
        meta[key] = name
    return meta


def _read_poses(path: Path, scale: float) -> np.ndarray:
    if not path.is_file():
        raise _fail(path, "", "file missing (the robot poses, named by 'poses' in dataset.yaml)")
    poses = []
    for k, line in enumerate(path.read_text().splitlines(), start=1):
        fields = line.replace(",", " ").split()
        if not fields:
            continue
        where = f"line {k} (view {len(poses)})"
        if len(fields) != 16:
            raise _fail(path, where, f"expected 16 numbers (a row-major 4x4), got {len(fields)}")
        try:
            T = np.array([float(x) for x in fields]).reshape(4, 4)
        except ValueError as exc:
            raise _fail(path, where, f"not a number ({exc})") from exc
        if not np.all(np.isfinite(T)):
            raise _fail(path, where, "NaN or infinite entry")
        if np.abs(T[3] - [0.0, 0.0, 0.0, 1.0]).max() > LAST_ROW_TOL:
            raise _fail(
                path,
                where,
                f"not a rigid transform: last row {T[3].tolist()}, expected (0, 0, 0, 1)",
            )
        R = T[:3, :3]
        err = float(np.abs(R.T @ R - np.eye(3)).max())
        if err > ROTATION_TOL or np.linalg.det(R) <= 0:
            raise _fail(
                path,
                where,
                f"not a rigid transform: rotation part has |R^T R - I| = {err:.2e} "
                f"(tolerance {ROTATION_TOL:g}) and det = {np.linalg.det(R):.6g}",
            )
        T[:3, :3] = Rotation.from_matrix(R).as_matrix()
        T[:3, 3] *= scale
        T[3] = [0.0, 0.0, 0.0, 1.0]
        poses.append(T)
    if not poses:
        raise _fail(path, "", "no poses (the file is empty)")
    return np.array(poses)


def _integer_column(df: pd.DataFrame, col: str, path: Path) -> np.ndarray:
    x = pd.to_numeric(df[col], errors="coerce").to_numpy(dtype=float)
    bad = ~np.isfinite(x) | (x != np.round(x))
    if bad.any():
        k = int(np.flatnonzero(bad)[0])
        raise _fail(
            path, f"line {k + 2}", f"column {col!r}: expected an integer, got {df[col].iloc[k]!r}"
        )
    return x.astype(np.int64)


def _first_line(mask: np.ndarray) -> int:
    return int(np.flatnonzero(mask)[0]) + 2  # 1-based, after the header line


def _read_corners(path: Path, meta: dict, n_poses: int, poses_path: Path):
    if not path.is_file():
        raise _fail(
            path, "", "file missing (the detected corners, named by 'corners' in dataset.yaml)"
        )
    try:
        df = pd.read_csv(path, dtype=str, keep_default_na=False, skipinitialspace=True)
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
        raise _fail(path, "", f"not a readable CSV file ({exc})") from exc
    missing = [c for c in _REQUIRED_COLUMNS if c not in df.columns]
    if missing:
        raise _fail(
            path,
            "line 1",
            f"column(s) {missing} missing; expected the header "
            "view,row,col,u,v (image and corner optional)",
        )
    if len(df) == 0:
        raise _fail(path, "", "no corners")
    view = _integer_column(df, "view", path)
    row = _integer_column(df, "row", path)
    col = _integer_column(df, "col", path)
    uv = np.column_stack([pd.to_numeric(df[c], errors="coerce").to_numpy(float) for c in "uv"])
    bad = ~np.isfinite(uv).all(axis=1)
    if bad.any():
        k = _first_line(bad)
        raise _fail(
            path,
            f"line {k}",
            f"u, v = {df['u'].iloc[k - 2]!r}, "
            f"{df['v'].iloc[k - 2]!r}: NaN, infinite or not a number",
        )
    w, h = meta["image_size"]
    outside = (uv[:, 0] < -0.5) | (uv[:, 0] > w - 0.5) | (uv[:, 1] < -0.5) | (uv[:, 1] > h - 0.5)
    if outside.any():
        k = _first_line(outside)
        raise _fail(
            path,
            f"line {k}",
            f"corner (u, v) = ({uv[k - 2, 0]:g}, {uv[k - 2, 1]:g}) "
            f"outside the {w} x {h} image (OpenCV convention: -0.5 <= u <= "
            f"{w - 0.5:g}, -0.5 <= v <= {h - 0.5:g})",
        )
    for name, x, n in (("row", row, meta["rows"]), ("col", col, meta["cols"])):
        out = (x < 0) | (x >= n)
        if out.any():
            k = _first_line(out)
            raise _fail(
                path,
                f"line {k}",
                f"{name} {x[k - 2]} outside the board "
                f"(0 .. {n - 1}, dataset.yaml board: rows {meta['rows']}, "
                f"cols {meta['cols']})",
            )
    ids = row * meta["cols"] + col
    if "corner" in df.columns:
        corner = _integer_column(df, "corner", path)
        wrong = corner != ids
        if wrong.any():
            k = _first_line(wrong)
            raise _fail(
                path, f"line {k}", f"corner {corner[k - 2]} is not row * cols + col = {ids[k - 2]}"
            )
    out = (view < 0) | (view >= n_poses)
    if out.any():
        k = _first_line(out)
        raise _fail(
            path,
            f"line {k}",
            f"view {view[k - 2]} has no pose: {poses_path.name} "
            f"has {n_poses} poses (views 0 .. {n_poses - 1})",
        )
    dup = pd.Series(view * (meta["rows"] * meta["cols"]) + ids).duplicated().to_numpy()
    if dup.any():
        k = _first_line(dup)
        raise _fail(
            path,
            f"line {k}",
            f"view {view[k - 2]} lists corner (row {row[k - 2]}, col {col[k - 2]}) twice",
        )
    counts = np.bincount(view, minlength=n_poses)
    if counts.min() == 0:
        empty = np.flatnonzero(counts == 0)
        raise ValueError(
            f"{poses_path} and {path}: pose count does not match the views: {n_poses} poses, "
            f"but view(s) {empty[:10].tolist()} have no corners in {path.name}"
        )
    few = np.flatnonzero(counts < MIN_CORNERS)
    if few.size:
        raise _fail(
            path, "", f"view {few[0]} has {counts[few[0]]} corners, fewer than {MIN_CORNERS}"
        )
    images = df["image"].astype(str).to_numpy() if "image" in df.columns else np.full(len(df), "")
    order = np.lexsort((ids, view))
    view, ids, uv, images = view[order], ids[order], uv[order], images[order]
    start = np.concatenate([[0], np.cumsum(counts)])
    per_view = [slice(start[i], start[i + 1]) for i in range(n_poses)]
    return (
        tuple(ids[s] for s in per_view),
        tuple(uv[s] for s in per_view),
        tuple(str(images[s][0]) for s in per_view),
    )


def load_eye_in_hand(directory) -> EyeInHandData:
    """Read and check an eye-in-hand data set directory (format: module docstring).

    Parameters
    ----------
    directory : str or os.PathLike
        The directory holding ``dataset.yaml``.

    Returns
    -------
    EyeInHandData
        Poses in mm, rotations exact.

    Raises
    ------
    ValueError
        Anything wrong with the files, naming the file and the line (see the module
        docstring); also fewer than :data:`MIN_VIEWS` views.
    """
    directory = Path(directory)
    meta = _read_yaml(directory)
    poses_path = directory / meta["poses"]
    flange2base = _read_poses(poses_path, _UNITS[meta["pose_unit"]])
    if flange2base.shape[0] < MIN_VIEWS:
        raise _fail(
            poses_path,
            "",
            f"{flange2base.shape[0]} poses; leave-one-view-out needs at least {MIN_VIEWS}",
        )
    ids, uv, images = _read_corners(directory / meta["corners"], meta, len(flange2base), poses_path)
    return EyeInHandData(
        name=meta["name"].strip(),
        directory=directory,
        image_size=meta["image_size"],
        rows=meta["rows"],
        cols=meta["cols"],
        square_mm=meta["square_mm"],
        flange2base=flange2base,
        corner_ids=ids,
        uv=uv,
        images=images,
        image_distance_mm=meta["image_distance_mm"],
    )


def write_eye_in_hand(
    directory,
    name: str,
    image_size: tuple[int, int],
    rows: int,
    cols: int,
    square_mm: float,
    flange2base_mm,
    uv_views,
    corner_ids=None,
) -> Path:
    """Write an eye-in-hand data set in the format of :func:`load_eye_in_hand`.

    Parameters
    ----------
    directory : str or os.PathLike
        Created if missing; its three files are overwritten.
    name : str
    image_size : (int, int)
        (width, height), px.
    rows, cols : int
        Inner corners of the board.
    square_mm : float, mm
    flange2base_mm : array-like, shape (V, 4, 4), mm
        Gripper pose in base per view; written in metres (``pose_unit: m``) with 17
        significant digits.
    uv_views : sequence of V array-like, shape (N_v, 2), px
        Pixels per view (OpenCV convention).
    corner_ids : sequence of V array-like of int, shape (N_v,), or None
        Corner index ``row * cols + col`` of each pixel; None: all corners in index order.

    Returns
    -------
    pathlib.Path
        The directory.
    """
    directory = Path(directory)
    T = check_array(flange2base_mm, "flange2base_mm", (-1, 4, 4))
    if len(uv_views) != len(T):
        raise ValueError(f"uv_views: expected {len(T)} views (one per pose), got {len(uv_views)}")
    if corner_ids is None:
        corner_ids = [np.arange(rows * cols)] * len(T)
    directory.mkdir(parents=True, exist_ok=True)
    meta = {
        "name": name,
        "kind": KIND,
        "image_size": [int(image_size[0]), int(image_size[1])],
        "board": {"cols": int(cols), "rows": int(rows), "square_mm": float(square_mm)},
        "poses": "RobotPosesVec.txt",
        "corners": "corners.csv",
        "pose_unit": "m",
    }
    (directory / "dataset.yaml").write_text(yaml.safe_dump(meta, sort_keys=False))
    T = T.copy()
    T[:, :3, 3] /= 1000.0
    lines = ["\t".join(f"{x:.17g}" for x in t.ravel()) for t in T]
    (directory / "RobotPosesVec.txt").write_text("\n".join(lines) + "\n")
    frames = []
    for i, (uv, ids) in enumerate(zip(uv_views, corner_ids, strict=True)):
        uv = check_array(uv, f"uv_views[{i}]", (-1, 2))
        ids = np.asarray(ids, dtype=np.int64)
        if ids.shape != (uv.shape[0],):
            raise ValueError(f"corner_ids[{i}]: expected shape ({uv.shape[0]},), got {ids.shape}")
        r, c = np.divmod(ids, cols)
        frames.append(
            pd.DataFrame(
                {
                    "view": i,
                    "image": "",
                    "corner": ids,
                    "row": r,
                    "col": c,
                    "u": uv[:, 0],
                    "v": uv[:, 1],
                }
            )
        )
    pd.concat(frames).to_csv(directory / "corners.csv", index=False, float_format="%.17g")
    return directory
