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

How to read this module
-----------------------
:func:`dlt_equations` and :func:`triangulation_equations` are the paper's equations in plain
numpy, line by line with the printed ones: the reference. The public functions hand float64
C-ordered input to the C kernels of :mod:`eyebench.paper._small` (``_small.c``: the same
equations and failure tests, one robot image in a few microseconds; :func:`triangulate` at every
size, :func:`dlt_calibrate` up to :data:`C_DLT_POINTS` points in all). Other input (lists,
other dtypes or strides, NaN, bad shapes) is checked, with the usual ValueError messages, and
solved by the readable forms when small (:data:`SMALL_POINTS`, :data:`SMALL_TRIALS`) or by the
fast numpy kernels of :mod:`eyebench.paper._kernels` when large, as are DLT batches above
:data:`C_DLT_POINTS`. All paths compute the same numbers (tested to 1e-9 relative with identical
failure masks, ``tests/test_kernels_batched.py`` and ``tests/test_kernels_small.py``); the
sizes where the path changes were chosen by measurement (``docs/performance.md``).
"""

from __future__ import annotations

import math
import sys
from typing import Literal, overload

import numpy as np
from scipy.linalg import lapack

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
from eyebench.paper import _kernels, _small

#: The 11 unknowns of eq. (3-1) with a34 = 1 need at least 6 points (two equations each).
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
# Smallest over largest |diagonal| of the R of the DLT's system below which it is rank deficient.
RANK_TOL = 1e-13

#: Largest number of points that :func:`triangulate` solves with the C kernel
#: :mod:`eyebench.paper._small` (for float64 C-ordered arrays): no limit, since it was measured
#: faster than the numpy kernel at every size from 10 to 10^6 points (docs/performance.md).
C_POINTS = sys.maxsize
#: Largest number of points in all (trials x points per trial) that :func:`dlt_calibrate`
#: solves with the C kernel; above it, the numpy paths (the blocked kernel is faster from about
#: 200 trials of 100 points on, docs/performance.md).
C_DLT_POINTS = 16384
#: Largest number of points that the numpy path of :func:`triangulate` solves with the
#: readable form :func:`triangulation_equations`; above it, the kernel (docs/performance.md).
SMALL_POINTS = 1024
#: Largest number of trials that the numpy path of :func:`dlt_calibrate` solves with the
#: readable form :func:`dlt_equations`; above it, the blocked kernel (docs/performance.md).
SMALL_TRIALS = 6
# |det| of a 3x3 below which :func:`_orientation` rescales the matrix (the products underflow)
_RESCALE_BELOW = 1e-200
# the failure bits of the C kernel's DLT, in the order of dlt_equations' failures
_DLT_BITS = (
    _small.DLT_COPLANAR,
    _small.DLT_RANK_DEFICIENT,
    _small.DLT_ORIGIN_ON_PLANE,
    _small.DLT_OVERFLOW,
)

# ---------------------------------------------------------------------------------------------
# 3.1: calibration, eq. (3-1)
# ---------------------------------------------------------------------------------------------


def dlt_equations(points: np.ndarray, uv: np.ndarray):
    """Eq. (3-1) with ``a34 = 1``, as printed: the least-squares solution and its failure tests.

    Parameters
    ----------
    points : ndarray, shape (N, 3), mm
        One calibration's N >= 6 base points (checked, float64).
    uv : ndarray, shape (N, 2), pixels
        Their images, the paper's ``(x', y')``.

    Returns
    -------
    P : ndarray, shape (3, 4)
        ``[[a11 .. a14], [a21 .. a24], [a31, a32, a33, 1]]``.
    failures : tuple of 4 bool
        ``(coplanar, rank_deficient, origin_on_plane, overflow)``: the points are coplanar or
        collinear (smallest over largest singular value of the centred points <=
        :data:`COPLANAR_TOL`); the system is rank deficient (smallest over largest ``|diag|``
        of its R <= :data:`RANK_TOL`); the world origin lies on the camera's principal plane
        (median of ``|a31 x + a32 y + a33 z + 1|`` >= ``1 / ORIGIN_DEPTH_TOL``, so that the
        normalisation ``a34 = 1`` blows every a_ij up); P is not finite.
    """
    n = points.shape[0]
    xp, yp = uv[:, 0:1], uv[:, 1:2]  # the paper's x', y'
    # (3-1) with t eliminated and a34 = 1, one row per equation, [A | b] (erratum E5: the
    # first equation has "a32 y x'" and "a33 z x'"):
    #   a11 x + a12 y + a13 z + a14 - a31 x x' - a32 y x' - a33 z x' = a34 x'
    #   a21 x + a22 y + a23 z + a24 - a31 x y' - a32 y y' - a33 z y' = a34 y'
    # with the unknowns in the order a14 a11 a12 a13, a24 a21 a22 a23, a31 a32 a33 (the constant
    # column first, so that R[1:4, 1:4] below is the R of the centred points)
    Ab = np.zeros((2 * n, 12))
    Ab[:n, 0], Ab[:n, 1:4], Ab[:n, 8:11], Ab[:n, 11:] = 1.0, points, -xp * points, xp
    Ab[n:, 4], Ab[n:, 5:8], Ab[n:, 8:11], Ab[n:, 11:] = 1.0, points, -yp * points, yp
    # "given at least six points the matrix is determined": least squares, by a Householder QR
    # [A | b] = Q [R | c], then R a = c (LAPACK's dgeqrf and dtrtrs: numpy's qr and solve cost
    # several times more on one small matrix)
    QR = lapack.dgeqrf(Ab)[0]
    R, c = QR[:11, :11], QR[:11, 11]
    diag = np.abs(R.diagonal())
    rank_deficient = diag.min() <= RANK_TOL * diag.max()
    # the columns 1, x, y, z of the first equations: R[1:4, 1:4] is the R of the points less
    # their mean, with the same singular values
    sv = lapack.dgesdd(np.triu(R[1:4, 1:4]), compute_uv=0)[1]
    coplanar = sv[2] <= COPLANAR_TOL * sv[0]
    bad = coplanar or rank_deficient
    a = np.zeros(11) if bad else lapack.dtrtrs(R, c)[0]
    P = np.append(a.take(_DLT_UNKNOWNS), 1.0).reshape(3, 4)
    # t = a31 x + a32 y + a33 z + a34, the depth of each point in units of the origin's depth;
    # the largest |t| bounds the median, so the median is only needed when it is large
    depth = np.abs(points @ P[2, :3] + 1.0)
    origin_on_plane = (
        not bad
        and depth.max() * ORIGIN_DEPTH_TOL >= 1.0
        and np.median(depth) * ORIGIN_DEPTH_TOL >= 1.0
    )
    overflow = not (bad or origin_on_plane) and not np.isfinite(P).all()
    return P, (bool(coplanar), bool(rank_deficient), bool(origin_on_plane), bool(overflow))


# a11 .. a14, a21 .. a24, a31 .. a33 in the order of the unknowns of dlt_equations' system
_DLT_UNKNOWNS = np.array([1, 2, 3, 0, 5, 6, 7, 4, 8, 9, 10])


def _dlt_readable(points: np.ndarray, uv: np.ndarray):
    """:func:`dlt_equations` for each of (T, N, 3), (T, N, 2) trials: P (T, 3, 4), 4 masks (T,)."""
    P = np.empty((points.shape[0], 3, 4))
    masks = np.empty((4, points.shape[0]), bool)
    for t in range(points.shape[0]):
        P[t], masks[:, t] = dlt_equations(points[t], uv[t])
    return P, tuple(masks)


_DLT_FAILURES = (
    "dlt_calibrate: the calibration points are coplanar or collinear; the "
    "11-parameter DLT needs a non-coplanar rig",
    "dlt_calibrate: the linear system of eq. (3-1) is rank deficient: "
    "the world origin lies on the camera's principal plane (a34 = 0, so a34 = 1 "
    "cannot be imposed) or the points are in a critical configuration",
    "dlt_calibrate: the world origin lies on the camera's principal "
    "plane, so a34 = 0 and the normalisation a34 = 1 is impossible",
    "dlt_calibrate: result not finite (coordinates too large or too small)",
)


@overload
def dlt_calibrate(points, uv, errors: Literal["raise"] = ...) -> np.ndarray: ...
@overload
def dlt_calibrate(points, uv, errors: Literal["mask"]) -> tuple[np.ndarray, np.ndarray]: ...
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
    The equations and the failure tests are :func:`dlt_equations`. Up to :data:`C_DLT_POINTS`
    points in all, float64 C-ordered arrays are solved by the C kernel
    :mod:`eyebench.paper._small`, the same equations and tests (the four reflections of the
    columns 1, x, y, z shared by the u and v rows computed once). Other inputs are checked and
    solved by :func:`dlt_equations` up to :data:`SMALL_TRIALS` trials; larger batches go to
    :func:`eyebench.paper._kernels.dlt_blocks`: one LAPACK QR per trial of the N x 12 matrix
    ``[1, X | u X, u | v X, v]``, which reduces the u rows and the v rows alike, then a
    Householder QR of the remaining 12 x 3 problem in a3, vectorised across the trials,
    closed-form back substitutions and a closed-form coplanarity test. It is the OLS solution
    to the accuracy of a QR of the whole system, with the same failure masks
    (docs/performance.md).
    """
    if (
        type(errors) is str
        and errors in ERRORS
        and type(points) is np.ndarray
        and points.ndim >= 2
        and math.prod(points.shape[:-1]) <= C_DLT_POINTS
    ):
        batch = points.shape[:-2]
        P = np.empty((*batch, 3, 4))
        code = np.empty(math.prod(batch), np.uint8)
        status = _small.dlt(points, uv, P, code, COPLANAR_TOL, ORIGIN_DEPTH_TOL, RANK_TOL)
        if status == _small.ALL_OK:
            return P if errors == "raise" else (P, np.ones(batch, bool))
        if status == _small.SOME_FAILED:
            masks = [(code & bit).astype(bool).reshape(batch) for bit in _DLT_BITS]
            return _dlt_finish(P, masks, errors)
    return _dlt_checked(points, uv, errors)


