"""Synthetic cameras: intrinsics, viewing poses, fixed cameras and stereo rigs.

Conventions (docs/conventions.md): the paper camera looks along its **+Y** axis, image x'
runs along camera X and image z' along camera Z; ``cam2base = [[R, lens], [0, 1]]`` with
``R = T1(theta) T2(phi) T3(psi)``. Pixels are ``u = u0 + Ku f X/Y``, ``v = v0 + Kv f Z/Y``;
the default intrinsics have ``Kv < 0`` (pixel v grows downwards while camera Z points up),
so that OpenCV's ``fy = -Kv f`` is positive.

:func:`look_at` with ``roll = 0`` keeps the camera X axis horizontal (perpendicular to base Z)
with image up (camera +Z) on the upper side; for a camera that is not looking straight up or
down this is exactly the paper's ``psi = 0`` (eq. 2-1), and ``roll`` is an active rotation of
the camera about its own optical axis, i.e. ``psi = -roll`` (the paper's ``T3`` turns about
Y by ``-psi``).

The true pixels of scene points (:func:`true_pixels`) are computed with
``cv2.projectPoints`` through the OpenCV form of the camera, independently of
``eyebench.paper.project``, so that the paper's formulas are tested against a separate
implementation.
"""

from __future__ import annotations

import numbers
from dataclasses import dataclass

import cv2
import numpy as np
import pytransform3d.rotations as pr
import pytransform3d.transformations as pt
from numpy.typing import ArrayLike

from eyebench._checks import check_array, check_points, check_scalar
from eyebench._errors import DegenerateGeometryError
from eyebench.paper import (
    PaperCamera,
    cv_from_paper_pose,
    image_distance,
    paper_camera_from_cam2base,
)
from eyebench.scenes._validate import (
    check_camera,
    check_count,
    check_length,
    check_transform,
    vector3,
)

__all__ = [
    "FIXED_INTRINSICS",
    "HAND_INTRINSICS",
    "Intrinsics",
    "camera_from_pose",
    "camera_points",
    "fixed_camera",
    "in_view",
    "look_at",
    "optical_axis",
    "stereo_rig",
    "true_pixels",
]

# Smallest focal length in pixels (|Ku f|, |Kv f|) an Intrinsics accepts.
_MIN_FOCAL_PX = 1e-9


