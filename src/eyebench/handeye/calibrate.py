"""The calibration chain of an eye-in-hand camera: intrinsics, then the hand-to-camera mount.

Intrinsics: :func:`calibrate_camera_views` runs :func:`eyebench.baselines.calibrate_opencv`
(Zhang's method, ``cv2.calibrateCameraExtended``) on the chessboard views and returns the
camera matrix, the distortion and the board pose in every view (``board2cam_cv``, OpenCV
camera frame). A calibration whose reprojection RMS is far above the injected pixel noise is
flagged (:func:`rms_flagged`) and raised as a failure: it means a model mismatch (e.g. an
unmodelled distortion) or a false minimum, and averaging it in would hide it. So is a
calibration whose focal lengths are far from the datasheet values (views too alike to
determine the intrinsics).

Hand-eye: :func:`calibrate_hand_eye` solves ``A X = X B`` with ``cv2.calibrateHandEye`` (TSAI,
PARK, HORAUD, ANDREFF, DANIILIDIS) or ``A X = Z B`` with ``cv2.calibrateRobotWorldHandEye``
(SHAH, LI), which also returns the board pose in base. OpenCV's conventions: the inputs are
``gripper2base`` (here ``flange2base``, the forward kinematics of the reported joints) and
``target2cam`` (``board2cam_cv``); the output is ``cam2gripper`` of the **OpenCV** camera frame.
It is converted to the paper camera frame (optical axis +Y) by
``cam2flange = cam2flange_cv @ [[PAPER_CAM_FROM_CV^T, 0], [0, 1]]``, the converters
:func:`eyebench.paper.paper_from_cv_pose` and :func:`eyebench.paper.cv_from_paper_pose`
(docs/conventions.md; re-exported here).

Failure modes, each raised (never returned as a plausible number):

- input poses that are not rigid transforms (rotation part not a proper rotation to
  :data:`ROTATION_TOL`, last row not ``(0, 0, 0, 1)``, non-finite or beyond 1e9 mm):
  ``ValueError`` (:func:`check_poses`), before anything is computed from them;
- fewer than 3 poses, fewer than 2 motions with a rotation, or all relative rotations about
  parallel axes (:func:`check_motion_set`): ``DegenerateGeometryError`` before OpenCV is called
  (``AX = XB`` then leaves a rotation about that axis, or a translation along it, free);
- OpenCV's TSAI, when the rotations between poses are small, logs "Hand-eye calibration
  failed! Not enough informative motions" and returns ``R = I, t = 0`` without raising;
  any method returning exactly that is a ``RuntimeError`` (a real mount is never exactly the
  identity with zero offset);
- OpenCV raising, or returning non-finite or non-rotation output: ``RuntimeError``;
- rotation axes parallel *within the measurement noise* (:func:`check_motion_set` with the
  board poses: their spread off the dominant axis is less than
  :data:`~eyebench.handeye.consistency.NOISE_SPREAD_FACTOR` times what the noise the data show
  would give parallel axes): ``DegenerateGeometryError``; a fixed tolerance on the measured
  axes passes such sets, because noise spreads the measured axes of parallel motions;
- a result that contradicts the data (:func:`check_result`): its residual of
  ``G_i X B_i = Z`` puts it more than
  :data:`~eyebench.handeye.consistency.MAX_MAHALANOBIS` standard deviations of the
  least-squares fit away, and more than
  :data:`~eyebench.handeye.consistency.CONSENSUS_FACTOR` times the distance of the closest of
  the seven methods' results (:mod:`eyebench.handeye.consistency`, no truth needed):
  ``RuntimeError`` naming the distances and, for TSAI, the motions it is known to mishandle
  (a repeated pose, a rotation near 180 degrees: OpenCV issue #24871). This catches TSAI's
  wrong translations from a repeated pose and from motions near 180 degrees, and single
  methods far off on small rotations (DANIILIDIS, ANDREFF, LI), which OpenCV returns without
  a sign.
"""

from __future__ import annotations

import numbers
from dataclasses import dataclass

import cv2
import numpy as np
import pytransform3d.transformations as pt

