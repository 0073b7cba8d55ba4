"""Section 3 of Li, Wu & Fan (1990): the fixed camera.

- :func:`dlt_calibrate`, eq. (3-1): the 11-parameter DLT with ``a34 = 1``, solved by ordinary
  linear least squares on raw coordinates (no normalisation), from at least six
  non-coplanar points.
- :func:`locate_with_known`, section 3.2: one image and one known base coordinate.
- :func:`triangulate`, eq. (3-2): two images, the 4x3 linear least-squares system
  ``P V = F``, solved as least squares (the printed ``V = P^-1 F`` is for a 4x3 matrix).

A projection matrix ``P`` (3, 4) maps homogeneous base points to ``(t u, t v, t)``; the
paper's image coordinates ``x', y'`` are the pixels ``u, v``. All functions accept any scale
of P and are vectorised over points; :func:`dlt_calibrate` also over leading batch axes.
"""

from __future__ import annotations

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

MIN_DLT_POINTS = 6
# Smallest singular value of the centred points over the largest below which the points are
# taken as coplanar (or collinear): the third column of P is then undetermined.
COPLANAR_TOL = 1e-9
# Depth of the world origin over the median depth of the points below which a34 = 1 cannot be
# imposed (the origin lies on the camera's principal plane): the fitted a_ij blow up as 1/depth.
ORIGIN_DEPTH_TOL = 1e-9
# Determinant of the column-equilibrated normal matrix below which two rays are taken as
# parallel (about 1e-7 rad between them).
PARALLEL_DET_TOL = 1e-14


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
        The ordinary least-squares solution with ``P[..., 2, 3] = 1``.

    Raises
    ------
    DegenerateGeometryError
        Fewer than 6 points, coplanar or collinear points, or a world origin on the camera's
        principal plane (a34 = 0, so a34 = 1 cannot be imposed).

    Notes
    -----
    Solved by block elimination, every step orthogonal:
    ``A = [[Xh, 0, -u X], [0, Xh, -v X]]`` (rows regrouped, which changes no least-squares
    solution). The a1 and a2 blocks share ``Xh = [1, X] = Q1 R1``; projecting the a3 columns and
    the right-hand side on the orthogonal complement of span(Xh) leaves a (2N, 3) problem in a3,
    solved by a QR of (2N, 4); then ``a1 = R1^-1 Q1^T (u + u X a3)``, likewise a2. Every step is
    orthogonal, so the result is the OLS solution to the accuracy of a QR of the whole A (the
    tests compare the two to 1e-9 relative), at a quarter of the flops. The diagonal of A's R is
    the blocks' diagonals (used for the same rank test), and ``R1[1:, 1:]`` is the R of the
    centred points (its singular values give the same coplanarity test without an SVD of the
    points). Column order inside the a1 block is [1, X], so the rank test's diagonal is that of
    this order.

    """
    check_choice(errors, "errors", ERRORS)
    points = check_points(points, batch=True)
    uv = check_uv(uv, batch=True)
    check_same_rows(points, uv, "points", "uv")
    *batch, n, _ = points.shape
    if n < MIN_DLT_POINTS:
        raise DegenerateGeometryError(
            f"dlt_calibrate: the 11 parameters need at least {MIN_DLT_POINTS} points, got {n}"
        )
    flat_points = points.reshape(-1, n, 3)
    flat_uv = uv.reshape(-1, n, 2)
    # blocks of trials small enough to stay in the caches (the cost per trial grows by ~1.5x
    # once the (T, 2N, 4) work arrays outgrow them)
    parts = [
        _dlt_block(flat_points[i : i + DLT_BLOCK], flat_uv[i : i + DLT_BLOCK])
        for i in range(0, max(flat_points.shape[0], 1), DLT_BLOCK)
    ]
    P = np.concatenate([part[0] for part in parts]).reshape(*batch, 3, 4)
    coplanar, rank_deficient, origin_on_plane, overflow = (
        np.concatenate([part[1][j] for part in parts]).reshape(batch) for j in range(4)
    )
    bad = coplanar | rank_deficient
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
    return np.where(ok[..., None, None], P, np.nan), ok


#: Trials per block of :func:`dlt_calibrate`.
DLT_BLOCK = 512


def _dlt_block(points: np.ndarray, uv: np.ndarray):
    """The core of :func:`dlt_calibrate` on (T, N, 3), (T, N, 2): P and the masks."""
    *batch, n, _ = points.shape
    Xh = np.concatenate([np.ones((*batch, n, 1)), points], axis=-1)
    Q1, R1 = np.linalg.qr(Xh)
    sv = np.linalg.svd(R1[..., 1:, 1:], compute_uv=False)
    coplanar = sv[..., 2] <= COPLANAR_TOL * sv[..., 0]
    Z = np.empty((*batch, 2 * n, 4))
    Zu, Zv = Z[..., :n, :], Z[..., n:, :]
    np.multiply(-uv[..., :1], points, out=Zu[..., :3])
    np.multiply(-uv[..., 1:], points, out=Zv[..., :3])
    Zu[..., 3], Zv[..., 3] = uv[..., 0], uv[..., 1]
    Q1t = np.swapaxes(Q1, -1, -2)
    Wu, Wv = Q1t @ Zu, Q1t @ Zv
    Zu -= Q1 @ Wu
    Zv -= Q1 @ Wv
    R2 = np.linalg.qr(Z, mode="r")
    d1 = np.abs(np.diagonal(R1, axis1=-2, axis2=-1))
    d2 = np.abs(np.diagonal(R2[..., :3, :3], axis1=-2, axis2=-1))
    lo = np.minimum(d1.min(axis=-1), d2.min(axis=-1))
    hi = np.maximum(d1.max(axis=-1), d2.max(axis=-1))
    rank_deficient = lo <= 1e-13 * hi
    bad = coplanar | rank_deficient
    # keep the solves finite for the batch items that will be reported as failed
    R2t = np.where(bad[..., None, None], np.eye(3), R2[..., :3, :3])
    R1s = np.where(bad[..., None, None], np.eye(4), R1)
    a3 = np.linalg.solve(R2t, R2[..., :3, 3:])
    a1 = np.linalg.solve(R1s, Wu[..., 3:] - Wu[..., :3] @ a3)[..., 0]
    a2 = np.linalg.solve(R1s, Wv[..., 3:] - Wv[..., :3] @ a3)[..., 0]
    a3 = a3[..., 0]
    P = np.empty((*batch, 3, 4))
    P[..., 0, :3], P[..., 0, 3] = a1[..., 1:], a1[..., 0]
    P[..., 1, :3], P[..., 1, 3] = a2[..., 1:], a2[..., 0]
    P[..., 2, :3], P[..., 2, 3] = a3, 1.0
    depth = np.abs((points @ a3[..., :, None])[..., 0] + 1.0)
    origin_on_plane = ~bad & (np.median(depth, axis=-1) * ORIGIN_DEPTH_TOL >= 1.0)
    overflow = ~(bad | origin_on_plane) & ~np.all(np.isfinite(P), axis=(-2, -1))
    return P, (coplanar, rank_deficient, origin_on_plane, overflow)


def _image_rows(P: np.ndarray, uv: np.ndarray) -> np.ndarray:
    """The two rows ``P[0] - u P[2]`` and ``P[1] - v P[2]`` per point, shape (N, 2, 4)."""
    return P[None, :2, :] - uv[:, :, None] * P[None, 2:3, :]


@quiet_numerics
def locate_with_known(P, uv, axis: str, value, errors: str = "raise"):
    """Locate points from one image when one base coordinate is known (section 3.2).

    Each image point gives the two equations obtained by eliminating t from eq. (3-1):
    ``(a11 - a31 u) x + (a12 - a32 u) y + (a13 - a33 u) z = a34 u - a14`` and likewise for v.
    With one coordinate known they are a 2x2 linear system in the other two.

    Parameters
    ----------
    P : array-like, shape (3, 4)
        Projection matrix (any scale).
    uv : array-like, shape (N, 2), pixels
    axis : "x" | "y" | "z"
    value : float or array-like, shape (N,), mm
    errors : "raise" | "mask"

    Returns
    -------
    ndarray, shape (N, 3), mm

    Raises
    ------
    DegenerateGeometryError
        The ray is parallel to the known plane, or the located point is behind the camera.
    """
    check_choice(errors, "errors", ERRORS)
    P = check_matrix(P, "P", (3, 4))
    k = check_axis(axis)
    uv = check_uv(uv)
    value = check_values(value, uv.shape[0])
    i, j = [c for c in range(3) if c != k]
    rows = _image_rows(P, uv)
    a, b = rows[:, 0], rows[:, 1]
    det = a[:, i] * b[:, j] - a[:, j] * b[:, i]
    scale = np.linalg.norm(a[:, :3], axis=1) * np.linalg.norm(b[:, :3], axis=1)
    parallel = np.abs(det) <= 1e-12 * scale
    ra = -(a[:, k] * value + a[:, 3])
    rb = -(b[:, k] * value + b[:, 3])
    with np.errstate(divide="ignore", invalid="ignore"):
        xi = (ra * b[:, j] - a[:, j] * rb) / det
        xj = (a[:, i] * rb - ra * b[:, i]) / det
    out = np.empty((uv.shape[0], 3))
    out[:, i], out[:, j], out[:, k] = xi, xj, value
    # cheirality: a point is in front of the camera iff det(M) * (P[2] . X) > 0, whatever P's scale
    w = out @ P[2, :3] + P[2, 3]
    behind = ~parallel & ~(np.sign(np.linalg.det(P[:, :3])) * w > 0)
    return finish(
        out,
        errors,
        [
            (parallel, f"locate_with_known: ray parallel to the known plane {axis} = value"),
            (behind, f"locate_with_known: the plane {axis} = value is cut behind the camera"),
        ],
    )


# The six distinct entries of a symmetric 3x3 matrix and the three of its last column in a 4x4,
# in the order m00 m01 m02 m11 m12 m22 g03 g13 g23.
_SYM_ROWS = np.array([0, 0, 0, 1, 1, 2, 0, 1, 2])
_SYM_COLS = np.array([0, 1, 2, 1, 2, 2, 3, 3, 3])


@quiet_numerics
def triangulate(P1, P2, uv1, uv2, errors: str = "raise"):
    """Two-image triangulation by the paper's 4x3 linear least squares, eq. (3-2).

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
        The two rays are parallel (including a zero baseline), or the least-squares point lies
        behind one of the cameras.

    Notes
    -----
    The least-squares solution is that of the 3x3 normal equations of the column-equilibrated
    system, solved in closed form (adjugate) for all points at once.
    Each point's four rows are ``g = P[r] - w P[2]`` (w its u or v), and its normal matrix
    ``G = sum g g^T`` (whose upper 3x3 is ``A^T A`` and last column ``-A^T F``) is a quadratic
    polynomial in the four pixel coordinates: ``G = C + sum_w w S_w + (u^2 + v^2) Q`` per image.
    So all N systems are one (N, 7) x (7, 9) matrix product, solved by the adjugate of the
    column-equilibrated matrix exactly as before (same determinant threshold). The pixels are
    centred first (``P[r] -= c P[2]``, which leaves every row unchanged) so that the expansion
    loses no more digits than the direct sum.

    """
    check_choice(errors, "errors", ERRORS)
    P1 = check_matrix(P1, "P1", (3, 4))
    P2 = check_matrix(P2, "P2", (3, 4))
    uv1 = check_uv(uv1, "uv1")
    uv2 = check_uv(uv2, "uv2")
    check_same_rows(uv1, uv2, "uv1", "uv2")
    n = uv1.shape[0]
    features = [np.ones(n)]
    C = np.zeros((4, 4))
    linear = []
    for P, uv in ((P1, uv1), (P2, uv2)):
        centre = uv.mean(axis=0) if n else np.zeros(2)
        Pc = P.copy()
        Pc[:2] -= centre[:, None] * P[2]
        q = Pc[2]
        C += np.outer(Pc[0], Pc[0]) + np.outer(Pc[1], Pc[1])
        for r in (0, 1):
            S = np.outer(Pc[r], q)
            linear.append(-(S + S.T))
        linear.append(np.outer(q, q))
        du, dv = uv[:, 0] - centre[0], uv[:, 1] - centre[1]
        features += [du, dv, du * du + dv * dv]
    W = np.stack([C] + linear)[:, _SYM_ROWS, _SYM_COLS]  # (7, 9)
    G = np.column_stack(features) @ W  # (N, 9)
    m00, m01, m02, m11, m12, m22 = (G[:, i] for i in range(6))
    s0, s1, s2 = 1.0 / np.sqrt(m00), 1.0 / np.sqrt(m11), 1.0 / np.sqrt(m22)
    # column-equilibrated system: unit diagonal
    e01, e02, e12 = m01 * (s0 * s1), m02 * (s0 * s2), m12 * (s1 * s2)
    r0, r1, r2 = -G[:, 6] * s0, -G[:, 7] * s1, -G[:, 8] * s2
    c00, c11, c22 = 1.0 - e12 * e12, 1.0 - e02 * e02, 1.0 - e01 * e01
    c01, c02, c12 = e02 * e12 - e01, e01 * e12 - e02, e01 * e02 - e12
    det = c00 + e01 * c01 + e02 * c02
    parallel = ~(det > PARALLEL_DET_TOL)
    out = np.empty((n, 3))
    out[:, 0] = (c00 * r0 + c01 * r1 + c02 * r2) / det * s0
    out[:, 1] = (c01 * r0 + c11 * r1 + c12 * r2) / det * s1
    out[:, 2] = (c02 * r0 + c12 * r1 + c22 * r2) / det * s2
    # cheirality, as in locate_with_known: in front iff det(M) * (P[2] . X) > 0, any scale of P
    front = np.ones(n, bool)
    for P in (P1, P2):
        front &= np.sign(np.linalg.det(P[:, :3])) * (out @ P[2, :3] + P[2, 3]) > 0
    behind = ~parallel & ~front
    return finish(
        out,
        errors,
        [
            (parallel, "triangulate: the two rays are parallel (or the baseline is zero)"),
            (behind, "triangulate: the triangulated point lies behind a camera"),
        ],
    )
