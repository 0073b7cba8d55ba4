"""Two-view triangulation baselines (Hartley & Zisserman, *Multiple View Geometry*, ch. 12).

- :func:`triangulate_opencv`: the homogeneous linear method, ``cv2.triangulatePoints``
  (SVD of the 4x4 system ``x cross P X = 0``).
- :func:`triangulate_midpoint`: the midpoint of the common perpendicular of the two rays.
- :func:`triangulate_optimal`: Hartley-Sturm's optimal correction of the correspondences onto the
  epipolar constraint (``cv2.correctMatches``, algorithm 12.1), then the linear method on the
  corrected pixels; the maximum-likelihood estimate under Gaussian pixel noise.
- :func:`triangulate_mid2`, :func:`triangulate_wmid2`: Lee & Civera's midpoint of the two ray
  points at the sine-rule depths, and its inverse-depth-weighted form ("Triangulation: Why
  Optimize?", BMVC 2019, arXiv:1907.11917), with their cheirality test.
- :func:`triangulate_lindstrom`: Lindstrom's two-iteration optimal correction (``niter2``,
  "Triangulation Made Easy", CVPR 2010, Listing 3) in pixel coordinates, then the linear method
  on the corrected pixels: the same estimate as :func:`triangulate_optimal` without its
  polynomial of degree six.

Failures. A zero baseline (or a camera at infinity) is a property of the two cameras and always
raises DegenerateGeometryError. Per point, with ``errors="raise" | "mask"``: rays closer to
parallel than ``MIN_PARALLAX`` (1e-7 rad, about the threshold of
:func:`eyebench.paper.triangulate`), a point at infinity or non-finite output, a point behind
either camera, and for the optimal method a correspondence that cv2.correctMatches cannot
correct (NaN output or an OpenCV error, which is isolated to its points by bisection), for
Lee & Civera's methods a pair of rays that fails their cheirality test, and for Lindstrom's a
correction without a real solution.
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


def _sine_rule_depths(P1, P2, uv1, uv2, C1, C2):
    """Unit base-frame ray directions and Lee & Civera's sine-rule depths along them.

    In the triangle of the two centres and the point, the depth along ray 1 is
    ``|f2 x b| / |f1 x f2|`` and along ray 2 ``|f1 x b| / |f1 x f2|`` (``b = C2 - C1``, unit
    ``f``): the law of sines, the depths at which the rays would meet were they coplanar.
    """
    f1, f2 = _ray_directions(P1, uv1), _ray_directions(P2, uv2)
    f1 = f1 / np.linalg.norm(f1, axis=1, keepdims=True)
    f2 = f2 / np.linalg.norm(f2, axis=1, keepdims=True)
    b = C2 - C1
    sine = np.linalg.norm(np.cross(f1, f2), axis=1)
    lam1 = np.linalg.norm(np.cross(f2, b), axis=1) / sine
    lam2 = np.linalg.norm(np.cross(f1, b), axis=1) / sine
    return f1, f2, b, lam1, lam2


def _leecivera_cheirality(f1, f2, b, lam1, lam2) -> np.ndarray:
    """Lee & Civera's cheirality test, True where the point is in front of both cameras.

    The depths are magnitudes, so they do not tell on which side of a camera the rays meet.
    Lee & Civera accept a point when the gap ``|b + lam2 f2 - lam1 f1|`` between the two ray
    points is the smallest of the four sign choices ``|b +- lam2 f2 -+ lam1 f1|``: only then do
    both rays come closest in front of their cameras.
    """
    p1, p2 = lam1[:, None] * f1, lam2[:, None] * f2
    nominal = np.sum((b + p2 - p1) ** 2, axis=1)
    others = [b + p2 + p1, b - p2 + p1, b - p2 - p1]
    ok = np.ones(lam1.shape, bool)
    for other in others:
        ok &= np.sum(other**2, axis=1) >= nominal
    return ok


def _leecivera(name: str, weighted: bool, P1, P2, uv1, uv2, errors: str):
    P1, P2, uv1, uv2, C1, C2 = _setup(P1, P2, uv1, uv2, errors)
    f1, f2, b, lam1, lam2 = _sine_rule_depths(P1, P2, uv1, uv2, C1, C2)
    X1 = C1 + lam1[:, None] * f1
    X2 = C2 + lam2[:, None] * f2
    if weighted:
        # inverse-depth weights 1/lam1, 1/lam2, normalised: lam2 / (lam1 + lam2) on ray 1
        w1 = (lam2 / (lam1 + lam2))[:, None]
        X = w1 * X1 + (1.0 - w1) * X2
    else:
        X = 0.5 * (X1 + X2)
    ok = _leecivera_cheirality(f1, f2, b, lam1, lam2)
    parallel = ~(_parallax_sine(P1, P2, uv1, uv2) > MIN_PARALLAX)
    cheiral = (
        ~parallel & np.isfinite(lam1) & np.isfinite(lam2) & ~ok,
        "the rays fail Lee & Civera's cheirality test (they meet behind a camera or diverge)",
    )
    checks = _checks(P1, P2, uv1, uv2, X, extra=[cheiral])
    return finish(X, errors, [(bad, f"{name}: {m}") for bad, m in checks])


@quiet_numerics
def triangulate_mid2(
    P1, P2, uv1, uv2, errors: str = "raise"
) -> np.ndarray | tuple[np.ndarray, np.ndarray]:
    """Triangulate by Lee & Civera's mid2: the midpoint of the ray points at sine-rule depths.

    Lee & Civera, "Triangulation: Why Optimize?" (BMVC 2019, arXiv:1907.11917), the alternative
    midpoint method "Mid2": with unit ray directions ``f1``, ``f2`` from the centres ``C1``,
    ``C2`` and ``b = C2 - C1``, the depths from the law of sines are

        lam1 = |f2 x b| / |f1 x f2|,    lam2 = |f1 x b| / |f1 x f2|,

    and the point is ``X = ((C1 + lam1 f1) + (C2 + lam2 f2)) / 2``. Unlike the classical
    midpoint (:func:`triangulate_midpoint`), the two ray points are not the closest pair, which
    the paper shows lowers the 3D error. A point is refused unless it passes the paper's
    cheirality test (the gap between the ray points is smallest for positive depths).

    Parameters and failures as :func:`triangulate_opencv`, plus the failed cheirality test.

    Returns
    -------
    ndarray, shape (N, 3), mm
    """
    return _leecivera("triangulate_mid2", False, P1, P2, uv1, uv2, errors)


@quiet_numerics
def triangulate_wmid2(
    P1, P2, uv1, uv2, errors: str = "raise"
) -> np.ndarray | tuple[np.ndarray, np.ndarray]:
    """Triangulate by Lee & Civera's wmid2: mid2 weighted by the inverse depths.

    Lee & Civera, "Triangulation: Why Optimize?" (BMVC 2019, arXiv:1907.11917), "wMid2": the
    ray points ``C1 + lam1 f1`` and ``C2 + lam2 f2`` at the sine-rule depths of
    :func:`triangulate_mid2` are averaged with weights ``1/lam1`` and ``1/lam2``,

        X = (lam2 (C1 + lam1 f1) + lam1 (C2 + lam2 f2)) / (lam1 + lam2),

    so that the point lies nearer the ray of the nearer camera, whose angular error moves it
    least. Same cheirality test as mid2.

    Parameters and failures as :func:`triangulate_mid2`.

    Returns
    -------
    ndarray, shape (N, 3), mm
    """
    return _leecivera("triangulate_wmid2", True, P1, P2, uv1, uv2, errors)


def lindstrom_niter2(F, uv1, uv2) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Lindstrom's two-iteration optimal correction of correspondences onto ``x2^T F x1 = 0``.

    Lindstrom, "Triangulation Made Easy" (CVPR 2010), Listing 3 (``niter2``), written for
    ``x^T E x' = 0`` with ``x = x2`` (image 2), ``x' = x1`` (image 1), ``E = F`` (pixel
    coordinates, ``S = [I2 | 0]``, ``E~ = S E S^T``):

        n = S E x',  n' = S E^T x,  a = n^T E~ n',  b = (n^T n + n'^T n') / 2,  c = x^T E x'
        d = sqrt(b^2 - a c),  lam = c / (b + d),  dx = lam n,  dx' = lam n'
        n <- n - E~ dx',  n' <- n' - E~^T dx,  lam <- lam 2 d / (n^T n + n'^T n')
        x <- x - S^T lam n,  x' <- x' - S^T lam n'

    The result minimises the summed squared pixel displacement subject to the epipolar
    constraint, as Hartley-Sturm's method does; two iterations reach it to rounding in
    practice (the paper's Sec. 5).

    Parameters
    ----------
    F : ndarray, shape (3, 3)
        Fundamental matrix with ``x2^T F x1 = 0``.
    uv1, uv2 : ndarray, shape (N, 2), pixels

    Returns
    -------
    c1, c2 : ndarray, shape (N, 2), pixels
        The corrected correspondences.
    real : ndarray of bool, shape (N,)
        False where ``b^2 - a c < 0`` (the quadratic has no real root, the step is undefined).
    """
    x, xp = uv2, uv1
    Et = F[:2, :2]
    n = xp @ F[:2, :2].T + F[:2, 2]  # S E x'
    nn = x @ F[:2, :2] + F[2, :2]  # S E^T x
    a = np.einsum("ni,ij,nj->n", n, Et, nn)
    b = 0.5 * (np.sum(n * n, axis=1) + np.sum(nn * nn, axis=1))
    c = np.sum(x * n, axis=1) + (xp @ F[2, :2] + F[2, 2])  # x^T E x'
    disc = b * b - a * c
    d = np.sqrt(np.maximum(disc, 0.0))
    lam = c / (b + d)
    dx, dxp = lam[:, None] * n, lam[:, None] * nn
    n = n - dxp @ Et.T
    nn = nn - dx @ Et
    lam = lam * 2.0 * d / (np.sum(n * n, axis=1) + np.sum(nn * nn, axis=1))
    return xp - lam[:, None] * nn, x - lam[:, None] * n, disc >= 0.0