@quiet_numerics
def _dlt_checked(points, uv, errors: str):
    """:func:`dlt_calibrate` with the checks of its input, by the numpy forms."""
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
    if flat_points.shape[0] == 1 and errors == "raise":  # one calibration: no batch bookkeeping
        P, failures = dlt_equations(flat_points[0], flat_uv[0])
        if not any(failures):
            return P.reshape(*batch, 3, 4)
    if flat_points.shape[0] <= SMALL_TRIALS:
        P, masks = _dlt_readable(flat_points, flat_uv)
    else:
        P, masks = _kernels.dlt_blocks(
            flat_points, flat_uv, COPLANAR_TOL, ORIGIN_DEPTH_TOL, RANK_TOL
        )
    P = P.reshape(*batch, 3, 4)
    return _dlt_finish(P, [mask.reshape(batch) for mask in masks], errors)


def _dlt_finish(P: np.ndarray, masks: list[np.ndarray], errors: str):
    """The failure policy of :func:`dlt_calibrate` given the four masks of the batch shape."""
    failed = masks[0] | masks[1] | masks[2] | masks[3]
    if errors == "raise":
        if not failed.any():
            return P
        for mask, message in zip(masks, _DLT_FAILURES, strict=True):
            if mask.any():
                where = (
                    "" if mask.ndim == 0 else f" (batch items {np.flatnonzero(mask)[:5].tolist()})"
                )
                raise DegenerateGeometryError(message + where)
        return P
    ok = ~failed
    return np.where(ok[..., None, None], P, np.nan), ok


