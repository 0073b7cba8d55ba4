"""OpenCV camera calibration (Zhang's method and its non-planar variant) as a baseline.

:func:`calibrate_opencv` wraps ``cv2.calibrateCameraExtended``. OpenCV initialises the
intrinsics by itself only for planar targets (from homographies); for a non-coplanar rig the
camera matrix is initialised from the normalised DLT of the largest non-coplanar view
(:func:`eyebench.baselines.dlt_normalized` and :func:`eyebench.baselines.decompose_projection`,
skew dropped; a principal point outside the image, which OpenCV refuses, is replaced by the
image centre) and passed with ``CALIB_USE_INTRINSIC_GUESS``.

OpenCV's model has zero skew and its distortion coefficients are, in order,
``(k1, k2, p1, p2, k3)`` acting on normalised image coordinates; ``distortion`` chooses which
are estimated (the others are fixed at zero).

Convergence. OpenCV's Levenberg-Marquardt returns no status, so after it stops the result is
checked: the Jacobian of all residuals with respect to all estimated parameters
(cv2.projectPoints) gives the Gauss-Newton step from the returned solution, and if that step
would still lower the RMS by more than ``gn_tol * rms + 1e-9`` px (default ``gn_tol`` 1e-4:
a hundredth of a percent of the RMS; the floor serves noise-free data) the calibration has not
converged. Non-finite output and OpenCV exceptions are failures too.
"""

from __future__ import annotations

import numbers
from dataclasses import dataclass

import cv2
import numpy as np

from eyebench._checks import check_choice, check_points, check_uv
from eyebench._errors import DegenerateGeometryError
from eyebench._failures import ERRORS
from eyebench.baselines.dlt import COPLANAR_TOL, decompose_projection, dlt_normalized

DISTORTION_MODELS = ("none", "k1k2", "k1k2p1p2k3")
_FLAGS = {
    "none": cv2.CALIB_FIX_K1 | cv2.CALIB_FIX_K2 | cv2.CALIB_FIX_K3 | cv2.CALIB_ZERO_TANGENT_DIST,
    "k1k2": cv2.CALIB_FIX_K3 | cv2.CALIB_ZERO_TANGENT_DIST,
    "k1k2p1p2k3": 0,
}
# indices into OpenCV's (k1, k2, p1, p2, k3) that each model estimates
_FREE_DIST = {"none": [], "k1k2": [0, 1], "k1k2p1p2k3": [0, 1, 2, 3, 4]}
GN_TOL = 1e-4  # relative to the RMS
GN_FLOOR = 1e-9  # px


@dataclass(frozen=True, eq=False)
class CalibrationResult:
    """Result of :func:`calibrate_opencv`.

    Attributes
    ----------
    K : ndarray, shape (3, 3)
        Camera matrix ``[[fx, 0, cx], [0, fy, cy], [0, 0, 1]]``, pixels.
    dist : ndarray, shape (5,)
        ``(k1, k2, p1, p2, k3)``; the terms not estimated are 0.
    rvecs, tvecs : ndarray, shape (V, 3)
        Per view, the Rodrigues vector (radians) and translation (mm) from the pattern frame to
        the OpenCV camera frame.
    rms : float
        RMS reprojection error over all points, pixels (OpenCV's definition, sqrt of the mean
        squared Euclidean error).
    std_intrinsics : ndarray, shape (4 + 5,)
        OpenCV's standard deviations of ``(fx, fy, cx, cy, k1, k2, p1, p2, k3)``.
    per_view_errors : ndarray, shape (V,)
        RMS reprojection error of each view, pixels.
    converged : bool
        Whether the convergence check passed (see the module docstring).
    gn_gain : float
        RMS decrease a further Gauss-Newton step would bring, pixels.
    distortion : str
        The distortion model.
    """

    K: np.ndarray
    dist: np.ndarray
    rvecs: np.ndarray
    tvecs: np.ndarray
    rms: float
    std_intrinsics: np.ndarray
    per_view_errors: np.ndarray
    converged: bool
    gn_gain: float
    distortion: str


def _views(views, name: str) -> list:
    """``(index, view)`` pairs of a list of per-view arrays; one bare (N, d) array is one view."""
    if isinstance(views, np.ndarray) and views.ndim == 2:
        return [(0, views)]
    if not isinstance(views, list | tuple) and not (
        isinstance(views, np.ndarray) and views.ndim == 3
    ):
        raise ValueError(
            f"{name}: expected a list of per-view arrays of shape (N_v, d), "
            f"got {type(views).__name__}"
        )
    return list(enumerate(views))


