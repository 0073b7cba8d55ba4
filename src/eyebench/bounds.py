"""Cramer-Rao lower bounds of the study's estimation problems under Gaussian pixel noise.

Measurement model: every measured pixel is its true projection ``pi(P X)`` plus independent
N(0, sigma^2) noise in u and in v; 3D calibration points and known coordinates are exact. The
Fisher information of the unknowns theta is ``J^T J / sigma^2`` with ``J`` the Jacobian of all
measured pixels with respect to theta (analytic, :func:`jacobian_point` and
:func:`jacobian_dlt`), and the bound on the covariance of any unbiased estimator is its inverse.
Bounds on functions of theta (reprojected pixels, located points) are propagated to first order
(the CRLB of a function g is ``G CRLB G^T``, G the Jacobian of g).

- :func:`crlb_triangulation`: a point from two calibrated views (4 pixels, 3 unknowns).
- :func:`crlb_backprojection`: a point with one known coordinate from one calibrated view
  (2 pixels, 2 unknowns), eye-in-hand or fixed camera.
- :func:`crlb_dlt`: the 11 DLT parameters, a34 = 1 parametrisation, row-major order
  ``(a11, a12, a13, a14, a21, a22, a23, a24, a31, a32, a33)``.
- :func:`crlb_dlt_reprojection`, :func:`crlb_dlt_location`: the calibration bound propagated to
  held-out pixels and to points located with the calibrated camera.
- :func:`efficiency`: RMSE over the bound.

Units: sigma in pixels; point covariances in mm^2; DLT parameter covariances in the units of the
a_ij (px/mm, px, 1/mm).
"""

from __future__ import annotations

import numpy as np

from eyebench._checks import (
    _as_float_array,
    check_axis,
    check_choice,
    check_finite,
    check_points,
    check_scalar,
)
from eyebench._errors import DegenerateGeometryError
from eyebench._failures import ERRORS
from eyebench.baselines._common import check_projection
from eyebench.paper.fixed import MIN_DLT_POINTS

# reciprocal condition number of a Fisher matrix below which the unknowns are not determined
RCOND_TOL = 1e-12


def _homogeneous(points: np.ndarray) -> np.ndarray:
    return np.concatenate([points, np.ones((points.shape[0], 1))], axis=1)


