"""Two-view triangulation baselines (Hartley & Zisserman, *Multiple View Geometry*, ch. 12).

- :func:`triangulate_opencv`: the homogeneous linear method, ``cv2.triangulatePoints``
  (SVD of the 4x4 system ``x cross P X = 0``).
- :func:`triangulate_midpoint`: the midpoint of the common perpendicular of the two rays.
- :func:`triangulate_optimal`: Hartley-Sturm's optimal correction of the correspondences onto the
  epipolar constraint (``cv2.correctMatches``, algorithm 12.1), then the linear method on the
  corrected pixels; the maximum-likelihood estimate under Gaussian pixel noise.

Failures. A zero baseline (or a camera at infinity) is a property of the two cameras and always
raises DegenerateGeometryError. Per point, with ``errors="raise" | "mask"``: rays closer to
parallel than ``MIN_PARALLAX`` (1e-7 rad, about the threshold of
:func:`eyebench.paper.triangulate`), a point at infinity or non-finite output, a point behind
either camera, and for the optimal method a correspondence that cv2.correctMatches cannot
correct (NaN output or an OpenCV error, which is isolated to its points by bisection).
"""

from __future__ import annotations

import cv2
import numpy as np

from eyebench._checks import check_choice, check_same_rows, check_uv
from eyebench._errors import DegenerateGeometryError
from eyebench._failures import ERRORS, finish, quiet_numerics
from eyebench.baselines._common import camera_centre, check_projection, homogeneous

MIN_PARALLAX = 1e-7  # rad
BASELINE_TOL = 1e-9  # baseline over the larger distance of a centre from the origin (or 1 mm)


def _cameras(P1, P2):
    """Validated (unit-peak) projection matrices of two finite cameras and their centres."""
    P1 = check_projection(P1, "P1")
    P2 = check_projection(P2, "P2")
    C1, C2 = camera_centre(P1), camera_centre(P2)
    with np.errstate(all="ignore"):  # a norm that overflows is rejected below
        baseline = np.linalg.norm(C1 - C2)
        far = max(np.linalg.norm(C1), np.linalg.norm(C2), 1.0)
    if not np.isfinite(far):
        raise DegenerateGeometryError(
            "a camera centre is too far from the base origin to represent its distance in float64"
        )
    if not baseline > BASELINE_TOL * far:
        raise DegenerateGeometryError(
            f"the two camera centres coincide (baseline {baseline:.3g} mm): a zero baseline "
            "determines no depth"
        )
    return P1, P2, C1, C2


def _setup(P1, P2, uv1, uv2, errors):
    check_choice(errors, "errors", ERRORS)
    P1, P2, C1, C2 = _cameras(P1, P2)
    uv1 = check_uv(uv1, "uv1")
    uv2 = check_uv(uv2, "uv2")
    check_same_rows(uv1, uv2, "uv1", "uv2")
    return P1, P2, uv1, uv2, C1, C2


def _ray_directions(P: np.ndarray, uv: np.ndarray) -> np.ndarray:
    """Base-frame directions (N, 3) of the rays through the pixels, pointing forward."""
    M = P[:, :3]
    d = np.linalg.solve(M, homogeneous(uv).T).T
    # X = C + lambda d is in front (w > 0) for lambda > 0 iff det(M) > 0
    return d * np.sign(np.linalg.det(M))


def _parallax_sine(P1, P2, uv1, uv2) -> np.ndarray:
    d1, d2 = _ray_directions(P1, uv1), _ray_directions(P2, uv2)
    cross = np.linalg.norm(np.cross(d1, d2), axis=1)
    return cross / (np.linalg.norm(d1, axis=1) * np.linalg.norm(d2, axis=1))


def _depth_sign_ok(P: np.ndarray, X: np.ndarray) -> np.ndarray:
    w = homogeneous(X) @ P[2]
    return np.sign(np.linalg.det(P[:, :3])) * w > 0


def _checks(P1, P2, uv1, uv2, X, extra=()) -> list[tuple[np.ndarray, str]]:
    """The per-point failure conditions ``(bad (N,), cause)``, ``extra`` first."""
    parallel = ~(_parallax_sine(P1, P2, uv1, uv2) > MIN_PARALLAX)
    finite = np.all(np.isfinite(X), axis=1)
    behind = ~parallel & finite & ~(_depth_sign_ok(P1, X) & _depth_sign_ok(P2, X))
    return [
        *extra,
        (parallel, f"the two rays are parallel (parallax below {MIN_PARALLAX:g} rad)"),
        (~parallel & ~finite, "the triangulated point is at infinity"),
        (behind, "the triangulated point lies behind a camera"),
    ]


def _linear(P1, P2, uv1, uv2) -> np.ndarray:
    Xh = cv2.triangulatePoints(P1, P2, np.ascontiguousarray(uv1.T), np.ascontiguousarray(uv2.T))
    X = (Xh[:3] / Xh[3]).T
    # a homogeneous w of rounding size is a point at infinity, not a far point
    tiny = np.abs(Xh[3]) <= 1e-12 * np.linalg.norm(Xh[:3], axis=0)
    X[tiny] = np.inf
    return X


