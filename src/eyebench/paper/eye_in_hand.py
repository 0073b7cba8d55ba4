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

How to read the back-projection
-------------------------------
:func:`printed_line_cut` is eqs. (2-2)-(2-8) line by line, axis by axis, and
:func:`corrected_ray_cut` the corrected ray, both in plain numpy: the reference. For the corrected
variant :func:`backproject` hands float64 C-ordered pixels (and a float or float64 (N,) value)
to the C kernel of :mod:`eyebench.paper._small`, which computes :func:`pixel_to_base_matrix`
from the camera's angles on every call and then :func:`corrected_ray_cut`, at every size
(:data:`C_PIXELS`). Other input is checked, with the usual ValueError messages, and cut by
:func:`corrected_ray_cut` up to :data:`SMALL_PIXELS` pixels, above by the kernels of
:mod:`eyebench.paper._kernels` (the cut as one homography of the pixel). All paths compute the
same numbers (tested to 1e-9 with identical failure masks, ``tests/test_kernels_batched.py``,
``tests/test_kernels_small.py``); the printed variant is numpy only. The frame change to
OpenCV's camera is written once, :data:`PAPER_CAM_FROM_CV`, and applied by
:func:`cv_from_paper_pose` / :func:`paper_from_cv_pose`.
"""

from __future__ import annotations

import functools
import math
import numbers
import sys
import warnings
from dataclasses import dataclass
from typing import Literal, overload

import numpy as np

from eyebench._checks import (
    AXES,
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
from eyebench._rotation import rotation_from_matrix
from eyebench.paper import _kernels, _small

VARIANTS = ("printed", "corrected")

# A ray is "parallel" to the known plane when its direction component along the plane normal
# is below this fraction of its length: the cut would then lie ~1e12 ray lengths away.
PARALLEL_TOL = 1e-12
#: Largest number of pixels that :func:`backproject` ("corrected") cuts with the C kernel
#: :mod:`eyebench.paper._small` (float64 C-ordered pixels, a float or float64 (N,) value): no
#: limit, since it was measured no slower than the numpy kernels at every size from 10 to 10^6
#: pixels (docs/performance.md).
C_PIXELS = sys.maxsize
#: Largest number of pixels that the numpy path of :func:`backproject` ("corrected") cuts with
#: the readable form :func:`corrected_ray_cut`; above it, the kernels (docs/performance.md).
SMALL_PIXELS = 512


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
        """Camera-to-base rotation ``T1 T2 T3``, shape (3, 3) (a new array on every call)."""
        return self._cam2base[:3, :3].copy()

    @property
    def cam2base(self) -> np.ndarray:
        """Camera-to-base homogeneous transform, shape (4, 4) (a new array on every call)."""
        return self._cam2base.copy()

    @functools.cached_property
    def _cam2base(self) -> np.ndarray:
        # built once per camera (the fields are frozen): a measurement asks for it many times
        T = np.eye(4)
        # the angles were checked by __post_init__: the product of :func:`rotation` unchecked
        T[:3, :3] = _T1(self.theta) @ _T2(self.phi) @ _T3(self.psi)
        T[:3, 3] = self.lens
        T.setflags(write=False)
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


_EYE3 = np.eye(3)
_EYE3.setflags(write=False)


def paper_angles_from_matrix(R) -> tuple[float, float, float]:
    """The paper's (theta, phi, psi) of a camera-to-base rotation matrix.

    ``T1 T2 T3 = Rz(theta) Rx(phi) Ry(-psi)`` is scipy's intrinsic "ZXY" Euler sequence with
    the last angle negated. phi is returned in [-pi/2, pi/2]; at phi = +-pi/2 (optical axis
    along base Z) theta and psi are not unique and scipy's choice is returned.
    """
    R = check_matrix(R, "R", (3, 3))
    # np.allclose(R @ R.T, I, atol=1e-9) written out (isclose's test for finite values; inf
    # and NaN fail both): allclose's overhead is half the cost of a call
    if not (np.abs(R @ R.T - _EYE3) <= 1e-9 + 1e-5 * _EYE3).all() or np.linalg.det(R) <= 0:
        raise ValueError("R: expected a proper rotation matrix (orthonormal, det = +1)")
    with warnings.catch_warnings():
        # at phi = +-pi/2 scipy warns of gimbal lock; the choice it makes is documented above
        # and round-trips exactly (tests/test_paper_eye_in_hand.py)
        warnings.simplefilter("ignore", UserWarning)
        theta, phi, minus_psi = rotation_from_matrix(R).as_euler("ZXY")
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


#: The rotation from the OpenCV camera frame (x right, y down, z optical axis) to the paper's
#: camera frame (optical axis +Y, image x' along X, z' along Z): its columns are the OpenCV
#: axes in the paper frame, cv x = paper X, cv y = -paper Z, cv z = paper Y (docs/conventions.md).
#: The one place this fact is written; :func:`cv_from_paper_pose` and :func:`paper_from_cv_pose`
#: apply it, and every other module (scenes, hand-eye) calls them.
PAPER_CAM_FROM_CV = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])
PAPER_CAM_FROM_CV.setflags(write=False)


def cv_from_paper_pose(T_paper) -> np.ndarray:
    """Pose of the OpenCV camera frame from that of the paper camera frame.

    Parameters
    ----------
    T_paper : array-like, shape (..., 4, 4)
        ``cam2X`` of the paper camera frame (+Y optical axis), e.g. ``cam2base``; mm.

    Returns
    -------
    ndarray, shape (..., 4, 4)
        ``cam2X`` of the OpenCV camera frame: the rotation ``R @ PAPER_CAM_FROM_CV``, the same
        translation.
    """
    T = check_array(T_paper, "T_paper", (4, 4), batch=True)
    T[..., :3, :3] = T[..., :3, :3] @ PAPER_CAM_FROM_CV
    return T


def paper_from_cv_pose(T_cv) -> np.ndarray:
    """The inverse of :func:`cv_from_paper_pose`: the rotation ``R_cv @ PAPER_CAM_FROM_CV.T``.

    Parameters
    ----------
    T_cv : array-like, shape (..., 4, 4)
        ``cam2X`` of the OpenCV camera frame (z optical axis), e.g. ``cam2flange_cv``; mm.

    Returns
    -------
    ndarray, shape (..., 4, 4)
        ``cam2X`` of the paper camera frame (+Y optical axis).
    """
    T = check_array(T_cv, "T_cv", (4, 4), batch=True)
    T[..., :3, :3] = T[..., :3, :3] @ PAPER_CAM_FROM_CV.T
    return T


def opencv_from_paper(cam: PaperCamera) -> tuple[np.ndarray, np.ndarray]:
    """OpenCV intrinsics and camera pose of a paper camera.

    Returns
    -------
    K : ndarray, shape (3, 3)
        ``[[Ku f, 0, u0], [0, -Kv f, v0], [0, 0, 1]]``.
    cam2base_cv : ndarray, shape (4, 4)
        Pose of the OpenCV camera frame in base (:func:`cv_from_paper_pose`).
    """
    K = np.array([[cam.Ku * cam.f, 0.0, cam.u0], [0.0, -cam.Kv * cam.f, cam.v0], [0.0, 0.0, 1.0]])
    return K, cv_from_paper_pose(cam.cam2base)


def paper_from_opencv(K, cam2base_cv, f: float) -> PaperCamera:
    """The inverse of :func:`opencv_from_paper` for a zero-skew K and a given image distance f."""
    K = check_matrix(K, "K", (3, 3))
    T = check_matrix(cam2base_cv, "cam2base_cv", (4, 4))
    f = check_scalar(f, "f", positive=True)
    if abs(K[0, 1]) > 1e-12 * abs(K[0, 0]) or not np.allclose(K[2], [0, 0, 1]):
        raise ValueError(
            "K: the paper's model has no skew; expected K[0, 1] = 0 and K[2] = (0, 0, 1)"
        )
    T = paper_from_cv_pose(T)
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


@overload
def project(cam: PaperCamera, points, errors: Literal["raise"] = ...) -> np.ndarray: ...
@overload
def project(cam: PaperCamera, points, errors: Literal["mask"]) -> tuple[np.ndarray, np.ndarray]: ...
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


@overload
def backproject(
    cam: PaperCamera,
    uv,
    axis: str,
    value,
    variant: str,
    psi_zero: bool = False,
    errors: Literal["raise"] = ...,
) -> np.ndarray: ...
@overload
def backproject(
    cam: PaperCamera,
    uv,
    axis: str,
    value,
    variant: str,
    psi_zero: bool = False,
    *,
    errors: Literal["mask"],
) -> tuple[np.ndarray, np.ndarray]: ...
@overload
def backproject(
    cam: PaperCamera,
    uv,
    axis: str,
    value,
    variant: str,
    psi_zero: bool,
    errors: Literal["mask"],
) -> tuple[np.ndarray, np.ndarray]: ...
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

    Notes
    -----
    "corrected" is :func:`pixel_to_base_matrix` and :func:`corrected_ray_cut`. Up to
    :data:`C_PIXELS` pixels (float64 C-ordered, a float or float64 (N,) ``value``) the C kernel
    :mod:`eyebench.paper._small` computes both, the camera chain from the camera's angles on
    every call (a robot has a new pose in every image). Other inputs are checked and cut by
    :func:`corrected_ray_cut` up to :data:`SMALL_PIXELS` pixels, by the kernels of
    :mod:`eyebench.paper._kernels` above (docs/performance.md).
    """
    if (
        type(variant) is str
        and variant == "corrected"
        and type(errors) is str
        and errors in ERRORS
        and type(cam) is PaperCamera
        and type(axis) is str
        and (k := AXES.get(axis.lower())) is not None
        and type(uv) is np.ndarray
        and uv.ndim == 2
        and uv.shape[0] <= C_PIXELS
        and isinstance(value, float | np.ndarray)
    ):
        n = uv.shape[0]
        out = np.empty((n, 3))
        code = np.empty(n, np.uint8)
        status = _small.backproject(cam, psi_zero, uv, k, value, out, code, PARALLEL_TOL)
        if status == _small.ALL_OK:
            return out if errors == "raise" else (out, np.ones(n, bool))
        if status == _small.SOME_FAILED:
            return _corrected_finish(
                out, code == _small.CODE_PARALLEL, code == _small.CODE_BEHIND, axis, errors
            )
    return _backproject_checked(cam, uv, axis, value, variant, psi_zero, errors)


