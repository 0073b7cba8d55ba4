"""Noise and model mismatch applied to true scene data.

- Gaussian pixel noise on image points (sigma in px, independent in u and v).
- Radial lens distortion, a model the paper lacks: OpenCV's
  ``x_d = x (1 + k1 r^2 + k2 r^4)`` on normalised image coordinates ``x = K^-1 (u, v, 1)``
  (no tangential terms), applied to undistorted true pixels.
- An error in the "known" coordinate of section 2.2 / 3.2 (Gaussian, mm).
- Joint-angle noise (Gaussian, rad), the robot's encoder and calibration error.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from eyebench._checks import check_array, check_matrix, check_scalar, check_uv
from eyebench._errors import DegenerateGeometryError
from eyebench.paper import PaperCamera
from eyebench.scenes._validate import check_rng
from eyebench.scenes.cameras import Intrinsics, _K_from

__all__ = ["add_pixel_noise", "distort_radial", "joint_noise", "perturb"]


def _check_sigma(sigma, name: str = "sigma") -> float:
    sigma = check_scalar(sigma, name)
    if sigma < 0:
        raise ValueError(f"{name}: expected a standard deviation >= 0, got {sigma}")
    return sigma


def add_pixel_noise(uv: ArrayLike, sigma: float, rng: np.random.Generator) -> np.ndarray:
    """Add independent Gaussian noise to pixel coordinates.

    Parameters
    ----------
    uv : array-like, shape (..., N, 2), pixels
    sigma : float, px
        Standard deviation per coordinate, >= 0.
    rng : numpy.random.Generator

    Returns
    -------
    uv_noisy : ndarray, same shape as ``uv``, pixels
    """
    uv = check_uv(uv, batch=True)
    sigma = _check_sigma(sigma)
    rng = check_rng(rng)
    return uv + sigma * rng.standard_normal(uv.shape)


def _camera_matrix(cam_or_K) -> np.ndarray:
    if isinstance(cam_or_K, PaperCamera | Intrinsics):
        c = cam_or_K
        return _K_from(c.f, c.Ku, c.Kv, c.u0, c.v0)
    K = check_matrix(cam_or_K, "cam_or_K", (3, 3))
    if not np.allclose(K[2], [0.0, 0.0, 1.0]) or abs(np.linalg.det(K)) < 1e-12:
        raise ValueError("cam_or_K: expected an invertible camera matrix with last row (0, 0, 1)")
    return K


def distort_radial(
    cam_or_K: PaperCamera | Intrinsics | ArrayLike, uv: ArrayLike, k1: float, k2: float = 0.0
) -> np.ndarray:
    """Apply radial lens distortion to undistorted pixels (OpenCV's radial model).

    ``(x, y, 1) = K^-1 (u, v, 1)``, ``r^2 = x^2 + y^2``,
    ``(x_d, y_d) = (x, y) (1 + k1 r^2 + k2 r^4)``, ``(u_d, v_d, 1) = K (x_d, y_d, 1)``;
    identical to ``cv2.projectPoints`` with ``distCoeffs = (k1, k2, 0, 0)``.

    Parameters
    ----------
    cam_or_K : PaperCamera, Intrinsics or array-like, shape (3, 3)
        The camera, or its OpenCV matrix ``K`` (``fx = Ku f``, ``fy = -Kv f``).
    uv : array-like, shape (..., N, 2), pixels
        True (undistorted) pixels.
    k1 : float
        Coefficient of ``r^2`` (normalised coordinates, dimensionless); < 0 is barrel.
    k2 : float
        Coefficient of ``r^4``.

    Returns
    -------
    uv_distorted : ndarray, same shape as ``uv``, pixels

    Raises
    ------
    DegenerateGeometryError
        If a distorted pixel overflows to a non-finite value.
    """
    K = _camera_matrix(cam_or_K)
    uv = check_uv(uv, batch=True)
    k1 = check_scalar(k1, "k1")
    k2 = check_scalar(k2, "k2")
    homog = np.concatenate([uv, np.ones(uv.shape[:-1] + (1,))], axis=-1)
    # Huge pixels or coefficients overflow r^2 or r^4; that is reported below, not warned.
    with np.errstate(over="ignore", invalid="ignore"):
        xy = (homog @ np.linalg.inv(K).T)[..., :2]
        r2 = np.sum(xy**2, axis=-1, keepdims=True)
        xy_d = xy * (1.0 + k1 * r2 + k2 * r2**2)
        uv_d = xy_d @ K[:2, :2].T + K[:2, 2]
    if not np.all(np.isfinite(uv_d)):
        bad = int(np.sum(~np.isfinite(uv_d).all(axis=-1)))
        raise DegenerateGeometryError(
            f"distort_radial: {bad} pixel(s) distort to non-finite values "
            f"(pixels or k1 = {k1:g}, k2 = {k2:g} too large)"
        )
    return uv_d


def perturb(value: float | ArrayLike, sigma: float, rng: np.random.Generator) -> float | np.ndarray:
    """Add Gaussian error to a "known" coordinate (or array of them).

    Parameters
    ----------
    value : float or array-like, mm
    sigma : float, mm
        Standard deviation, >= 0.
    rng : numpy.random.Generator

    Returns
    -------
    float or ndarray
        A float for a scalar ``value``, else an array of the same shape.
    """
    sigma = _check_sigma(sigma)
    rng = check_rng(rng)
    if np.ndim(value) == 0:
        return check_scalar(value, "value") + sigma * float(rng.standard_normal())
    arr = check_array(value, "value", (-1,), batch=True)
    return arr + sigma * rng.standard_normal(arr.shape)


def joint_noise(q: ArrayLike, sigma: float | ArrayLike, rng: np.random.Generator) -> np.ndarray:
    """Add independent Gaussian noise to joint angles.

    Parameters
    ----------
    q : array-like, shape (..., n), rad
    sigma : float or array-like, shape (n,), rad
        Standard deviation, the same for all joints or one per joint, >= 0.
    rng : numpy.random.Generator

    Returns
    -------
    q_noisy : ndarray, shape (..., n), rad
    """
    q = check_array(q, "q", (-1,), batch=True)
    rng = check_rng(rng)
    if np.ndim(sigma) == 0:
        s = np.full(q.shape[-1], _check_sigma(sigma))
    else:
        s = check_array(sigma, "sigma", (q.shape[-1],))
        if np.any(s < 0):
            raise ValueError(f"sigma: expected standard deviations >= 0, got {s}")
    return q + s * rng.standard_normal(q.shape)