from eyebench._checks import check_array, check_choice, check_scalar
from eyebench._errors import DegenerateGeometryError
from eyebench._rotation import rotation_from_matrix
from eyebench.baselines import CalibrationResult, calibrate_opencv
from eyebench.handeye import consistency as cons
from eyebench.paper import cv_from_paper_pose, paper_from_cv_pose
from eyebench.scenes._validate import check_lengths

__all__ = [
    "HAND_EYE_METHODS",
    "METHODS",
    "ROBOT_WORLD_METHODS",
    "CameraCalibration",
    "HandEyeEstimate",
    "calibrate_camera_views",
    "calibrate_hand_eye",
    "check_motion_set",
    "check_poses",
    "check_result",
    "cv_from_paper_pose",
    "paper_from_cv_pose",
    "pose_error",
    "rms_flagged",
]

HAND_EYE_METHODS = {
    "TSAI": cv2.CALIB_HAND_EYE_TSAI,
    "PARK": cv2.CALIB_HAND_EYE_PARK,
    "HORAUD": cv2.CALIB_HAND_EYE_HORAUD,
    "ANDREFF": cv2.CALIB_HAND_EYE_ANDREFF,
    "DANIILIDIS": cv2.CALIB_HAND_EYE_DANIILIDIS,
}
ROBOT_WORLD_METHODS = {
    "SHAH": cv2.CALIB_ROBOT_WORLD_HAND_EYE_SHAH,
    "LI": cv2.CALIB_ROBOT_WORLD_HAND_EYE_LI,
}
#: Every hand-eye method, in report order.
METHODS = tuple(HAND_EYE_METHODS) + tuple(ROBOT_WORLD_METHODS)

#: Relative rotations below this angle (rad) carry no axis; they are ignored by the
#: parallel-axis check.
MIN_MOTION = 1e-9
#: Default of ``parallel_tol``: the axes of all relative rotations are "parallel" when the
#: second singular value of their stacked unit vectors is below this fraction of the first
#: (about the RMS angle between the axes, rad).
PARALLEL_TOL = 1e-3
#: Default RMS flag: RMS above ``RMS_FACTOR`` times the RMS expected from the injected
#: noise (``sqrt(2) sigma``) plus ``RMS_FLOOR_PX``.
RMS_FACTOR = 2.0
RMS_FLOOR_PX = 0.02
#: Default largest relative deviation of the calibrated focal lengths from the datasheet.
MAX_F_DEVIATION = 0.2

#: Largest ``|R^T R - I|`` of an input pose's rotation part. Poses from forward kinematics,
#: ``cv2.Rodrigues`` or a matrix inverse are orthonormal to ~1e-15; OpenCV's hand-eye solvers
#: and ``Rotation.from_matrix`` would silently re-orthonormalise anything else.
ROTATION_TOL = 1e-6


def check_poses(T, name: str, n: int = -1) -> np.ndarray:
    """Rigid transforms of shape (V, 4, 4) (``V = n`` unless -1), float64, or ValueError.

    Each rotation part must be a proper rotation (``|R^T R - I| <= ROTATION_TOL``,
    ``det R > 0``), each last row ``(0, 0, 0, 1)``, each translation within
    ``eyebench.scenes``' length bound (1e9 mm).
    """
    T = check_array(T, name, (n, 4, 4))
    if len(T) == 0:
        return T
    R = T[:, :3, :3]
    # huge entries overflow R^T R to inf or NaN, and LAPACK's determinant of subnormal ones
    # divides by zero: those are no rotations either
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        err = np.abs(np.swapaxes(R, -1, -2) @ R - np.eye(3)).max(axis=(1, 2))
        det = np.linalg.det(R)
    bad = np.flatnonzero(~(err <= ROTATION_TOL) | ~(det > 0))
    if bad.size:
        k = bad[0]
        raise ValueError(
            f"{name}: {bad.size} rotation part(s) are not proper rotations (pose {k}: "
            f"|R^T R - I| = {err[k]:.2e}, det = {det[k]:.6g})"
        )
    last = np.abs(T[:, 3] - [0.0, 0.0, 0.0, 1.0]).max(axis=1)
    if np.any(last > 1e-9):
        k = int(np.argmax(last))
        raise ValueError(f"{name}: last row must be (0, 0, 0, 1), pose {k} has {T[k, 3]}")
    check_lengths(T[:, :3, 3], f"{name} translations")
    return T


