"""Section 2 of Li, Wu & Fan (1990): the eye-in-hand object-image relations.

Conventions (also in ``docs/conventions.md``)
---------------------------------------------
- Lengths in mm, angles in radians, ``Ku``/``Kv`` in px/mm, ``u0``/``v0`` in px.
- The paper's camera frame has its origin at the lens centre, the optical axis along camera
  **+Y**, image x' along camera X and image z' along camera Z; the image plane lies at distance
  ``f`` in front of the lens, so an image point is the camera-frame point ``(x', f, z')``.
- A point with camera coordinates (Xc, Yc, Zc), Yc > 0, images at ``x' = f Xc / Yc``,
  ``z' = f Zc / Yc`` and pixel ``u = u0 + Ku x'``, ``v = v0 + Kv z'``.
- Camera-to-base rotation ``R = T1(theta) T2(phi) T3(psi)`` with the matrices exactly as
  printed in section 2.1: T1 an active rotation about Z by theta, T2 about X by phi and
  ``T3 = [[c, 0, -s], [0, 1, 0], [s, 0, c]]``, an active rotation about Y by **-psi**.
- ``mu`` is the translation to the lens position ``(x_l, y_l, z_l)`` in base, so
  ``p_base = lens + R p_cam`` and ``cam2base = [[R, lens], [0, 1]]``.

What is as printed and what is corrected
----------------------------------------
``pixel_to_base_matrix`` is the paper's ``mu T1 T2 T3 D`` (with the evident intent of the
garbled D matrix); with ``psi_zero=True`` it is eq. (2-1) typed entry by entry.
``backproject(..., variant="printed")`` is the paper's *method* of eqs. (2-2)-(2-8): the
back-projection line is ``lambda (x0, y0, z0)``, a line through the **base origin** and the
image point, with the paper's separate cases for a known coordinate equal to zero.
``variant="corrected"`` is the ray from the lens through the image point. See
``docs/paper-errata.md`` for each erratum, the condition under which the variants agree, and
the closed form of their difference.
"""

from __future__ import annotations

import numbers
import warnings
from dataclasses import dataclass

import cv2
import numpy as np
from scipy.spatial.transform import Rotation

from eyebench._checks import (
    check_array,
    check_axis,
    check_choice,
    check_matrix,
    check_points,
    check_scalar,
    check_uv,
    check_values,
)
from eyebench._failures import ERRORS, finish, finish_lazy, quiet_numerics

VARIANTS = ("printed", "corrected")

# A ray is "parallel" to the known plane when its direction component along the plane normal
# is below this fraction of its length: the cut would then lie ~1e12 ray lengths away.
PARALLEL_TOL = 1e-12


@dataclass(frozen=True)
class PaperCamera:
    """A camera in the paper's parametrisation.

    Parameters
    ----------
    theta, phi, psi : float, radians
        The rotation angles of T1 (about Z), T2 (about X) and T3 (about Y, by -psi).
    lens : tuple of 3 floats, mm
        The lens centre ``(x_l, y_l, z_l)`` in the base frame.
    f : float, mm
        Image distance of the lens (``f = (mu + 1) F``, see :func:`image_distance`).
    Ku, Kv : float, px/mm
        Pixels per millimetre along image x' and z' (``Kv < 0`` when v grows downwards).
    u0, v0 : float, px
        The pixel of the image origin (the principal point).
    """

    theta: float
    phi: float
    psi: float
    lens: tuple[float, float, float]
    f: float
    Ku: float
    Kv: float
    u0: float
    v0: float

    def __post_init__(self) -> None:
        for name in ("theta", "phi", "psi", "u0", "v0"):
            object.__setattr__(self, name, check_scalar(getattr(self, name), name))
        object.__setattr__(self, "f", check_scalar(self.f, "f", positive=True))
        for name in ("Ku", "Kv"):
            object.__setattr__(self, name, check_scalar(getattr(self, name), name, nonzero=True))
        lens = check_array(self.lens, "lens", (3,))
        object.__setattr__(self, "lens", tuple(float(c) for c in lens))

    @property
    def lens_array(self) -> np.ndarray:
        """The lens centre in base, shape (3,), mm."""
        return np.array(self.lens)

    @property
    def R(self) -> np.ndarray:
        """Camera-to-base rotation ``T1 T2 T3``, shape (3, 3)."""
        return rotation(self.theta, self.phi, self.psi)

    @property
    def cam2base(self) -> np.ndarray:
        """Camera-to-base homogeneous transform, shape (4, 4)."""
        T = np.eye(4)
        T[:3, :3] = self.R
        T[:3, 3] = self.lens
        return T


