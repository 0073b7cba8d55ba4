"""The fast batched kernels behind :mod:`eyebench.paper` (private).

Each public function of :mod:`eyebench.paper` shows its equation in plain numpy and solves it
that way for small inputs (the 10 to ~10^3 points of one image). For large inputs it calls the
kernel here that computes the same thing faster: a blocked Householder QR for the DLT (3-1),
a polynomial expansion of the normal equations for the 4x3 least squares (3-2), and a
homography of the pixel for the corrected back-projection. ``tests/test_kernels_batched.py``
checks every kernel against the readable form (1e-9 relative, identical failure masks); the
method and the measurements are in ``docs/performance.md``.

The thresholds belong to the public functions (``eyebench.paper.fixed.COPLANAR_TOL`` and so
on) and are passed in: this module holds no fact of the paper.
"""

from __future__ import annotations

import functools

import cv2
import numpy as np

# --------------------------------------------------------------------------------------------
# DLT, eq. (3-1): one LAPACK QR per trial, the rest vectorised across the trials
# --------------------------------------------------------------------------------------------


def dlt_blocks(
    points: np.ndarray, uv: np.ndarray, coplanar_tol: float, depth_tol: float, rank_tol: float
):
    """The DLT of (T, N, 3), (T, N, 2) trials in blocks of :data:`DLT_BLOCK`: P and 4 masks.

    Returns ``P`` (T, 3, 4) and ``(coplanar, rank_deficient, origin_on_plane, overflow)``, each
    (T,), with the meaning of :func:`eyebench.paper.fixed.dlt_equations`.
    """
    parts = [
        dlt_block(
            points[i : i + DLT_BLOCK], uv[i : i + DLT_BLOCK], coplanar_tol, depth_tol, rank_tol
        )
        for i in range(0, max(points.shape[0], 1), DLT_BLOCK)
    ]
    P = np.concatenate([part[0] for part in parts])
    masks = tuple(np.concatenate([part[1][j] for part in parts]) for j in range(4))
    return P, masks


#: Trials per block of :func:`dlt_blocks`: large enough that the few dozen vectorised steps
#: on arrays over the trials cost little per trial (the block's arrays are small: R is
#: T x 12 x 12); chosen by measurement, docs/performance.md.
DLT_BLOCK = 2048
#: Trials per LAPACK call of :func:`dlt_block`: for N ~ 100 points its (12, T, N) input (and
#: numpy's copy of it) then stays in the L2 cache.
_QR_BLOCK = 64
# Columns of the per-trial matrix M = [Xh | Zu | Zv] factorised by dlt_block.
_XH, _ZU, _ZV = slice(0, 4), slice(4, 8), slice(8, 12)