def _check_pose(T, name: str) -> np.ndarray:
    """One rigid transform, shape (4, 4) (see :func:`check_poses`)."""
    return check_poses(check_array(T, name, (4, 4))[None], name)[0]


def pose_error(T_est, T_true) -> tuple[float, float]:
    """Rotation (rad) and translation (mm) error of an estimated rigid transform.

    Parameters
    ----------
    T_est, T_true : array-like, shape (4, 4), mm
        Rigid transforms (:func:`check_poses`).

    Returns
    -------
    rot : float, rad
        Angle of ``R_true^T R_est``.
    trans : float, mm
        ``|t_est - t_true|``.
    """
    T_est = _check_pose(T_est, "T_est")
    T_true = _check_pose(T_true, "T_true")
    rot = rotation_from_matrix(T_true[:3, :3].T @ T_est[:3, :3]).magnitude()
    return float(rot), float(np.linalg.norm(T_est[:3, 3] - T_true[:3, 3]))


def rms_flagged(
    rms: float, sigma_px: float, factor: float = RMS_FACTOR, floor_px: float = RMS_FLOOR_PX
) -> bool:
    """Whether a reprojection RMS is far above what the injected pixel noise explains.

    With independent Gaussian noise ``sigma_px`` per coordinate the RMS Euclidean residual
    is at most ``sqrt(2) sigma_px``; the flag is ``rms > factor sqrt(2) sigma_px + floor_px``.

    Parameters
    ----------
    rms : float, px
    sigma_px : float, px
    factor : float
    floor_px : float, px

    Returns
    -------
    bool
        True also for a non-finite RMS.
    """
    # rms may be NaN or inf (flagged below), so check_scalar does not apply
    if (
        isinstance(rms, bool)
        or not isinstance(rms, numbers.Real | np.number)
        or np.iscomplexobj(rms)
    ):
        raise ValueError(f"rms: expected a real number, got {type(rms).__name__} {rms!r}")
    sigma_px = check_scalar(sigma_px, "sigma_px")
    if sigma_px < 0:
        raise ValueError(f"sigma_px: expected a standard deviation >= 0, got {sigma_px}")
    factor = check_scalar(factor, "factor")
    floor_px = check_scalar(floor_px, "floor_px")
    if not np.isfinite(rms):
        return True
    # a huge factor or sigma makes the threshold inf: nothing is flagged, which is the answer
    with np.errstate(over="ignore", invalid="ignore"):
        return bool(rms > factor * np.sqrt(2.0) * sigma_px + floor_px)


@dataclass(frozen=True, eq=False)
class CameraCalibration:
    """Intrinsic calibration from the chessboard views.

    Attributes
    ----------
    result : eyebench.baselines.CalibrationResult
        ``K`` (3, 3) px, ``dist`` (5,), ``rms`` px, per-view errors, ...
    board2cam_cv : ndarray, shape (V, 4, 4), mm
        Board pose in the OpenCV camera frame per view (``target2cam`` of OpenCV).
    """

    result: CalibrationResult
    board2cam_cv: np.ndarray

    @property
    def K(self) -> np.ndarray:
        return self.result.K

    @property
    def dist(self) -> np.ndarray:
        return self.result.dist


