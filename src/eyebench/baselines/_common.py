"""Helpers shared by the baselines: scaling, camera centres and projection with a P.

The failure policy (``errors="raise" | "mask"``) is the project's, :mod:`eyebench._failures`.
"""

from __future__ import annotations

import numpy as np

from eyebench._errors import DegenerateGeometryError


def scale_projection(P: np.ndarray) -> np.ndarray:
    """Scale P, shape (..., 3, 4), to ``P[2, 3] = 1``, or to unit Frobenius norm when a34 = 0.

    The same rule as :func:`eyebench.paper.projection_matrix`: a34 = 1 is the paper's
    normalisation; it is impossible when the base origin lies on the camera's principal plane.
    """
    a34 = P[..., 2, 3]
    norm = np.linalg.norm(P, axis=(-2, -1))
    finite = np.abs(a34) > 1e-12 * norm
    scale = np.where(finite, a34, norm)
    return P / scale[..., None, None]


def camera_centre(P: np.ndarray) -> np.ndarray:
    """Camera centre of a finite camera, shape (3,), mm: ``-M^-1 p4`` with ``P = [M | p4]``.

    Raises
    ------
    DegenerateGeometryError
        M is singular (an affine camera: its centre is at infinity).
    """
    M = P[:, :3]
    if np.linalg.cond(M) > 1e12:
        raise DegenerateGeometryError(
            "projection matrix: its left 3x3 block is singular, the camera centre is at infinity"
        )
    return -np.linalg.solve(M, P[:, 3])


def homogeneous(points: np.ndarray) -> np.ndarray:
    """Append a column of ones: (..., N, 3) -> (..., N, 4)."""
    return np.concatenate([points, np.ones((*points.shape[:-1], 1))], axis=-1)


def project(P: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Pixels of points under P (no cheirality check): (3, 4), (N, 3) -> (N, 2)."""
    x = homogeneous(points) @ np.swapaxes(P, -1, -2)
    return x[..., :2] / x[..., 2:]