# ---------------------------------------------------------------------------------------------
# 3.2: location from one image with one known coordinate
# ---------------------------------------------------------------------------------------------


def _image_rows(P: np.ndarray, uv: np.ndarray) -> np.ndarray:
    """The two rows ``P[0] - u P[2]`` and ``P[1] - v P[2]`` per point, shape (N, 2, 4)."""
    return P[None, :2, :] - uv[:, :, None] * P[None, 2:3, :]


@overload
def locate_with_known(P, uv, axis: str, value, errors: Literal["raise"] = ...) -> np.ndarray: ...
@overload
def locate_with_known(
    P, uv, axis: str, value, errors: Literal["mask"]
) -> tuple[np.ndarray, np.ndarray]: ...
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
        With "mask", return ``(points, ok)``; failed rows are NaN.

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


# ---------------------------------------------------------------------------------------------
# 3.2: two images, eq. (3-2)
# ---------------------------------------------------------------------------------------------

# The cofactors of a 3x3 matrix M, the upper left of a 4x4 flattened row-major:
# C_ij = M[i+1, j+1] M[i+2, j+2] - M[i+1, j+2] M[i+2, j+1], indices mod 3.
_NEXT, _AFTER = (1, 2, 0), (2, 0, 1)
_COF = [
    np.array([4 * r[i] + c[j] for i in range(3) for j in range(3)])
    for r, c in ((_NEXT, _NEXT), (_AFTER, _AFTER), (_NEXT, _AFTER), (_AFTER, _NEXT))
]