def _image_size(image_size) -> tuple[int, int]:
    """(width, height) as two positive integers that OpenCV's int32 sizes hold."""
    message = f"image_size: expected (width, height), two positive integers, got {image_size!r}"
    try:
        size = tuple(image_size)
    except TypeError:
        raise ValueError(message) from None
    if len(size) != 2 or not all(
        isinstance(x, numbers.Real) and not isinstance(x, bool) and np.isfinite(x)
        and x == int(x) and 0 < x < 2**31
        for x in size
    ):  # fmt: skip
        raise ValueError(message)
    return int(size[0]), int(size[1])


def _coplanar(points: np.ndarray) -> bool:
    if points.shape[0] < 4:  # three points always span a plane
        return True
    sv = np.linalg.svd(points - points.mean(axis=0), compute_uv=False)
    return bool(sv[2] <= COPLANAR_TOL * sv[0])


def _initial_camera(objs: list[np.ndarray], imgs: list[np.ndarray], size) -> np.ndarray | None:
    """Zero-skew K from the DLT of the largest non-coplanar view, or None if all are planar.

    OpenCV refuses a guess whose principal point lies outside the image; a noisy DLT of few
    points can put it there, and then the image centre is the start instead.
    """
    rigs = [i for i, o in enumerate(objs) if not _coplanar(o)]
    if not rigs:
        return None
    i = max(rigs, key=lambda j: objs[j].shape[0])
    K = decompose_projection(dlt_normalized(objs[i], imgs[i]))[0]
    K[0, 1] = 0.0
    if not (0 <= K[0, 2] < size[0] and 0 <= K[1, 2] < size[1]):
        K[:2, 2] = (size[0] - 1) / 2, (size[1] - 1) / 2
    return K


def _gauss_newton_gain(objs, imgs, K, dist, rvecs, tvecs, free_dist) -> tuple[float, float]:
    """RMS now and the RMS decrease of one Gauss-Newton step over all estimated parameters."""
    n_views = len(objs)
    n_int = 4 + len(free_dist)
    blocks, resid = [], []
    for v in range(n_views):
        proj, J = cv2.projectPoints(objs[v], rvecs[v], tvecs[v], K, dist)
        resid.append((proj.reshape(-1, 2) - imgs[v]).reshape(-1))
        row = np.zeros((J.shape[0], n_int + 6 * n_views))
        row[:, :4] = J[:, 6:10]
        row[:, 4:n_int] = J[:, [10 + k for k in free_dist]]
        row[:, n_int + 6 * v : n_int + 6 * v + 6] = J[:, :6]
        blocks.append(row)
    J = np.vstack(blocks)
    r = np.concatenate(resid)
    n_pts = r.size // 2
    step = np.linalg.lstsq(J, -r, rcond=None)[0]
    rms = float(np.sqrt(r @ r / n_pts))
    after = r + J @ step
    return rms, rms - float(np.sqrt(after @ after / n_pts))


def _nan_result(n_views: int, distortion: str, gn_gain: float) -> CalibrationResult:
    return CalibrationResult(
        K=np.full((3, 3), np.nan),
        dist=np.full(5, np.nan),
        rvecs=np.full((n_views, 3), np.nan),
        tvecs=np.full((n_views, 3), np.nan),
        rms=np.nan,
        std_intrinsics=np.full(9, np.nan),
        per_view_errors=np.full(n_views, np.nan),
        converged=False,
        gn_gain=gn_gain,
        distortion=distortion,
    )


