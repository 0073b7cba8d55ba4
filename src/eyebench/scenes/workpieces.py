"""Work-pieces and calibration targets in the base frame (mm).

- Weld seams: planar curves at a known height ``z`` (line, circular arc, interpolating
  spline through control points) and spatial curves (a random 3-D spline, or the saddle
  seam where a branch pipe meets a main pipe).
- Calibration targets: a non-coplanar 3-D rig for the paper's DLT (eq. 3-1), and planar
  chessboard views for ``cv2.calibrateCamera``, fully in view and tilted 20-45 degrees to
  the image plane so that the calibration is well posed.

Board frame (:func:`chessboard`): corners at ``(j square, i square, 0)`` for row ``i`` and
column ``j``, column index fastest, as in OpenCV's calibration samples; the board normal is
board +z. ``board2base`` maps board coordinates to base coordinates.
"""

from __future__ import annotations

import numpy as np
import pytransform3d.rotations as pr
import pytransform3d.transformations as pt
from numpy.typing import ArrayLike
from scipy.interpolate import make_interp_spline

from eyebench._checks import check_array, check_scalar
from eyebench._errors import DegenerateGeometryError
from eyebench.paper import PaperCamera
from eyebench.paper.fixed import MIN_DLT_POINTS
from eyebench.scenes._validate import (
    MAX_COUNT,
    check_camera,
    check_count,
    check_length,
    check_lengths,
    check_rng,
    vector3,
)
from eyebench.scenes.cameras import (
    FIXED_INTRINSICS,
    HAND_INTRINSICS,
    Intrinsics,
    check_intrinsics,
    in_view,
)

__all__ = [
    "SEAM_KINDS",
    "chessboard",
    "chessboard_views",
    "random_planar_seam",
    "rig_3d",
    "seam_arc",
    "seam_line",
    "seam_spatial",
    "seam_spline",
]

SEAM_KINDS = ("line", "arc", "spline")

# Board tilt to the image plane: a board parallel to the image plane leaves the calibration
# degenerate (Zhang, PAMI 2000), and Zhang's tests do best near 45 degrees.
_TILT_RANGE = (np.deg2rad(20.0), np.deg2rad(45.0))


def _vector2(x, name: str) -> np.ndarray:
    if np.ndim(x) != 1 or np.shape(x)[0] != 2:
        raise ValueError(f"{name}: expected shape (2,), got {np.shape(x)}")
    return check_lengths(check_array(x, name, (2,)), name)


def _at_height(xy: np.ndarray, height: float) -> np.ndarray:
    return np.column_stack([xy, np.full(len(xy), height)])


def seam_line(start: ArrayLike, end: ArrayLike, n: int) -> np.ndarray:
    """``n`` evenly spaced points on the segment from ``start`` to ``end``.

    Parameters
    ----------
    start, end : array-like, shape (3,), mm
        End points in base; give them the same z for a seam at a known height.
    n : int
        Number of points, >= 2.

    Returns
    -------
    points : ndarray, shape (n, 3), mm
    """
    start = vector3(start, "start")
    end = vector3(end, "end")
    n = check_count(n, "n", 2)
    if np.linalg.norm(end - start) == 0:
        raise ValueError("start, end: the seam has zero length")
    t = np.linspace(0.0, 1.0, n)[:, None]
    # start + t (end - start) keeps a coordinate that start and end share exact (the height)
    return start + t * (end - start)


def seam_arc(
    center: ArrayLike, radius: float, start_angle: float, stop_angle: float, n: int, height: float
) -> np.ndarray:
    """``n`` points on a circular arc in the plane ``z = height``.

    Parameters
    ----------
    center : array-like, shape (2,), mm
        Arc centre (x, y) in base.
    radius : float, mm
        > 0.
    start_angle, stop_angle : float, rad
        Polar angles about +z (counter-clockwise from base +x) of the first and last point;
        evenly spaced in angle, either direction, not equal.
    n : int
        >= 2.
    height : float, mm
        The known z of the seam.

    Returns
    -------
    points : ndarray, shape (n, 3), mm
    """
    center = _vector2(center, "center")
    radius = check_length(radius, "radius", positive=True)
    start_angle = check_scalar(start_angle, "start_angle")
    stop_angle = check_scalar(stop_angle, "stop_angle")
    n = check_count(n, "n", 2)
    height = check_length(height, "height")
    if start_angle == stop_angle:
        raise ValueError("start_angle, stop_angle: the arc has zero length")
    a = np.linspace(start_angle, stop_angle, n)
    xy = center + radius * np.column_stack([np.cos(a), np.sin(a)])
    return _at_height(xy, height)


def _chord_parameter(pts: np.ndarray, name: str) -> np.ndarray:
    step = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    if np.any(step == 0):
        raise ValueError(f"{name}: consecutive control points must differ")
    t = np.concatenate([[0.0], np.cumsum(step)])
    return t / t[-1]