def triangulation_equations(A: np.ndarray, B: np.ndarray, uv1: np.ndarray, uv2: np.ndarray):
    """Eq. (3-2), ``P V = F``, as printed, and its least-squares solution, for every point.

    Parameters
    ----------
    A, B : ndarray, shape (3, 4)
        The projection matrices ``a_ij`` and ``b_ij`` of the two images (checked, float64).
    uv1, uv2 : ndarray, shape (N, 2), pixels
        The paper's ``(x', y')`` and ``(x'', y'')``.

    Returns
    -------
    V : ndarray, shape (N, 3), mm
    parallel : ndarray of bool, shape (N,)
        The two rays are parallel: the determinant of the normal matrix of the
        column-equilibrated system is not above :data:`PARALLEL_DET_TOL`.

    Notes
    -----
    Every array has the points last (``rows[r, j]`` is the (N,) row of entry j of equation r),
    so that each step is one pass over contiguous rows.
    """
    n = uv1.shape[0]
    image = np.concatenate([uv1, uv2], axis=1).T  # x', y', x'', y''
    # the rows of (3-2), each written as (p_r1, p_r2, p_r3, -f_r) (erratum E6: a11 in row 1):
    #   (a11 - a31 x') x + (a12 - a32 x') y + (a13 - a33 x') z = a34 x' - a14
    #   (a21 - a31 y') x + (a22 - a32 y') y + (a23 - a33 y') z = a34 y' - a24
    #   (b11 - b31 x'') x + (b12 - b32 x'') y + (b13 - b33 x'') z = b34 x'' - b14
    #   (b21 - b31 y'') x + (b22 - b32 y'') y + (b23 - b33 y'') z = b34 y'' - b24
    AB = np.concatenate([A, B])
    first = AB.take([0, 1, 3, 4], axis=0)[:, :, None]  # a_1j, a_2j, b_1j, b_2j
    third = AB.take([2, 2, 5, 5], axis=0)[:, :, None]  # a_3j, a_3j, b_3j, b_3j
    rows = first - third * image[:, None, :]  # (4 equations, 4 entries, N)
    # "V = P^-1 F": P is 4x3 (erratum E7), V is its least-squares solution: the normal
    # equations (P^T P) V = P^T F of the column-equilibrated system (unit columns), solved by
    # the adjugate, (P^T P)^-1 = C / det with C the (symmetric) cofactors
    s = 1.0 / np.sqrt(np.add.reduce(rows[:, :3] * rows[:, :3], axis=0))  # (3, N)
    rows[:, :3] *= s
    G = np.add.reduce(rows[:, :, None] * rows[:, None, :], axis=0).reshape(16, n)
    # G = [[P^T P, -P^T F], [., .]] per point; C (9, N) the cofactors of P^T P
    C = G.take(_COF[0], axis=0) * G.take(_COF[1], axis=0)
    C -= G.take(_COF[2], axis=0) * G.take(_COF[3], axis=0)
    det = np.add.reduce(G[0:3] * C[0:3], axis=0)
    PtF = -G.take([3, 7, 11], axis=0)
    V = np.add.reduce(C.reshape(3, 3, n) * PtF, axis=1) * (s / det)
    return V.T.copy(), ~(det > PARALLEL_DET_TOL)