def calibrate_camera_views(
    corners,
    uv_views,
    image_size: tuple[int, int],
    sigma_px: float,
    distortion: str = "k1k2",
    rms_factor: float = RMS_FACTOR,
    rms_floor_px: float = RMS_FLOOR_PX,
    K_nominal=None,
    max_f_deviation: float = MAX_F_DEVIATION,
) -> CameraCalibration:
    """Calibrate the intrinsics from chessboard views and flag a suspicious result.

    Two flags: the reprojection RMS far above the injected noise (:func:`rms_flagged`), and,
    when the datasheet camera matrix ``K_nominal`` is given, focal lengths ``fx``, ``fy`` more
    than ``max_f_deviation`` (relative) away from it. The second catches views too alike to
    determine the intrinsics (e.g. rotations of a degree between them): OpenCV then converges
    to a focal length off by a factor, with a small RMS and a small reported standard
    deviation, so neither the RMS nor OpenCV's uncertainty shows it.

    Parameters
    ----------
    corners : array-like, shape (M, 3), mm
        Board corners in the board frame (z = 0).
    uv_views : array-like, shape (V, M, 2), pixels
        Their observed pixels per view.
    image_size : (int, int)
        (width, height), px.
    sigma_px : float, px
        The pixel noise the views were made with (for the RMS flag), >= 0.
    distortion : "none" | "k1k2" | "k1k2p1p2k3"
        Distortion terms estimated by OpenCV.
    rms_factor, rms_floor_px : float
        See :func:`rms_flagged`.
    K_nominal : array-like, shape (3, 3), px, or None
        Datasheet camera matrix (lens focal length over pixel pitch); None: no check.
    max_f_deviation : float
        Largest accepted ``|fx / fx_nominal - 1|`` (and the same for fy).

    Returns
    -------
    CameraCalibration

    Raises
    ------
    RuntimeError
        OpenCV failed or did not converge, or a flag was raised (the message gives the values).
    """
    corners = check_array(corners, "corners", (-1, 3))
    uv_views = check_array(uv_views, "uv_views", (-1, corners.shape[0], 2))
    sigma_px = check_scalar(sigma_px, "sigma_px")
    objs = [corners] * uv_views.shape[0]
    res = calibrate_opencv(objs, list(uv_views), image_size, distortion)
    if rms_flagged(res.rms, sigma_px, rms_factor, rms_floor_px):
        raise RuntimeError(
            f"calibration flagged: reprojection RMS {res.rms:.3g} px is far above the "
            f"{np.sqrt(2.0) * sigma_px:.3g} px expected from the injected noise "
            f"({sigma_px:g} px per coordinate)"
        )
    if K_nominal is not None:
        K0 = check_array(K_nominal, "K_nominal", (3, 3))
        dev = np.abs(np.array([res.K[0, 0] / K0[0, 0], res.K[1, 1] / K0[1, 1]]) - 1.0)
        if np.max(dev) > max_f_deviation:
            raise RuntimeError(
                f"calibration flagged: focal lengths fx = {res.K[0, 0]:.4g}, "
                f"fy = {res.K[1, 1]:.4g} px are {100 * np.max(dev):.3g} % from the datasheet "
                f"values (limit "
                f"{100 * max_f_deviation:g} %): the views do not determine the intrinsics"
            )
    R = np.array([cv2.Rodrigues(r)[0] for r in res.rvecs])
    T = np.tile(np.eye(4), (len(R), 1, 1))
    T[:, :3, :3] = R
    T[:, :3, 3] = res.tvecs
    return CameraCalibration(res, T)


def check_motion_set(
    flange2base,
    parallel_tol: float = PARALLEL_TOL,
    board2cam_cv=None,
    noise_factor: float = cons.NOISE_SPREAD_FACTOR,
) -> None:
    """Raise if a set of robot poses cannot determine the hand-eye transform.

    Parameters
    ----------
    flange2base : array-like, shape (V, 4, 4), mm
        Reported robot poses.
    parallel_tol : float
        Tolerance of the exact parallel-axis test (see :data:`PARALLEL_TOL`), in [0, 1).
    board2cam_cv : array-like, shape (V, 4, 4), mm, or None
        The board poses of the same views. Given, the axes must also spread beyond the
        noise: their spread off the dominant axis at least ``noise_factor`` times what the
        noise the data show would give parallel axes
        (:func:`eyebench.handeye.consistency.axis_spread`).
    noise_factor : float
        >= 0; 0 switches the noise-aware test off.

    Raises
    ------
    DegenerateGeometryError
        Fewer than 3 poses, fewer than 2 relative motions with a rotation, the rotation axes
        of all relative motions (in the flange frame) parallel, or parallel within the noise.
    ValueError
        ``flange2base`` or ``board2cam_cv`` not a stack of rigid transforms
        (:func:`check_poses`), mismatched counts, or a bad ``parallel_tol`` or
        ``noise_factor``.
    """
    T = check_poses(flange2base, "flange2base")
    parallel_tol, noise_factor = _check_motion_tolerances(parallel_tol, noise_factor)
    B = None if board2cam_cv is None else check_poses(board2cam_cv, "board2cam_cv", T.shape[0])
    flaw = _motion_set_flaw(T, parallel_tol, B, noise_factor)
    if flaw:
        raise DegenerateGeometryError(flaw)


