"""The modern route for locating a point with one known base coordinate from one image.

:func:`backproject_opencv` undistorts the pixels to normalised OpenCV image coordinates
(``cv2.undistortPoints`` with tight termination criteria, so the iteration runs to convergence
instead of OpenCV's default fixed five steps), and cuts the ray from the camera centre with the
known plane. The cut is the paper's own linear solve :func:`eyebench.paper.locate_with_known`
applied to the normalised camera ``[R^T | -R^T c]`` (K = I), so no ray-plane code is duplicated.

Failures, per point, with ``errors="raise" | "mask"``: the camera centre lies on the known
plane (every ray meets the plane at the centre), the undistortion did not converge (redistorting
the result misses the pixel by more than ``UNDISTORT_TOL`` px), the ray is parallel to the plane,
or the plane is cut behind the camera.
"""

from __future__ import annotations

import cv2
import numpy as np
from pytransform3d.transformations import check_transform

from eyebench._checks import (
    check_array,
    check_axis,
    check_choice,
    check_matrix,
    check_uv,
    check_values,
)
from eyebench._failures import ERRORS, finish, quiet_numerics
from eyebench.paper import locate_with_known

UNDISTORT_CRITERIA = (cv2.TERM_CRITERIA_COUNT + cv2.TERM_CRITERIA_EPS, 200, 1e-12)
UNDISTORT_TOL = 1e-6  # px
ON_PLANE_TOL = 1e-9  # relative to 1 mm + |centre coordinate| + |value|


_EYE3 = np.eye(3)
_EYE3.setflags(write=False)
_LAST_ROW = np.array([0.0, 0.0, 0.0, 1.0])
_LAST_ROW.setflags(write=False)


def _check_rigid(T: np.ndarray) -> np.ndarray:
    """pytransform3d's ``check_transform(T, strict_check=True)`` of a finite (4, 4) T.

    A pose that passes a stricter form of its tests (``|R R^T - I| <= 0.5e-6 + 1e-5 |I|``
    against its ``np.allclose(R R^T, I, atol=1e-6)``, ``det R > 0``, the last row exactly
    ``(0, 0, 0, 1)``) is returned at once; anything else goes to pytransform3d, which raises
    its own errors. Its allclose calls are most of the cost of a backprojection of a seam.
    """
    R = T[:3, :3]
    if (
        (np.abs(R @ R.T - _EYE3) <= 0.5e-6 + 1e-5 * _EYE3).all()
        and np.linalg.det(R) > 0.0
        and (T[3] == _LAST_ROW).all()
    ):
        return T
    return check_transform(T, strict_check=True)


def check_opencv_camera_matrix(K) -> np.ndarray:
    """An OpenCV camera matrix ``[[fx, 0, cx], [0, fy, cy], [0, 0, 1]]``, fx, fy > 0.

    OpenCV's distortion functions ignore ``K[0, 1]``, so a skewed K is rejected rather than
    silently misread.
    """
    K = check_matrix(K, "K", (3, 3))
    if not (K[0, 0] > 0 and K[1, 1] > 0):
        raise ValueError(f"K: expected positive focal lengths, got fx={K[0, 0]}, fy={K[1, 1]}")
    if abs(K[0, 1]) > 1e-12 * K[0, 0] or np.any(K[[1, 2, 2], [0, 0, 1]] != 0) or K[2, 2] != 1:
        raise ValueError(
            "K: expected [[fx, 0, cx], [0, fy, cy], [0, 0, 1]] (OpenCV's distortion model has "
            f"no skew), got {K.tolist()}"
        )
    return K


def undistort_to_normalised(K: np.ndarray, dist: np.ndarray, uv: np.ndarray):
    """Normalised image coordinates (N, 2) of distorted pixels and a convergence mask (N,).

    A point is converged when redistorting it with cv2.projectPoints reproduces the pixel to
    ``UNDISTORT_TOL`` px.
    """
    xy = cv2.undistortPoints(uv[:, None, :], K, dist, criteria=UNDISTORT_CRITERIA)[:, 0, :]
    rays = np.column_stack([xy, np.ones(len(xy))])
    back = cv2.projectPoints(rays, np.zeros(3), np.zeros(3), K, dist)[0][:, 0, :]
    converged = np.all(np.isfinite(xy), axis=1) & (
        np.linalg.norm(back - uv, axis=1) <= UNDISTORT_TOL
    )
    return xy, converged


@quiet_numerics
def backproject_opencv(
    K, dist, cam2base, uv, axis: str, value, errors: str = "raise"
) -> np.ndarray | tuple[np.ndarray, np.ndarray]:
    """Base coordinates of image points whose ``axis`` coordinate is known (OpenCV route).

    Parameters
    ----------
    K : array-like, shape (3, 3)
        OpenCV camera matrix, pixels.
    dist : array-like, shape (0,), (4,), (5,), (8,), (12,) or (14,), or None
        OpenCV distortion coefficients ``(k1, k2, p1, p2[, k3[, ...]])``.
    cam2base : array-like, shape (4, 4)
        Pose of the **OpenCV** camera frame (z optical axis, x right, y down) in base, mm;
        for a paper camera use ``eyebench.paper.opencv_from_paper`` (docs/conventions.md).
    uv : array-like, shape (N, 2), pixels
        Observed (distorted) pixels.
    axis : "x" | "y" | "z"
        The known base coordinate.
    value : float or array-like, shape (N,), mm
    errors : "raise" | "mask"
        With "mask", return ``(points, ok)``, failed rows NaN.

    Returns
    -------
    ndarray, shape (N, 3), mm

    Raises
    ------
    DegenerateGeometryError
        Per point (``errors="raise"``): camera centre on the known plane, undistortion not
        converged, ray parallel to the plane, plane behind the camera.
    """
    check_choice(errors, "errors", ERRORS)
    K = check_opencv_camera_matrix(K)
    dist = np.zeros(0) if dist is None else check_array(np.ravel(dist), "dist", (-1,))
    if dist.size not in (0, 4, 5, 8, 12, 14):
        raise ValueError(f"dist: expected 0, 4, 5, 8, 12 or 14 coefficients, got {dist.size}")
    T = _check_rigid(check_matrix(cam2base, "cam2base", (4, 4)))
    k = check_axis(axis)
    uv = check_uv(uv)
    value = check_values(value, uv.shape[0])

    xy, converged = undistort_to_normalised(K, dist, uv)
    R, c = T[:3, :3], T[:3, 3]
    on_plane = np.abs(c[k] - value) <= ON_PLANE_TOL * (1.0 + abs(c[k]) + np.abs(value))
    base2cam = np.column_stack([R.T, -R.T @ c])  # the projection matrix of normalised coordinates
    messages = [
        (on_plane, f"backproject_opencv: the camera centre lies on the known plane {axis} = value"),
        (
            ~converged,
            f"backproject_opencv: cv2.undistortPoints did not converge to {UNDISTORT_TOL:g} px",
        ),
    ]
    xy = np.where(converged[:, None], xy, 0.0)  # NaN-free stand-in for the rows that failed
    if errors == "raise":
        finish(xy, "raise", messages)
        # the cut names its own failures (ray parallel to the plane, plane behind the camera)
        return locate_with_known(base2cam, xy, axis, value, errors="raise")
    X, ok_cut = locate_with_known(base2cam, xy, axis, value, errors="mask")
    cut_failed = ~ok_cut & converged & ~on_plane
    return finish(X, "mask", [*messages, (cut_failed, "backproject_opencv: ray-plane cut failed")])