def _orientation(P: np.ndarray) -> float:
    """The sign of ``det P[:, :3]`` (+1, -1 or 0), from the scaled 3x3 expansion."""
    (a, b, c, _), (d, e, f, _), (g, h, i, _) = P.tolist()
    det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g)
    if not math.isfinite(det) or abs(det) < _RESCALE_BELOW:  # scaled: the products over/underflow
        m = max(abs(a), abs(b), abs(c), abs(d), abs(e), abs(f), abs(g), abs(h), abs(i)) or 1.0
        a, b, c, d, e, f, g, h, i = (x / m for x in (a, b, c, d, e, f, g, h, i))
        det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g)
    return float(det > 0) - float(det < 0)


@overload
def triangulate(P1, P2, uv1, uv2, errors: Literal["raise"] = ...) -> np.ndarray: ...
@overload
def triangulate(P1, P2, uv1, uv2, errors: Literal["mask"]) -> tuple[np.ndarray, np.ndarray]: ...
def triangulate(P1, P2, uv1, uv2, errors: str = "raise"):
    """Two-image triangulation by the paper's 4x3 linear least squares, eq. (3-2).

    Parameters
    ----------
    P1, P2 : array-like, shape (3, 4)
        Projection matrices of the two images (any scale).
    uv1, uv2 : array-like, shape (N, 2), pixels
    errors : "raise" | "mask"
        With "mask", return ``(points, ok)``; failed rows are NaN.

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
    The system and its solution are :func:`triangulation_equations`. Up to :data:`C_POINTS`
    points in float64 C-ordered arrays are solved by the C kernel :mod:`eyebench.paper._small`,
    the same equations, tests and order of operations. Other inputs are checked and solved by
    :func:`triangulation_equations` up to :data:`SMALL_POINTS` points; more points go to
    :func:`eyebench.paper._kernels.triangulate_normal`: the same normal equations, whose
    matrices are a quadratic polynomial in the pixels, so all N of them are one (N, 7) x (7, 9)
    matrix product (docs/performance.md).
    """
    if (
        type(errors) is str
        and errors in ERRORS
        and type(uv1) is np.ndarray
        and uv1.ndim == 2
        and uv1.shape[0] <= C_POINTS
    ):
        n = uv1.shape[0]
        out = np.empty((n, 3))
        code = np.empty(n, np.uint8)
        status = _small.triangulate(P1, P2, uv1, uv2, out, code, PARALLEL_DET_TOL, _RESCALE_BELOW)
        if status == _small.ALL_OK:
            return out if errors == "raise" else (out, np.ones(n, bool))
        if status == _small.SOME_FAILED:
            return _triangulate_finish(
                out, code == _small.CODE_PARALLEL, code == _small.CODE_BEHIND, errors
            )
    return _triangulate_checked(P1, P2, uv1, uv2, errors)


@quiet_numerics
def _triangulate_checked(P1, P2, uv1, uv2, errors: str):
    """:func:`triangulate` with the checks of its input, by the numpy forms."""
    check_choice(errors, "errors", ERRORS)
    P1 = check_matrix(P1, "P1", (3, 4))
    P2 = check_matrix(P2, "P2", (3, 4))
    uv1 = check_uv(uv1, "uv1")
    uv2 = check_uv(uv2, "uv2")
    check_same_rows(uv1, uv2, "uv1", "uv2")
    if uv1.shape[0] <= SMALL_POINTS:
        out, parallel = triangulation_equations(P1, P2, uv1, uv2)
    else:
        out, parallel = _kernels.triangulate_normal(P1, P2, uv1, uv2, PARALLEL_DET_TOL)
    # cheirality, as in locate_with_known: in front iff det(M) * (P[2] . X) > 0, any scale of P
    depth = np.concatenate([_orientation(P1) * P1[2:], _orientation(P2) * P2[2:]])  # (2, 4)
    w = out @ depth[:, :3].T
    w += depth[:, 3]
    front = np.logical_and.reduce(w > 0, axis=1)
    return _triangulate_finish(out, parallel, ~parallel & ~front, errors)


def _triangulate_finish(out: np.ndarray, parallel: np.ndarray, behind: np.ndarray, errors: str):
    """The failure policy of :func:`triangulate`: raise, or mask the failed rows."""
    return finish(
        out,
        errors,
        [
            (parallel, "triangulate: the two rays are parallel (or the baseline is zero)"),
            (behind, "triangulate: the triangulated point lies behind a camera"),
        ],
    )