def dlt_block(
    points: np.ndarray, uv: np.ndarray, coplanar_tol: float, depth_tol: float, rank_tol: float
):
    """The DLT of (T, N, 3), (T, N, 2) trials, one block: P (T, 3, 4) and the masks.

    Returns ``P`` and the masks ``(coplanar, rank_deficient, origin_on_plane, overflow)``, each
    of shape (T,), as :func:`eyebench.paper.fixed.dlt_equations` computes them; ``coplanar_tol``
    and ``depth_tol`` are ``COPLANAR_TOL`` and ``ORIGIN_DEPTH_TOL`` of :mod:`eyebench.paper.fixed`.

    Notes
    -----
    Solved by orthogonal reductions only (no normal equations). With the rows regrouped (which
    changes no least-squares solution), ``A = [[Xh, 0, -Zu'], [0, Xh, -Zv']]`` with
    ``Xh = [1, X]``, ``Zu' = u X``, ``Zv' = v X`` and the right-hand side ``(u, v)``. One
    Householder QR (LAPACK, R only) per trial of the N x 12 matrix ``M = [Xh | u X, u | v X, v]
    = Q R`` reduces the u rows and the v rows alike (``Q^T`` applied to each block is orthogonal),
    which leaves a problem of at most 24 rows made of R's entries:

    - rows 0..3 of each block, ``R1 a1 = R[:4, u] + R[:4, u X] a3`` (likewise a2), with
      ``R1 = R[:4, :4]`` the R of Xh: exactly solvable for a1, a2 once a3 is known;
    - the other rows involve a3 alone: a3 is the least-squares solution of the stacked
      ``[R[4:, u X]; R[4:, v X]] a3 = -[R[4:, u]; R[4:, v]]`` (at most 12 x 3: the zero rows of
      R below its diagonal are left out), solved by a Householder QR vectorised across the batch.

    The result is the OLS solution to the accuracy of an orthogonal QR of the whole A (the tests
    compare it with a QR of A to 1e-9 relative, also in the ill-conditioned cases that the DLT
    study sweeps). Tests and failure masks:

    - rank: the smallest over the largest ``|diag|`` of R1 and of the reduced problem's R, as
      for a QR of A (column order [1, X] inside the a1 block), <= 1e-13;
    - coplanarity: ``R1[1:, 1:]`` is the R of the centred points, and the ratio of its extreme
      singular values is computed in closed form (``s3 / s1 = |det| / (s_max(adj) s_max)``, see
      ``_coplanar``), to a relative accuracy of ~1e-8 or better at any ratio, so that it agrees
      with an SVD of the centred points except within ~1e-8 relative of ``COPLANAR_TOL``;
    - origin on the principal plane: the median of ``|P[2] . X|`` over the points, computed only
      for the trials that a bound from R1's column norms does not clear.
    """
    T, n, _ = points.shape
    k = min(n, 12)
    R = np.empty((T, k, 12))  # R[:, i, j] for i <= j (below: LAPACK's Householder vectors)
    for s in range(0, T, _QR_BLOCK):
        R[s : s + _QR_BLOCK] = _qr_raw(points[s : s + _QR_BLOCK], uv[s : s + _QR_BLOCK])[:, :k]
    # the reduced problem in a3: the R of [R[4:, Zu]; R[4:, Zv]] (rows 4..k-1), without the zero
    # rows of the Zu triangle; scaled per trial by a power of 2 (exact) for its sums of squares
    ku = min(k, 8) - 4
    S = np.empty((4, ku + k - 4, T))
    np.copyto(S[:, :ku], R[:, 4 : 4 + ku, _ZU].transpose(2, 1, 0))
    np.copyto(S[:, ku:], R[:, 4:k, _ZV].transpose(2, 1, 0))
    S[~_reduced_mask(n)] = 0.0  # the entries below the diagonals of R
    _, exponent = np.frexp(np.abs(S).max(axis=(0, 1)))
    S *= np.ldexp(1.0, -exponent)
    R2 = _householder_r(S)  # (3, 4, T): [R2 | Q2^T rhs] of the scaled reduced problem
    top = np.ascontiguousarray(R[:, :4].transpose(1, 2, 0))  # rows 0..3 of R, (4, 12, T)
    r1 = {(i, j): top[i, j] for j in range(12) for i in range(min(j + 1, 4))}
    coplanar = _coplanar(
        *(r1[ij] for ij in ((1, 1), (1, 2), (1, 3), (2, 2), (2, 3), (3, 3))), tol=coplanar_tol
    )
    unscale = np.ldexp(1.0, exponent)
    diag = [np.abs(r1[i, i]) for i in range(4)] + [np.abs(R2[i, i]) * unscale for i in range(3)]
    rank_deficient = np.minimum.reduce(diag) <= rank_tol * np.maximum.reduce(diag)
    bad = coplanar | rank_deficient
    # back substitution; unit diagonals keep it finite for the items that will be reported failed.
    # M holds +u X, so the unknown of the reduced problem is b = -a3.
    r = [np.where(bad, 1.0, R2[i, i]) for i in range(3)]
    b2 = R2[2, 3] / r[2]
    b1 = (R2[1, 3] - R2[1, 2] * b2) / r[1]
    b0 = (R2[0, 3] - R2[0, 1] * b1 - R2[0, 2] * b2) / r[0]
    d = [np.where(bad, 1.0, r1[i, i]) for i in range(4)]
    P = np.empty((T, 3, 4))
    for row, off in ((0, 4), (1, 8)):
        # R1 (a_i4, a_i1, a_i2, a_i3) = Q1^T (rhs) - Q1^T (columns x, y, z) b, rows 0..3 of R
        c = [r1[i, off + 3] - r1[i, off] * b0 - r1[i, off + 1] * b1 - r1[i, off + 2] * b2
             for i in range(4)]  # fmt: skip
        x3 = c[3] / d[3]
        x2 = (c[2] - r1[2, 3] * x3) / d[2]
        x1 = (c[1] - r1[1, 2] * x2 - r1[1, 3] * x3) / d[1]
        x0 = (c[0] - r1[0, 1] * x1 - r1[0, 2] * x2 - r1[0, 3] * x3) / d[0]
        P[:, row, 0], P[:, row, 1], P[:, row, 2], P[:, row, 3] = x1, x2, x3, x0
    P[:, 2, 0], P[:, 2, 1], P[:, 2, 2], P[:, 2, 3] = -b0, -b1, -b2, 1.0
    # the norms of the columns x, y, z of [1, X] (those of R1's columns) bound every |X_ij|
    colnorm = np.sqrt(np.stack([sum(r1[i, j] ** 2 for i in range(j + 1)) for j in (1, 2, 3)], -1))
    origin_on_plane = _origin_on_plane(P[:, 2, :3], points, colnorm, bad, depth_tol)
    overflow = ~(bad | origin_on_plane) & ~np.isfinite(P.reshape(T, 12)).all(axis=-1)
    return P, (coplanar, rank_deficient, origin_on_plane, overflow)