def calibrate_opencv(
    object_points,
    image_points,
    image_size,
    distortion: str = "k1k2",
    *,
    max_iter: int = 100,
    gn_tol: float = GN_TOL,
    errors: str = "raise",
) -> CalibrationResult | tuple[CalibrationResult, bool]:
    """Calibrate a camera with OpenCV (cv2.calibrateCameraExtended).

    Parameters
    ----------
    object_points : list of array-like, shape (N_v, 3), mm (any length unit)
        Target points per view in the target frame (z = 0 for a planar target).
    image_points : list of array-like, shape (N_v, 2), pixels
        Their detected images, same order.
    image_size : (int, int)
        (width, height) of the image, pixels; OpenCV uses it for its initial guess.
    distortion : "none" | "k1k2" | "k1k2p1p2k3"
        Which OpenCV distortion terms are estimated.
    max_iter : int
        Iteration limit of OpenCV's Levenberg-Marquardt (termination COUNT + EPS,
        eps = DBL_EPSILON).
    gn_tol : float
        Convergence check: the largest RMS decrease a further Gauss-Newton step may bring, as a
        fraction of the RMS (plus 1e-9 px).
    errors : "raise" | "mask"
        With "mask", return ``(result, ok)``; a failed calibration has NaN fields and
        ``converged=False``.

    Returns
    -------
    CalibrationResult

    Raises
    ------
    DegenerateGeometryError
        A view has fewer than 4 points (planar) or 6 points (non-coplanar), or a non-coplanar
        view is degenerate for the DLT initialisation.
    RuntimeError
        OpenCV raised, returned non-finite values, or did not converge (names the cause).
    """
    check_choice(distortion, "distortion", DISTORTION_MODELS)
    check_choice(errors, "errors", ERRORS)
    objs = [
        check_points(o, f"object_points[{i}]") for i, o in _views(object_points, "object_points")
    ]
    imgs = [check_uv(u, f"image_points[{i}]") for i, u in _views(image_points, "image_points")]
    if len(objs) == 0 or len(objs) != len(imgs):
        raise ValueError(
            f"object_points and image_points: expected the same non-zero number of views, "
            f"got {len(objs)} and {len(imgs)}"
        )
    for i, (o, u) in enumerate(zip(objs, imgs, strict=True)):
        if o.shape[0] != u.shape[0]:
            raise ValueError(
                f"view {i}: {o.shape[0]} object points against {u.shape[0]} image points"
            )
        need = 4 if _coplanar(o) else 6
        if o.shape[0] < need:
            raise DegenerateGeometryError(
                f"view {i}: needs at least {need} points, got {o.shape[0]}"
            )
    size = _image_size(image_size)

    flags = _FLAGS[distortion]
    K0 = _initial_camera(objs, imgs, size)
    if K0 is not None:
        flags |= cv2.CALIB_USE_INTRINSIC_GUESS
    else:
        K0 = np.eye(3)
    criteria = (cv2.TERM_CRITERIA_COUNT + cv2.TERM_CRITERIA_EPS, int(max_iter), np.finfo(float).eps)
    n_views = len(objs)

    def fail(message: str, gain: float = np.nan):
        if errors == "raise":
            raise RuntimeError(f"calibrate_opencv: {message}")
        return _nan_result(n_views, distortion, gain), False

    try:
        rms, K, dist, rvecs, tvecs, std_int, _, per_view = cv2.calibrateCameraExtended(
            objs, imgs, size, K0, np.zeros(5), flags=flags, criteria=criteria
        )
    except cv2.error as exc:
        return fail(f"OpenCV raised: {str(exc).strip().splitlines()[-1]}")
    dist = np.ravel(dist)[:5]
    rvecs = np.array([np.ravel(r) for r in rvecs])
    tvecs = np.array([np.ravel(t) for t in tvecs])
    values = [rms, K, dist, rvecs, tvecs]
    if not all(np.all(np.isfinite(x)) for x in values):
        return fail("OpenCV returned non-finite parameters")
    if not (K[0, 0] > 0 and K[1, 1] > 0):
        return fail(f"OpenCV returned non-positive focal lengths fx={K[0, 0]}, fy={K[1, 1]}")
    rms_now, gain = _gauss_newton_gain(objs, imgs, K, dist, rvecs, tvecs, _FREE_DIST[distortion])
    tol = gn_tol * rms_now + GN_FLOOR
    if not gain <= tol:
        return fail(
            f"Levenberg-Marquardt did not converge within {max_iter} iterations: a further "
            f"Gauss-Newton step would lower the RMS of {rms_now:.3g} px by {gain:.3g} px "
            f"(tolerance {tol:.3g} px)",
            gain,
        )
    result = CalibrationResult(
        K=K,
        dist=dist,
        rvecs=rvecs,
        tvecs=tvecs,
        rms=float(rms),
        std_intrinsics=np.ravel(std_int)[:9],
        per_view_errors=np.ravel(per_view),
        converged=True,
        gn_gain=float(gain),
        distortion=distortion,
    )
    if errors == "raise":
        return result
    return result, True
