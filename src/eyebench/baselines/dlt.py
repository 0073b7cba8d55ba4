"""The textbook DLT baselines for the fixed camera, and small projection-matrix utilities.

- :func:`dlt_normalized`: Hartley's normalised homogeneous DLT (Hartley & Zisserman,
  *Multiple View Geometry*, 2nd ed., algorithm 7.1): translate and scale the points and the
  pixels, solve ``A p = 0`` by SVD, undo the normalisation.
- :func:`dlt_gold_standard`: the normalised DLT refined by Levenberg-Marquardt on the
  reprojection error (algorithm 7.1, step (iii)), the maximum-likelihood estimate under
  Gaussian pixel noise when the 3D points are exact.
- :func:`decompose_projection`, :func:`projection_from_calibration`,
  :func:`reprojection_error`.

All projection matrices returned here follow docs/conventions.md: they map homogeneous base
points to ``(t u, t v, t)`` and are scaled so that ``P[2, 3] = 1`` (the paper's a34 = 1), or to
unit Frobenius norm when the base origin lies on the camera's principal plane.
"""

from __future__ import annotations

import cv2
import numpy as np
from scipy.linalg import rq
from scipy.optimize import leastsq

from eyebench._checks import (
    check_array,
    check_choice,
    check_matrix,
    check_points,
    check_same_rows,
    check_uv,
)
from eyebench._errors import DegenerateGeometryError
from eyebench._failures import ERRORS, finish, quiet_numerics
from eyebench.baselines._common import check_projection, homogeneous, scale_projection
from eyebench.paper.fixed import MIN_DLT_POINTS

# Smallest over largest singular value of the centred (normalised) points below which the
# points are coplanar or collinear, the same threshold as eyebench.paper.dlt_calibrate.
COPLANAR_TOL = 1e-9
# Second-smallest over largest singular value of the normalised design matrix below which
# its null space has more than one dimension, so that P is not determined.
NULLSPACE_TOL = 1e-10


def _similarity(x: np.ndarray, name: str) -> np.ndarray:
    """Hartley's normalising similarity of points x, shape (..., N, d): (..., d+1, d+1).

    Moves the centroid to the origin and scales the mean distance from it to sqrt(d).

    Raises
    ------
    DegenerateGeometryError
        The points coincide (no scale), or their spread is not representable in float64.
    """
    d = x.shape[-1]
    with np.errstate(all="ignore"):  # checked below
        c = x.mean(axis=-2)
        mean_dist = np.linalg.norm(x - c[..., None, :], axis=-1).mean(axis=-1)
        s = np.sqrt(d) / mean_dist
    if np.any(mean_dist == 0):
        raise DegenerateGeometryError(f"{name}: all points coincide, they determine no camera")
    if not (np.all(np.isfinite(c)) and np.all(np.isfinite(s)) and np.all(s > 0)):
        raise DegenerateGeometryError(
            f"{name}: coordinates too large or too small to normalise in float64"
        )
    T = np.zeros((*x.shape[:-2], d + 1, d + 1))
    idx = np.arange(d)
    T[..., idx, idx] = s[..., None]
    T[..., :d, d] = -s[..., None] * c
    T[..., d, d] = 1.0
    return T


