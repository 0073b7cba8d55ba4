"""Robot poses of the eye-in-hand calibration, chosen by numerical inverse kinematics.

The calibration board (:func:`eyebench.scenes.chessboard`) lies flat on the table at
``board2base``. The reference camera pose looks straight down at the board centre from
``distance`` mm. Calibration pose ``i`` is the reference pose turned rigidly about the board
centre by a rotation of angle ``uniform(0, spread)`` about a random axis (uniform on the
sphere), then shifted by ``uniform(-jitter, jitter)`` mm along each base axis. ``spread``
bounds the rotation of each pose from the reference, so the rotations *between* poses are at
most ``2 spread``. Without the shift (``jitter = 0``) every view has the board centre on its
optical axis at the same distance: a point fixed in both the camera and the board frame,
for which OpenCV's ANDREFF and LI return a wrong translation even from exact data (a
finding of this study, see :mod:`eyebench.study.handeye`). A rotation about the vertical
through the centre is a roll of the camera about its optical axis; about a horizontal axis it
tilts the view. The robot joints come from :func:`eyebench.scenes.place_hand_camera` (IK,
seeded at :data:`eyebench.scenes.PUMA560_Q_DOWN`);
a draw is rejected (and drawn again) when the IK does not converge, the joints leave the
PUMA's limits, or a board corner images less than ``margin`` px from the image border
(checked on the requested pose before the IK, which meets it to 1e-9 mm).

Frames (docs/conventions.md): ``cam2base`` is the paper camera (optical axis +Y); the hand
camera is ``cam2base = flange2base @ cam2flange``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytransform3d.rotations as pr
import pytransform3d.transformations as pt
from scipy.spatial.transform import Rotation

from eyebench import scenes
from eyebench._checks import check_array, check_matrix, check_points, check_scalar
from eyebench._errors import DegenerateGeometryError
from eyebench._rotation import rotation_from_matrix
from eyebench.handeye.calibrate import check_poses

#: Default range of the measurement camera's tilt from straight down, rad.
MEASUREMENT_TILTS = (float(np.deg2rad(10.0)), float(np.deg2rad(30.0)))

__all__ = [
    "CalibrationPoses",
    "board_pose",
    "calibration_poses",
    "measurement_pose",
    "rotation_spread",
]


@dataclass(frozen=True, eq=False)
class CalibrationPoses:
    """The true robot poses of one calibration run.

    Attributes
    ----------
    q : ndarray, shape (V, 6), rad
        True joint angles (within the joint limits).
    flange2base : ndarray, shape (V, 4, 4), mm
        ``fk(q)``.
    cam2base : ndarray, shape (V, 4, 4), mm
        True paper-camera poses, ``flange2base @ cam2flange``.
    uv : ndarray, shape (V, M, 2), pixels
        Noise-free pixels of the ``M`` board corners in every view.
    """

    q: np.ndarray
    flange2base: np.ndarray
    cam2base: np.ndarray
    uv: np.ndarray


def board_pose(center, yaw: float = 0.0, rows: int = 6, cols: int = 8, square: float = 10.0):
    """``board2base`` of a chessboard lying flat (board z up) with its centre at ``center``.

    Parameters
    ----------
    center : array-like, shape (3,), mm
        Board centre (the mean of its inner corners) in base.
    yaw : float, rad
        Turn of the board about base z.
    rows, cols : int
        Inner corners (see :func:`eyebench.scenes.chessboard`).
    square : float, mm

    Returns
    -------
    board2base : ndarray, shape (4, 4)
    """
    center = check_array(center, "center", (3,))
    yaw = check_scalar(yaw, "yaw")
    R = pr.active_matrix_from_angle(2, yaw)
    mid = scenes.chessboard(rows, cols, square).mean(axis=0)
    return pt.transform_from(R, center - R @ mid)


#: Centre of the axis cone of :func:`calibration_poses` (base frame): 45 degrees from the
#: vertical towards base +x. Not vertical: turns about the vertical through the board centre
#: only roll the fronto-parallel view, from which the intrinsics cannot be calibrated.
CONE_AXIS = np.array([1.0, 0.0, 1.0]) / np.sqrt(2.0)
CONE_AXIS.setflags(write=False)


def _random_rotation(
    rng: np.random.Generator, spread: float, cone: float | None = None
) -> np.ndarray:
    """A rotation by uniform(0, spread) about an axis uniform on the sphere, or, with ``cone``
    (rad), uniform on the cap of half-angle ``cone`` around :data:`CONE_AXIS` (either sign)."""
    if cone is None:
        axis = rng.standard_normal(3)
        axis /= np.linalg.norm(axis)
    else:
        # uniform on the cap: cos of the polar angle uniform in [cos(cone), 1]
        cos_t = rng.uniform(np.cos(cone), 1.0)
        phi = rng.uniform(0.0, 2.0 * np.pi)
        u = np.cross(CONE_AXIS, [0.0, 1.0, 0.0])
        u /= np.linalg.norm(u)
        v = np.cross(CONE_AXIS, u)
        sin_t = np.sqrt(max(1.0 - cos_t**2, 0.0))
        axis = cos_t * CONE_AXIS + sin_t * (np.cos(phi) * u + np.sin(phi) * v)
        axis *= rng.choice([-1.0, 1.0])
    return Rotation.from_rotvec(axis * rng.uniform(0.0, spread)).as_matrix()


def calibration_poses(
    rng: np.random.Generator,
    n_poses: int,
    spread: float,
    *,
    board2base,
    corners,
    distance: float = 400.0,
    jitter: float = 30.0,
    robot: scenes.DHRobot = scenes.PUMA560,
    cam2flange=scenes.CAM2FLANGE_DEFAULT,
    intr: scenes.Intrinsics = scenes.HAND_INTRINSICS,
    dist=None,
    margin: float = 10.0,
    max_tries: int = 50,
    axis_cone: float | None = None,
) -> CalibrationPoses:
    """Draw ``n_poses`` robot poses from which the hand camera sees the whole board.

    Parameters
    ----------
    rng : numpy.random.Generator
    n_poses : int
        Number of views, >= 1 (hand-eye calibration needs >= 3).
    spread : float, rad
        Largest rotation of a pose from the reference pose (straight down), >= 0.
    board2base : array-like, shape (4, 4), mm
    corners : array-like, shape (M, 3), mm
        Board corners in the board frame.
    distance : float, mm
        Lens to board centre in the reference pose.
    jitter : float, mm
        Largest shift of a pose along each base axis, >= 0.
    robot : DHRobot
    cam2flange : array-like, shape (4, 4), mm
        The true hand-camera mount.
    intr : Intrinsics
    dist : array-like, shape (5,), or None
        OpenCV lens distortion ``(k1, k2, p1, p2, k3)`` the corner pixels are imaged through
        (None: none). Visibility is checked on the undistorted pixels.
    margin : float, px
    max_tries : int
        Draws allowed per pose.
    axis_cone : float, rad, or None
        None: the rotation axes are uniform on the sphere. Else they are drawn within this
        half-angle of :data:`CONE_AXIS` (0: all poses turn about parallel axes, the degenerate
        motion set of hand-eye calibration), in [0, pi].

    Returns
    -------
    CalibrationPoses

    Raises
    ------
    DegenerateGeometryError
        No acceptable pose in ``max_tries`` draws.
    """
    n_poses = int(n_poses)
    if n_poses < 1:
        raise ValueError(f"n_poses: expected at least 1, got {n_poses}")
    spread = check_scalar(spread, "spread")
    if spread < 0:
        raise ValueError(f"spread: expected a rotation >= 0 rad, got {spread}")
    distance = check_scalar(distance, "distance", positive=True)
    jitter = check_scalar(jitter, "jitter")
    if jitter < 0:
        raise ValueError(f"jitter: expected a shift >= 0 mm, got {jitter}")
    if axis_cone is not None:
        axis_cone = check_scalar(axis_cone, "axis_cone")
        if not 0.0 <= axis_cone <= np.pi:
            raise ValueError(f"axis_cone: expected a half-angle in [0, pi] rad, got {axis_cone}")
    board2base = check_matrix(board2base, "board2base", (4, 4))
    corners = check_points(corners, "corners", min_rows=1)
    corners_base = pt.transform(board2base, np.column_stack([corners, np.ones(len(corners))]))[
        :, :3
    ]
    center = corners_base.mean(axis=0)
    ref = scenes.look_at(center + [0.0, 0.0, distance], center)
    to_center = pt.transform_from(np.eye(3), center)
    from_center = pt.transform_from(np.eye(3), -center)
    qs, flanges, cams, uvs = [], [], [], []
    for i in range(n_poses):
        for _ in range(max_tries):
            turn = pt.transform_from(_random_rotation(rng, spread, axis_cone), np.zeros(3))
            shift = pt.transform_from(np.eye(3), rng.uniform(-jitter, jitter, 3))
            cam2base = shift @ to_center @ turn @ from_center @ ref
            # visibility first: it rejects most draws and costs no IK
            if not np.all(
                scenes.in_view(
                    scenes.camera_from_pose(cam2base, intr), corners_base, intr, margin=margin
                )
            ):
                continue
            try:
                q = scenes.place_hand_camera(
                    robot, cam2base, cam2flange, scenes.PUMA560_Q_DOWN, restarts=2, max_nfev=100
                )
            except RuntimeError:
                continue
            q = robot.wrap_to_limits(q)
            if not robot.within_limits(q):
                continue
            cam = scenes.hand_camera(robot, q, cam2flange, intr)
            qs.append(q)
            flanges.append(robot.fk(q))
            cams.append(cam.cam2base)
            uvs.append(scenes.true_pixels(cam, corners_base, dist))
            break
        else:
            raise DegenerateGeometryError(
                f"calibration_poses: no reachable pose seeing the whole board for view {i} "
                f"in {max_tries} draws (spread {np.rad2deg(spread):.3g} deg, "
                f"distance {distance} mm)"
            )
    return CalibrationPoses(np.array(qs), np.array(flanges), np.array(cams), np.array(uvs))


def rotation_spread(flange2base) -> float:
    """RMS rotation angle between all pairs of poses, rad: how informative a motion set is.

    Parameters
    ----------
    flange2base : array-like, shape (V, 4, 4)

    Returns
    -------
    float, rad
        NaN for fewer than 2 poses.

    Raises
    ------
    ValueError
        ``flange2base`` not a stack of rigid transforms
        (:func:`eyebench.handeye.calibrate.check_poses`).
    """
    T = check_poses(flange2base, "flange2base")
    if T.shape[0] < 2:
        return float("nan")
    i, j = np.triu_indices(T.shape[0], k=1)
    rel = np.swapaxes(T[i, :3, :3], -1, -2) @ T[j, :3, :3]
    angles = rotation_from_matrix(rel).magnitude()
    return float(np.sqrt(np.mean(angles**2)))


def measurement_pose(
    rng: np.random.Generator,
    psi: float,
    *,
    reach=(350.0, 600.0),
    heights=(-200.0, 100.0),
    distances=(350.0, 500.0),
    tilts=MEASUREMENT_TILTS,
    robot: scenes.DHRobot = scenes.PUMA560,
    cam2flange=scenes.CAM2FLANGE_DEFAULT,
    max_tries: int = 200,
) -> np.ndarray:
    """Joint angles of a measurement pose: the hand camera over the table, rolled by ``psi``.

    The seam centre is drawn at horizontal distance ``reach`` from the base z axis (polar
    angle within +-90 degrees of base +x) and height ``heights``; the camera ``distances``
    from it, tilted ``tilts`` from straight down towards a random direction, with the paper
    angle ``psi`` exactly (``look_at`` roll ``-psi``). The joints come from the IK.

    Parameters
    ----------
    rng : numpy.random.Generator
    psi : float, rad
        The paper's psi of the true camera.
    reach, heights, distances : (float, float), mm
    tilts : (float, float), rad
    robot : DHRobot
    cam2flange : array-like, shape (4, 4), mm
    max_tries : int

    Returns
    -------
    q : ndarray, shape (6,), rad

    Raises
    ------
    DegenerateGeometryError
        No reachable pose in ``max_tries`` draws.
    """
    psi = check_scalar(psi, "psi")
    for _ in range(max_tries):
        rho, az = rng.uniform(*reach), rng.uniform(-np.pi / 2, np.pi / 2)
        target = np.array([rho * np.cos(az), rho * np.sin(az), rng.uniform(*heights)])
        tilt, tdir = rng.uniform(*tilts), rng.uniform(-np.pi, np.pi)
        back = np.array([np.sin(tilt) * np.cos(tdir), np.sin(tilt) * np.sin(tdir), np.cos(tilt)])
        cam2base = scenes.look_at(target + rng.uniform(*distances) * back, target, roll=-psi)
        try:
            q = scenes.place_hand_camera(
                robot, cam2base, cam2flange, scenes.PUMA560_Q_DOWN, restarts=0, max_nfev=50
            )
        except RuntimeError:
            continue
        q = robot.wrap_to_limits(q)
        if robot.within_limits(q):
            return q
    raise DegenerateGeometryError(
        f"measurement_pose: no reachable camera pose in {max_tries} draws"
    )