def _check_motion_tolerances(parallel_tol, noise_factor) -> tuple[float, float]:
    """:func:`check_motion_set`'s ``parallel_tol`` and ``noise_factor``, checked."""
    parallel_tol = check_scalar(parallel_tol, "parallel_tol")
    # s[1] <= s[0] always: a tolerance of 1 or more would refuse every motion set
    if not 0.0 <= parallel_tol < 1.0:
        raise ValueError(f"parallel_tol: expected a tolerance in [0, 1), got {parallel_tol}")
    noise_factor = check_scalar(noise_factor, "noise_factor")
    if not noise_factor >= 0.0:
        raise ValueError(f"noise_factor: expected a factor >= 0, got {noise_factor}")
    return parallel_tol, noise_factor


#: The verdict of :func:`_motion_set_flaw` on the last inputs (the seven methods of a trial
#: check the same motion set).
_MOTION_CACHE: dict = {}


def _motion_set_flaw(
    T: np.ndarray, parallel_tol: float, B: np.ndarray | None, noise_factor: float
) -> str:
    """Why a checked motion set is degenerate (the error message), or "" when it is not.

    Cached for the last inputs: :func:`check_motion_set` raises a new
    ``DegenerateGeometryError`` with the cached message on every call.
    """
    key = (T.shape, T.tobytes(), None if B is None else B.tobytes(), parallel_tol, noise_factor)
    if key not in _MOTION_CACHE:
        flaw = _motion_set_flaw_uncached(T, parallel_tol, B, noise_factor)
        _MOTION_CACHE.clear()
        _MOTION_CACHE[key] = flaw
    return _MOTION_CACHE[key]


def _motion_set_flaw_uncached(
    T: np.ndarray, parallel_tol: float, B: np.ndarray | None, noise_factor: float
) -> str:
    if T.shape[0] < 3:
        return f"hand-eye calibration needs at least 3 poses (2 motions), got {T.shape[0]}"
    i, j = np.triu_indices(T.shape[0], k=1)
    rel = np.swapaxes(T[i, :3, :3], -1, -2) @ T[j, :3, :3]
    rotvec = rotation_from_matrix(rel).as_rotvec()
    angle = np.linalg.norm(rotvec, axis=1)
    moving = angle > MIN_MOTION
    if np.count_nonzero(moving) < 2:
        return (
            f"hand-eye calibration needs at least 2 motions with a rotation, got "
            f"{np.count_nonzero(moving)} (the poses differ only by translations)"
        )
    axes = rotvec[moving] / angle[moving, None]
    s = np.linalg.svd(axes, compute_uv=False)
    if s[1] <= parallel_tol * s[0]:
        return (
            "hand-eye calibration: all relative rotations are about parallel axes "
            f"(axis spread {s[1] / s[0]:.2e} <= {parallel_tol:g}); the mount is then not "
            "determined (rotate the wrist about at least two different axes)"
        )
    if B is not None and noise_factor > 0.0:
        spread = cons.axis_spread(T, _view_fit(T, B))
        if not spread.ratio >= noise_factor:
            return (
                "hand-eye calibration: the rotation axes are parallel within the measurement "
                f"noise (their spread off the dominant axis, {np.rad2deg(spread.spread):.3g} "
                f"deg RMS, is {spread.ratio:.2g} times the {np.rad2deg(spread.noise):.3g} deg "
                f"that noise alone gives parallel axes, below {noise_factor:g}); the mount is "
                "not determined beyond the noise (rotate the wrist about at least two "
                "different axes, by more)"
            )
    return ""


#: The last least-squares fit of :func:`_view_fit` (the seven methods of a trial share it).
_FIT_CACHE: dict = {}


def _view_fit(G: np.ndarray, B: np.ndarray) -> cons.ViewFit:
    """:func:`eyebench.handeye.consistency.fit_views` of (G, B), cached for the last pair."""
    key = (G.shape, G.tobytes(), B.tobytes())
    if key not in _FIT_CACHE:
        _FIT_CACHE.clear()
        _FIT_CACHE[key] = cons.fit_views(G, B)
    return _FIT_CACHE[key]