def image_distance(F: float, magnification: float) -> float:
    """Image distance of a thin lens, ``f = (mu + 1) F`` (section 2.1).

    Parameters
    ----------
    F : float, mm
        Focal length of the lens.
    magnification : float
        The magnification mu (image size over object size), >= 0.
    """
    F = check_scalar(F, "F", positive=True)
    mu = check_scalar(magnification, "magnification")
    if mu < 0:
        raise ValueError(f"magnification: expected a value >= 0, got {mu}")
    return (mu + 1.0) * F


def _T1(theta: float) -> np.ndarray:
    c, s = np.cos(theta), np.sin(theta)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _T2(phi: float) -> np.ndarray:
    c, s = np.cos(phi), np.sin(phi)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _T3(psi: float) -> np.ndarray:
    c, s = np.cos(psi), np.sin(psi)
    return np.array([[c, 0.0, -s], [0.0, 1.0, 0.0], [s, 0.0, c]])


def rotation(theta: float, phi: float, psi: float) -> np.ndarray:
    """The paper's camera-to-base rotation ``T1(theta) T2(phi) T3(psi)``, shape (3, 3).

    The matrices are typed exactly as printed in section 2.1.
    """
    theta = check_scalar(theta, "theta")
    phi = check_scalar(phi, "phi")
    psi = check_scalar(psi, "psi")
    return _T1(theta) @ _T2(phi) @ _T3(psi)


matrix_from_paper_angles = rotation


def paper_angles_from_matrix(R) -> tuple[float, float, float]:
    """The paper's (theta, phi, psi) of a camera-to-base rotation matrix.

    ``T1 T2 T3 = Rz(theta) Rx(phi) Ry(-psi)`` is scipy's intrinsic "ZXY" Euler sequence with
    the last angle negated. phi is returned in [-pi/2, pi/2]; at phi = +-pi/2 (optical axis
    along base Z) theta and psi are not unique and scipy's choice is returned.
    """
    R = check_matrix(R, "R", (3, 3))
    if not np.allclose(R @ R.T, np.eye(3), atol=1e-9) or np.linalg.det(R) <= 0:
        raise ValueError("R: expected a proper rotation matrix (orthonormal, det = +1)")
    with warnings.catch_warnings():
        # at phi = +-pi/2 scipy warns of gimbal lock; the choice it makes is documented above
        # and round-trips exactly (tests/test_paper_eye_in_hand.py)
        warnings.simplefilter("ignore", UserWarning)
        theta, phi, minus_psi = Rotation.from_matrix(R).as_euler("ZXY")
    return float(theta), float(phi), float(-minus_psi)


def paper_camera_from_cam2base(cam2base, f: float, Ku: float, Kv: float, u0: float, v0: float):
    """A :class:`PaperCamera` from a camera-to-base transform of the paper's camera frame.

    Parameters
    ----------
    cam2base : array-like, shape (4, 4)
        Pose of the paper camera frame (optical axis +Y) in base, mm.
    f, Ku, Kv, u0, v0 : float
        Intrinsics as in :class:`PaperCamera`.
    """
    T = check_matrix(cam2base, "cam2base", (4, 4))
    theta, phi, psi = paper_angles_from_matrix(T[:3, :3])
    return PaperCamera(theta, phi, psi, tuple(T[:3, 3]), f, Ku, Kv, u0, v0)


# Columns: the OpenCV camera axes (x right, y down, z optical) in the paper camera frame.
PAPER_CAM_FROM_CV = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])


def opencv_from_paper(cam: PaperCamera) -> tuple[np.ndarray, np.ndarray]:
    """OpenCV intrinsics and camera pose of a paper camera.

    Returns
    -------
    K : ndarray, shape (3, 3)
        ``[[Ku f, 0, u0], [0, -Kv f, v0], [0, 0, 1]]``.
    cam2base_cv : ndarray, shape (4, 4)
        Pose of the OpenCV camera frame in base.
    """
    K = np.array([[cam.Ku * cam.f, 0.0, cam.u0], [0.0, -cam.Kv * cam.f, cam.v0], [0.0, 0.0, 1.0]])
    T = cam.cam2base
    T[:3, :3] = T[:3, :3] @ PAPER_CAM_FROM_CV
    return K, T