def _qr_raw(points: np.ndarray, uv: np.ndarray) -> np.ndarray:
    """LAPACK's QR of ``M = [1, x, y, z, u x, u y, u z, u, v x, v y, v z, v]``, per trial.

    Returns (T, N, 12): R is the upper triangle of the result (its first min(N, 12) rows); the
    entries below it hold the Householder vectors (``mode="raw"`` skips zeroing them). M is built
    as (12, T, N), each of its columns a contiguous row, so that building it takes a few flat
    passes.
    """
    t, n, _ = points.shape
    M = np.empty((12, t, n))
    M[0] = 1.0
    np.copyto(M[1:4], points.transpose(2, 0, 1))
    np.copyto(M[7], uv[:, :, 0])
    np.copyto(M[11], uv[:, :, 1])
    np.multiply(M[1:4], M[7], out=M[4:7])
    np.multiply(M[1:4], M[11], out=M[8:11])
    h, _ = np.linalg.qr(M.transpose(1, 2, 0), mode="raw")  # h: (T, 12, N), R transposed
    return h.transpose(0, 2, 1)


@functools.cache
def _reduced_mask(n: int) -> np.ndarray:
    """(4, rows) boolean mask of the entries of the reduced problem of :func:`dlt_block`
    (columns first) that lie on or above the diagonals of R (the others hold LAPACK's
    Householder vectors)."""
    k = min(n, 12)
    ku = min(k, 8) - 4
    rows_u = np.arange(4, 4 + ku)[:, None]  # rows of R, Zu columns 4..7
    rows_v = np.arange(4, k)[:, None]  # rows of R, Zv columns 8..11
    mask = np.vstack([rows_u <= np.arange(4, 8), rows_v <= np.arange(8, 12)]).T
    mask.flags.writeable = False
    return mask