def _tsai_hazards(G: np.ndarray) -> str:
    """The motions OpenCV's TSAI mishandles (issue #24871), as a clause, or ""."""
    i, j = np.triu_indices(G.shape[0], k=1)
    angle = rotation_from_matrix(np.swapaxes(G[i, :3, :3], -1, -2) @ G[j, :3, :3]).magnitude()
    parts = []
    k = int(np.argmin(angle))
    if angle[k] < TSAI_SMALL_ROTATION:
        parts.append(
            f"poses {i[k]} and {j[k]} differ by a rotation of {np.rad2deg(angle[k]):.3g} deg "
            "(a repeated pose: OpenCV's TSAI drops small rotations)"
        )
    k = int(np.argmax(angle))
    if angle[k] > np.pi - TSAI_NEAR_PI:
        parts.append(
            f"poses {i[k]} and {j[k]} differ by {np.rad2deg(angle[k]):.4g} deg (Tsai-Lenz is "
            "singular at 180 deg)"
        )
    if not parts:
        return ""
    return "; " + " and ".join(parts) + " (OpenCV issue #24871)"


#: Rotations between poses below this (rad) or within :data:`TSAI_NEAR_PI` of pi are named as
#: the likely cause when a TSAI result fails :func:`check_result`.
TSAI_SMALL_ROTATION = float(np.deg2rad(1.0))
TSAI_NEAR_PI = float(np.deg2rad(10.0))


def _check_limit(limit) -> float:
    """``max_mahalanobis``: a real number > 0, inf allowed (no check)."""
    if isinstance(limit, bool) or not isinstance(limit, numbers.Real | np.number):
        raise ValueError(f"max_mahalanobis: expected a number > 0, got {limit!r}")
    limit = float(limit)
    if not limit > 0.0:
        raise ValueError(f"max_mahalanobis: expected a number > 0 (inf: no check), got {limit}")
    return limit


def check_result(
    flange2base,
    board2cam_cv,
    cam2flange_cv,
    method: str,
    max_mahalanobis: float = cons.MAX_MAHALANOBIS,
    consensus_factor: float = cons.CONSENSUS_FACTOR,
) -> cons.Consistency:
    """Refuse a hand-eye result that contradicts the data it came from (no truth needed).

    The result's residual of ``G_i X B_i = Z`` (with its best board pose) is compared with the
    least-squares fit's (:func:`eyebench.handeye.consistency.consistency`), giving its distance
    ``d`` in standard deviations of the fit. The result is refused when ``d`` exceeds both
    ``max_mahalanobis`` and ``consensus_factor`` times the smallest distance among the results
    of all of :data:`METHODS` on the same data (those OpenCV returns): far from what the data
    allow, and far beyond the closest closed form on these data. The second limit keeps precise
    data (where every closed form is many fit deviations from the optimum, PARK's 2 mm against
    the fit's 1 mm) from refusing accurate methods.

    Parameters
    ----------
    flange2base : array-like, shape (V, 4, 4), mm
    board2cam_cv : array-like, shape (V, 4, 4), mm
    cam2flange_cv : array-like, shape (4, 4), mm
        The result, mount of the **OpenCV** camera frame.
    method : str
        Its name, for the message.
    max_mahalanobis : float
        > 0; inf accepts every result.
    consensus_factor : float
        >= 0; 0 uses ``max_mahalanobis`` alone.

    Returns
    -------
    eyebench.handeye.consistency.Consistency
        When the result passes.

    Raises
    ------
    RuntimeError
        ``"<method>: the result contradicts the data ..."`` with the distances, the residuals
        and, for TSAI, the motions it mishandles.
    """
    G = check_poses(flange2base, "flange2base")
    B = check_poses(board2cam_cv, "board2cam_cv", G.shape[0])
    X = _check_pose(cam2flange_cv, "cam2flange_cv")
    max_mahalanobis = _check_limit(max_mahalanobis)
    consensus_factor = check_scalar(consensus_factor, "consensus_factor")
    if not consensus_factor >= 0.0:
        raise ValueError(f"consensus_factor: expected a factor >= 0, got {consensus_factor}")
    c = cons.consistency(G, B, X, _view_fit(G, B))
    return _judge(c, G, B, method, max_mahalanobis, consensus_factor)


