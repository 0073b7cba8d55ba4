"""Predicted uncertainty of each measured point, and whether it tells the truth.

A user who calibrates once gets one estimate and, from most tools, an error bar. This module
computes the error bars each method gives (or that a user computes from one data set) and
compares them with the Monte-Carlo spread of the same estimator.

Predictions (covariances of measured points, mm^2, or of reprojected pixels, px^2)
---------------------------------------------------------------------------------
Noise model: independent N(0, sigma^2) noise in every measured pixel coordinate and, where a
coordinate is known, N(0, known_sigma^2) error in it; calibration points exact. ``sigma`` is the
noise a user assumes (a detector's accuracy); :func:`residual_sigma` estimates it from a
calibration's residuals instead.

- The Cramer-Rao bound as a method's prediction (:mod:`eyebench.bounds`, evaluated at the true
  geometry): :func:`crlb_triangulation`, :func:`crlb_located`.
- The covariance propagated to first order through each estimator's own Jacobian **at its
  estimate** (what a user computes from one data set, ``cov = G Sigma G^T``, G the derivative of
  the estimate with respect to the noisy inputs):

  - :func:`cov_triangulation_paper`: the paper's 4x3 linear least squares, eq. (3-2) (analytic:
    implicit differentiation of its normal equations);
  - :func:`cov_triangulation_gauss_newton`: the first-order covariance of a maximum-likelihood
    triangulation (Hartley-Sturm, :func:`eyebench.baselines.triangulate_optimal`),
    ``sigma^2 (J^T J)^-1`` with J at the estimate;
  - :func:`cov_per_point_numerical`: any estimator that treats points independently
    (cv2.triangulatePoints, the midpoint method, the printed back-projection), by central
    differences (step :data:`NUMERICAL_STEP_PX`); used only where no simple analytic Jacobian
    exists;
  - :func:`cov_backprojection`: the corrected back-projection of eqs. (2-3)..(2-8), the ray from
    the lens cut by the known plane (analytic, pixel noise and known-coordinate error);
  - :func:`cov_located`: location with one known coordinate through a projection matrix
    (section 3.2), with the calibration's covariance propagated in if given;
  - :func:`cov_dlt_paper`: the paper's DLT, eq. (3-1) (OLS with a34 = 1, analytic implicit
    differentiation), :func:`cov_dlt_gauss_newton` for the gold standard,
    :func:`cov_reprojection` to reprojected held-out pixels and
    :func:`cov_heldout_residual` to their residuals against measured pixels (the leave-one-out
    check of real data);
  - OpenCV's ``calibrateCameraExtended`` standard deviations of the intrinsics are returned by
    :func:`eyebench.baselines.calibrate_opencv` (``std_intrinsics``) and compared as they are.

Comparison with the Monte-Carlo spread
---------------------------------------
- :func:`compare_spread`: the square roots of the eigenvalues of the predicted covariance
  against those of the empirical second moment of the errors (about the truth, so that a bias
  counts against the error bar), paired by rank, and the angle between the major axes (as in
  mrcal's own uncertainty tests).
- :func:`nees` and :func:`coverage`: the normalised estimation error squared
  ``e^T C^-1 e`` of every trial against its own predicted covariance, and the fraction of trials
  inside the predicted ``level`` region (NEES below the chi-square quantile with the
  covariance's rank as degrees of freedom), with a percentile-bootstrap interval over trials.

This module is a domain module: it never imports :mod:`eyebench.study`.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from scipy import stats

from eyebench import bounds
from eyebench._checks import (
    _as_float_array,
    check_axis,
    check_matrix,
    check_points,
    check_same_rows,
    check_scalar,
    check_uv,
    check_values,
)
from eyebench._errors import DegenerateGeometryError
from eyebench.paper.eye_in_hand import PaperCamera, pixel_to_base_matrix

#: Central-difference step of :func:`cov_per_point_numerical`, px. The estimators are smooth on
#: a scale of many pixels, so the truncation error (~ step^2) is negligible, and the rounding
#: error (~ 1e-16 |X| / step ~ 1e-10 mm for |X| ~ 1 m) is far below any error bar studied.
NUMERICAL_STEP_PX = 1e-3
#: Relative size of an eigenvalue of a predicted covariance below which its direction counts as
#: known exactly (a known coordinate): it is left out of the NEES and of its degrees of freedom.
RANK_RTOL = 1e-10
#: Variance on the diagonal, relative to the largest, below which a coordinate counts as exact
#: before the equilibration of :func:`nees` (far below the range of honest variances: the DLT's
#: a31 has ~1e-12 of a14's; far above rounding of an exact zero, ~1e-32).
DIAG_RTOL = 1e-20
#: An error component along such an exact direction larger than this fraction of the largest
#: predicted standard deviation falls outside the predicted region (NEES = inf).
NULL_ATOL = 1e-6


def _nonneg(x, name: str) -> float:
    x = check_scalar(x, name)
    if x < 0:
        raise ValueError(f"{name}: expected a non-negative number, got {x}")
    return x


def _sym(C: np.ndarray) -> np.ndarray:
    return 0.5 * (C + np.swapaxes(C, -1, -2))


# --------------------------------------------------------------------------- predictions: CRLB


def crlb_triangulation(P1, P2, X, sigma: float) -> np.ndarray:
    """The Cramer-Rao bound of a triangulated point as its predicted covariance, (N, 3, 3), mm^2.

    :func:`eyebench.bounds.crlb_triangulation` at the true points ``X`` (N, 3), mm, with the
    exact projection matrices; ``sigma`` in px. Points whose rays are parallel are NaN.
    """
    cov, _ = bounds.crlb_triangulation(P1, P2, X, sigma, errors="mask")
    return cov


def crlb_located(
    P,
    X,
    axis: str,
    sigma: float,
    known_sigma: float = 0.0,
    points_cal=None,
    include_pixel_noise: bool = True,
) -> np.ndarray:
    """The Cramer-Rao bound of a point located with one known coordinate, (N, 3, 3), mm^2.

    With ``known_sigma = 0`` this is :func:`eyebench.bounds.crlb_backprojection` (exact camera)
    or, with ``points_cal``, :func:`eyebench.bounds.crlb_dlt_location` (camera calibrated by a
    DLT from those points with the same pixel noise). A known coordinate measured with error
    ``known_sigma`` adds its own information: the two pixels and the coordinate determine the
    point exactly, so the bound is the propagation ``M diag(sigma^2, sigma^2, known_sigma^2)
    M^T`` of :func:`cov_located` at the true geometry.

    Parameters
    ----------
    P : array-like, shape (3, 4)
        True projection matrix.
    X : array-like, shape (N, 3), mm
        True points.
    axis : "x" | "y" | "z"
    sigma : float, px
    known_sigma : float, mm
    points_cal : array-like, shape (M, 3), mm, or None
        Calibration points of a DLT whose bound :func:`eyebench.bounds.crlb_dlt` is propagated.
    include_pixel_noise : bool
        If False, the test pixels are exact (only calibration and known-coordinate error).
    """
    sigma = check_scalar(sigma, "sigma", positive=True)
    cov_a = None if points_cal is None else bounds.crlb_dlt(P, points_cal, sigma)
    return cov_located(
        P,
        None,
        axis,
        None,
        sigma if include_pixel_noise else 0.0,
        known_sigma,
        cov_dlt=cov_a,
        X=X,
    )


# ------------------------------------------------------------------ predictions: propagation


def cov_triangulation_paper(P1, P2, uv1, uv2, sigma: float, X=None) -> np.ndarray:
    """Covariance of the paper's two-view least squares, eq. (3-2), at its estimate.

    Each point solves ``min |A X - b|^2`` with the four rows ``g = P_c[r] - w P_c[2]`` (w its u
    or v in image c), ``A = g[:3]``, ``b = -g[3]``. Differentiating the normal equations
    ``sum_i A_i^T r_i = 0`` (``r_i = g_i . (X, 1)``) in ``w_i`` gives
    ``dX/dw_i = (A^T A)^-1 (P_c[2, :3] r_i + A_i^T (P_c[2] . (X, 1)))``, and the covariance
    ``sigma^2 G G^T`` with G (3, 4) those four columns. The weighting by ``P_c[2] . (X, 1)``
    (the depth times the scale of P) makes this estimator inefficient: its covariance exceeds
    the bound whenever the two depths differ.

    Parameters
    ----------
    P1, P2 : array-like, shape (3, 4)
        The projection matrices given to :func:`eyebench.paper.triangulate`, **at the same
        scale** (the least squares weights the two images by the scales of P1 and P2).
    uv1, uv2 : array-like, shape (N, 2), px
        The measured pixels.
    sigma : float, px
    X : array-like, shape (N, 3), mm, or None
        The estimate; None: computed by :func:`eyebench.paper.triangulate` (NaN where it fails).

    Returns
    -------
    ndarray, shape (N, 3, 3), mm^2
    """
    from eyebench.paper import triangulate

    P1 = check_matrix(P1, "P1", (3, 4))
    P2 = check_matrix(P2, "P2", (3, 4))
    uv1, uv2 = check_uv(uv1, "uv1"), check_uv(uv2, "uv2")
    check_same_rows(uv1, uv2, "uv1", "uv2")
    sigma = _nonneg(sigma, "sigma")
    if X is None:
        X, _ = triangulate(P1, P2, uv1, uv2, errors="mask")
    X = _as_float_array(X, "X")
    if X.shape != (uv1.shape[0], 3):
        raise ValueError(f"X: expected shape ({uv1.shape[0]}, 3), got {X.shape}")
    n = uv1.shape[0]
    Xh = np.concatenate([X, np.ones((n, 1))], axis=1)
    rows, H, s = [], [], []
    for P, uv in ((P1, uv1), (P2, uv2)):
        depth = Xh @ P[2]
        for r in (0, 1):
            rows.append(P[None, r, :] - uv[:, r : r + 1] * P[None, 2, :])  # (N, 4)
            H.append(P[2, :3])
            s.append(depth)
    g = np.stack(rows, axis=1)  # (N, 4 rows, 4)
    A = g[:, :, :3]
    resid = np.einsum("nrj,nj->nr", g, Xh)  # (N, 4)
    S = np.stack(s, axis=1)  # (N, 4)
    terms = np.asarray(H)[None, :, :] * resid[:, :, None] + A * S[:, :, None]  # (N, 4, 3)
    with np.errstate(all="ignore"):
        G = np.linalg.solve(np.einsum("nri,nrj->nij", A, A), np.swapaxes(terms, 1, 2))
    return _sym(sigma**2 * G @ np.swapaxes(G, 1, 2))


def cov_triangulation_gauss_newton(P1, P2, X, sigma: float) -> np.ndarray:
    """First-order covariance of a maximum-likelihood triangulation at its estimate, mm^2.

    For the estimate minimising the summed squared reprojection error (Hartley-Sturm), the
    covariance to first order is ``sigma^2 (J1^T J1 + J2^T J2)^-1`` with the Jacobians of the
    pixels at the estimate ``X`` (N, 3): the bound's formula evaluated where a user can
    evaluate it. Points with parallel rays are NaN.
    """
    cov, _ = bounds.crlb_triangulation(P1, P2, X, sigma, errors="mask")
    return cov


def jacobian_per_point_numerical(
    fn: Callable[..., np.ndarray], inputs: Sequence, step: float = NUMERICAL_STEP_PX
) -> np.ndarray:
    """Central-difference Jacobian of an estimator that treats points independently.

    Parameters
    ----------
    fn : callable
        ``fn(*inputs) -> (N, m)``; row i of the output may depend only on row i of every
        input (true of the per-point estimators: triangulation, back-projection), so that
        perturbing one column of all rows at once gives that column of every point's Jacobian.
        NaN rows stay NaN.
    inputs : sequence of array-like, each shape (N, d_j)
        The measured inputs at which to differentiate.
    step : float
        Central-difference step, in the inputs' units.

    Returns
    -------
    ndarray, shape (N, m, sum_j d_j)
    """
    arrays = [_as_float_array(a, f"inputs[{j}]") for j, a in enumerate(inputs)]
    if any(a.ndim != 2 or a.shape[0] != arrays[0].shape[0] for a in arrays):
        raise ValueError(
            f"inputs: expected arrays of shape (N, d) with one N, got {[a.shape for a in arrays]}"
        )
    step = check_scalar(step, "step", positive=True)
    cols = []
    for j, a in enumerate(arrays):
        for c in range(a.shape[1]):
            out = []
            for sign in (1.0, -1.0):
                moved = [b.copy() for b in arrays]
                moved[j][:, c] += sign * step
                out.append(np.asarray(fn(*moved), dtype=np.float64))
            cols.append((out[0] - out[1]) / (2.0 * step))
    return np.stack(cols, axis=-1)


def cov_per_point_numerical(
    fn: Callable[..., np.ndarray],
    inputs: Sequence,
    sigmas: Sequence[float],
    step: float = NUMERICAL_STEP_PX,
) -> np.ndarray:
    """Covariance of a per-point estimator by its central-difference Jacobian, (N, m, m).

    ``G diag(sigma_j^2 per column of input j) G^T`` with G from
    :func:`jacobian_per_point_numerical`; ``sigmas[j]`` is the noise of every column of
    ``inputs[j]`` (px for pixels, mm for a known coordinate).
    """
    if len(sigmas) != len(inputs):
        raise ValueError(f"sigmas: expected {len(inputs)} values, got {len(sigmas)}")
    G = jacobian_per_point_numerical(fn, inputs, step)
    var = np.concatenate(
        [
            np.full(np.shape(a)[1], _nonneg(s, f"sigmas[{j}]") ** 2)
            for j, (a, s) in enumerate(zip(inputs, sigmas, strict=True))
        ]
    )
    return _sym(np.einsum("nik,k,njk->nij", G, var, G))


def _free_axes(k: int) -> list[int]:
    return [c for c in range(3) if c != k]


def cov_backprojection(
    cam: PaperCamera,
    uv,
    axis: str,
    value,
    sigma: float,
    known_sigma: float = 0.0,
    psi_zero: bool = False,
) -> np.ndarray:
    """Covariance of the corrected back-projection, eqs. (2-3)..(2-8), at its estimate.

    The corrected variant cuts the ray ``X = lens + t d``, ``d = A (u, v, 1)`` (A the columns of
    ``mu T1 T2 T3 D`` less the lens, as in :func:`eyebench.paper.backproject`), with the plane
    ``X_k = value``: ``t = (value - lens_k) / d_k``. Its derivatives are
    ``dX/du = t (A[:, 0] - d A[k, 0] / d_k)`` (likewise v) and ``dX/dvalue = d / d_k``, so the
    covariance is ``sigma^2 (J_u J_u^T + J_v J_v^T) + known_sigma^2 J_z J_z^T``. The camera is
    the one the method uses (the robot's reported pose): its own error is not in this model.

    Parameters
    ----------
    cam : PaperCamera
        The camera given to :func:`eyebench.paper.backproject`.
    uv : array-like, shape (N, 2), px
        The measured pixels.
    axis : "x" | "y" | "z"
    value : float or array-like, shape (N,), mm
        The known coordinate as given to the method.
    sigma : float, px
    known_sigma : float, mm
    psi_zero : bool
        As in :func:`eyebench.paper.backproject` (eq. 2-1).

    Returns
    -------
    ndarray, shape (N, 3, 3), mm^2
        NaN for a ray parallel to the plane.
    """
    if not isinstance(cam, PaperCamera):
        raise ValueError(f"cam: expected a PaperCamera, got {type(cam).__name__}")
    uv = check_uv(uv)
    k = check_axis(axis)
    value = check_values(value, uv.shape[0])
    sigma, known_sigma = _nonneg(sigma, "sigma"), _nonneg(known_sigma, "known_sigma")
    M = pixel_to_base_matrix(cam, psi_zero)
    lens = cam.lens_array
    A = np.column_stack([M[:3, 0], M[:3, 2], cam.f * M[:3, 1] + M[:3, 3] - lens])
    d = uv @ A[:, :2].T + A[:, 2]  # (N, 3)
    with np.errstate(all="ignore"):  # a parallel ray: NaN, reported as such
        dk = d[:, k]
        t = (value - lens[k]) / dk
        Ju = t[:, None] * (A[None, :, 0] - d * (A[k, 0] / dk)[:, None])
        Jv = t[:, None] * (A[None, :, 1] - d * (A[k, 1] / dk)[:, None])
        Jz = d / dk[:, None]
    parallel = np.abs(dk) <= 1e-12 * np.linalg.norm(d, axis=1)
    cov = sigma**2 * (Ju[:, :, None] * Ju[:, None, :] + Jv[:, :, None] * Jv[:, None, :])
    cov = cov + known_sigma**2 * Jz[:, :, None] * Jz[:, None, :]
    cov[parallel] = np.nan
    return _sym(cov)


def cov_located(
    P,
    uv,
    axis: str,
    value,
    sigma: float,
    known_sigma: float = 0.0,
    cov_dlt=None,
    X=None,
) -> np.ndarray:
    """Covariance of a point located with one known coordinate through P, at the estimate.

    The located point solves ``pi(P, X) = uv`` with ``X_k = value`` (section 3.2, and the
    corrected eye-in-hand back-projection with ``P = projection_matrix(cam)``). To first order
    ``dX_free = J_X^-1 (d uv - J_k d value - J_a d a)`` and ``dX_k = d value``, with ``J_X``,
    ``J_k`` the pixel Jacobian's columns in the free and the known coordinates
    (:func:`eyebench.bounds.jacobian_point`) and ``J_a`` the Jacobian in the 11 DLT parameters
    (:func:`eyebench.bounds.jacobian_dlt`); pixel noise, known-coordinate error and calibration
    error are independent.

    Parameters
    ----------
    P : array-like, shape (3, 4)
        The projection matrix used (estimated, or true for a bound).
    uv : array-like, shape (N, 2), px, or None
        The measured pixels; None: ``X`` must be given.
    axis : "x" | "y" | "z"
    value : float or array-like, shape (N,), mm, or None
        The known coordinate; with ``uv`` it gives the estimate by
        :func:`eyebench.paper.locate_with_known`.
    sigma : float, px
        Noise of the measured pixels (0: exact pixels).
    known_sigma : float, mm
    cov_dlt : array-like, shape (11, 11), or None
        Covariance of the DLT parameters of P (a34 = 1, order of
        :func:`eyebench.bounds.jacobian_dlt`, in P's coordinates), e.g. :func:`cov_dlt_paper`.
    X : array-like, shape (N, 3), mm, or None
        The point at which to evaluate (the estimate); None: located from ``uv`` and ``value``.

    Returns
    -------
    ndarray, shape (N, 3, 3), mm^2 (in the units of P's coordinates)
        NaN for a ray parallel to the known plane.
    """
    from eyebench.paper import locate_with_known

    P = check_matrix(P, "P", (3, 4))
    k = check_axis(axis)
    sigma, known_sigma = _nonneg(sigma, "sigma"), _nonneg(known_sigma, "known_sigma")
    if X is None:
        if uv is None or value is None:
            raise ValueError("cov_located: give the estimate X, or uv and value to locate it")
        X, _ = locate_with_known(P, uv, axis, value, errors="mask")
    X = _as_float_array(X, "X")
    if X.ndim != 2 or X.shape[1] != 3:
        raise ValueError(f"X: expected shape (N, 3), got {X.shape}")
    n = X.shape[0]
    good = np.all(np.isfinite(X), axis=1)
    cov = np.full((n, 3, 3), np.nan)
    if not good.any():
        return cov
    Xg = X[good]
    free = _free_axes(k)
    J = bounds.jacobian_point(P, Xg)  # (n, 2, 3)
    JX, Jk = J[:, :, free], J[:, :, k]
    det = np.linalg.det(JX)
    parallel = ~(np.abs(det) > bounds.RCOND_TOL * np.linalg.norm(JX, axis=(1, 2)) ** 2)
    Ji = np.linalg.inv(np.where(parallel[:, None, None], np.eye(2), JX))
    m = Xg.shape[0]
    # the linear map from (du, dv, d value) to dX, (m, 3, 3)
    Mx = np.zeros((m, 3, 3))
    Mx[:, free, :2] = Ji
    Mx[:, free, 2] = -np.einsum("nij,nj->ni", Ji, Jk)
    Mx[:, k, 2] = 1.0
    cg = np.einsum("nik,k,njk->nij", Mx, np.array([sigma**2, sigma**2, known_sigma**2]), Mx)
    if cov_dlt is not None:
        Ca = check_matrix(cov_dlt, "cov_dlt", (11, 11))
        Ma = np.zeros((m, 3, 11))
        Ma[:, free] = -Ji @ bounds.jacobian_dlt(P, Xg)
        cg = cg + np.einsum("nik,kl,njl->nij", Ma, Ca, Ma)
    cg[parallel] = np.nan
    cov[good] = cg
    return _sym(cov)


def _dlt_rows(points: np.ndarray, uv: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Design matrix (2N, 11) and right-hand side (2N,) of eq. (3-1), rows u_1, v_1, u_2, ..."""
    n = points.shape[0]
    Xh = np.concatenate([points, np.ones((n, 1))], axis=1)
    A = np.zeros((n, 2, 11))
    A[:, 0, 0:4] = Xh
    A[:, 1, 4:8] = Xh
    A[:, :, 8:11] = -uv[:, :, None] * points[:, None, :]
    return A.reshape(2 * n, 11), uv.reshape(2 * n)


def _dlt_vector(P: np.ndarray) -> np.ndarray:
    """The 11 DLT parameters of P (rescaled to a34 = 1), order of bounds.jacobian_dlt."""
    if not abs(P[2, 3]) > 1e-12 * np.linalg.norm(P):
        raise DegenerateGeometryError(
            "P[2, 3] = 0: the world origin lies on the camera's principal plane, so the "
            "a34 = 1 parameters (and their covariance) do not exist"
        )
    return (P / P[2, 3]).reshape(12)[:11]


def dlt_jacobian_paper(points, uv, P) -> np.ndarray:
    """Derivative of the paper's DLT estimate (eq. 3-1) with respect to the pixels, (11, 2N).

    The estimate solves the normal equations ``sum_i A_i^T r_i = 0`` of the rows
    ``A_u = [X, 1, 0, 0, 0, 0, -u X]``, ``r_u = A_u . a - u`` (likewise v). A pixel u_i enters
    its row only: ``dA_u/du = [0, ..., 0, -X]`` and ``dr_u/du = -(1 + a3 . X) = -w_i``, so
    ``da/du_i = (A^T A)^-1 (w_i A_u^T + r_u (0, ..., 0, X))``. Column ``2 i`` is u_i, ``2 i + 1``
    is v_i.

    Parameters
    ----------
    points : array-like, shape (N, 3)
        Calibration points (the coordinates the DLT was run in).
    uv : array-like, shape (N, 2), px
        Their measured pixels.
    P : array-like, shape (3, 4)
        The estimate (any scale; rescaled to a34 = 1).
    """
    points = check_points(points, min_rows=bounds.MIN_DLT_POINTS)
    uv = check_uv(uv)
    check_same_rows(points, uv, "points", "uv")
    a = _dlt_vector(check_matrix(P, "P", (3, 4)))
    A, b = _dlt_rows(points, uv)
    r = A @ a - b
    w = np.repeat(1.0 + points @ a[8:11], 2)
    terms = A * w[:, None]
    terms[:, 8:11] += r[:, None] * np.repeat(points, 2, axis=0)
    return np.linalg.solve(A.T @ A, terms.T)


def cov_dlt_paper(points, uv, sigma: float, P=None) -> np.ndarray:
    """Covariance of the paper's DLT parameters (eq. 3-1, a34 = 1) at its estimate, (11, 11).

    ``sigma^2 G G^T`` with G from :func:`dlt_jacobian_paper`. The paper's OLS weights each
    point's two equations by its depth ``w_i = 1 + a3 . X_i`` and by nothing else, so this
    sandwich covariance exceeds the bound :func:`eyebench.bounds.crlb_dlt` (the gold standard's).

    Parameters
    ----------
    points : array-like, shape (N, 3)
    uv : array-like, shape (N, 2), px
    sigma : float, px
    P : array-like, shape (3, 4), or None
        The estimate; None: :func:`eyebench.paper.dlt_calibrate` of the data.

    Raises
    ------
    DegenerateGeometryError
        As :func:`eyebench.paper.dlt_calibrate`, or a34 = 0.
    """
    from eyebench.paper import dlt_calibrate

    sigma = _nonneg(sigma, "sigma")
    if P is None:
        P = dlt_calibrate(points, uv)
    G = dlt_jacobian_paper(points, uv, P)
    return _sym(sigma**2 * G @ G.T)


def cov_dlt_gauss_newton(P, points, sigma: float) -> np.ndarray:
    """First-order covariance of the gold-standard DLT at its estimate, (11, 11).

    The gold standard minimises the reprojection error, so its covariance to first order is
    ``sigma^2 (J^T J)^-1`` with J the pixels' Jacobian in the 11 parameters (a34 = 1) at the
    estimate ``P``: :func:`eyebench.bounds.crlb_dlt` evaluated at the estimate.
    """
    return bounds.crlb_dlt(P, points, sigma)


def cov_reprojection(P, cov_dlt, points_test) -> np.ndarray:
    """Covariance of reprojected held-out pixels ``pi(P_hat, X_j)``, (M, 2, 2), px^2.

    ``G_j C_a G_j^T`` with ``G_j`` :func:`eyebench.bounds.jacobian_dlt` at the estimate P and
    ``C_a`` the covariance of its 11 parameters.
    """
    C = check_matrix(cov_dlt, "cov_dlt", (11, 11))
    G = bounds.jacobian_dlt(P, points_test)
    return _sym(np.einsum("nki,ij,nlj->nkl", G, C, G))


def cov_heldout_residual(P, cov_dlt, points_test, sigma: float) -> np.ndarray:
    """Covariance of a held-out point's residual ``pi(P_hat, X_j) - uv_j``, (M, 2, 2), px^2.

    The reprojection's covariance (:func:`cov_reprojection`) plus the held-out pixel's own
    noise ``sigma^2 I`` (independent of the calibration that did not use it): what a
    leave-one-out check on real data compares its residuals with.
    """
    sigma = _nonneg(sigma, "sigma")
    return cov_reprojection(P, cov_dlt, points_test) + sigma**2 * np.eye(2)


def residual_sigma(P, points, uv, n_params: int = 11) -> float:
    """The pixel noise estimated from a calibration's residuals, px.

    ``sqrt(sum |pi(P X_i) - uv_i|^2 / (2 N - n_params))``, the estimate OpenCV's
    ``calibrateCameraExtended`` uses for its standard deviations.
    """
    points = check_points(points)
    uv = check_uv(uv)
    check_same_rows(points, uv, "points", "uv")
    dof = 2 * points.shape[0] - int(n_params)
    if dof <= 0:
        raise DegenerateGeometryError(
            f"residual_sigma: {points.shape[0]} points leave no residual degrees of freedom "
            f"for {n_params} parameters"
        )
    P = check_matrix(P, "P", (3, 4))
    x = np.concatenate([points, np.ones((points.shape[0], 1))], axis=1) @ P.T
    r = x[:, :2] / x[:, 2:] - uv
    return float(np.sqrt(np.sum(r**2) / dof))


# ------------------------------------------------------------------------------- comparison


def _check_errors_cov(errors, cov) -> tuple[np.ndarray, np.ndarray]:
    e = _as_float_array(errors, "errors")
    C = _as_float_array(cov, "cov")
    if e.ndim < 1 or C.shape[-2:] != (e.shape[-1], e.shape[-1]):
        raise ValueError(
            f"errors and cov: expected errors (..., k) and cov (..., k, k), got {e.shape} and "
            f"{C.shape}"
        )
    try:
        np.broadcast_shapes(e.shape[:-1], C.shape[:-2])
    except ValueError as exc:
        raise ValueError(
            f"errors and cov: leading shapes {e.shape[:-1]} and {C.shape[:-2]} do not broadcast"
        ) from exc
    return e, C


def nees(errors, cov) -> tuple[np.ndarray, np.ndarray]:
    """Normalised estimation error squared ``e^T C^+ e`` and the degrees of freedom.

    Directions whose predicted variance is below ``RANK_RTOL`` times the largest (a coordinate
    the prediction takes as exact) are left out of both; an error along such a direction larger
    than ``NULL_ATOL`` times the largest predicted standard deviation lies outside every
    predicted region, and its NEES is inf. Non-finite errors or covariances give NaN.

    Parameters
    ----------
    errors : array-like, shape (..., k)
        Estimate minus truth.
    cov : array-like, shape (..., k, k)
        Predicted covariances (broadcast against ``errors``).

    Returns
    -------
    nees : ndarray, shape (...)
    dof : ndarray of int, shape (...)
        The rank of each predicted covariance (0 where it is not finite).
    """
    e, C = _check_errors_cov(errors, cov)
    shape = np.broadcast_shapes(e.shape[:-1], C.shape[:-2])
    k = e.shape[-1]
    e = np.broadcast_to(e, (*shape, k))
    C = np.broadcast_to(C, (*shape, k, k))
    finite_cov = np.all(np.isfinite(C), axis=(-2, -1))
    valid = np.all(np.isfinite(e), axis=-1) & finite_cov
    C = np.where(finite_cov[..., None, None], _sym(C), np.eye(k))
    # equilibrated (unit diagonal where the variance is not 0): the NEES does not change, and
    # parameters of different units (the DLT's px and 1/mm) keep their digits in the eigh
    diag = np.diagonal(C, axis1=-2, axis2=-1)
    top = np.max(np.abs(diag), axis=-1, keepdims=True)
    scale = np.where(
        diag > DIAG_RTOL * top, np.sqrt(np.abs(diag)), np.sqrt(np.where(top > 0, top, 1.0))
    )
    C = C / (scale[..., :, None] * scale[..., None, :])
    e = e / scale
    w, V = np.linalg.eigh(C)
    wmax = np.maximum(w[..., -1:], 0.0)
    kept = w > RANK_RTOL * wmax
    proj = np.einsum("...ji,...j->...i", V, np.where(valid[..., None], e, 0.0))
    with np.errstate(divide="ignore", invalid="ignore"):
        value = np.sum(np.where(kept, proj**2 / np.where(kept, w, 1.0), 0.0), axis=-1)
    null = np.sqrt(np.sum(np.where(kept, 0.0, proj**2), axis=-1))
    outside = null > NULL_ATOL * np.sqrt(wmax[..., 0])
    value = np.where(outside, np.inf, value)
    value = np.where(valid & (wmax[..., 0] > 0), value, np.nan)
    return value, np.where(finite_cov, np.sum(kept, axis=-1), 0)


@dataclass(frozen=True)
class Coverage:
    """Fraction of trials inside the predicted region, with its bootstrap interval.

    Attributes
    ----------
    coverage : float
        Fraction of the (finite-NEES) cases whose NEES is at most the chi-square quantile.
    lo, hi : float
        Percentile-bootstrap interval (trials resampled with their points), level ``ci``.
    level : float
        The predicted region's probability (0.95: the 95 % region).
    n : int
        Cases counted (trials times points with a defined NEES).
    n_trials : int
        Trials with at least one counted case.
    mean_nees_over_dof : float
        Mean of NEES / dof (1 for a correct prediction; inf counts as excluded here).
    """

    coverage: float
    lo: float
    hi: float
    level: float
    n: int
    n_trials: int
    mean_nees_over_dof: float


def inside(nees_values, dof, level: float = 0.95) -> np.ndarray:
    """Whether each NEES lies inside the predicted ``level`` region: ``NEES <= chi2(dof)``.

    NaN (undefined) NEES give False; use :func:`coverage` to leave them out of a fraction.
    """
    level = check_scalar(level, "level")
    if not 0.0 < level < 1.0:
        raise ValueError(f"level: expected a probability in (0, 1), got {level}")
    v = _as_float_array(nees_values, "nees")
    d = np.broadcast_to(np.asarray(dof), v.shape)
    q = stats.chi2.ppf(level, np.maximum(d, 1))
    return np.isfinite(v) & (v <= q) & (d > 0)


def coverage(
    nees_values,
    dof,
    rng: np.random.Generator,
    level: float = 0.95,
    n_boot: int = 1000,
    ci: float = 0.95,
) -> Coverage:
    """Coverage of a predicted ``level`` region over trials, with a bootstrap interval.

    Parameters
    ----------
    nees_values : array-like, shape (T,) or (T, N)
        NEES per trial (and per point of the trial); NaN where undefined (a failed estimate),
        left out; inf (outside every region) counts as outside.
    dof : int or array-like, shape of ``nees_values``
        Degrees of freedom (the predicted covariance's rank).
    rng : numpy.random.Generator
        Generator of the bootstrap resamples.
    level : float
        Probability of the predicted region (0.95).
    n_boot : int
        Bootstrap resamples of the trials (the points of a trial share its calibration, so
        trials, not points, are resampled).
    ci : float
        Level of the interval.

    Returns
    -------
    Coverage
        NaN fields when no case is defined.
    """
    if not isinstance(rng, np.random.Generator):
        raise ValueError(f"rng: expected a numpy.random.Generator, got {type(rng).__name__}")
    v = _as_float_array(nees_values, "nees")
    if v.ndim == 1:
        v = v[:, None]
    if v.ndim != 2:
        raise ValueError(f"nees: expected shape (T,) or (T, N), got {v.shape}")
    d = np.broadcast_to(np.asarray(dof).reshape(np.shape(dof) or ()), np.shape(nees_values))
    d = d.reshape(v.shape)
    if not 0.0 < ci < 1.0:
        raise ValueError(f"ci: expected a probability in (0, 1), got {ci}")
    defined = ~np.isnan(v) & (d > 0)
    hit = inside(v, d, level) & defined
    count, hits = defined.sum(axis=1), hit.sum(axis=1)
    keep = count > 0
    count, hits = count[keep], hits[keep]
    n = int(count.sum())
    if n == 0:
        return Coverage(np.nan, np.nan, np.nan, level, 0, 0, np.nan)
    finite = defined & np.isfinite(v)
    with np.errstate(invalid="ignore"):
        ratio = float(np.mean(v[finite] / d[finite])) if finite.any() else np.nan
    cov = float(hits.sum() / n)
    lo = hi = np.nan
    if int(n_boot) > 0:
        t = count.size
        idx = rng.integers(0, t, size=(int(n_boot), t))
        boot = hits[idx].sum(axis=1) / count[idx].sum(axis=1)
        lo, hi = (float(q) for q in np.quantile(boot, [(1 - ci) / 2, (1 + ci) / 2]))
    return Coverage(cov, lo, hi, float(level), n, int(count.size), ratio)


@dataclass(frozen=True)
class SpreadComparison:
    """Predicted against empirical spread of one point (or parameter vector).

    Attributes
    ----------
    predicted, empirical : ndarray, shape (k,)
        Square roots of the eigenvalues, largest first (units of the errors).
    ratio : ndarray, shape (k,)
        ``empirical / predicted`` (NaN where the prediction is 0).
    major_axis_deg : float
        Angle between the predicted and empirical major axes, degrees in [0, 90].
    anisotropy : float
        Predicted largest over second-largest sqrt-eigenvalue; the major axis is defined (and
        its angle meaningful) only when this is clearly above 1.
    n : int
        Trials in the empirical moment.
    """

    predicted: np.ndarray
    empirical: np.ndarray
    ratio: np.ndarray
    major_axis_deg: float
    anisotropy: float
    n: int


def compare_spread(errors, predicted, center: str = "truth") -> SpreadComparison:
    """Predicted covariance against the Monte-Carlo spread of the errors of one point.

    Parameters
    ----------
    errors : array-like, shape (T, k)
        Estimate minus truth over T trials; rows with NaN are left out.
    predicted : array-like, shape (k, k)
        The predicted covariance (e.g. the mean over trials of each trial's prediction).
    center : "truth" | "mean"
        ``"truth"``: the empirical second moment ``mean(e e^T)`` (a bias counts against the
        error bar); ``"mean"``: the sample covariance (spread about the mean estimate).

    Returns
    -------
    SpreadComparison
    """
    e = _as_float_array(errors, "errors")
    C = _as_float_array(predicted, "predicted")
    if e.ndim != 2 or C.shape != (e.shape[1], e.shape[1]):
        raise ValueError(
            f"errors and predicted: expected (T, k) and (k, k), got {e.shape} and {C.shape}"
        )
    if center not in ("truth", "mean"):
        raise ValueError(f"center: expected 'truth' or 'mean', got {center!r}")
    e = e[np.all(np.isfinite(e), axis=1)]
    k = C.shape[0]
    if e.shape[0] < 2 or not np.all(np.isfinite(C)):
        nan = np.full(k, np.nan)
        return SpreadComparison(nan, nan, nan, np.nan, np.nan, int(e.shape[0]))
    if center == "mean":
        e = e - e.mean(axis=0)
    E = e.T @ e / (e.shape[0] - (1 if center == "mean" else 0))
    wp, Vp = np.linalg.eigh(_sym(C))
    we, Ve = np.linalg.eigh(_sym(E))
    sp = np.sqrt(np.maximum(wp[::-1], 0.0))
    se = np.sqrt(np.maximum(we[::-1], 0.0))
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(sp > 0, se / np.where(sp > 0, sp, 1.0), np.nan)
        aniso = float(sp[0] / sp[1]) if k > 1 and sp[1] > 0 else np.inf
    cosang = min(abs(float(Vp[:, -1] @ Ve[:, -1])), 1.0)
    return SpreadComparison(
        sp, se, ratio, float(np.degrees(np.arccos(cosang))), aniso, int(e.shape[0])
    )