def _spline_through(pts: np.ndarray, n: int, name: str) -> np.ndarray:
    t = _chord_parameter(pts, name)
    spline = make_interp_spline(t, pts, k=min(3, len(pts) - 1))
    return spline(np.linspace(0.0, 1.0, n))


def seam_spline(control_xy: ArrayLike, n: int, height: float) -> np.ndarray:
    """``n`` points on the interpolating spline through planar control points at ``z = height``.

    A cubic (fewer than 4 control points: the highest possible degree) interpolating
    B-spline (``scipy.interpolate.make_interp_spline``) over the chord-length parameter,
    sampled at ``n`` evenly spaced parameter values; it passes through every control point,
    the first and last being the ends of the seam.

    Parameters
    ----------
    control_xy : array-like, shape (M, 2), mm
        Control points (x, y) in base, M >= 2, consecutive points distinct.
    n : int
        >= 2.
    height : float, mm

    Returns
    -------
    points : ndarray, shape (n, 3), mm
    """
    control_xy = check_lengths(
        check_array(control_xy, "control_xy", (-1, 2), min_rows=2), "control_xy"
    )
    n = check_count(n, "n", 2)
    height = check_length(height, "height")
    return _at_height(_spline_through(control_xy, n, "control_xy"), height)


def _unit(angle: float) -> np.ndarray:
    return np.array([np.cos(angle), np.sin(angle)])


def random_planar_seam(
    rng: np.random.Generator,
    center: ArrayLike,
    size: float,
    height: float,
    n: int,
    kind: str | None = None,
) -> np.ndarray:
    """A random line, arc or spline seam of about ``size`` mm around ``center`` at ``z = height``.

    - line: length ``size`` through ``center``, random direction;
    - arc: chord ``size``, opening 60-180 degrees, centred so that the midpoint between chord
      and arc is ``center``;
    - spline: through 5 control points spread ``size`` along a random direction with lateral
      offsets up to 15 % of ``size``.

    Parameters
    ----------
    rng : numpy.random.Generator
    center : array-like, shape (2,), mm
    size : float, mm
        > 0.
    height : float, mm
    n : int
        >= 2.
    kind : {"line", "arc", "spline"} or None
        None: drawn uniformly.

    Returns
    -------
    points : ndarray, shape (n, 3), mm
    """
    rng = check_rng(rng)
    center = _vector2(center, "center")
    size = check_length(size, "size", positive=True)
    height = check_length(height, "height")
    n = check_count(n, "n", 2)
    if kind is None:
        kind = SEAM_KINDS[rng.integers(len(SEAM_KINDS))]
    if kind not in SEAM_KINDS:
        raise ValueError(f"kind: expected one of {list(SEAM_KINDS)} or None, got {kind!r}")
    direction = rng.uniform(-np.pi, np.pi)
    if kind == "line":
        d = _unit(direction) * size / 2.0
        return seam_line(np.append(center - d, height), np.append(center + d, height), n)
    if kind == "arc":
        span = rng.uniform(np.pi / 3.0, np.pi)
        radius = size / (2.0 * np.sin(span / 2.0))
        mid = center - radius * (1.0 + np.cos(span / 2.0)) / 2.0 * _unit(direction)
        a0, a1 = direction - span / 2.0, direction + span / 2.0
        if rng.random() < 0.5:
            a0, a1 = a1, a0
        return seam_arc(mid, radius, a0, a1, n, height)
    along = np.linspace(-size / 2.0, size / 2.0, 5)
    lateral = rng.uniform(-0.15, 0.15, 5) * size
    e1, e2 = _unit(direction), _unit(direction + np.pi / 2.0)
    control = center + along[:, None] * e1 + lateral[:, None] * e2
    return seam_spline(control, n, height)