def _judge(c, G, B, method: str, max_mahalanobis: float, consensus_factor: float):
    """:func:`check_result`'s decision on a result's :class:`Consistency` ``c``."""
    if c.mahalanobis <= max_mahalanobis:
        return c
    best = float(min((m.mahalanobis for m in _method_checks(G, B).values()), default=0.0))
    limit = max(max_mahalanobis, consensus_factor * best)
    if c.mahalanobis <= limit:
        return c
    hint = _tsai_hazards(G) if method == "TSAI" else ""
    raise RuntimeError(
        f"{method}: the result contradicts the data: it is {c.mahalanobis:.3g} standard "
        f"deviations of the least-squares fit from it, beyond {max_mahalanobis:g} and "
        f"{consensus_factor:g} times the {best:.3g} of the closest method; residual "
        f"{np.rad2deg(c.rms_rot):.3g} deg, {c.rms_trans:.3g} mm RMS per view against the "
        f"fit's {np.rad2deg(c.fit_rms_rot):.3g} deg, {c.fit_rms_trans:.3g} mm" + hint
    )


#: Every method's result and its consistency on the last data (:func:`_method_checks`).
_CHECK_CACHE: dict = {}


def _method_checks(G: np.ndarray, B: np.ndarray) -> dict:
    """Method -> Consistency of OpenCV's result, for the methods that return one (cached)."""
    key = (G.shape, G.tobytes(), B.tobytes())
    if key not in _CHECK_CACHE:
        fit = _view_fit(G, B)
        out = {}
        for m in METHODS:
            try:
                X, _ = _mount(G, B, m)
            except RuntimeError:
                continue
            out[m] = cons.consistency(G, B, X, fit)
        _CHECK_CACHE.clear()
        _CHECK_CACHE[key] = out
    return _CHECK_CACHE[key]


@dataclass(frozen=True, eq=False)
class HandEyeEstimate:
    """A hand-eye calibration result.

    Attributes
    ----------
    method : str
        One of :data:`METHODS`.
    cam2flange : ndarray, shape (4, 4), mm
        Estimated mount of the **paper** camera frame on the flange.
    board2base : ndarray, shape (4, 4), mm, or None
        Estimated board pose in base (robot-world methods SHAH, LI only).
    """

    method: str
    cam2flange: np.ndarray
    board2base: np.ndarray | None = None


def _silent_call(fn, *args, **kwargs):
    # TSAI reports its failure only through OpenCV's logger; the failure is detected from the
    # result instead, so the log line would only flood the job logs.
    level = cv2.utils.logging.getLogLevel()
    cv2.utils.logging.setLogLevel(cv2.utils.logging.LOG_LEVEL_SILENT)
    try:
        return fn(*args, **kwargs)
    finally:
        cv2.utils.logging.setLogLevel(level)


def _rigid(R, t, method: str, what: str) -> np.ndarray:
    R = np.asarray(R, dtype=float)
    t = np.asarray(t, dtype=float).reshape(3)
    if not (np.all(np.isfinite(R)) and np.all(np.isfinite(t))):
        raise RuntimeError(f"{method}: OpenCV returned non-finite {what}")
    if not np.allclose(R.T @ R, np.eye(3), atol=1e-6) or np.linalg.det(R) <= 0:
        raise RuntimeError(f"{method}: OpenCV returned a {what} rotation that is not a rotation")
    if np.allclose(R, np.eye(3), rtol=0.0, atol=1e-12) and np.allclose(
        t, 0.0, rtol=0.0, atol=1e-12
    ):
        raise RuntimeError(
            f"{method}: OpenCV returned R = I, t = 0 for the {what} (its silent failure: "
            "not enough informative motions, the rotations between poses are too small)"
        )
    # re-orthonormalise: OpenCV's solutions are orthonormal only to ~1e-12
    R = rotation_from_matrix(R).as_matrix()
    return pt.transform_from(R, t)