def _householder_r(S: np.ndarray) -> np.ndarray:
    """Householder QR of the (m, 4) matrices ``S[:, :, t]`` across the batch, m >= 3, in place.

    ``S`` is (4, m, T): column j of trial t is ``S[j, :, t]``, so every step is a flat pass over
    the trials. Returns the first three rows of R, shape (3, 4, T) (the last column: the first
    three entries of ``Q^T S[3]``, the right-hand side of a least-squares problem).
    """
    m, T = S.shape[1], S.shape[2]
    R = np.zeros((3, 4, T))
    tmp = np.empty((m, T))
    for j in range(3):
        x = S[j, j:]
        norm = np.sqrt(np.einsum("mt,mt->t", x, x))
        x0 = x[0]
        alpha = np.where(x0 >= 0, -norm, norm)
        half = norm * (norm + np.abs(x0))  # v^T v / 2 for v = x - alpha e1
        null = ~(half > 0)
        half[null] = 1.0
        R[j, j] = alpha
        t = tmp[: m - j]
        for col in range(j + 1, 4):
            y = S[col, j:]
            # y -= v (v^T y) / half, with v = x except v[0] = x0 - alpha
            f = (np.einsum("mt,mt->t", x, y) - alpha * y[0]) / half
            f[null] = 0.0
            np.multiply(x, f, out=t)
            y -= t
            y[0] += f * alpha
            R[j, col] = y[0]
    return R


def _smax_upper(a, b, c, d, e, f):
    """Largest singular value of the upper triangular ``[[a, b, c], [0, d, e], [0, 0, f]]``.

    The square root of the largest eigenvalue of its Gram matrix, in closed form
    (trigonometric solution of the characteristic cubic); the largest eigenvalue is computed to
    a relative accuracy of about 1e-8 at worst (two equal largest eigenvalues), 1e-15 typically.
    """
    g00, g11, g22 = a * a, b * b + d * d, c * c + e * e + f * f
    g01, g02, g12 = a * b, a * c, b * c + d * e
    q = (g00 + g11 + g22) / 3.0
    h00, h11, h22 = g00 - q, g11 - q, g22 - q
    p = np.sqrt(
        (h00 * h00 + h11 * h11 + h22 * h22 + 2.0 * (g01 * g01 + g02 * g02 + g12 * g12)) / 6.0
    )
    det = (h00 * (h11 * h22 - g12 * g12) - g01 * (g01 * h22 - g12 * g02)
           + g02 * (g01 * g12 - h11 * g02))  # fmt: skip
    cos3 = np.clip(det / (2.0 * p * p * p), -1.0, 1.0)
    cos3[~(p > 0)] = 1.0
    return np.sqrt(q + 2.0 * p * np.cos(np.arccos(cos3) / 3.0))


def _coplanar(a, b, c, d, e, f, *, tol: float) -> np.ndarray:
    """``s3 <= tol s1`` for the singular values of ``[[a, b, c], [0, d, e], [0, 0, f]]``.

    The arguments are (T,) arrays: the R of the centred points (same singular values).
    ``s3 / s1 = |det| / (s_max(adj) s_max)``, since ``adj = det R^-1`` has the singular values
    ``s1 s2 >= s1 s3 >= s2 s3``; neither factor loses relative accuracy when the points are
    nearly coplanar (unlike the smallest eigenvalue of ``R^T R``, which resolves ratios only down
    to ~1e-8). The Frobenius norm bounds each largest singular value within a factor sqrt(3), so
    ``g = |det| / (|adj|_F |R|_F)`` gives ``g <= s3 / s1 <= 3 g``; only the items whose g falls in
    that band around the tolerance get the closed-form largest singular values.
    """
    scale = np.maximum.reduce([np.abs(x) for x in (a, b, c, d, e, f)])
    scale[~(scale > 0)] = 1.0
    a, b, c, d, e, f = (x / scale for x in (a, b, c, d, e, f))
    det = np.abs(a * d * f)
    adj = (d * f, -b * f, b * e - c * d, a * f, -a * e, a * d)  # its upper triangle, row-major
    g = det / (np.sqrt(sum(x * x for x in adj)) * np.sqrt(sum(x * x for x in (a, b, c, d, e, f))))
    coplanar = (det == 0) | (3.0 * g < tol * (1.0 - 1e-6))
    band = ~coplanar & ~(g > tol * (1.0 + 1e-6))  # NaN (overflow) stays undecided
    if band.any():
        i = np.flatnonzero(band)
        ratio = det[i] / (
            _smax_upper(*(x[i] for x in adj)) * _smax_upper(*(x[i] for x in (a, b, c, d, e, f)))
        )
        coplanar[i] = ratio <= tol
    return coplanar