@quiet_numerics
def _backproject_checked(cam, uv, axis, value, variant, psi_zero, errors):
    """:func:`backproject` with the checks of its input, by the numpy forms."""
    k = check_axis(axis)
    check_choice(variant, "variant", VARIANTS)
    check_choice(errors, "errors", ERRORS)
    if variant == "corrected":
        return _backproject_corrected(cam, uv, k, axis, value, psi_zero, errors)
    p0 = image_point_in_base(cam, uv, psi_zero)
    value = check_values(value, p0.shape[0])
    return _backproject_printed(p0, k, value, errors)


def corrected_ray_cut(A: np.ndarray, lens: np.ndarray, uv: np.ndarray, k: int, value):
    """The corrected back-projection in plain numpy: the ray from the lens, cut by a plane.

    Parameters
    ----------
    A : ndarray, shape (3, 3)
        The ray direction as an affine map of the pixel, ``d = p0 - lens = A (u, v, 1)``: the
        columns u, v and (f, 1) of ``mu T1 T2 T3 D`` (or of eq. 2-1), less the lens.
    lens : ndarray, shape (3,), mm
    uv : ndarray, shape (N, 2), pixels
    k : int
        The known axis (0, 1, 2 for x, y, z).
    value : ndarray, shape (N,), mm
        The known coordinate.

    Returns
    -------
    X : ndarray, shape (N, 3), mm
    parallel, behind : ndarrays of bool, shape (N,)
        The ray is parallel to the plane (``|d_k| <= PARALLEL_TOL |d|``), or meets it behind
        the lens (``t <= 0``).
    """
    # the true ray L + t (p0 - L) through the lens L and the image point p0 (erratum E8)
    d = uv @ A[:, :2].T + A[:, 2]
    t = (value - lens[k]) / d[:, k]  # the ray meets the plane axis_k = value at t
    X = lens + t[:, None] * d
    X[:, k] = value
    parallel = d[:, k] ** 2 <= PARALLEL_TOL**2 * np.add.reduce(d * d, axis=1)
    return X, parallel, ~parallel & ~(t > 0)