def _opencv_mount(G: np.ndarray, B: np.ndarray, method: str):
    """OpenCV's result of ``method``: ``(cam2flange_cv, board2base or None)``, or RuntimeError."""
    try:
        if method in HAND_EYE_METHODS:
            R, t = _silent_call(
                cv2.calibrateHandEye,
                list(G[:, :3, :3]),
                list(G[:, :3, 3:]),
                list(B[:, :3, :3]),
                list(B[:, :3, 3:]),
                method=HAND_EYE_METHODS[method],
            )
            return _rigid(R, t, method, "cam2gripper"), None
        base2flange = np.linalg.inv(G)
        R_bw, t_bw, R_gc, t_gc = _silent_call(
            cv2.calibrateRobotWorldHandEye,
            list(B[:, :3, :3]),
            list(B[:, :3, 3:]),
            list(base2flange[:, :3, :3]),
            list(base2flange[:, :3, 3:]),
            method=ROBOT_WORLD_METHODS[method],
        )
    except cv2.error as exc:
        raise RuntimeError(f"{method}: OpenCV raised: {str(exc).strip().splitlines()[-1]}") from exc
    base2board = _rigid(R_bw, t_bw, method, "base2world")
    flange2cam_cv = _rigid(R_gc, t_gc, method, "gripper2cam")
    return pt.invert_transform(flange2cam_cv), pt.invert_transform(base2board)


#: OpenCV's result of each method on the last data: :func:`calibrate_hand_eye` and
#: :func:`_method_checks` need the same seven (OpenCV's solvers are deterministic).
_MOUNT_CACHE: dict = {}


def _mount(G: np.ndarray, B: np.ndarray, method: str):
    """:func:`_opencv_mount`, cached for the last (G, B); a failure is not cached (re-raised)."""
    key = (G.shape, G.tobytes(), B.tobytes())
    if key not in _MOUNT_CACHE:
        _MOUNT_CACHE.clear()
        _MOUNT_CACHE[key] = {}
    done = _MOUNT_CACHE[key]
    if method not in done:
        done[method] = _opencv_mount(G, B, method)
    X, Z = done[method]
    return X.copy(), None if Z is None else Z.copy()


def calibrate_hand_eye(
    flange2base,
    board2cam_cv,
    method: str,
    parallel_tol: float = PARALLEL_TOL,
    noise_factor: float = cons.NOISE_SPREAD_FACTOR,
    max_mahalanobis: float = cons.MAX_MAHALANOBIS,
    consensus_factor: float = cons.CONSENSUS_FACTOR,
) -> HandEyeEstimate:
    """Estimate the hand-camera mount from robot poses and board poses.

    Parameters
    ----------
    flange2base : array-like, shape (V, 4, 4), mm
        Reported robot poses (forward kinematics of the measured joints), OpenCV's
        ``gripper2base``.
    board2cam_cv : array-like, shape (V, 4, 4), mm
        Board pose in the OpenCV camera frame per view, OpenCV's ``target2cam``.
    method : str
        One of :data:`METHODS`.
    parallel_tol, noise_factor : float
        See :func:`check_motion_set`.
    max_mahalanobis, consensus_factor : float
        See :func:`check_result` (``max_mahalanobis=inf``: no check).

    Returns
    -------
    HandEyeEstimate

    Raises
    ------
    DegenerateGeometryError
        Degenerate motion set, also within the noise (:func:`check_motion_set`).
    ValueError
        Poses that are not rigid transforms (:func:`check_poses`), mismatched counts, an
        unknown ``method`` or a bad tolerance.
    RuntimeError
        OpenCV raised, returned non-finite output or its silent ``R = I, t = 0``, or a result
        that contradicts the data (:func:`check_result`).
    """
    check_choice(method, "method", METHODS)
    G = check_poses(flange2base, "flange2base")
    B = check_poses(board2cam_cv, "board2cam_cv", G.shape[0])
    max_mahalanobis = _check_limit(max_mahalanobis)
    # check_motion_set without its second check of G and B
    parallel_tol, noise_factor = _check_motion_tolerances(parallel_tol, noise_factor)
    flaw = _motion_set_flaw(G, parallel_tol, B, noise_factor)
    if flaw:
        raise DegenerateGeometryError(flaw)
    cam2flange_cv, board2base = _mount(G, B, method)
    if np.isfinite(max_mahalanobis):
        consensus_factor = check_scalar(consensus_factor, "consensus_factor")
        if not consensus_factor >= 0.0:
            raise ValueError(f"consensus_factor: expected a factor >= 0, got {consensus_factor}")
        _judge(_method_checks(G, B)[method], G, B, method, max_mahalanobis, consensus_factor)
    return HandEyeEstimate(method, paper_from_cv_pose(cam2flange_cv), board2base)