def _origin_on_plane(a3, X, colnorm, bad, tol: float) -> np.ndarray:
    """The median over the points of ``|1 + a3 . X|`` is at least ``1 / tol``.

    ``a3`` (T, 3); ``X`` (T, N, 3) the points; ``colnorm`` (T, 3) the norms of the columns x, y,
    z of the points, which bound every ``|X_ij|``. The bound ``1 + sum_j |a3_j| colnorm_j`` clears
    almost every trial without a pass over its points; the others get the median itself. Items
    in ``bad`` are False.
    """
    bound = 1.0 + np.einsum("tj,tj->t", np.abs(a3), colnorm)
    out = np.zeros(a3.shape[0], bool)
    check = ~bad & ~(bound * tol < 0.5)
    if check.any():
        i = np.flatnonzero(check)
        depth = np.abs(np.einsum("tj,tnj->tn", a3[i], X[i]) + 1.0)
        out[i] = np.median(depth, axis=-1) * tol >= 1.0
    return out


# --------------------------------------------------------------------------------------------
# Triangulation, eq. (3-2)
# --------------------------------------------------------------------------------------------

# The six distinct entries of a symmetric 3x3 matrix and the three of its last column in a 4x4,
# in the order m00 m01 m02 m11 m12 m22 g03 g13 g23.
_SYM_ROWS = np.array([0, 0, 0, 1, 1, 2, 0, 1, 2])
_SYM_COLS = np.array([0, 1, 2, 1, 2, 2, 3, 3, 3])


def triangulate_normal(P1, P2, uv1, uv2, det_tol: float):
    """The 4x3 least squares of eq. (3-2) for all points at once: ``(X, parallel)``.

    The least-squares solution is that of the 3x3 normal equations of the column-equilibrated
    system, solved in closed form (adjugate), as in the readable form
    (:func:`eyebench.paper.fixed.triangulation_equations`). Each point's four rows are
    ``g = P[r] - w P[2]`` (w its u or v), and its normal matrix ``G = sum g g^T`` (whose upper
    3x3 is ``A^T A`` and last column ``-A^T F``) is a quadratic polynomial in the four pixel
    coordinates: ``G = C + sum_w w S_w + (u^2 + v^2) Q`` per image. So all N systems are one
    (N, 7) x (7, 9) matrix product. The pixels are centred first (``P[r] -= c P[2]``, which
    leaves every row unchanged) so that the expansion loses no more digits than the direct sum.
    ``parallel``: the determinant of the equilibrated normal matrix is not above ``det_tol``.
    """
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
    parallel = ~(det > det_tol)
    out = np.empty((n, 3))
    out[:, 0] = (c00 * r0 + c01 * r1 + c02 * r2) / det * s0
    out[:, 1] = (c01 * r0 + c11 * r1 + c12 * r2) / det * s1
    out[:, 2] = (c02 * r0 + c12 * r1 + c22 * r2) / det * s2
    return out, parallel


# --------------------------------------------------------------------------------------------
# Corrected back-projection
# --------------------------------------------------------------------------------------------


def _ray_masks(D: np.ndarray, k: int, t: np.ndarray, tol: float) -> tuple[np.ndarray, np.ndarray]:
    """``(parallel, behind)`` of rays with directions ``D`` (3, m) and parameters ``t`` (m,)."""
    dk = D[k]
    parallel = dk * dk <= tol**2 * np.einsum("ij,ij->j", D, D)
    return parallel, ~parallel & ~(t > 0)


