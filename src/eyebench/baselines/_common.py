"""Helpers shared by the baselines: scaling, camera centres and projection with a P.

The failure policy (``errors="raise" | "mask"``) is the project's, :mod:`eyebench._failures`.
"""

from __future__ import annotations

import numpy as np

from eyebench._checks import check_matrix
from eyebench._errors import DegenerateGeometryError


def scale_projection(P: np.ndarray) -> np.ndarray:
    """Scale P, shape (..., 3, 4), to ``P[2, 3] = 1``, or to unit Frobenius norm when a34 = 0.

    The same rule as :func:`eyebench.paper.projection_matrix`: a34 = 1 is the paper's
    normalisation; it is impossible when the base origin lies on the camera's principal plane.

    Raises
    ------
    DegenerateGeometryError
        P is zero or not finite (no camera).
    """
    with np.errstate(all="ignore"):  # checked below
        peak = np.abs(P).max(axis=(-2, -1))
        Pu = P / peak[..., None, None]  # unit peak first, so that the norm cannot overflow
        a34 = Pu[..., 2, 3]
        norm = np.linalg.norm(Pu, axis=(-2, -1))
        finite = np.abs(a34) > 1e-12 * norm
        scale = np.where(finite, a34, norm)
        out = Pu / scale[..., None, None]
    if not (np.all(peak > 0) and np.all(np.isfinite(out))):
        raise DegenerateGeometryError("projection matrix: zero or not finite, it is no camera")
    return out


def check_projection(P, name: str = "P") -> np.ndarray:
    """A finite, non-zero (3, 4) projection matrix, rescaled to unit largest entry.

    Pixels, rays and camera centres do not depend on the scale of P; rescaling keeps the
    arithmetic on huge or tiny P from overflowing.
    """
    P = check_matrix(P, name, (3, 4))
    peak = np.abs(P).max()
    if not peak > 0:
        raise DegenerateGeometryError(f"{name}: the projection matrix is zero, it is no camera")
    return P / peak


def camera_centre(P: np.ndarray) -> np.ndarray:
    """Camera centre of a finite camera, shape (3,), mm: ``-M^-1 p4`` with ``P = [M | p4]``.

    Raises
    ------
    DegenerateGeometryError
        M is singular (an affine camera: its centre is at infinity).
    """
    M = P[:, :3]
    with np.errstate(all="ignore"):  # cond of a zero block is NaN, rejected below
        cond = np.linalg.cond(M)
        C = -np.linalg.solve(M, P[:, 3]) if cond <= 1e12 else None
    if C is None:
        raise DegenerateGeometryError(
            "projection matrix: its left 3x3 block is singular, the camera centre is at infinity"
        )
    if not np.all(np.isfinite(C)):
        raise DegenerateGeometryError("projection matrix: its camera centre is not representable")
    return C


def homogeneous(points: np.ndarray) -> np.ndarray:
    """Append a column of ones: (..., N, 3) -> (..., N, 4)."""
    return np.concatenate([points, np.ones((*points.shape[:-1], 1))], axis=-1)


def project(P: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Pixels of points under P (no cheirality check): (3, 4), (N, 3) -> (N, 2)."""
    x = homogeneous(points) @ np.swapaxes(P, -1, -2)
    return x[..., :2] / x[..., 2:]