def _backproject_corrected(cam, uv, k: int, axis: str, value, psi_zero: bool, errors: str):
    """The ray from the lens through the image point, cut by the plane ``axis = value``.

    Up to :data:`SMALL_PIXELS` pixels, :func:`corrected_ray_cut`. More pixels go to the
    kernels: for a scalar ``value`` the cut is a homography of the pixel,
    :func:`eyebench.paper._kernels.cut_plane` (one OpenCV pass); for per-point values, or inputs
    so large or small that the homography's bounds do not hold,
    :func:`eyebench.paper._kernels.cut_rays` (the readable form on contiguous rows).
    """
    uv = check_uv(uv)
    n = uv.shape[0]
    scalar = _scalar_value(value, n)
    values = check_values(value, n) if scalar is None else None
    M = pixel_to_base_matrix(cam, psi_zero)
    lens = cam.lens_array
    A = np.empty((3, 3))
    A[:, 0], A[:, 1], A[:, 2] = M[:3, 0], M[:3, 2], cam.f * M[:3, 1] + M[:3, 3] - lens
    if n <= SMALL_PIXELS:
        out, parallel, behind = corrected_ray_cut(
            A, lens, uv, k, np.full(n, scalar) if values is None else values
        )
        failed = parallel | behind
        masks = lambda: (parallel, behind)  # noqa: E731
    else:
        cut = None if scalar is None else _kernels.cut_plane(A, lens, uv, k, scalar, PARALLEL_TOL)
        if cut is None:
            full = np.full(n, scalar) if values is None else values
            cut = _kernels.cut_rays(A, lens, uv, k, full, PARALLEL_TOL)
        out, failed, masks = cut
    return finish_lazy(out, errors, failed, lambda: _corrected_checks(*masks(), axis))