def paper_from_opencv(K, cam2base_cv, f: float) -> PaperCamera:
    """The inverse of :func:`opencv_from_paper` for a zero-skew K and a given image distance f."""
    K = check_matrix(K, "K", (3, 3))
    T = check_matrix(cam2base_cv, "cam2base_cv", (4, 4))
    f = check_scalar(f, "f", positive=True)
    if abs(K[0, 1]) > 1e-12 * abs(K[0, 0]) or not np.allclose(K[2], [0, 0, 1]):
        raise ValueError(
            "K: the paper's model has no skew; expected K[0, 1] = 0 and K[2] = (0, 0, 1)"
        )
    T = T.copy()
    T[:3, :3] = T[:3, :3] @ PAPER_CAM_FROM_CV.T
    return paper_camera_from_cam2base(T, f, K[0, 0] / f, -K[1, 1] / f, K[0, 2], K[1, 2])


@quiet_numerics
def projection_matrix(cam: PaperCamera) -> np.ndarray:
    """The 3x4 pixel projection matrix of a paper camera (homogeneous base -> (t u, t v, t)).

    Scaled so that ``P[2, 3] = 1`` (the paper's a34 = 1), or to unit Frobenius norm when the
    base origin lies on the camera's principal plane (then a34 = 0 and cannot be 1).
    """
    # rows of the intrinsic map from camera (X, Y, Z) to (t u, t v, t), t = Y
    A = np.array([[cam.Ku * cam.f, cam.u0, 0.0], [0.0, cam.v0, cam.Kv * cam.f], [0.0, 1.0, 0.0]])
    Rt = cam.R.T
    P = A @ np.hstack([Rt, -(Rt @ cam.lens_array)[:, None]])
    scale = P[2, 3]
    if abs(scale) > 1e-12 * np.linalg.norm(P):
        return P / scale
    return P / np.linalg.norm(P)