def _project(P: np.ndarray, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    with np.errstate(all="ignore"):  # overflow is checked below
        x = _homogeneous(points) @ P.T
        w = x[:, 2]
        scale = np.linalg.norm(P) * (1.0 + np.linalg.norm(points, axis=1))
        uv = x[:, :2] / w[:, None]
    if not np.all(np.isfinite(x)) or not np.all(np.isfinite(scale)):
        raise DegenerateGeometryError(
            "points: coordinates too large to project in float64 (result not finite)"
        )
    if not np.all(np.abs(w) > 1e-12 * scale):
        raise DegenerateGeometryError("a point lies on the camera's principal plane (w = 0)")
    return uv, w


def _scaled_bound(C: np.ndarray, sigma: float, what: str) -> np.ndarray:
    """``sigma^2 C`` for C the inverse of ``J^T J``; refuses a bound float64 cannot hold."""
    with np.errstate(all="ignore"):
        out = C * np.float64(sigma) ** 2
    if not np.all(np.isfinite(out[np.all(np.isfinite(C), axis=(-2, -1))])):
        raise DegenerateGeometryError(
            f"{what}: the bound is not representable in float64 (sigma = {sigma:g} px is too "
            "large or too small for this geometry)"
        )
    return out


def jacobian_point(P, points) -> np.ndarray:
    """Jacobian of the pixels ``pi(P X)`` with respect to the base point X.

    ``d(u, v)/dX = (P[:2, :3] - (u, v)^T P[2, :3]) / w`` with ``w = P[2] . (X, 1)``.

    Parameters
    ----------
    P : array-like, shape (3, 4)
    points : array-like, shape (N, 3), mm

    Returns
    -------
    ndarray, shape (N, 2, 3), px/mm
    """
    P = check_projection(P, "P")
    points = check_points(points)
    uv, w = _project(P, points)
    return (P[None, :2, :3] - uv[:, :, None] * P[None, 2:3, :3]) / w[:, None, None]


def _dlt_scaled(P: np.ndarray) -> np.ndarray:
    if not abs(P[2, 3]) > 1e-12 * np.linalg.norm(P):
        raise DegenerateGeometryError(
            "P[2, 3] = 0: the base origin lies on the camera's principal plane, so the "
            "a34 = 1 parametrisation of the DLT does not exist"
        )
    return P / P[2, 3]


def jacobian_dlt(P, points) -> np.ndarray:
    """Jacobian of the pixels with respect to the 11 DLT parameters (a34 = 1).

    Parameters
    ----------
    P : array-like, shape (3, 4)
        Any scale; it is rescaled to ``P[2, 3] = 1``.
    points : array-like, shape (N, 3), mm

    Returns
    -------
    ndarray, shape (N, 2, 11)
        Columns in the order ``(a11, a12, a13, a14, a21, a22, a23, a24, a31, a32, a33)``.
    """
    P = _dlt_scaled(check_projection(P, "P"))
    points = check_points(points)
    uv, w = _project(P, points)
    Xh = _homogeneous(points) / w[:, None]
    J = np.zeros((points.shape[0], 2, 11))
    J[:, 0, 0:4] = Xh
    J[:, 1, 4:8] = Xh
    J[:, :, 8:11] = -uv[:, :, None] * Xh[:, None, :3]
    return J


def _inverse_fisher(F: np.ndarray, errors: str, what: str):
    """Batched inverse of Fisher matrices (..., k, k); singular ones fail.

    The matrix is equilibrated (unit diagonal) before the singularity test and the inversion:
    the unknowns have different units (the DLT's a14 in px, a31 in 1/mm), so the raw condition
    number measures the choice of units and the distance of the points from the origin, not
    whether the unknowns are determined.
    """
    eye = np.eye(F.shape[-1])
    with np.errstate(all="ignore"):  # tiny or huge information: checked below
        diag = np.diagonal(F, axis1=-2, axis2=-1)
        d = np.where(diag > 0, 1.0 / np.sqrt(np.where(diag > 0, diag, 1.0)), 0.0)
        Fe = F * d[..., :, None] * d[..., None, :]
        ok = np.all(diag > 0, axis=-1) & np.all(np.isfinite(Fe), axis=(-2, -1))
        s = np.linalg.svd(np.where(ok[..., None, None], Fe, eye), compute_uv=False)
        ok &= s[..., -1] > RCOND_TOL * s[..., 0]
        C = (
            np.linalg.inv(np.where(ok[..., None, None], Fe, eye))
            * d[..., :, None]
            * d[..., None, :]
        )
        C = 0.5 * (C + np.swapaxes(C, -1, -2))
    ok &= np.all(np.isfinite(C), axis=(-2, -1))
    if errors == "raise":
        if not np.all(ok):
            idx = np.flatnonzero(~ok)
            raise DegenerateGeometryError(
                f"{what}: the Fisher information is singular, the unknowns are not determined "
                f"({idx.size} of {ok.size}, first at index {idx[0]})"
            )
        return C
    C = np.where(ok[..., None, None], C, np.nan)
    return C, ok


def crlb_triangulation(
    P1, P2, X, sigma: float, errors: str = "raise"
) -> np.ndarray | tuple[np.ndarray, np.ndarray]:
    """CRLB of a point triangulated from two calibrated views.

    Parameters
    ----------
    P1, P2 : array-like, shape (3, 4)
        Exact projection matrices.
    X : array-like, shape (N, 3), mm
        True points.
    sigma : float, pixels
        Standard deviation of the noise in each pixel coordinate, both images.
    errors : "raise" | "mask"
        With "mask", return ``(cov, ok)``; points whose rays are parallel are NaN.

    Returns
    -------
    ndarray, shape (N, 3, 3), mm^2
        ``sigma^2 (J1^T J1 + J2^T J2)^-1``.
    """
    check_choice(errors, "errors", ERRORS)
    sigma = check_scalar(sigma, "sigma", positive=True)
    J1, J2 = jacobian_point(P1, X), jacobian_point(P2, X)
    # the information without sigma^2, which only scales the bound (and could overflow)
    F = np.einsum("nki,nkj->nij", J1, J1) + np.einsum("nki,nkj->nij", J2, J2)
    res = _inverse_fisher(F, errors, "crlb_triangulation")
    if errors == "raise":
        return _scaled_bound(res, sigma, "crlb_triangulation")
    return _scaled_bound(res[0], sigma, "crlb_triangulation"), res[1]


def _unknown_axes(k: int) -> list[int]:
    return [c for c in range(3) if c != k]


def _embed(C2: np.ndarray, k: int) -> np.ndarray:
    """(N, 2, 2) covariance of the unknown coordinates -> (N, 3, 3) with zero row/col k."""
    idx = _unknown_axes(k)
    C = np.zeros((*C2.shape[:-2], 3, 3))
    for a, ia in enumerate(idx):
        for b, ib in enumerate(idx):
            C[..., ia, ib] = C2[..., a, b]
    C[np.isnan(C2).any(axis=(-2, -1))] = np.nan
    return C


def crlb_backprojection(
    P, X, axis: str, sigma: float, errors: str = "raise"
) -> np.ndarray | tuple[np.ndarray, np.ndarray]:
    """CRLB of a point located from one image with one known base coordinate.

    Two measured pixels, two unknowns: the bound is ``sigma^2 (J^T J)^-1 = sigma^2 J^-1 J^-T``
    with J the 2x2 Jacobian of the pixels with respect to the unknown coordinates. This holds
    for the eye-in-hand camera (P from :func:`eyebench.paper.projection_matrix`) and the fixed
    camera alike.

    Parameters
    ----------
    P : array-like, shape (3, 4)
        Exact projection matrix.
    X : array-like, shape (N, 3), mm
        True points.
    axis : "x" | "y" | "z"
        The known (exact) coordinate; its row and column of the result are zero.
    sigma : float, pixels
    errors : "raise" | "mask"
        With "mask", return ``(cov, ok)``; points whose ray is parallel to the plane are NaN.

    Returns
    -------
    ndarray, shape (N, 3, 3), mm^2
    """
    check_choice(errors, "errors", ERRORS)
    sigma = check_scalar(sigma, "sigma", positive=True)
    k = check_axis(axis)
    J = jacobian_point(P, X)[:, :, _unknown_axes(k)]
    res = _inverse_fisher(np.einsum("nki,nkj->nij", J, J), errors, "crlb_backprojection")
    if errors == "raise":
        return _embed(_scaled_bound(res, sigma, "crlb_backprojection"), k)
    return _embed(_scaled_bound(res[0], sigma, "crlb_backprojection"), k), res[1]


def crlb_dlt(P, points, sigma: float) -> np.ndarray:
    """CRLB of the 11 DLT parameters (a34 = 1) calibrated from exact points and noisy pixels.

    Parameters
    ----------
    P : array-like, shape (3, 4)
        True projection matrix (any scale; rescaled to a34 = 1).
    points : array-like, shape (N, 3), mm
        Calibration points, N >= 6, not coplanar.
    sigma : float, pixels

    Returns
    -------
    ndarray, shape (11, 11)
        ``sigma^2 (J^T J)^-1``, parameter order as :func:`jacobian_dlt`.

    Raises
    ------
    DegenerateGeometryError
        Singular Fisher information (e.g. coplanar points) or a34 = 0.
    """
    sigma = check_scalar(sigma, "sigma", positive=True)
    points = check_points(points, "points")
    if points.shape[0] < MIN_DLT_POINTS:
        raise DegenerateGeometryError(
            f"crlb_dlt: the 11 DLT parameters need at least {MIN_DLT_POINTS} calibration points, "
            f"got {points.shape[0]}"
        )
    J = jacobian_dlt(P, points).reshape(-1, 11)
    return _scaled_bound(_inverse_fisher(J.T @ J, "raise", "crlb_dlt"), sigma, "crlb_dlt")


def crlb_dlt_reprojection(
    P, points_cal, points_test, sigma: float, include_test_noise: bool = False
) -> float:
    """Lower bound on the RMS reprojection error of held-out points after a DLT calibration.

    The reprojected pixels ``pi(P_hat X_j)`` of the test points have the bound
    ``C_j = G_j CRLB_dlt G_j^T`` (G_j = :func:`jacobian_dlt` at X_j), so the expected squared
    error against the true pixels is at least ``trace C_j``; the RMS over test points is
    ``sqrt(mean_j trace C_j)``. With ``include_test_noise`` the error is taken against noisy
    measurements of the test points instead, which adds ``2 sigma^2`` per point.

    Parameters
    ----------
    P : array-like, shape (3, 4)
        True projection matrix.
    points_cal : array-like, shape (N, 3), mm
        Calibration points.
    points_test : array-like, shape (M, 3), mm
        Held-out points.
    sigma : float, pixels
    include_test_noise : bool

    Returns
    -------
    float, pixels
    """
    sigma = check_scalar(sigma, "sigma", positive=True)
    # the bound is linear in sigma: computed at 1 px and scaled, so that no tiny or huge
    # sigma^2 loses the arithmetic to underflow or overflow
    C = crlb_dlt(P, points_cal, 1.0)
    points_test = check_points(points_test, "points_test", min_rows=1)
    G = jacobian_dlt(P, points_test)
    tr = np.maximum(np.einsum("nki,ij,nkj->n", G, C, G), 0.0)  # >= 0 up to rounding
    if include_test_noise:
        tr = tr + 2.0
    out = sigma * float(np.sqrt(tr.mean()))
    if not np.isfinite(out):
        raise DegenerateGeometryError(
            f"crlb_dlt_reprojection: the bound is not representable in float64 (sigma = {sigma:g})"
        )
    return out


def crlb_dlt_location(
    P, points_cal, points_test, axis: str, sigma: float, include_pixel_noise: bool = True
) -> np.ndarray:
    """CRLB of points located with one known coordinate by a DLT-calibrated fixed camera.

    The located point solves ``pi(a, X) = uv`` with ``X[axis]`` known; to first order
    ``dX = J_X^-1 (d uv - J_a d a)`` (J_X the 2x2 Jacobian in the unknown coordinates, J_a
    :func:`jacobian_dlt`). With calibration error (bound :func:`crlb_dlt`) and the test pixel's
    own noise independent, the bound is ``J_X^-1 (sigma^2 I + J_a CRLB_dlt J_a^T) J_X^-T``.

    Parameters
    ----------
    P : array-like, shape (3, 4)
        True projection matrix.
    points_cal : array-like, shape (N, 3), mm
        Calibration points.
    points_test : array-like, shape (M, 3), mm
        True points to be located.
    axis : "x" | "y" | "z"
        The known (exact) coordinate; its row and column are zero.
    sigma : float, pixels
        Pixel noise of the calibration and of the test images.
    include_pixel_noise : bool
        If False, only the calibration error is propagated (the test pixels exact).

    Returns
    -------
    ndarray, shape (M, 3, 3), mm^2
    """
    k = check_axis(axis)
    sigma = check_scalar(sigma, "sigma", positive=True)
    C = crlb_dlt(P, points_cal, 1.0)  # at 1 px, scaled by sigma^2 at the end
    Ja = jacobian_dlt(P, points_test)
    JX = jacobian_point(P, points_test)[:, :, _unknown_axes(k)]
    S = np.einsum("nki,ij,nlj->nkl", Ja, C, Ja)
    if include_pixel_noise:
        S = S + np.eye(2)
    det = np.linalg.det(JX)
    if not np.all(np.abs(det) > RCOND_TOL * np.linalg.norm(JX, axis=(1, 2)) ** 2):
        raise DegenerateGeometryError(
            "crlb_dlt_location: a test point's ray is parallel to the known plane"
        )
    Ji = np.linalg.inv(JX)
    cov = _scaled_bound(np.einsum("nik,nkl,njl->nij", Ji, S, Ji), sigma, "crlb_dlt_location")
    return _embed(cov, k)


def efficiency(rmse, crlb_cov) -> np.ndarray | float:
    """RMSE over the bound: ``rmse / sqrt(trace CRLB)``; 1 for an efficient estimator.

    Parameters
    ----------
    rmse : float or array-like, shape (N,)
        Root-mean-square error (over trials) of an estimate, in the units of sqrt(cov).
    crlb_cov : array-like, shape (k, k) or (N, k, k)
        The bound(s).

    Returns
    -------
    float or ndarray, shape (N,)
        With per-point ``rmse`` (N,) and bounds (N, k, k): per-point ratios. With a scalar
        ``rmse`` and (N, k, k) bounds, the scalar is taken as the RMSE pooled over points and
        trials, ``sqrt(mean over points and trials of |error|^2)``, whose bound is
        ``sqrt(mean_i trace C_i)``: the traces are averaged over points before the square root.
    """
    C = check_finite(_as_float_array(crlb_cov, "crlb_cov"), "crlb_cov")
    if C.ndim not in (2, 3) or C.shape[-1] != C.shape[-2] or C.size == 0:
        raise ValueError(f"crlb_cov: expected shape (k, k) or (N, k, k), N, k >= 1, got {C.shape}")
    with np.errstate(all="ignore"):  # an overflowing trace is rejected below
        tr = np.trace(C, axis1=-2, axis2=-1)
    if not np.all((tr > 0) & np.isfinite(tr)):
        raise ValueError("crlb_cov: a bound has a non-positive or infinite trace")
    r = check_finite(_as_float_array(rmse, "rmse"), "rmse")
    if np.any(r < 0):
        raise ValueError("rmse: expected non-negative values")
    if r.ndim != 0 and (C.ndim != 3 or r.shape != tr.shape):
        raise ValueError(
            f"rmse and crlb_cov: per-point rmse of shape {r.shape} needs bounds of shape "
            f"({r.shape[0] if r.ndim == 1 else 'N'}, k, k), got {C.shape}"
        )
    with np.errstate(all="ignore"):  # checked below
        out = r / np.sqrt(np.mean(tr)) if r.ndim == 0 else r / np.sqrt(tr)
    if not np.all(np.isfinite(out)):
        raise ValueError("rmse and crlb_cov: the ratio is not representable in float64")
    return float(out) if r.ndim == 0 else out