def _corrected_checks(parallel: np.ndarray, behind: np.ndarray, axis: str) -> list:
    """The failure checks of the corrected back-projection: (mask, message) pairs."""
    return [
        (parallel, f"ray parallel to the known plane {axis} = value"),
        (behind, f"the plane {axis} = value lies behind the camera along the ray"),
    ]


def _corrected_finish(out, parallel, behind, axis: str, errors: str):
    """The failure policy of the corrected back-projection: raise, or mask the failed rows."""
    return finish(out, errors, _corrected_checks(parallel, behind, axis))


def _scalar_value(value, n: int) -> float | None:
    """``value`` as a float if it is a real scalar, else None; the errors of ``check_values``."""
    if type(value) is float and math.isfinite(value):  # the common case, without the checks
        return value
    if not isinstance(value, numbers.Real | np.ndarray) or np.ndim(value) != 0:
        return None
    try:
        return float(check_values(value, 1)[0])
    except ValueError:
        check_values(value, n)  # the message names the count, as for the broadcast array
        raise


def printed_line_cut(p0: np.ndarray, k: int, value: np.ndarray):
    """Eqs. (2-2)-(2-8) as printed: the line ``lambda (x0, y0, z0)`` cut by the known plane.

    Parameters
    ----------
    p0 : ndarray, shape (N, 3), mm
        The image points ``(x0, y0, z0)`` in base (:func:`image_point_in_base`; eq. 2-1 when
        psi = 0, as in the paper).
    k : int
        The known axis (0, 1, 2 for x, y, z).
    value : ndarray, shape (N,), mm
        The known coordinate.

    Returns
    -------
    X : ndarray, shape (N, 3), mm
    undefined : ndarray of bool, shape (N,)
        ``lambda = value / p0_k`` is undefined: the image point lies on the plane through the
        base origin, ``|p0_k| <= PARALLEL_TOL |p0|`` (and the value is not 0).
    """
    x0, y0, z0 = p0[:, 0], p0[:, 1], p0[:, 2]
    # (2-2): the points that image at (u, v) are taken as lambda (x0, y0, z0); the known
    # coordinate fixes lambda. The paper's zero case keeps the image point's other two
    # coordinates ("z = 0: x = x0, y = y0"), i.e. lambda = 1.
    zero = value == 0
    if k == 2:  # z known: lambda = z / z0, then x = lambda x0 (2-3), y = lambda y0 (2-4)
        lam = np.where(zero, 1.0, value / z0)
        X = np.column_stack([lam * x0, lam * y0, value])
    elif k == 1:  # y known: lambda = y / y0, then x = lambda x0 (2-5), z = lambda z0 (2-6)
        lam = np.where(zero, 1.0, value / y0)
        X = np.column_stack([lam * x0, value, lam * z0])
    else:  # x known: lambda = x / x0, then y = lambda y0 (2-7), z = lambda z0 (2-8)
        lam = np.where(zero, 1.0, value / x0)
        X = np.column_stack([value, lam * y0, lam * z0])
    undefined = ~zero & (np.abs(p0[:, k]) <= PARALLEL_TOL * np.linalg.norm(p0, axis=1))
    return X, undefined


def _backproject_printed(p0: np.ndarray, k: int, value: np.ndarray, errors: str):
    out, undefined = printed_line_cut(p0, k, value)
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
