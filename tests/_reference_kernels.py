"""Reference kernels: the first, direct implementations of the paper's kernels.

eyebench.paper now uses faster kernels (docs/performance.md); these straightforward versions
(a QR of the whole 2N x 11 system, the 4x3 system per point through einsum, the ray cut on (N, 3)
arrays) are kept here, and only here, so that tests can check the fast kernels against them.
"""

import numpy as np

from eyebench._checks import (
    check_axis,
    check_choice,
    check_matrix,
    check_points,
    check_same_rows,
    check_uv,
    check_values,
)
from eyebench._errors import DegenerateGeometryError
from eyebench._failures import ERRORS, finish, quiet_numerics
from eyebench.paper import image_point_in_base
from eyebench.paper.eye_in_hand import PARALLEL_TOL
from eyebench.paper.fixed import (
    COPLANAR_TOL,
    MIN_DLT_POINTS,
    ORIGIN_DEPTH_TOL,
    PARALLEL_DET_TOL,
)


def _dlt_system(points: np.ndarray, uv: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The 2N x 11 system of eq. (3-1) with a34 = 1, rows interleaved u, v."""
    *batch, n, _ = points.shape
    ones = np.ones((*batch, n, 1))
    zeros = np.zeros((*batch, n, 4))
    Xh = np.concatenate([points, ones], axis=-1)
    u, v = uv[..., :1], uv[..., 1:]
    row_u = np.concatenate([Xh, zeros, -u * points], axis=-1)
    row_v = np.concatenate([zeros, Xh, -v * points], axis=-1)
    A = np.stack([row_u, row_v], axis=-2).reshape(*batch, 2 * n, 11)
    b = uv.reshape(*batch, 2 * n)
    return A, b


@quiet_numerics
def dlt_calibrate(points, uv, errors: str = "raise"):
    """Calibrate a fixed camera by the paper's DLT, eq. (3-1), with a34 = 1.

    Parameters
    ----------
    points : array-like, shape (..., N, 3), mm
        Known base points, N >= 6, not coplanar. Leading axes are a batch (e.g. trials).
    uv : array-like, shape (..., N, 2), pixels
        Their images.
    errors : "raise" | "mask"
        With "mask", return ``(P, ok)`` where ``ok`` has the batch shape and failed P are NaN.

    Returns
    -------
    P : ndarray, shape (..., 3, 4)
        The projection matrix with ``P[..., 2, 3] = 1``.

    Raises
    ------
    DegenerateGeometryError
        Fewer than 6 points, coplanar or collinear points, or a world origin on the camera's
        principal plane (a34 = 0, so a34 = 1 cannot be imposed).
    """
    check_choice(errors, "errors", ERRORS)
    points = check_points(points, batch=True)
    uv = check_uv(uv, batch=True)
    check_same_rows(points, uv, "points", "uv")
    n = points.shape[-2]
    if n < MIN_DLT_POINTS:
        raise DegenerateGeometryError(
            f"dlt_calibrate: the 11 parameters need at least {MIN_DLT_POINTS} points, got {n}"
        )
    centred = points - points.mean(axis=-2, keepdims=True)
    sv = np.linalg.svd(centred, compute_uv=False)
    coplanar = sv[..., 2] <= COPLANAR_TOL * sv[..., 0]

    A, b = _dlt_system(points, uv)
    Q, Rm = np.linalg.qr(A)
    rdiag = np.abs(np.diagonal(Rm, axis1=-2, axis2=-1))
    rank_deficient = rdiag.min(axis=-1) <= 1e-13 * rdiag.max(axis=-1)
    bad = coplanar | rank_deficient
    # keep the triangular solve finite for the batch items that will be reported as failed
    Rm = np.where(bad[..., None, None], np.eye(11), Rm)
    a = np.linalg.solve(Rm, np.einsum("...ji,...j->...i", Q, b)[..., None])[..., 0]
    P = np.concatenate([a, np.ones((*a.shape[:-1], 1))], axis=-1).reshape(*a.shape[:-1], 3, 4)

    Xh = np.concatenate([points, np.ones((*points.shape[:-1], 1))], axis=-1)
    depth = np.abs(np.einsum("...j,...nj->...n", P[..., 2, :], Xh))
    origin_on_plane = ~bad & (np.median(depth, axis=-1) * ORIGIN_DEPTH_TOL >= 1.0)
    overflow = ~(bad | origin_on_plane) & ~np.all(np.isfinite(P), axis=(-2, -1))
    ok = ~(bad | origin_on_plane | overflow)
    if errors == "raise":
        checks = [
            (
                coplanar,
                "dlt_calibrate: the calibration points are coplanar or collinear; the "
                "11-parameter DLT needs a non-coplanar rig",
            ),
            (
                rank_deficient,
                "dlt_calibrate: the linear system of eq. (3-1) is rank deficient: "
                "the world origin lies on the camera's principal plane (a34 = 0, so a34 = 1 "
                "cannot be imposed) or the points are in a critical configuration",
            ),
            (
                origin_on_plane,
                "dlt_calibrate: the world origin lies on the camera's principal "
                "plane, so a34 = 0 and the normalisation a34 = 1 is impossible",
            ),
            (overflow, "dlt_calibrate: result not finite (coordinates too large or too small)"),
        ]
        for mask, message in checks:
            if np.any(mask):
                where = (
                    "" if mask.ndim == 0 else f" (batch items {np.flatnonzero(mask)[:5].tolist()})"
                )
                raise DegenerateGeometryError(message + where)
        return P
    P = np.where(ok[..., None, None], P, np.nan)
    return P, ok


def _image_rows(P: np.ndarray, uv: np.ndarray) -> np.ndarray:
    """The two rows ``P[0] - u P[2]`` and ``P[1] - v P[2]`` per point, shape (N, 2, 4)."""
    return P[None, :2, :] - uv[:, :, None] * P[None, 2:3, :]


@quiet_numerics
def triangulate(P1, P2, uv1, uv2, errors: str = "raise"):
    """Two-image triangulation by the paper's 4x3 linear least squares, eq. (3-2).

    Solved through the 3x3 normal equations of the column-equilibrated system, in closed form
    for all points at once.

    Parameters
    ----------
    P1, P2 : array-like, shape (3, 4)
        Projection matrices of the two images (any scale).
    uv1, uv2 : array-like, shape (N, 2), pixels
    errors : "raise" | "mask"

    Returns
    -------
    ndarray, shape (N, 3), mm

    Raises
    ------
    DegenerateGeometryError
        The two rays are parallel (including a zero baseline).
    """
    check_choice(errors, "errors", ERRORS)
    P1 = check_matrix(P1, "P1", (3, 4))
    P2 = check_matrix(P2, "P2", (3, 4))
    uv1 = check_uv(uv1, "uv1")
    uv2 = check_uv(uv2, "uv2")
    check_same_rows(uv1, uv2, "uv1", "uv2")
    rows = np.concatenate([_image_rows(P1, uv1), _image_rows(P2, uv2)], axis=1)  # (N, 4, 4)
    A, F = rows[:, :, :3], -rows[:, :, 3]
    s = 1.0 / np.linalg.norm(A, axis=1)  # (N, 3) column scales
    A = A * s[:, None, :]
    M = np.einsum("nki,nkj->nij", A, A)
    r = np.einsum("nki,nk->ni", A, F)
    # adjugate of the symmetric 3x3 normal matrix
    c00 = M[:, 1, 1] * M[:, 2, 2] - M[:, 1, 2] ** 2
    c01 = M[:, 0, 2] * M[:, 1, 2] - M[:, 0, 1] * M[:, 2, 2]
    c02 = M[:, 0, 1] * M[:, 1, 2] - M[:, 0, 2] * M[:, 1, 1]
    c11 = M[:, 0, 0] * M[:, 2, 2] - M[:, 0, 2] ** 2
    c12 = M[:, 0, 1] * M[:, 0, 2] - M[:, 0, 0] * M[:, 1, 2]
    c22 = M[:, 0, 0] * M[:, 1, 1] - M[:, 0, 1] ** 2
    det = M[:, 0, 0] * c00 + M[:, 0, 1] * c01 + M[:, 0, 2] * c02
    parallel = ~(det > PARALLEL_DET_TOL)
    with np.errstate(divide="ignore", invalid="ignore"):
        y0 = (c00 * r[:, 0] + c01 * r[:, 1] + c02 * r[:, 2]) / det
        y1 = (c01 * r[:, 0] + c11 * r[:, 1] + c12 * r[:, 2]) / det
        y2 = (c02 * r[:, 0] + c12 * r[:, 1] + c22 * r[:, 2]) / det
    out = np.column_stack([y0, y1, y2]) * s
    return finish(
        out,
        errors,
        [(parallel, "triangulate: the two rays are parallel (or the baseline is zero)")],
    )


@quiet_numerics
def backproject_corrected(cam, uv, axis, value, psi_zero=False, errors="raise"):
    """The corrected back-projection on (N, 3) arrays."""
    k = check_axis(axis)
    check_choice(errors, "errors", ERRORS)
    p0 = image_point_in_base(cam, uv, psi_zero)
    value = check_values(value, p0.shape[0])
    lens = cam.lens_array
    d = p0 - lens
    dk = d[:, k]
    parallel = np.abs(dk) <= PARALLEL_TOL * np.linalg.norm(d, axis=1)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        t = (value - lens[k]) / dk
        out = lens + t[:, None] * d
    behind = ~parallel & ~(t > 0)
    out[:, k] = value
    return finish(
        out,
        errors,
        [
            (parallel, f"ray parallel to the known plane {axis} = value"),
            (behind, f"the plane {axis} = value lies behind the camera along the ray"),
        ],
    )