def seam_spatial(
    n: int,
    rng: np.random.Generator,
    center: ArrayLike = (500.0, 0.0, -100.0),
    size: float = 100.0,
    depth: float = 30.0,
    kind: str = "spline",
) -> np.ndarray:
    """A spatial (non-planar) weld seam.

    - ``"spline"``: the interpolating cubic spline through 5 random control points spread
      ``size`` along a random horizontal direction, with lateral offsets up to 15 % of
      ``size`` and heights ``center z`` + uniform(-depth/2, depth/2);
    - ``"saddle"``: the closed seam where a vertical branch pipe of radius ``size / 2`` meets
      a horizontal main pipe of radius ``size / 2 * uniform(1.1, 2)``, main pipe axis in a
      random horizontal direction, the top of the main pipe at ``center``
      (``depth`` is unused: the pipes fix the height variation).

    Parameters
    ----------
    n : int
        Number of points, >= 4.
    rng : numpy.random.Generator
    center : array-like, shape (3,), mm
    size : float, mm
        > 0.
    depth : float, mm
        Height variation of the spline seam, > 0.
    kind : {"spline", "saddle"}

    Returns
    -------
    points : ndarray, shape (n, 3), mm
    """
    n = check_count(n, "n", 4)
    rng = check_rng(rng)
    center = vector3(center, "center")
    size = check_length(size, "size", positive=True)
    depth = check_length(depth, "depth", positive=True)
    if kind not in ("spline", "saddle"):
        raise ValueError(f"kind: expected 'spline' or 'saddle', got {kind!r}")
    direction = rng.uniform(-np.pi, np.pi)
    e1, e2 = _unit(direction), _unit(direction + np.pi / 2.0)
    if kind == "spline":
        along = np.linspace(-size / 2.0, size / 2.0, 5)
        lateral = rng.uniform(-0.15, 0.15, 5) * size
        dz = rng.uniform(-depth / 2.0, depth / 2.0, 5)
        xy = center[:2] + along[:, None] * e1 + lateral[:, None] * e2
        control = np.column_stack([xy, center[2] + dz])
        return _spline_through(control, n, "control points")
    r = size / 2.0
    r_main = r * rng.uniform(1.1, 2.0)
    t = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    # Branch pipe x^2 + y^2 = r^2 (vertical) on main pipe y^2 + z^2 = r_main^2 (axis along e1).
    a, b = r * np.cos(t), r * np.sin(t)
    z = np.sqrt(r_main**2 - b**2) - r_main
    xy = center[:2] + a[:, None] * e1 + b[:, None] * e2
    return np.column_stack([xy, center[2] + z])


def rig_3d(rng: np.random.Generator, n: int, center: ArrayLike, extent: ArrayLike) -> np.ndarray:
    """Points of a non-coplanar calibration rig, uniform in a box.

    Parameters
    ----------
    rng : numpy.random.Generator
    n : int
        Number of points, >= MIN_DLT_POINTS = 6 (the DLT's minimum, eq. 3-1).
    center : array-like, shape (3,), mm
        Box centre in base.
    extent : float or array-like, shape (3,), mm
        Box edge lengths along base x, y, z (all > 0).

    Returns
    -------
    points : ndarray, shape (n, 3), mm
        Guaranteed non-coplanar: the smallest singular value of the centred points is at
        least 5 % of ``sqrt(n) * min(extent) / sqrt(12)`` (a uniform box gives about 100 %).
    """
    rng = check_rng(rng)
    n = check_count(n, "n", MIN_DLT_POINTS)
    center = vector3(center, "center")
    if np.ndim(extent) == 0:
        extent = np.full(3, check_length(extent, "extent"))
    extent = vector3(extent, "extent")
    if np.any(extent <= 0):
        raise ValueError(f"extent: expected positive edge lengths, got {extent}")
    floor = 0.05 * np.sqrt(n) * extent.min() / np.sqrt(12.0)
    for _ in range(100):
        pts = center + (rng.random((n, 3)) - 0.5) * extent
        if np.linalg.svd(pts - pts.mean(axis=0), compute_uv=False)[-1] >= floor:
            return pts
    raise DegenerateGeometryError("rig_3d: could not draw non-coplanar points")  # pragma: no cover


def chessboard(rows: int, cols: int, square: float) -> np.ndarray:
    """Inner-corner coordinates of a chessboard in its own frame.

    Parameters
    ----------
    rows, cols : int
        Inner corners per column and per row, >= 2 (OpenCV's ``patternSize = (cols, rows)``).
    square : float, mm
        Edge of a square, > 0.

    Returns
    -------
    corners : ndarray, shape (rows * cols, 3), mm
        ``(j square, i square, 0)``, column index ``j`` fastest.
    """
    rows = check_count(rows, "rows", 2)
    cols = check_count(cols, "cols", 2)
    square = check_length(square, "square", positive=True)
    if rows * cols > MAX_COUNT:
        raise ValueError(f"rows, cols: {rows} x {cols} corners exceed the maximum of {MAX_COUNT}")
    j, i = np.meshgrid(np.arange(cols), np.arange(rows))
    return np.column_stack([j.ravel() * square, i.ravel() * square, np.zeros(rows * cols)])


def _intrinsics_of(cam: PaperCamera) -> Intrinsics:
    for intr in (FIXED_INTRINSICS, HAND_INTRINSICS):
        if (cam.f, cam.Ku, cam.Kv, cam.u0, cam.v0) == (intr.f, intr.Ku, intr.Kv, intr.u0, intr.v0):
            return intr
    raise ValueError("intr: needed for the image size (cam has non-default intrinsics)")