@quiet_numerics
def triangulate_opencv(
    P1, P2, uv1, uv2, errors: str = "raise"
) -> np.ndarray | tuple[np.ndarray, np.ndarray]:
    """Triangulate by the homogeneous linear method, cv2.triangulatePoints.

    Parameters
    ----------
    P1, P2 : array-like, shape (3, 4)
        Projection matrices of finite cameras (any scale).
    uv1, uv2 : array-like, shape (N, 2), pixels
    errors : "raise" | "mask"
        With "mask", return ``(points, ok)``, failed rows NaN.

    Returns
    -------
    ndarray, shape (N, 3), mm

    Raises
    ------
    DegenerateGeometryError
        Zero baseline or a camera at infinity; per point (``errors="raise"``), parallel rays,
        a point at infinity or behind a camera.
    """
    P1, P2, uv1, uv2, _, _ = _setup(P1, P2, uv1, uv2, errors)
    X = _linear(P1, P2, uv1, uv2)
    return finish(
        X, errors, [(b, f"triangulate_opencv: {m}") for b, m in _checks(P1, P2, uv1, uv2, X)]
    )


@quiet_numerics
def triangulate_midpoint(
    P1, P2, uv1, uv2, errors: str = "raise"
) -> np.ndarray | tuple[np.ndarray, np.ndarray]:
    """Triangulate as the midpoint of the common perpendicular of the two rays.

    Parameters and failures as :func:`triangulate_opencv`.

    Returns
    -------
    ndarray, shape (N, 3), mm
    """
    P1, P2, uv1, uv2, C1, C2 = _setup(P1, P2, uv1, uv2, errors)
    d1, d2 = _ray_directions(P1, uv1), _ray_directions(P2, uv2)
    d1 = d1 / np.linalg.norm(d1, axis=1, keepdims=True)
    d2 = d2 / np.linalg.norm(d2, axis=1, keepdims=True)
    # minimise |C1 + s d1 - C2 - t d2|: normal equations with unit directions
    b = C2 - C1
    c = np.einsum("ij,ij->i", d1, d2)
    p, q = d1 @ b, d2 @ b
    det = 1.0 - c**2
    s = (p - c * q) / det
    t = (c * p - q) / det
    X = 0.5 * ((C1 + s[:, None] * d1) + (C2 + t[:, None] * d2))
    checks = _checks(P1, P2, uv1, uv2, X)
    return finish(X, errors, [(bad, f"triangulate_midpoint: {m}") for bad, m in checks])


def fundamental_from_projections(P1, P2) -> np.ndarray:
    """F with ``x2^T F x1 = 0``: ``[e2]_x P2 P1^+`` (H&Z eq. 9.1), unit Frobenius norm.

    Parameters
    ----------
    P1, P2 : array-like, shape (3, 4)
        Projection matrices of two finite cameras (any scale).

    Returns
    -------
    ndarray, shape (3, 3)

    Raises
    ------
    DegenerateGeometryError
        A camera at infinity, or a zero baseline (no epipolar geometry).
    """
    P1, P2, C1, _ = _cameras(P1, P2)
    with np.errstate(all="ignore"):  # checked below
        e2 = P2 @ np.append(C1, 1.0)
        ex = np.array([[0.0, -e2[2], e2[1]], [e2[2], 0.0, -e2[0]], [-e2[1], e2[0], 0.0]])
        F = ex @ P2 @ np.linalg.pinv(P1)
        F = F / np.linalg.norm(F)
    if not np.all(np.isfinite(F)):
        raise DegenerateGeometryError(
            "fundamental_from_projections: F is not representable in float64 (cameras too far "
            "from the base origin)"
        )
    return F


def _correct_matches(F, uv1, uv2):
    """cv2.correctMatches over all points; OpenCV errors are isolated by bisection."""
    try:
        n1, n2 = cv2.correctMatches(F, uv1[None], uv2[None])
        return n1[0], n2[0]
    except cv2.error:
        n = uv1.shape[0]
        if n == 1:
            return np.full((1, 2), np.nan), np.full((1, 2), np.nan)
        h = n // 2
        a1, a2 = _correct_matches(F, uv1[:h], uv2[:h])
        b1, b2 = _correct_matches(F, uv1[h:], uv2[h:])
        return np.vstack([a1, b1]), np.vstack([a2, b2])


@quiet_numerics
def triangulate_optimal(
    P1, P2, uv1, uv2, errors: str = "raise"
) -> np.ndarray | tuple[np.ndarray, np.ndarray]:
    """Triangulate by Hartley-Sturm's optimal method: cv2.correctMatches, then linear.

    The correspondences are moved to the nearest pair (in summed squared pixel distance) that
    satisfies the epipolar constraint of F = [e2]_x P2 P1^+; the two corrected rays then meet and
    cv2.triangulatePoints returns their intersection.

    Parameters and failures as :func:`triangulate_opencv`, plus a correspondence that
    cv2.correctMatches returns as NaN or rejects with an error.

    Returns
    -------
    ndarray, shape (N, 3), mm
    """
    P1, P2, uv1, uv2, _, _ = _setup(P1, P2, uv1, uv2, errors)
    F = fundamental_from_projections(P1, P2)
    c1, c2 = _correct_matches(F, uv1, uv2)
    nan = ~(np.all(np.isfinite(c1), axis=1) & np.all(np.isfinite(c2), axis=1))
    # any finite stand-in keeps the arithmetic of the failed rows quiet; they are reported
    c1 = np.where(nan[:, None], 0.0, c1)
    c2 = np.where(nan[:, None], 0.0, c2)
    X = _linear(P1, P2, c1, c2)
    checks = _checks(
        P1, P2, c1, c2, X, extra=[(nan, "cv2.correctMatches returned NaN for the correspondence")]
    )
    return finish(X, errors, [(b, f"triangulate_optimal: {m}") for b, m in checks])