def D_matrix(cam: PaperCamera) -> np.ndarray:
    """The paper's D: ``(u, f, v, 1) -> (x', f, z', 1)``, shape (4, 4).

    The printed D is a garbled 5x4 array (erratum E1); this is its evident intent.
    """
    return np.array(
        [
            [1.0 / cam.Ku, 0.0, 0.0, -cam.u0 / cam.Ku],
            [0.0, 1.0, 0.0, 0.0],
            [0.0, 0.0, 1.0 / cam.Kv, -cam.v0 / cam.Kv],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


def _mu(cam: PaperCamera) -> np.ndarray:
    M = np.eye(4)
    M[:3, 3] = cam.lens
    return M


def _homogeneous(R3: np.ndarray) -> np.ndarray:
    M = np.eye(4)
    M[:3, :3] = R3
    return M


def eq_2_1(cam: PaperCamera) -> np.ndarray:
    """Eq. (2-1) typed entry by entry: ``mu T1 T2 D`` for psi = 0, shape (4, 4).

    The camera's own psi is ignored: this is the paper's simplification.
    """
    ct, st = np.cos(cam.theta), np.sin(cam.theta)
    cp, sp = np.cos(cam.phi), np.sin(cam.phi)
    Ku, Kv, u0, v0 = cam.Ku, cam.Kv, cam.u0, cam.v0
    xl, yl, zl = cam.lens
    return np.array(
        [
            [ct / Ku, -st * cp, st * sp / Kv, -u0 / Ku * ct - v0 / Kv * st * sp + xl],
            [st / Ku, ct * cp, -ct * sp / Kv, -u0 / Ku * st - v0 / Kv * (-ct * sp) + yl],
            [0.0, sp, cp / Kv, -v0 / Kv * cp + zl],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


def pixel_to_base_matrix(cam: PaperCamera, psi_zero: bool = False) -> np.ndarray:
    """The paper's ``mu T1 T2 T3 D``, mapping ``(u, f, v, 1)`` to the image point in base.

    Parameters
    ----------
    cam : PaperCamera
    psi_zero : bool
        If True, eq. (2-1): the paper's simplification psi = 0, whatever ``cam.psi`` is.

    Returns
    -------
    ndarray, shape (4, 4)
    """
    if not isinstance(cam, PaperCamera):
        raise ValueError(f"cam: expected a PaperCamera, got {type(cam).__name__}")
    if psi_zero:
        return eq_2_1(cam)
    T123 = _homogeneous(_T1(cam.theta) @ _T2(cam.phi) @ _T3(cam.psi))
    return _mu(cam) @ T123 @ D_matrix(cam)


@quiet_numerics
def image_point_in_base(cam: PaperCamera, uv, psi_zero: bool = False) -> np.ndarray:
    """The base coordinates ``(x0, y0, z0)`` of the image point ``(u, f, v)``.

    Parameters
    ----------
    cam : PaperCamera
    uv : array-like, shape (N, 2), pixels
    psi_zero : bool
        Use eq. (2-1) (psi = 0) instead of the full chain.

    Returns
    -------
    ndarray, shape (N, 3), mm
    """
    uv = check_uv(uv)
    M = pixel_to_base_matrix(cam, psi_zero)
    p0 = uv[:, :1] * M[:3, 0] + cam.f * M[:3, 1] + uv[:, 1:] * M[:3, 2] + M[:3, 3]
    if not np.all(np.isfinite(p0)):
        raise ValueError("image_point_in_base: result not finite (pixels or camera too large)")
    return p0


@quiet_numerics
def project(cam: PaperCamera, points, errors: str = "raise"):
    """Pixels of base points: the forward model of section 2.

    Parameters
    ----------
    cam : PaperCamera
    points : array-like, shape (N, 3), mm, base frame
    errors : "raise" | "mask"
        With "mask", return ``(uv, ok)``; points behind or on the lens plane are NaN, not ok.

    Returns
    -------
    uv : ndarray, shape (N, 2), pixels
    """
    check_choice(errors, "errors", ERRORS)
    points = check_points(points)
    pc = (points - cam.lens_array) @ cam.R  # rows R^T (p - lens)
    Y = pc[:, 1]
    behind = ~(Y > 0)
    with np.errstate(divide="ignore", invalid="ignore"):
        uv = np.column_stack(
            [cam.u0 + cam.Ku * cam.f * pc[:, 0] / Y, cam.v0 + cam.Kv * cam.f * pc[:, 2] / Y]
        )
    return finish(uv, errors, [(behind, "point behind the camera or on its lens plane")])


@quiet_numerics
def backproject(
    cam: PaperCamera,
    uv,
    axis: str,
    value,
    variant: str,
    psi_zero: bool = False,
    errors: str = "raise",
):
    """Base coordinates of image points whose ``axis`` coordinate is known, eqs. (2-2)-(2-8).

    Parameters
    ----------
    cam : PaperCamera
    uv : array-like, shape (N, 2), pixels
    axis : "x" | "y" | "z"
        The base coordinate that is known.
    value : float or array-like, shape (N,), mm
        The known coordinate.
    variant : "printed" | "corrected"
        "printed": the paper's line ``lambda (x0, y0, z0)`` through the base origin, cut by the
        plane ``axis = value`` (eqs. 2-3 .. 2-8), and for ``value == 0`` the paper's separate
        case, which returns the image point's other two coordinates.
        "corrected": the ray from the lens through the image point, cut by the plane.
    psi_zero : bool
        Use eq. (2-1) (psi = 0) for the image point instead of the full chain.
    errors : "raise" | "mask"
        What to do with degenerate points (ray parallel to the plane, cut behind the camera,
        image point on the plane through the base origin for "printed"): raise
        DegenerateGeometryError, or return ``(points, ok)`` with failed rows NaN.

    Returns
    -------
    ndarray, shape (N, 3), mm
    """
    k = check_axis(axis)
    check_choice(variant, "variant", VARIANTS)
    check_choice(errors, "errors", ERRORS)
    if variant == "corrected":
        return _backproject_corrected(cam, uv, k, axis, value, psi_zero, errors)
    p0 = image_point_in_base(cam, uv, psi_zero)
    value = check_values(value, p0.shape[0])
    return _backproject_printed(p0, k, value, errors)


def _backproject_corrected(cam, uv, k: int, axis: str, value, psi_zero: bool, errors: str):
    """The ray from the lens through the image point, cut by the plane ``axis = value``.

    The ray direction ``d = p0 - lens = A (u, v, 1)`` is affine in the pixel, with ``A`` the
    columns of ``mu T1 T2 T3 D`` (less the lens). For a scalar ``value`` the cut is a homography
    of the pixel, :func:`_cut_plane` (one OpenCV pass); for per-point values, or inputs so large
    or small that the homography's bounds do not hold, :func:`_cut_rays`.
    """
    uv = check_uv(uv)
    n = uv.shape[0]
    scalar = _scalar_value(value, n)
    values = check_values(value, n) if scalar is None else None
    M = pixel_to_base_matrix(cam, psi_zero)
    lens = cam.lens_array
    A = np.column_stack([M[:3, 0], M[:3, 2], cam.f * M[:3, 1] + M[:3, 3] - lens])
    cut = None if scalar is None else _cut_plane(A, lens, uv, k, scalar)
    if cut is None:
        cut = _cut_rays(A, lens, uv, k, np.full(n, scalar) if values is None else values)
    out, failed, masks = cut
    return finish_lazy(
        out,
        errors,
        failed,
        lambda: [
            (masks()[0], f"ray parallel to the known plane {axis} = value"),
            (masks()[1], f"the plane {axis} = value lies behind the camera along the ray"),
        ],
    )


def _scalar_value(value, n: int) -> float | None:
    """``value`` as a float if it is a real scalar, else None; the errors of ``check_values``."""
    if not isinstance(value, numbers.Real | np.ndarray) or np.ndim(value) != 0:
        return None
    try:
        return float(check_values(value, 1)[0])
    except ValueError:
        check_values(value, n)  # the message names the count, as for the broadcast array
        raise


def _ray_masks(D: np.ndarray, k: int, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(parallel, behind)`` of rays with directions ``D`` (3, m) and parameters ``t`` (m,)."""
    dk = D[k]
    parallel = dk * dk <= PARALLEL_TOL**2 * np.einsum("ij,ij->j", D, D)
    return parallel, ~parallel & ~(t > 0)


def _cut_rays(A: np.ndarray, lens: np.ndarray, uv: np.ndarray, k: int, value: np.ndarray):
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
    parallel, behind = _ray_masks(D, k, t)
    for j in range(3):
        if j != k:
            row = D[j]
            row *= t
            row += lens[j]
            out[:, j] = row
    return out, parallel | behind, lambda: (parallel, behind)


# Smallest |w| for which cv2.perspectiveTransform divides; it returns 0 below (FLT_EPSILON).
_CV_MIN_W = float(np.finfo(np.float32).eps)


def _cut_plane(A: np.ndarray, lens: np.ndarray, uv: np.ndarray, k: int, value: float):
    """The cut of every ray with the plane ``axis = value`` as a homography of the pixel.

    With ``p = (u, v, 1)``, ``d = A p`` and ``t0 = value - lens_k``, the free coordinates are
    ``X_i = lens_i + t0 d_i / d_k = (lens_i A_k + t0 A_i) p / (A_k p)``: one
    ``cv2.perspectiveTransform`` pass. The failure tests need only ``d_k = A_k p``: a ray whose
    ``d_k`` has the sign of t0 and exceeds ``2 PARALLEL_TOL |A|_F max|p|`` (>= twice the parallel
    threshold ``PARALLEL_TOL |d|``) is neither parallel nor behind; the few others get the tests
    and the cut of :func:`_cut_rays`, so that masks and results are those of the general path.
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
    threshold = 2.0 * PARALLEL_TOL * dmax
    dk = uv @ A[k, :2]
    dk += A[k, 2]
    clear = dk > threshold if t0 > 0 else dk < -threshold
    i, j = (c for c in range(3) if c != k)
    rest = None if clear.all() else np.flatnonzero(~clear)
    # the rays near the parallel threshold or behind: the tests and the cut of _cut_rays
    sub = None if rest is None else _cut_rays(A, lens, uv[rest], k, np.full(rest.size, value))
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


def _backproject_printed(p0: np.ndarray, k: int, value: np.ndarray, errors: str):
    zero = value == 0
    pk = p0[:, k]
    # lambda = value / p0_k is undefined when the image point lies on the plane axis = 0
    undefined = ~zero & (np.abs(pk) <= PARALLEL_TOL * np.linalg.norm(p0, axis=1))
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        lam = np.where(zero, 1.0, value / pk)
        out = lam[:, None] * p0  # eqs (2-3)..(2-8); for value == 0 the paper keeps (x0, y0, z0)
    out[:, k] = value
    return finish(
        out,
        errors,
        [
            (
                undefined,
                "printed formula divides by zero: the image point lies on the plane "
                "through the base origin",
            )
        ],
    )