@quiet_numerics
def triangulate_lindstrom(
    P1, P2, uv1, uv2, errors: str = "raise"
) -> np.ndarray | tuple[np.ndarray, np.ndarray]:
    """Triangulate by Lindstrom's ``niter2`` optimal correction, then the linear method.

    The correspondences are corrected onto the epipolar constraint of
    F = [e2]_x P2 P1^+ by :func:`lindstrom_niter2` (Lindstrom 2010, Listing 3: the
    nearest pair in summed squared pixel distance, as :func:`triangulate_optimal`), after which
    the two rays meet and cv2.triangulatePoints returns their intersection.

    Parameters and failures as :func:`triangulate_opencv`, plus a correction without a real
    solution.

    Returns
    -------
    ndarray, shape (N, 3), mm
    """
    P1, P2, uv1, uv2, _, _ = _setup(P1, P2, uv1, uv2, errors)
    F = fundamental_from_projections(P1, P2)
    c1, c2, real = lindstrom_niter2(F, uv1, uv2)
    bad = ~real | ~(np.all(np.isfinite(c1), axis=1) & np.all(np.isfinite(c2), axis=1))
    c1 = np.where(bad[:, None], 0.0, c1)
    c2 = np.where(bad[:, None], 0.0, c2)
    X = _linear(P1, P2, c1, c2)
    checks = _checks(
        P1,
        P2,
        c1,
        c2,
        X,
        extra=[(bad, "the Lindstrom correction has no real solution for the correspondence")],
    )
    return finish(X, errors, [(b, f"triangulate_lindstrom: {m}") for b, m in checks])