@dataclass(frozen=True)
class Intrinsics:
    """Intrinsic parameters of a paper camera plus the image size.

    Parameters
    ----------
    f : float, mm
        Image distance (the paper's ``f = (mu + 1) F``), > 0.
    Ku, Kv : float, px/mm
        Pixel scale along image x' and z' (non-zero; ``Kv < 0`` when v grows downwards).
    u0, v0 : float, px
        Principal point.
    width, height : int, px
        Image size; a pixel is inside the image when ``0 <= u < width`` and
        ``0 <= v < height``.
    """

    f: float
    Ku: float
    Kv: float
    u0: float
    v0: float
    width: int
    height: int

    def __post_init__(self) -> None:
        # Bounded so that K = [[Ku f, 0, u0], [0, -Kv f, v0], [0, 0, 1]] stays finite.
        object.__setattr__(self, "f", check_length(self.f, "f", positive=True))
        for name, unit in (("Ku", "px/mm"), ("Kv", "px/mm"), ("u0", "px"), ("v0", "px")):
            value = check_length(getattr(self, name), name, unit=unit)
            object.__setattr__(self, name, value)
        for name in ("Ku", "Kv"):
            # The focal length in pixels; far below one pixel (or underflowing to zero) K is
            # singular in float64.
            if not abs(getattr(self, name) * self.f) >= _MIN_FOCAL_PX:
                raise ValueError(
                    f"{name}: expected |{name} f| >= {_MIN_FOCAL_PX:g} px, got "
                    f"{name} = {getattr(self, name)}, f = {self.f}"
                )
        for name in ("width", "height"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < 1:
                raise ValueError(f"{name}: expected a positive integer, got {value!r}")
            object.__setattr__(self, name, check_count(value, name, 1))

    @property
    def K(self) -> np.ndarray:
        """OpenCV camera matrix, shape (3, 3): ``fx = Ku f``, ``fy = -Kv f``, ``cx = u0``."""
        return _K_from(self.f, self.Ku, self.Kv, self.u0, self.v0)


def _K_from(f: float, Ku: float, Kv: float, u0: float, v0: float) -> np.ndarray:
    return np.array([[Ku * f, 0.0, u0], [0.0, -Kv * f, v0], [0.0, 0.0, 1.0]])


def _image_distance(F: float, object_distance: float) -> float:
    # The paper's f = (mu + 1) F with the thin-lens magnification mu = F / (d - F).
    return image_distance(F, F / (object_distance - F))


#: Hand camera: a 16 mm lens focused at 450 mm on a 640 x 480 CCD with 8.33 x 8.0 um
#: cells (Ku = 120, |Kv| = 125 px/mm, non-square on purpose so that swapped axes show),
#: principal point a few pixels off centre. Field of view about 145 x 105 mm at 450 mm.
HAND_INTRINSICS = Intrinsics(
    f=_image_distance(16.0, 450.0), Ku=120.0, Kv=-125.0, u0=322.0, v0=236.0, width=640, height=480
)

#: Fixed camera: a 12 mm lens focused at 1000 mm on a 1280 x 1024 sensor with 5.26 um
#: square cells (190 px/mm), principal point off centre. Field of view about 550 x 440 mm
#: at 1000 mm.
FIXED_INTRINSICS = Intrinsics(
    f=_image_distance(12.0, 1000.0),
    Ku=190.0,
    Kv=-190.0,
    u0=644.0,
    v0=508.0,
    width=1280,
    height=1024,
)


def check_intrinsics(intr, name: str = "intr") -> Intrinsics:
    if not isinstance(intr, Intrinsics):
        raise ValueError(
            f"{name}: expected an eyebench.scenes.Intrinsics, got {type(intr).__name__}"
        )
    return intr


def look_at(eye: ArrayLike, target: ArrayLike, roll: float = 0.0) -> np.ndarray:
    """``cam2base`` of a paper camera at ``eye`` whose optical axis (+Y) points at ``target``.

    Parameters
    ----------
    eye : array-like, shape (3,), mm
        Lens centre in base coordinates.
    target : array-like, shape (3,), mm
        Point that should image at the principal point ``(u0, v0)``.
    roll : float, rad
        Active rotation of the camera about its own optical axis, applied after the
        level orientation (camera X horizontal, camera Z on the upper side). For a camera
        not looking straight up or down the paper angles of the result have ``psi = -roll``.
        When the optical axis is vertical, base +Y is taken as the image-up reference.

    Returns
    -------
    cam2base : ndarray, shape (4, 4)
        ``[[R, eye], [0, 1]]`` with the columns of ``R`` the camera X, Y, Z axes in base.

    Raises
    ------
    DegenerateGeometryError
        If ``eye`` and ``target`` coincide.
    """
    eye = vector3(eye, "eye")
    target = vector3(target, "target")
    roll = check_scalar(roll, "roll")
    axis = target - eye
    dist = np.linalg.norm(axis)
    if dist < 1e-9:
        raise DegenerateGeometryError(f"eye and target coincide ({eye}); no viewing direction")
    y = axis / dist
    x = np.cross(y, [0.0, 0.0, 1.0])
    if np.linalg.norm(x) < 1e-9:
        # Looking straight up or down: the horizontal direction is undefined; use base +Y as
        # the image-up reference so the result is still a well-defined rotation.
        x = np.cross(y, [0.0, 1.0, 0.0])
    x /= np.linalg.norm(x)
    z = np.cross(x, y)
    R_level = np.column_stack([x, y, z])
    R = R_level @ pr.active_matrix_from_angle(1, roll)
    return pt.transform_from(R, eye)


def camera_from_pose(cam2base: ArrayLike, intr: Intrinsics) -> PaperCamera:
    """The paper camera (theta, phi, psi, lens, f, Ku, Kv, u0, v0) with a given pose.

    Parameters
    ----------
    cam2base : array-like, shape (4, 4), mm
        Rigid transform from the paper camera frame (optical axis +Y) to base.
    intr : Intrinsics

    Returns
    -------
    PaperCamera
        Its ``cam2base`` equals the input (to rounding); the angles come from
        ``eyebench.paper.paper_angles_from_matrix``.
    """
    cam2base = check_transform(cam2base, "cam2base")
    intr = check_intrinsics(intr)
    return paper_camera_from_cam2base(cam2base, intr.f, intr.Ku, intr.Kv, intr.u0, intr.v0)


def fixed_camera(
    eye: ArrayLike, target: ArrayLike, intr: Intrinsics, roll: float = 0.0
) -> PaperCamera:
    """A fixed camera at ``eye`` looking at ``target`` (see :func:`look_at`).

    Parameters
    ----------
    eye, target : array-like, shape (3,), mm
    intr : Intrinsics
    roll : float, rad

    Returns
    -------
    PaperCamera
    """
    return camera_from_pose(look_at(eye, target, roll), intr)


def optical_axis(cam: PaperCamera) -> np.ndarray:
    """Unit optical axis (camera +Y) of ``cam`` in base, shape (3,)."""
    return np.asarray(check_camera(cam).R, dtype=float)[:, 1].copy()


def stereo_rig(
    baseline: float,
    convergence: float | None,
    distance: float,
    intr: Intrinsics,
    center: ArrayLike = (0.0, 0.0, 0.0),
    *,
    direction: ArrayLike = (0.0, 1.0, -1.0),
) -> tuple[PaperCamera, PaperCamera]:
    """Two fixed cameras on a horizontal baseline, converging on the work volume.

    The rig's forward axis is ``direction`` (from the rig towards ``center``); the baseline
    is horizontal and perpendicular to it; its midpoint lies ``distance`` before ``center``
    along the forward axis. Both optical axes lie in the plane of the baseline and the
    forward axis, each turned inwards by ``convergence / 2``, so they cross on the forward
    axis at ``baseline / (2 tan(convergence / 2))`` from the midpoint. With
    ``convergence=None`` the crossing point is ``center`` itself (both cameras look at
    ``center``, ``convergence = 2 atan(baseline / (2 distance))``). Camera 1 is on the left
    as seen looking along ``direction``. Both cameras have zero roll (``psi = 0``).

    Parameters
    ----------
    baseline : float, mm
        Distance between the two lens centres, > 0.
    convergence : float or None, rad
        Total angle between the two optical axes, in [0, pi); None: both look at ``center``.
    distance : float, mm
        Working distance from the baseline midpoint to ``center``, > 0.
    intr : Intrinsics
        Shared by both cameras.
    center : array-like, shape (3,), mm
        Centre of the work volume.
    direction : array-like, shape (3,)
        Forward axis of the rig, not vertical (default: forward along base +Y and 45 degrees
        down).

    Returns
    -------
    cam1, cam2 : PaperCamera
    """
    baseline = check_length(baseline, "baseline", positive=True)
    distance = check_length(distance, "distance", positive=True)
    intr = check_intrinsics(intr)
    center = vector3(center, "center")
    fwd = vector3(direction, "direction")
    if np.linalg.norm(fwd) == 0:
        raise ValueError("direction: must be a non-zero vector")
    fwd = fwd / np.linalg.norm(fwd)
    side = np.cross(fwd, [0.0, 0.0, 1.0])
    if np.linalg.norm(side) < 1e-6:
        raise ValueError("direction: must not be vertical (the baseline is horizontal)")
    side /= np.linalg.norm(side)
    if convergence is None:
        half = np.arctan2(baseline / 2.0, distance)
    else:
        convergence = check_scalar(convergence, "convergence")
        if not 0.0 <= convergence < np.pi:
            raise ValueError(f"convergence: expected a value in [0, pi) rad, got {convergence}")
        half = convergence / 2.0
    mid = center - distance * fwd
    cams = []
    for sign in (-1.0, 1.0):
        eye = mid + sign * (baseline / 2.0) * side
        # Turn the forward axis inwards (towards the other camera) by half the convergence.
        axis = np.cos(half) * fwd - sign * np.sin(half) * side
        cams.append(camera_from_pose(look_at(eye, eye + axis), intr))
    return cams[0], cams[1]


def camera_points(cam: PaperCamera, points: ArrayLike) -> np.ndarray:
    """Coordinates of base points in the paper camera frame, shape (N, 3), mm.

    ``p_cam = R^T (p_base - lens)``; ``p_cam[:, 1]`` is the depth along the optical axis.
    """
    cam = check_camera(cam)
    points = check_points(points)
    base2cam = _poses(cam)[0]
    return points @ base2cam[:3, :3].T + base2cam[:3, 3]


#: The camera of the last :func:`_poses` call and its poses: scene builders test a camera's
#: view several times (one seam draw after another) and then take its pixels.
_POSE_CACHE: list = [None, None]


def _poses(cam: PaperCamera) -> tuple:
    """``(base2cam, rvec, tvec, K)`` of a camera (read-only), kept for the last camera object.

    Keyed by identity, not equality: equal cameras whose fields differ in the sign of a zero
    would not give the same bits.
    """
    if _POSE_CACHE[0] is not cam:
        # cam2base is built from the camera's angles, a rotation by construction: no checks
        base2cam = pt.invert_transform(np.asarray(cam.cam2base, dtype=float), check=False)
        cam2base_cv = cv_from_paper_pose(cam.cam2base)
        base2cam_cv = pt.invert_transform(cam2base_cv, check=False)
        rvec, _ = cv2.Rodrigues(base2cam_cv[:3, :3])
        K = _K_from(cam.f, cam.Ku, cam.Kv, cam.u0, cam.v0)
        poses = (base2cam, rvec, base2cam_cv[:3, 3].copy(), K)
        for a in poses:
            a.setflags(write=False)
        _POSE_CACHE[:] = [cam, poses]
    return _POSE_CACHE[1]


def _cv_pose(cam: PaperCamera) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    _, rvec, tvec, K = _poses(cam)
    return rvec.copy(), tvec.copy(), K.copy()


#: Lengths of a distortion vector that ``cv2.projectPoints`` accepts.
DIST_COEFF_SIZES = (4, 5, 8, 12, 14)


def check_dist_coeffs(dist_coeffs) -> np.ndarray:
    """OpenCV distortion coefficients, shape (4,), (5,), (8,), (12,) or (14,); None: zeros (5,)."""
    if dist_coeffs is None:
        return np.zeros(5)
    try:
        flat = np.ravel(dist_coeffs)
    except (TypeError, ValueError) as exc:  # ragged lists and the like
        raise ValueError(f"dist_coeffs: cannot be read as a numeric array ({exc})") from exc
    dist = check_array(flat, "dist_coeffs", (-1,))
    if dist.size not in DIST_COEFF_SIZES:
        raise ValueError(
            f"dist_coeffs: expected {', '.join(map(str, DIST_COEFF_SIZES))} coefficients, "
            f"got {dist.size}"
        )
    return dist


def true_pixels(
    cam: PaperCamera, points: ArrayLike, dist_coeffs: ArrayLike | None = None
) -> np.ndarray:
    """Pixels of base points, projected with ``cv2.projectPoints``.

    Independent of ``eyebench.paper.project`` (it goes through the OpenCV camera of
    docs/conventions.md). Points behind the camera project to meaningless pixels; screen
    them with :func:`in_view`.

    Parameters
    ----------
    cam : PaperCamera
    points : array-like, shape (N, 3), mm
        Base coordinates.
    dist_coeffs : array-like, shape (4,), (5,), (8,), (12,), (14,) or None
        OpenCV distortion coefficients ``(k1, k2, p1, p2[, k3, ...])``; None: no distortion.

    Returns
    -------
    uv : ndarray, shape (N, 2), pixels

    Raises
    ------
    DegenerateGeometryError
        If a pixel comes out non-finite (coordinates or distortion too large).
    """
    cam = check_camera(cam)
    points = check_points(points)
    if len(points) == 0:
        return np.zeros((0, 2))
    rvec, tvec, K = _cv_pose(cam)
    dist = check_dist_coeffs(dist_coeffs)
    uv, _ = cv2.projectPoints(points.reshape(-1, 1, 3), rvec, tvec, K, dist)
    uv = uv.reshape(-1, 2).astype(np.float64)
    if not np.all(np.isfinite(uv)):
        raise DegenerateGeometryError(
            f"true_pixels: {int(np.sum(~np.isfinite(uv).all(axis=1)))} point(s) project to "
            "non-finite pixels (coordinates or distortion too large)"
        )
    return uv


def in_view(
    cam: PaperCamera, points: ArrayLike, intr: Intrinsics, margin: float = 0.0
) -> np.ndarray:
    """Which base points are in front of the camera and image inside the picture.

    Parameters
    ----------
    cam : PaperCamera
    points : array-like, shape (N, 3), mm
    intr : Intrinsics
        Supplies the image size.
    margin : float, px
        Required distance from the image border, >= 0.

    Returns
    -------
    ok : ndarray of bool, shape (N,)
        ``depth > 0`` and ``margin <= u < width - margin``, ``margin <= v < height - margin``.
    """
    cam = check_camera(cam)
    points = check_points(points)
    intr = check_intrinsics(intr)
    margin = check_scalar(margin, "margin")
    if margin < 0:
        raise ValueError(f"margin: expected a value >= 0, got {margin}")
    depth = camera_points(cam, points)[:, 1]
    front = depth > 0.0
    uv = np.full((len(points), 2), np.nan)
    if np.any(front):
        uv[front] = true_pixels(cam, points[front])
    # NaN rows (behind the camera) compare False
    inside = (
        (uv[:, 0] >= margin)
        & (uv[:, 0] < intr.width - margin)
        & (uv[:, 1] >= margin)
        & (uv[:, 1] < intr.height - margin)
    )
    return front & inside