def cut_rays(
    A: np.ndarray, lens: np.ndarray, uv: np.ndarray, k: int, value: np.ndarray, tol: float
):
    """The cut of every ray with its own plane ``axis = value[p]``: ``(out, failed, masks)``.

    All N directions are one BLAS product into a (3, N) array whose rows are contiguous, and the
    cut works in place on those rows (numpy is several times slower on (N, 3) arrays broadcast
    against (N, 1) than on contiguous rows). ``value`` is consumed (it becomes t).
    """
    n = uv.shape[0]
    D = A[:, :2] @ uv.T
    D += A[:, 2:]
    out = np.empty((n, 3))
    out[:, k] = value
    t = value
    t -= lens[k]
    t /= D[k]
    parallel, behind = _ray_masks(D, k, t, tol)
    for j in range(3):
        if j != k:
            row = D[j]
            row *= t
            row += lens[j]
            out[:, j] = row
    return out, parallel | behind, lambda: (parallel, behind)


# Smallest |w| for which cv2.perspectiveTransform divides; it returns 0 below (FLT_EPSILON).
_CV_MIN_W = float(np.finfo(np.float32).eps)


def cut_plane(A: np.ndarray, lens: np.ndarray, uv: np.ndarray, k: int, value: float, tol: float):
    """The cut of every ray with the plane ``axis = value`` as a homography of the pixel.

    With ``p = (u, v, 1)``, ``d = A p`` and ``t0 = value - lens_k``, the free coordinates are
    ``X_i = lens_i + t0 d_i / d_k = (lens_i A_k + t0 A_i) p / (A_k p)``: one
    ``cv2.perspectiveTransform`` pass. The failure tests need only ``d_k = A_k p``: a ray whose
    ``d_k`` has the sign of t0 and exceeds ``2 tol |A|_F max|p|`` (>= twice the parallel
    threshold ``tol |d|``) is neither parallel nor behind; the few others get the tests
    and the cut of :func:`cut_rays`, so that masks and results are those of the general path.
    ``uv`` is overwritten (the caller's own copy). Returns ``(out, failed, masks)``, or None,
    with ``uv`` untouched, when the bounds that this relies on may not hold (a plane through the
    lens, pixels or camera so large or small that d or the homography's products could overflow
    or underflow).
    """
    n = uv.shape[0]
    t0 = value - lens[k]
    if n == 0 or not t0:
        return None
    m = cv2.norm(uv, cv2.NORM_INF)  # max |u|, |v|
    dmax = float(np.linalg.norm(A)) * np.sqrt(2.0 * m * m + 1.0)  # >= |d| for every pixel
    scale = max(float(np.abs(lens).max()), abs(t0))
    if not (1e-100 < dmax < 1e100 and abs(t0) > 1e-200 * dmax and scale < 1e200):
        return None
    threshold = 2.0 * tol * dmax
    dk = uv @ A[k, :2]
    dk += A[k, 2]
    clear = dk > threshold if t0 > 0 else dk < -threshold
    i, j = (c for c in range(3) if c != k)
    rest = None if clear.all() else np.flatnonzero(~clear)
    # the rays near the parallel threshold or behind: the tests and the cut of cut_rays
    sub = None if rest is None else cut_rays(A, lens, uv[rest], k, np.full(rest.size, value), tol)
    # scaled so that |w| = s |d_k| > 2 FLT_EPSILON for every clear ray (and no product overflows)
    H = np.stack([lens[i] * A[k] + t0 * A[i], lens[j] * A[k] + t0 * A[j], A[k]])
    H *= 2.0 * _CV_MIN_W / threshold
    free = uv.reshape(n, 1, 2)
    cv2.perspectiveTransform(free, H, dst=free)  # in place: uv now holds (X_i, X_j)
    out = np.empty((n, 3))
    out[:, k] = value
    cv2.mixChannels([free], [out.reshape(n, 1, 3)], [0, i, 1, j])
    if sub is None:
        none = np.zeros(n, bool)
        return out, none, lambda: (none, none)
    sub_out, sub_failed, sub_masks = sub
    out[rest] = sub_out
    failed = np.zeros(n, bool)
    failed[rest] = sub_failed
    parallel, behind = np.zeros(n, bool), np.zeros(n, bool)
    parallel[rest], behind[rest] = sub_masks()
    return out, failed, lambda: (parallel, behind)