def chessboard_views(
    rng: np.random.Generator,
    cam: PaperCamera,
    n_views: int,
    rows: int,
    cols: int,
    square: float,
    *,
    intr: Intrinsics | None = None,
    tilt: ArrayLike = _TILT_RANGE,
    fill: ArrayLike = (0.4, 0.7),
    margin: float = 10.0,
    max_tries: int = 200,
) -> list[np.ndarray]:
    """Poses of a chessboard seen by ``cam``, fully in view and tilted to the image plane.

    Each view draws a tilt angle uniformly in ``tilt`` about a random axis in the image
    plane, a random in-plane rotation, a distance at which the board diagonal spans a
    ``fill`` fraction (uniform) of the image diagonal, and a random board position that keeps
    every corner at least ``margin`` px inside the image (rejection sampling).

    Parameters
    ----------
    rng : numpy.random.Generator
    cam : PaperCamera
        The camera to be calibrated.
    n_views : int
        >= 1.
    rows, cols : int
        Inner corners (see :func:`chessboard`).
    square : float, mm
    intr : Intrinsics, optional
        Gives the image size (keyword). None: whichever of ``FIXED_INTRINSICS`` and
        ``HAND_INTRINSICS`` has the intrinsics of ``cam`` (ValueError if neither).
    tilt : (float, float), rad
        Range of the angle between the board normal and the optical axis,
        0 <= min <= max < pi/2.
    fill : (float, float)
        Range of the board-diagonal to image-diagonal ratio, 0 < min <= max <= 1.
    margin : float, px
    max_tries : int
        Draws allowed per view before giving up.

    Returns
    -------
    board2base : list of ndarray, each shape (4, 4), mm
        Apply to :func:`chessboard` corners to get base coordinates.

    Raises
    ------
    DegenerateGeometryError
        If a view that is fully in view cannot be found in ``max_tries`` draws.
    """
    rng = check_rng(rng)
    cam = check_camera(cam)
    intr = _intrinsics_of(cam) if intr is None else check_intrinsics(intr)
    n_views = check_count(n_views, "n_views", 1)
    corners = chessboard(rows, cols, square)
    max_tries = check_count(max_tries, "max_tries", 1)
    margin = check_scalar(margin, "margin")
    tilt = check_array(tilt, "tilt", (2,))
    if not 0.0 <= tilt[0] <= tilt[1] < np.pi / 2:
        raise ValueError(f"tilt: expected 0 <= min <= max < pi/2 rad, got {tuple(tilt)}")
    fill = check_array(fill, "fill", (2,))
    if not 0.0 < fill[0] <= fill[1] <= 1.0:
        raise ValueError(f"fill: expected 0 < min <= max <= 1, got {tuple(fill)}")
    center_b = corners.mean(axis=0)
    diag_mm = np.linalg.norm(corners.max(axis=0) - corners.min(axis=0))
    diag_px = np.hypot(intr.width, intr.height)
    px_per_mm = cam.f * np.sqrt(abs(cam.Ku * cam.Kv))  # at unit depth
    cam2base = np.asarray(cam.cam2base, dtype=float)
    # Board facing the camera, Rx(-90 deg): board x = camera X, board y = camera -Z (image
    # down), board z = camera +Y (away from the camera).
    face = pr.active_matrix_from_angle(0, -np.pi / 2)
    views = []
    for _ in range(n_views):
        for _ in range(max_tries):
            tau = rng.uniform(tilt[0], tilt[1])
            beta = rng.uniform(-np.pi, np.pi)
            axis = np.array([np.cos(beta), 0.0, np.sin(beta)])  # in the image plane (X-Z)
            spin = rng.uniform(-np.pi, np.pi)
            R = (
                pr.matrix_from_axis_angle(np.append(axis, tau))
                @ face
                @ pr.active_matrix_from_angle(2, spin)
            )
            depth = px_per_mm * diag_mm / (rng.uniform(fill[0], fill[1]) * diag_px)
            # Board centre at a random pixel, back-projected to that depth.
            u = rng.uniform(margin, intr.width - margin)
            v = rng.uniform(margin, intr.height - margin)
            c_cam = (
                np.array([(u - cam.u0) / (cam.Ku * cam.f), 1.0, (v - cam.v0) / (cam.Kv * cam.f)])
                * depth
            )
            board2cam = pt.transform_from(R, c_cam - R @ center_b)
            board2base = pt.concat(board2cam, cam2base)
            pts = corners @ board2base[:3, :3].T + board2base[:3, 3]
            if np.all(in_view(cam, pts, intr, margin=margin)):
                views.append(board2base)
                break
        else:
            raise DegenerateGeometryError(
                f"chessboard_views: no view with all {len(corners)} corners at least {margin} px "
                f"inside the image in {max_tries} draws; reduce fill or the board size"
            )
    return views
