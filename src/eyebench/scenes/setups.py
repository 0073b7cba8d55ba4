"""The scene set-ups of the studies: where their cameras stand and how their points are drawn.

Each study of :mod:`eyebench.study` draws its trials from one of these set-ups; they live here
(not in the study layer) so that tests, figures and later studies build the same scenes.

- Eye-in-hand (section 2): :func:`robot_pose` puts the PUMA 560's hand camera over the table
  with a given paper roll psi; the lens-distance set-up is a free camera (:func:`free_camera`,
  no robot, the lens at a distance from the base origin along :data:`LENS_DIRECTION`) looking
  at a seam :data:`FREE_DISTANCE` mm away (:func:`free_seam`); :func:`spatial_seam` draws a
  spatial seam around a planar one, fully in view.
- Fixed camera (section 3.1, 3.2): :func:`fixed_study_camera` at :data:`FIXED_EYE` looking at
  the base origin 1000 mm away, points uniform in a cube around the base origin
  (:func:`cube_points`; side :data:`CUBE_SIDE` mm for the legacy camera, the config's
  ``cube_mm``), calibrated in a world frame of :func:`world_frame`.
- Two cameras (eq. 3-2): :func:`converging_rig`, a stereo pair converging on the base origin.

Every builder takes the camera's :class:`~eyebench.scenes.Intrinsics` (the studies take them
from a preset of :mod:`eyebench.scenes.presets`, the config's ``camera``); the sizes of seams and
point clouds are fractions of the field of view or config values, so that the points cover the
image of a wide camera as well as of the legacy narrow one (:func:`eyebench.scenes.presets
.covered_radius` measures how far they reach).

Lengths mm, angles rad (``psi`` as the paper's roll: ``look_at``'s roll is ``-psi``).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from eyebench._errors import DegenerateGeometryError
from eyebench.paper import PaperCamera
from eyebench.scenes.cameras import (
    Intrinsics,
    camera_from_pose,
    fixed_camera,
    in_view,
    look_at,
    optical_axis,
    stereo_rig,
)
from eyebench.scenes.eye_in_hand import PUMA560_Q_DOWN
from eyebench.scenes.robot import CAM2FLANGE_DEFAULT, PUMA560, place_hand_camera
from eyebench.scenes.workpieces import random_planar_seam, seam_spatial

__all__ = [
    "CUBE_SIDE",
    "FIXED_EYE",
    "FREE_AXIS",
    "FREE_DISTANCE",
    "LENS_DIRECTION",
    "SEAM_SIZE",
    "converging_rig",
    "cube_points",
    "fixed_study_camera",
    "fov_side",
    "free_camera",
    "free_seam",
    "frustum_points",
    "robot_pose",
    "spatial_seam",
    "world_frame",
]

#: Direction of the lens from the base origin in the lens-distance set-up (unit vector).
LENS_DIRECTION = np.array([0.6, 0.48, 0.64])
#: Optical axis of the free camera of the lens-distance set-up: 20 degrees from straight down.
FREE_AXIS = np.array([np.sin(np.deg2rad(20.0)), 0.0, -np.cos(np.deg2rad(20.0))])
#: Distance from the free camera's lens to the seam along its axis, mm.
FREE_DISTANCE = 450.0
#: Lens centre of the fixed camera in base, mm (1000 mm from the base origin it looks at).
FIXED_EYE = (0.0, -800.0, 600.0)
#: Side of the cube of calibration and test points around the base origin with the legacy
#: fixed camera, mm (the config's ``cube_mm`` sets it per study).
CUBE_SIDE = 300.0
#: Range of a seam's size as a fraction of the smaller side of the field of view at the seam's
#: distance, for the legacy hand camera (the config's ``seam_size`` sets it per study).
SEAM_SIZE = (0.3, 0.6)


def robot_pose(rng: np.random.Generator, psi: float, max_tries: int = 200) -> np.ndarray:
    """Joint angles putting the hand camera over the table with paper roll ``psi``.

    The camera looks at a random point 350-600 mm in front of the robot from 350-550 mm,
    tilted 10-30 degrees from straight down; the first draw whose IK converges within the
    joint limits wins.

    Parameters
    ----------
    rng : numpy.random.Generator
    psi : float, rad
        The paper's camera roll.
    max_tries : int
        Draws before giving up.

    Returns
    -------
    ndarray, shape (6,), rad

    Raises
    ------
    DegenerateGeometryError
        If no draw is reachable.
    """
    for _ in range(max_tries):
        h = rng.uniform(-200.0, 100.0)
        rho, az = rng.uniform(350.0, 600.0), rng.uniform(-np.pi / 2, np.pi / 2)
        target = np.array([rho * np.cos(az), rho * np.sin(az), h])
        dist = rng.uniform(350.0, 550.0)
        tilt, tdir = float(np.deg2rad(rng.uniform(10.0, 30.0))), rng.uniform(-np.pi, np.pi)
        back = np.array([np.sin(tilt) * np.cos(tdir), np.sin(tilt) * np.sin(tdir), np.cos(tilt)])
        # look_at's roll is an active turn about the optical axis, the paper's psi = -roll
        cam2base = look_at(target + dist * back, target, roll=-psi)
        try:
            q = place_hand_camera(
                PUMA560, cam2base, CAM2FLANGE_DEFAULT, PUMA560_Q_DOWN, restarts=0, max_nfev=50
            )
        except RuntimeError:
            continue
        q = PUMA560.wrap_to_limits(q)
        if PUMA560.within_limits(q):
            return q
    raise DegenerateGeometryError(f"robot_pose: no reachable camera pose in {max_tries} draws")


def free_camera(lens_distance: float, psi: float, intr: Intrinsics) -> PaperCamera:
    """The free hand camera of the lens-distance set-up.

    Parameters
    ----------
    lens_distance : float, mm
        Distance of the lens from the base origin along :data:`LENS_DIRECTION`.
    psi : float, rad
        The paper's camera roll.
    intr : Intrinsics
        The hand camera.

    Returns
    -------
    PaperCamera
        Looking along :data:`FREE_AXIS`.
    """
    eye = lens_distance * LENS_DIRECTION / np.linalg.norm(LENS_DIRECTION)
    return camera_from_pose(look_at(eye, eye + FREE_DISTANCE * FREE_AXIS, roll=-psi), intr)


def fov_side(intr: Intrinsics) -> float:
    """Smaller side of the field of view per unit distance (dimensionless)."""
    return min(intr.width / abs(intr.Ku), intr.height / abs(intr.Kv)) / intr.f


def free_seam(
    rng: np.random.Generator,
    cam: PaperCamera,
    n: int,
    intr: Intrinsics,
    seam_size: tuple[float, float] = SEAM_SIZE,
    max_tries: int = 100,
) -> np.ndarray:
    """A random planar seam of ``n`` points around the free camera's axis point, fully in view.

    Parameters
    ----------
    rng : numpy.random.Generator
    cam : PaperCamera
        The free camera (:func:`free_camera`).
    n : int
    intr : Intrinsics
        Its intrinsics (image size).
    seam_size : (float, float)
        Range of the seam size as a fraction of the smaller side of the field of view.
    max_tries : int
        Draws before giving up.

    Returns
    -------
    ndarray, shape (n, 3), mm
    """
    target = cam.lens_array + FREE_DISTANCE * optical_axis(cam)
    lo, hi = (float(a) for a in seam_size)
    for _ in range(max_tries):
        size = rng.uniform(lo, hi) * fov_side(intr) * FREE_DISTANCE
        pts = random_planar_seam(rng, target[:2], size, float(target[2]), n)
        if np.all(in_view(cam, pts, intr, margin=5.0)):
            return pts
    raise DegenerateGeometryError(f"free_seam: no seam fully in view in {max_tries} draws")


def spatial_seam(
    rng: np.random.Generator, cam: PaperCamera, planar: np.ndarray, n: int, intr: Intrinsics
) -> np.ndarray:
    """A spatial seam around a planar seam's centre, fully in view of the hand camera ``cam``.

    Its span starts at 0.8 times the planar seam's and shrinks until the seam is in view of
    ``cam`` (image size of ``intr``).

    Returns
    -------
    ndarray, shape (n, 3), mm (at least 4 points)
    """
    center = planar.mean(axis=0)
    span = float(np.ptp(planar[:, :2], axis=0).max())
    for shrink in (0.8, 0.6, 0.4, 0.3, 0.2, 0.1):
        pts = seam_spatial(max(n, 4), rng, center, max(shrink * span, 5.0), 30.0)
        if np.all(in_view(cam, pts, intr, margin=5.0)):
            return pts[:n] if n >= 4 else pts
    raise DegenerateGeometryError("spatial_seam: no spatial seam fully in view")


def fixed_study_camera(intr: Intrinsics) -> PaperCamera:
    """The fixed camera of the calibration and location studies at :data:`FIXED_EYE`.

    Looks at the base origin, 1000 mm away, with intrinsics ``intr``.
    """
    return fixed_camera(FIXED_EYE, (0.0, 0.0, 0.0), intr)


def world_frame(cam: PaperCamera, depth: float, scale: float) -> tuple[np.ndarray, np.ndarray]:
    """``(origin, world_from_base)``: a world origin on the optical axis and the 4x4 point map.

    ``X_world = scale (X_base - origin)``, ``origin = lens + depth * optical axis``.

    Parameters
    ----------
    cam : PaperCamera
    depth : float, mm
        Signed depth of the world origin along the optical axis.
    scale : float, 1/mm
        World units per mm.

    Returns
    -------
    origin : ndarray, shape (3,), mm
    world_from_base : ndarray, shape (4, 4)
    """
    origin = cam.lens_array + depth * optical_axis(cam)
    T = np.eye(4)
    T[:3, :3] *= scale
    T[:3, 3] = -scale * origin
    return origin, T


def cube_points(
    rng: np.random.Generator, n_trials: int, n: int, side: float = CUBE_SIDE
) -> np.ndarray:
    """Points uniform in the cube of side ``side`` mm around the base origin.

    Returns
    -------
    ndarray, shape (n_trials, n, 3), mm
    """
    side = float(side)
    if not side > 0.0:
        raise ValueError(f"cube_mm: expected a positive cube side in mm, got {side!r}")
    return rng.uniform(-side / 2.0, side / 2.0, size=(n_trials, n, 3))


def frustum_points(
    rng: np.random.Generator,
    cam: PaperCamera,
    intr: Intrinsics,
    n_trials: int,
    n: int,
    depth: float,
    fill: float = 0.9,
) -> np.ndarray:
    """Points spread over the whole image of ``cam``, in a slab of its view frustum.

    Each point's pixel is uniform in the central ``fill`` fraction of each image side, its
    depth along the optical axis uniform within ``depth / 2`` of the base origin's depth; the
    point is the pixel's ray at that depth. So the points fill the image (to its corners, for
    ``fill`` near 1) at every depth, unlike a cube, whose image is a hexagon around the centre.

    Parameters
    ----------
    rng : numpy.random.Generator
    cam : PaperCamera
        Looking at the base origin (e.g. :func:`fixed_study_camera`).
    intr : Intrinsics
        Its intrinsics (image size).
    n_trials, n : int
    depth : float, mm
        Thickness of the slab along the optical axis, > 0 and less than twice the origin's
        depth.
    fill : float
        Fraction of each image side the pixels span, in (0, 1].

    Returns
    -------
    ndarray, shape (n_trials, n, 3), mm
    """
    center = float((-cam.lens_array) @ optical_axis(cam))
    depth, fill = float(depth), float(fill)
    if not 0.0 < depth < 2.0 * center:
        raise ValueError(
            f"depth_mm: expected a slab depth in (0, {2.0 * center:g}) mm, got {depth!r}"
        )
    if not 0.0 < fill <= 1.0:
        raise ValueError(f"image_fill: expected a fraction in (0, 1], got {fill!r}")
    half_u, half_v = fill * intr.width / 2.0, fill * intr.height / 2.0
    u = intr.width / 2.0 + rng.uniform(-half_u, half_u, size=(n_trials, n))
    v = intr.height / 2.0 + rng.uniform(-half_v, half_v, size=(n_trials, n))
    y = rng.uniform(center - depth / 2.0, center + depth / 2.0, size=(n_trials, n))
    # the paper camera: x' = (u - u0) / Ku, z' = (v - v0) / Kv, point = (x', f, z') y / f
    p_cam = np.stack(
        [(u - intr.u0) / intr.Ku * y / intr.f, y, (v - intr.v0) / intr.Kv * y / intr.f], axis=-1
    )
    return p_cam @ np.asarray(cam.R, dtype=float).T + cam.lens_array


def converging_rig(cond: Mapping, intr: Intrinsics) -> tuple[PaperCamera, PaperCamera]:
    """Two fixed cameras converging on the base origin.

    Parameters
    ----------
    cond : mapping
        ``convergence_deg`` (angle between the optical axes, degrees) and ``distance_mm``
        (from the baseline midpoint to the origin); ``baseline = 2 distance tan(conv / 2)``.
    intr : Intrinsics
        Shared by both cameras.

    Returns
    -------
    tuple of PaperCamera
    """
    conv = float(np.deg2rad(cond["convergence_deg"]))
    distance = float(cond["distance_mm"])
    baseline = 2.0 * distance * np.tan(conv / 2.0)
    return stereo_rig(baseline, None, distance, intr)