def _apply(T: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Apply the similarity T (..., d+1, d+1) to points x (..., N, d)."""
    d = x.shape[-1]
    return x @ np.swapaxes(T[..., :d, :d], -1, -2) + T[..., None, :d, d]


def _check_dlt_input(points, uv) -> tuple[np.ndarray, np.ndarray]:
    points = check_points(points, batch=True)
    uv = check_uv(uv, batch=True)
    if points.shape[-2] != uv.shape[-2]:
        raise ValueError(
            f"points and uv: point counts differ, {points.shape[-2]} against {uv.shape[-2]}"
        )
    try:
        batch = np.broadcast_shapes(points.shape[:-2], uv.shape[:-2])
    except ValueError as exc:
        raise ValueError(
            f"points and uv: batch shapes {points.shape[:-2]} and {uv.shape[:-2]} do not broadcast"
        ) from exc
    n = points.shape[-2]
    if n < MIN_DLT_POINTS:
        raise DegenerateGeometryError(
            f"the DLT's 11 parameters need at least {MIN_DLT_POINTS} points, got {n}"
        )
    points = np.broadcast_to(points, (*batch, n, 3))
    uv = np.broadcast_to(uv, (*batch, n, 2))
    return points, uv


def _normalised_dlt(points: np.ndarray, uv: np.ndarray):
    """The DLT in normalised coordinates: ``(Pn, TX, Tuv)`` with ``P ~ Tuv^-1 Pn TX``."""
    TX = _similarity(points, "points")
    Tuv = _similarity(uv, "uv")
    Xn = _apply(TX, points)
    xn = _apply(Tuv, uv)
    sv = np.linalg.svd(Xn, compute_uv=False)
    if np.any(sv[..., 2] <= COPLANAR_TOL * sv[..., 0]):
        raise DegenerateGeometryError(
            "the calibration points are coplanar or collinear: a plane leaves the third column "
            "of P undetermined, so the 11-parameter DLT needs a non-coplanar rig"
        )
    Xh = homogeneous(Xn)
    zeros = np.zeros_like(Xh)
    u, v = xn[..., :1], xn[..., 1:]
    # rows of x_i cross (P X_i) = 0 that are independent for a finite image point
    row_u = np.concatenate([Xh, zeros, -u * Xh], axis=-1)
    row_v = np.concatenate([zeros, Xh, -v * Xh], axis=-1)
    A = np.stack([row_u, row_v], axis=-2).reshape(*Xh.shape[:-2], -1, 12)
    _, s, Vt = np.linalg.svd(A, full_matrices=False)
    if np.any(s[..., -2] <= NULLSPACE_TOL * s[..., 0]):
        raise DegenerateGeometryError(
            "the DLT design matrix has a null space of dimension > 1, so P is not determined "
            "(a critical configuration: e.g. the points and the camera centre on a twisted cubic)"
        )
    Pn = Vt[..., -1, :].reshape(*Vt.shape[:-2], 3, 4)
    return Pn, TX, Tuv


def _denormalise(Pn: np.ndarray, TX: np.ndarray, Tuv: np.ndarray) -> np.ndarray:
    return scale_projection(np.linalg.inv(Tuv) @ Pn @ TX)


def dlt_normalized(points, uv) -> np.ndarray:
    """Calibrate a camera by Hartley's normalised homogeneous DLT.

    Parameters
    ----------
    points : array-like, shape (..., N, 3), mm
        Known base points, N >= 6, not coplanar. Leading axes are a batch and broadcast
        against those of ``uv``.
    uv : array-like, shape (..., N, 2), pixels
        Their images.

    Returns
    -------
    P : ndarray, shape (..., 3, 4)
        Projection matrix, ``P[..., 2, 3] = 1`` (unit norm if a34 = 0).

    Raises
    ------
    DegenerateGeometryError
        Fewer than 6 points, coplanar or collinear points, or a design matrix with a null space
        of more than one dimension.
    """
    points, uv = _check_dlt_input(points, uv)
    return _denormalise(*_normalised_dlt(points, uv))


def _residuals_and_jacobian(Pvec: np.ndarray, Xh: np.ndarray, uv: np.ndarray):
    """Reprojection residuals (2N,) of P = Pvec.reshape(3, 4) and their Jacobian (2N, 12)."""
    P = Pvec.reshape(3, 4)
    x = Xh @ P.T
    w = x[:, 2]
    proj = x[:, :2] / w[:, None]
    r = (proj - uv).reshape(-1)
    n = Xh.shape[0]
    J = np.zeros((n, 2, 12))
    J[:, 0, 0:4] = Xh / w[:, None]
    J[:, 1, 4:8] = Xh / w[:, None]
    J[:, 0, 8:12] = -proj[:, :1] * Xh / w[:, None]
    J[:, 1, 8:12] = -proj[:, 1:] * Xh / w[:, None]
    return r, J.reshape(2 * n, 12)


def _gold_standard_one(points: np.ndarray, uv: np.ndarray, max_nfev: int) -> np.ndarray:
    Pn, TX, Tuv = _normalised_dlt(points, uv)
    Xh = homogeneous(_apply(TX, points))
    xn = _apply(Tuv, uv)
    p0 = Pn.reshape(12) / np.linalg.norm(Pn)
    # a local chart of the projective space around p0: p = p0 + B delta, B an orthonormal
    # basis of the complement of p0, so the 11 unknowns are well defined whatever a34 is
    B = np.linalg.svd(p0[None, :])[2][1:].T  # (12, 11)

    # Levenberg-Marquardt asks for the Jacobian where it last evaluated the residuals: one
    # evaluation of _residuals_and_jacobian serves both
    last: dict = {}

    def both(delta):
        key = delta.tobytes()
        if key not in last:
            last.clear()
            last[key] = _residuals_and_jacobian(p0 + B @ delta, Xh, xn)
        return last[key]

    def fun(delta):
        return both(delta)[0].copy()

    def jac(delta):
        return both(delta)[1] @ B

    # residuals in normalised pixels are the pixel residuals times one constant (Tuv is a
    # similarity), so this minimises the reprojection error in pixels
    # MINPACK's lmder, as least_squares(method="lm") calls it, without least_squares' wrappers
    # (and with its one check of the start)
    if not np.all(np.isfinite(fun(np.zeros(11)))):
        raise ValueError("Residuals are not finite in the initial point.")
    with np.errstate(all="ignore"):  # a trial step may put a point on the principal plane
        x, _, info, message, status = leastsq(
            fun,
            np.zeros(11),
            Dfun=jac,
            full_output=True,
            xtol=1e-14,
            ftol=1e-14,
            gtol=1e-14,
            maxfev=max_nfev,
        )
    if status not in (1, 2, 3, 4, 6, 7, 8):  # 6-8: a tolerance met at machine precision
        if status == 5:
            message = "The maximum number of function evaluations is exceeded."
        raise RuntimeError(
            f"dlt_gold_standard: Levenberg-Marquardt did not converge ({message}, "
            f"{info['nfev']} evaluations)"
        )
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(info["fvec"]))):
        raise RuntimeError(
            "dlt_gold_standard: Levenberg-Marquardt ended at a camera whose principal plane "
            "passes through a calibration point (non-finite residuals)"
        )
    Pn = (p0 + B @ x).reshape(3, 4)
    return _denormalise(Pn, TX, Tuv)


def dlt_gold_standard(points, uv, *, max_nfev: int = 200) -> np.ndarray:
    """Calibrate a camera by the normalised DLT refined by Levenberg-Marquardt ("gold standard").

    Minimises the sum of squared reprojection errors in pixels over the 11 degrees of freedom of
    P (MINPACK's Levenberg-Marquardt ``lmder`` through scipy.optimize.leastsq, the routine of
    scipy.optimize.least_squares' method "lm"; analytic Jacobian, tolerances 1e-14), started
    from :func:`dlt_normalized`. Under Gaussian pixel noise and exact 3D points this is the
    maximum-likelihood estimate of P.

    Parameters
    ----------
    points : array-like, shape (..., N, 3), mm
        Known base points, N >= 6, not coplanar.
    uv : array-like, shape (..., N, 2), pixels
        Their images. Leading batch axes (trials) are looped over.
    max_nfev : int
        Evaluation budget of the optimiser per problem.

    Returns
    -------
    P : ndarray, shape (..., 3, 4)
        Projection matrix, ``P[..., 2, 3] = 1`` (unit norm if a34 = 0).

    Raises
    ------
    DegenerateGeometryError
        As :func:`dlt_normalized`.
    RuntimeError
        The optimiser stopped at its evaluation budget without meeting a tolerance.
    """
    points, uv = _check_dlt_input(points, uv)
    batch = points.shape[:-2]
    out = np.empty((*batch, 3, 4))
    for idx in np.ndindex(*batch):
        out[idx] = _gold_standard_one(points[idx], uv[idx], int(max_nfev))
    return out


def decompose_projection(P) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Split a finite projection matrix into ``K [R | t]`` (RQ decomposition, scipy.linalg.rq).

    ``cv2.decomposeProjectionMatrix`` is not used: its Givens-rotation RQ returns a zero on K's
    diagonal for blocks with exact zeros in places (e.g. a permutation matrix, a camera whose
    axes are the base axes), from which no positive diagonal can be made.

    Parameters
    ----------
    P : array-like, shape (3, 4)
        Projection matrix, any scale and sign.

    Returns
    -------
    K : ndarray, shape (3, 3)
        Upper triangular, positive diagonal, ``K[2, 2] = 1`` (pixels; skew in ``K[0, 1]``).
    R : ndarray, shape (3, 3)
        Proper rotation base -> OpenCV camera frame.
    t : ndarray, shape (3,), mm
        Translation base -> OpenCV camera frame: ``x_cam = R x_base + t``.

    Raises
    ------
    DegenerateGeometryError
        The left 3x3 block of P is singular (no finite camera centre).
    """
    P = check_projection(P, "P")
    M = P[:, :3]
    with np.errstate(all="ignore"):  # the det of a subnormal block may underflow: singular
        det = np.linalg.det(M)
        scale = np.linalg.norm(M) ** 3
    if not abs(det) > 1e-12 * scale:
        raise DegenerateGeometryError(
            "decompose_projection: the left 3x3 block of P is singular (camera at infinity)"
        )
    # P and -P are the same camera; the sign with det(M) > 0 puts the points in front (w > 0)
    P = P * np.sign(det)
    K, R = rq(P[:, :3])
    # RQ is unique up to the signs of K's columns; make K's diagonal positive (M is regular, so
    # no diagonal entry is 0, and det R = det M / det K > 0: a proper rotation)
    D = np.diag(np.where(np.diag(K) < 0, -1.0, 1.0))
    K, R = K @ D, D @ R
    t = np.linalg.solve(K, P[:, 3])  # P = K [R | t]
    return K / K[2, 2], R, t


def projection_from_calibration(K, rvec, tvec) -> np.ndarray:
    """The projection matrix ``K [R(rvec) | tvec]`` of an OpenCV calibration.

    Parameters
    ----------
    K : array-like, shape (3, 3)
        Camera matrix, pixels.
    rvec : array-like, shape (3,)
        Rodrigues vector base (pattern) -> OpenCV camera, radians.
    tvec : array-like, shape (3,), mm
        Translation base (pattern) -> OpenCV camera.

    Returns
    -------
    P : ndarray, shape (3, 4)
        Scaled to ``P[2, 3] = 1`` (unit norm if a34 = 0). Lens distortion is not in P.

    Raises
    ------
    DegenerateGeometryError
        K is singular, or the product is not finite.
    """
    K = check_matrix(K, "K", (3, 3))
    rvec = check_array(np.ravel(rvec), "rvec", (3,))
    tvec = check_array(np.ravel(tvec), "tvec", (3,))
    with np.errstate(all="ignore"):  # cond of a zero K is NaN, rejected here
        cond = np.linalg.cond(K)
    if not cond <= 1e12:
        raise DegenerateGeometryError("K: the camera matrix is singular")
    R = cv2.Rodrigues(rvec)[0]
    with np.errstate(all="ignore"):  # an overflow is rejected by scale_projection
        P = K @ np.column_stack([R, tvec])
    return scale_projection(P)


@quiet_numerics
def reprojection_error(
    P, points, uv, errors: str = "raise"
) -> np.ndarray | tuple[np.ndarray, np.ndarray]:
    """Euclidean reprojection error of each point, pixels.

    Parameters
    ----------
    P : array-like, shape (3, 4)
        Projection matrix (any scale).
    points : array-like, shape (N, 3), mm
    uv : array-like, shape (N, 2), pixels
        Measured pixels.
    errors : "raise" | "mask"
        With "mask", return ``(e, ok)``, failed points NaN.

    Returns
    -------
    ndarray, shape (N,), pixels
        ``|pi(P X_i) - uv_i|``. The RMS over points is ``sqrt(mean(e**2))``, the definition of
        OpenCV's calibration RMS.

    Raises
    ------
    DegenerateGeometryError
        Per point (``errors="raise"``): the point lies on the camera's principal plane (it has
        no image), or the error is not representable (coordinates too large).
    """
    check_choice(errors, "errors", ERRORS)
    P = check_projection(P, "P")
    points = check_points(points)
    uv = check_uv(uv)
    check_same_rows(points, uv, "points", "uv")
    x = homogeneous(points) @ P.T
    scale = np.linalg.norm(P[2]) * (1.0 + np.linalg.norm(points, axis=1))
    on_plane = ~(np.abs(x[:, 2]) > 1e-15 * scale)
    e = np.linalg.norm(x[:, :2] / x[:, 2:] - uv, axis=1)
    return finish(
        e, errors, [(on_plane, "reprojection_error: point on the camera's principal plane")]
    )
