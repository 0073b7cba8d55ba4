"""A realistic eye-in-hand scene for a weld-seam robot (the paper's section 2 setting).

The PUMA 560 carries the hand camera (``CAM2FLANGE_DEFAULT``, ``HAND_INTRINSICS``) and looks
down-ish at a work-piece table: a planar weld seam at a known height ``z`` (base frame,
whose origin is on the PUMA's shoulder, so the table is below it), about 300-600 mm in
front of the camera. :func:`eye_in_hand_scene` draws one such scene per call; the paper's
method then recovers the seam from its pixels and the known ``z`` (eqs. 2-3, 2-4).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from eyebench._checks import check_array, check_scalar
from eyebench._errors import DegenerateGeometryError
from eyebench.paper import PaperCamera
from eyebench.scenes._validate import check_count, check_rng, check_transform
from eyebench.scenes.cameras import (
    HAND_INTRINSICS,
    Intrinsics,
    check_intrinsics,
    in_view,
    look_at,
    optical_axis,
    true_pixels,
)
from eyebench.scenes.robot import (
    _IK_LENGTH,
    CAM2FLANGE_DEFAULT,
    PUMA560,
    DHRobot,
    hand_camera,
    place_hand_camera,
)
from eyebench.scenes.workpieces import SEAM_KINDS, random_planar_seam

__all__ = ["PUMA560_Q_DOWN", "EyeInHandScene", "eye_in_hand_scene"]

#: IK seed with the PUMA 560 reaching forward, elbow up and the tool axis pointing straight
#: down (flange at about (596, -150, -14) mm): Corke's ``qn`` with joint 3 wrapped into its
#: limits and the wrist bent the other way.
PUMA560_Q_DOWN = np.array([0.0, np.pi / 4, -np.pi, 0.0, -np.pi / 4, 0.0])
PUMA560_Q_DOWN.setflags(write=False)


@dataclass(frozen=True, eq=False)
class EyeInHandScene:
    """One eye-in-hand trial: robot pose, true camera, seam and its true pixels.

    Attributes
    ----------
    q : ndarray, shape (6,), rad
        True joint angles (within the robot's joint limits).
    camera : PaperCamera
        True hand camera, ``cam2base = fk(q) @ cam2flange``.
    points : ndarray, shape (N, 3), mm
        Seam points in base, all at ``z = height``.
    uv : ndarray, shape (N, 2), pixels
        Their noise-free, undistorted pixels (all inside the image).
    height : float, mm
        The known z of the seam.
    cam2flange : ndarray, shape (4, 4), mm
    intr : Intrinsics
    """

    q: np.ndarray
    camera: PaperCamera
    points: np.ndarray
    uv: np.ndarray
    height: float
    cam2flange: np.ndarray
    intr: Intrinsics


def _range(x, name: str, positive: bool = False) -> tuple[float, float]:
    lo, hi = check_array(x, name, (2,))
    if lo > hi or (positive and lo <= 0):
        raise ValueError(f"{name}: expected (min, max) with min <= max{' and min > 0' * positive}")
    return float(lo), float(hi)


def _frozen(a: np.ndarray) -> np.ndarray:
    a = np.array(a, dtype=float)
    a.setflags(write=False)
    return a


def eye_in_hand_scene(
    rng: np.random.Generator,
    *,
    n: int = 20,
    q: ArrayLike | None = None,
    robot: DHRobot = PUMA560,
    cam2flange: ArrayLike = CAM2FLANGE_DEFAULT,
    intr: Intrinsics = HAND_INTRINSICS,
    heights: ArrayLike = (-200.0, 100.0),
    distances: ArrayLike = (300.0, 600.0),
    tilts: ArrayLike = (np.pi / 36, np.pi / 6),
    rolls: ArrayLike = (-np.pi, np.pi),
    reach: ArrayLike = (300.0, 600.0),
    azimuths: ArrayLike = (-np.pi / 2, np.pi / 2),
    seam_size: ArrayLike = (0.3, 0.6),
    kind: str | None = None,
    q0: ArrayLike = PUMA560_Q_DOWN,
    min_singular: float = 0.1,
    margin: float = 5.0,
    max_tries: int = 100,
) -> EyeInHandScene:
    """Draw an eye-in-hand weld-seam scene.

    Without ``q``: draw the seam height ``z`` in ``heights``, the seam centre at horizontal
    distance ``reach`` from the base z axis and polar angle ``azimuths`` (about base +z from
    +x), a camera ``distances`` from the centre, tilted ``tilts`` from straight down in a
    random direction and rolled about its axis by ``rolls`` (its paper angle is then
    ``psi = -roll``); solve the IK (from ``q0``) for that camera pose; accept it if the joints
    are within the robot's limits and the arm is well away from singularities, else draw
    again. This costs about 5-10 ms a scene: the IK takes 1-3 ms a solve, and about 1.4
    rejected draws per scene (mostly the PUMA's +-100 degree wrist limit) come on top.

    With ``q``: keep that robot pose (no IK, about 1.5 ms) and put the seam centre on the
    optical axis at a height drawn from the part of ``heights`` that lies ``distances``
    from the camera along the axis.

    Either way a random planar seam (:func:`eyebench.scenes.random_planar_seam`) of size
    ``seam_size`` times the smaller side of the field of view at that distance is drawn
    around the centre until all ``n`` points image at least ``margin`` px inside the image.

    Parameters
    ----------
    rng : numpy.random.Generator
    n : int
        Seam points, >= 2.
    q : array-like, shape (6,), rad, optional
        A precomputed robot pose (e.g. ``scene.q`` of an earlier call).
    robot : DHRobot
    cam2flange : array-like, shape (4, 4), mm
    intr : Intrinsics
    heights : (float, float), mm
        Range of the seam height z in base.
    distances : (float, float), mm
        Range of the distance from the lens to the seam centre along the optical axis.
    tilts : (float, float), rad
        Range of the angle between the optical axis and straight down (default 5-30
        degrees: down-ish, but never exactly down, where the paper's theta and psi are
        not separable).
    rolls : (float, float), rad
        Range of the roll about the optical axis (:func:`eyebench.scenes.look_at`);
        ``(0, 0)`` gives the paper's ``psi = 0`` of eq. (2-1). Unused with ``q``.
    reach : (float, float), mm
        Range of the horizontal distance of the seam centre from the base z axis.
    azimuths : (float, float), rad
        Range of the polar angle of the seam centre about base +z.
    seam_size : (float, float)
        Range of the seam size as a fraction of the smaller field-of-view side.
    kind : {"line", "arc", "spline"} or None
        Seam shape; None: drawn per scene.
    q0 : array-like, shape (6,), rad
        IK seed (default: the PUMA looking down, :data:`PUMA560_Q_DOWN`); its joint 1 (a
        base joint about base z, as on the PUMA) is turned by the seam centre's azimuth.
    min_singular : float
        Smallest accepted singular value of the Jacobian with its linear rows divided by
        100 mm (a unit-free distance from singular poses).
    margin : float, px
    max_tries : int
        Draws allowed before giving up.

    Returns
    -------
    EyeInHandScene

    Raises
    ------
    DegenerateGeometryError
        If no acceptable scene is found in ``max_tries`` draws, or a given ``q`` does not
        look down at any height in ``heights`` within ``distances``.
    """
    rng = check_rng(rng)
    n = check_count(n, "n", 2)
    if not isinstance(robot, DHRobot):
        raise ValueError(f"robot: expected a DHRobot, got {type(robot).__name__}")
    cam2flange = check_transform(cam2flange, "cam2flange")
    intr = check_intrinsics(intr)
    heights = _range(heights, "heights")
    distances = _range(distances, "distances", positive=True)
    tilts = _range(tilts, "tilts")
    if tilts[0] < 0 or tilts[1] >= np.pi / 2:
        raise ValueError(f"tilts: expected angles in [0, pi/2) rad, got {tilts}")
    rolls = _range(rolls, "rolls")
    reach = _range(reach, "reach")
    azimuths = _range(azimuths, "azimuths")
    seam_size = _range(seam_size, "seam_size", positive=True)
    if kind is not None and kind not in SEAM_KINDS:
        raise ValueError(f"kind: expected one of {list(SEAM_KINDS)} or None, got {kind!r}")
    q0 = check_array(q0, "q0", (robot.n,))
    min_singular = check_scalar(min_singular, "min_singular")
    margin = check_scalar(margin, "margin")
    max_tries = check_count(max_tries, "max_tries", 1)
    fov_side = min(intr.width / abs(intr.Ku), intr.height / abs(intr.Kv)) / intr.f  # mm per mm

    if q is not None:
        q = check_array(q, "q", (robot.n,))
        camera = hand_camera(robot, q, cam2flange, intr)
        axis, lens = optical_axis(camera), camera.lens_array
        if axis[2] >= 0:
            raise DegenerateGeometryError(f"q: the hand camera does not look down (axis {axis})")
        # Heights reachable along the axis within the distance range, intersected with heights.
        lo = max(heights[0], lens[2] + axis[2] * distances[1])
        hi = min(heights[1], lens[2] + axis[2] * distances[0])
        if lo > hi:
            raise DegenerateGeometryError(
                f"q: the optical axis meets no height in {heights} mm within {distances} mm"
            )

    for _ in range(max_tries):
        if q is None:
            height = rng.uniform(*heights)
            rho, az = rng.uniform(*reach), rng.uniform(*azimuths)
            target = np.array([rho * np.cos(az), rho * np.sin(az), height])
            dist = rng.uniform(*distances)
            tilt, tilt_dir = rng.uniform(*tilts), rng.uniform(-np.pi, np.pi)
            back = [np.sin(tilt) * np.cos(tilt_dir), np.sin(tilt) * np.sin(tilt_dir), np.cos(tilt)]
            cam2base = look_at(target + dist * np.array(back), target, rng.uniform(*rolls))
            try:
                # Seed the base joint towards the seam: fewer iterations, fewer failures.
                seed = q0 + np.eye(robot.n)[0] * az
                q_try = place_hand_camera(
                    robot, cam2base, cam2flange, seed, restarts=0, max_nfev=50
                )
            except RuntimeError:
                continue
            q_try = robot.wrap_to_limits(q_try)
            if not robot.within_limits(q_try):
                continue
            J = robot.jacobian(q_try)
            J[:3] /= _IK_LENGTH
            if np.linalg.svd(J, compute_uv=False)[-1] < min_singular:
                continue
            camera = hand_camera(robot, q_try, cam2flange, intr)
        else:
            q_try = q
            height = rng.uniform(lo, hi)
            dist = (height - lens[2]) / axis[2]
            target = lens + dist * axis
        size = rng.uniform(*seam_size) * fov_side * dist
        points = random_planar_seam(rng, target[:2], size, height, n, kind)
        if not np.all(in_view(camera, points, intr, margin=margin)):
            continue
        return EyeInHandScene(
            q=_frozen(q_try),
            camera=camera,
            points=_frozen(points),
            uv=_frozen(true_pixels(camera, points)),
            height=float(height),
            cam2flange=_frozen(cam2flange),
            intr=intr,
        )
    raise DegenerateGeometryError(
        f"eye_in_hand_scene: no reachable, fully visible scene in {max_tries} draws"
    )
