"""The paper's section 2 on a real robot: leave one view out on eye-in-hand calibration data.

Protocol (issue 11, section 1), for a data set of V views (:mod:`eyebench.real.eye_in_hand_data`)
and each held-out view ``i`` (one *fold*):

1. Intrinsics from the other V - 1 views: :func:`eyebench.baselines.calibrate_opencv`
   (OpenCV ``calibrateCamera``, distortion ``k1 k2 p1 p2 k3``, its convergence check), which
   also gives the board pose in each of those views, ``board2cam_cv`` (OpenCV camera frame).
2. The hand-eye mount from the same views, by each method of
   :data:`eyebench.handeye.METHODS` (:func:`eyebench.handeye.calibrate_hand_eye`: the five
   ``calibrateHandEye`` methods and SHAH, LI), fed the reported gripper poses.
3. The board's pose in the robot base: every training view gives one through its chain,
   ``board2base_j = flange2base_j @ cam2flange_cv @ board2cam_cv_j``; the estimate is their
   mean (``scipy.spatial.transform.Rotation.mean`` of the rotations, the mean of the
   translations). The same rule serves every method (SHAH and LI also return a board pose;
   it is not used, so that the methods differ only in their mount). The scatter of the
   chains about the mean (``board_scatter_mm``, ``board_scatter_deg``: RMS distance and RMS
   angle) measures how consistent the robot poses and the mount are.
4. View ``i``'s corners are measured with the paper's formulas: the camera at view ``i`` is
   ``flange2base_i @ cam2flange`` (:func:`eyebench.handeye.chain.estimated_camera` with the
   fold's K), each corner's pixel is back-projected to the board plane (the one known
   coordinate), and the result is compared with the corner's known position on the board:
   ``loo_err_mm`` is the RMS over the view's corners of the 3D distance, mm. Nothing of view
   ``i`` but its pixels and its robot pose enters.

Which frame plays the paper's "base". The paper's formulas (2-2)-(2-8) take a frame in which
the point has one known coordinate. The board plane is not a coordinate plane of the robot
base (on the KUKA data the board hangs on a wall, its normal within 1.6 degrees of base x),
so the measurement frame is the **board frame with its axes renamed**: ``X = board x`` (along
the columns), ``Y = s * board z`` (the board normal, ``s = +-1`` chosen so that Y points away
from the cameras, i.e. the cameras look along +Y as the paper's camera does), ``Z = X x Y``
(``-s * board y``), origin at corner (0, 0). The board plane is then ``y = 0``. Not the board
frame itself (plane ``z = 0``): its z axis is close to every optical axis, so the paper angle
phi is near +-90 degrees, where ``T1(theta) T2(phi) T3(psi)`` is singular and psi (the roll
that eq. (2-1) sets to zero) is not defined (on the KUKA data phi = 87 degrees and the split
of the roll between theta and psi is arbitrary). In the renamed frame phi and psi are small and
psi is the camera's roll against the board's rows (``psi_deg``, and ``abs_psi_deg``; the
roll against the robot base's horizontal is ``psi_base_deg``, meaningful only when the optical
axis is far from the base's vertical, as on the KUKA data). The corrected variants do not
depend on the choice (a rigid change of frame moves the ray and the plane together).

The printed formula does (erratum E8, ``docs/paper-errata.md``): its line passes through the
origin of the chosen frame, so its error is a property of the frame as much as of the camera.
With the known coordinate 0 (the board plane ``y = 0``) the paper's separate zero case
applies, which returns the image point's x and z: its error is about the distance between the
lens's foot on the board plane and the corner. Variant ``paper/printed_robot_base`` applies
the printed formula in the robot base frame instead, with the base coordinate closest to the
board normal as the known one (its value per corner from the estimated board pose), the
general case (2-3)-(2-8).

Variants of step 4 (:data:`VARIANTS`):

- ``paper/printed``: eqs. (2-2)-(2-8) as printed, raw pixels;
- ``paper/corrected``: the ray through the lens, raw pixels (the paper has no lens model);
- ``paper/corrected_psi0``: the same with eq. (2-1) (psi = 0);
- ``paper/corrected_undistorted``, ``paper/corrected_psi0_undistorted``: the same on pixels
  undistorted with the fold's calibrated distortion
  (:func:`eyebench.baselines.backprojection.undistort_to_normalised`, then K);
- ``opencv``: :func:`eyebench.baselines.backproject_opencv` (``undistortPoints`` and the ray
  cut), the modern route;
- ``paper/printed_robot_base``: the printed formula in the robot base frame (see above).

Other per-fold rows: ``calibration//calib_rms_px`` (the fold's reprojection RMS, px) and its
``fx_px``, ``fy_px``, ``cx_px``, ``cy_px``; per method ``chain_reproj_px``, the RMS distance
between view ``i``'s detected corners and the board projected through the chain (fold's K and
distortion, the method's mount, view ``i``'s robot pose, the mean board pose). Calibration
fits each view's board pose to its pixels, so its RMS is the detection noise; the chain
replaces that pose by the robot's, so the excess of ``chain_reproj_px`` over ``calib_rms_px``
is the robot's pose error (plus the mount's), which synthetic data does not have.

Result: a tidy frame with the columns of the study layer's contract (``study, sweep, x,
method, variant, chunk, trial, metric, value, failed, reason``): ``study`` is :data:`STUDY`,
``sweep`` the data set's name, ``x`` 0, ``method`` the hand-eye method (``calibration`` for
the intrinsics rows), ``chunk`` 0, ``trial`` the held-out view. A failure (calibration not
converged, a degenerate motion set, OpenCV raising, a degenerate point) is a row with
``failed=True``, value NaN and the exception as reason.

Cost: one fold is one OpenCV calibration of 29 views x 476 corners (0.3 s) and its
convergence check (0.5 s, a dense least-squares step over all 180 parameters), then 7
hand-eye calibrations and 7 x 7 back-projections of 476 points (0.1 s): about 30 s for the
KUKA set on one core. Every fold is independent (``views`` runs a subset).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

import cv2
import numpy as np
import pandas as pd
import pytransform3d.transformations as pt
from scipy.spatial.transform import Rotation

from eyebench import baselines, paper
from eyebench._errors import DegenerateGeometryError
from eyebench.baselines.backprojection import undistort_to_normalised
from eyebench.handeye.calibrate import METHODS, calibrate_hand_eye, cv_from_paper_pose
from eyebench.handeye.chain import estimated_camera
from eyebench.handeye.refine import refine_hand_eye, refined_label
from eyebench.real.eye_in_hand_data import EyeInHandData

__all__ = [
    "CALIBRATION",
    "COLUMNS",
    "DISTORTION",
    "MAIN_METRIC",
    "STUDY",
    "VARIANTS",
    "FoldCalibration",
    "board_frame_sign",
    "leave_one_view_out",
    "leave_one_view_out_with_folds",
    "mean_pose",
    "measurement_frame",
]

STUDY = "real_eye_in_hand"
#: Distortion model of the intrinsic calibration.
DISTORTION = "k1k2p1p2k3"
#: The reprojection-error refinement of the hand-eye mount and board pose (issue 13), started
#: from PARK: ``REPROJ(PARK)``.
REFINE_START = "PARK"
REFINED = refined_label(REFINE_START)
#: Every hand-eye label of the tables: the seven closed-form methods, then the refinement.
HANDEYE_LABELS = (*METHODS, REFINED)
#: ``method`` of the rows that belong to the intrinsic calibration.
CALIBRATION = "calibration"
MAIN_METRIC = "loo_err_mm"
#: Variant -> (formula, psi_zero, undistorted pixels, frame); formula "opencv" is the
#: OpenCV route, frame "board" the renamed board frame, "robot_base" the robot's base.
VARIANTS = {
    "paper/printed": ("printed", False, False, "board"),
    "paper/corrected": ("corrected", False, False, "board"),
    "paper/corrected_psi0": ("corrected", True, False, "board"),
    "paper/corrected_undistorted": ("corrected", False, True, "board"),
    "paper/corrected_psi0_undistorted": ("corrected", True, True, "board"),
    "opencv": ("opencv", False, False, "board"),
    "paper/printed_robot_base": ("printed", False, False, "robot_base"),
}
#: Tidy columns (the study layer's contract, restated so that this package does not import it).
COLUMNS = (
    "study",
    "sweep",
    "x",
    "method",
    "variant",
    "chunk",
    "trial",
    "metric",
    "value",
    "failed",
    "reason",
)
_CALIB_METRICS = ("calib_rms_px", "fx_px", "fy_px", "cx_px", "cy_px")
_METHOD_METRICS = (
    "board_scatter_mm",
    "board_scatter_deg",
    "chain_reproj_px",
    "psi_deg",
    "abs_psi_deg",
    "psi_base_deg",
)


def _reason(exc: BaseException) -> str:
    return f"{type(exc).__name__}: {exc}".replace("\n", " ")[:300]


def mean_pose(T) -> np.ndarray:
    """The mean of rigid transforms: ``Rotation.mean`` of the rotations, mean translation.

    Parameters
    ----------
    T : array-like, shape (V, 4, 4)

    Returns
    -------
    ndarray, shape (4, 4)
    """
    T = np.asarray(T, dtype=float)
    R = Rotation.from_matrix(T[:, :3, :3]).mean().as_matrix()
    return pt.transform_from(R, T[:, :3, 3].mean(axis=0))


def _scatter(T, mean) -> tuple[float, float]:
    """RMS distance (mm) and RMS angle (degrees) of poses about their mean."""
    d = np.linalg.norm(T[:, :3, 3] - mean[:3, 3], axis=1)
    ang = Rotation.from_matrix(mean[:3, :3].T @ T[:, :3, :3]).magnitude()
    return float(np.sqrt(np.mean(d**2))), float(np.rad2deg(np.sqrt(np.mean(ang**2))))


def board_frame_sign(board2cam_cv) -> int:
    """+1 if the board's z axis points away from the cameras (on average), else -1.

    Parameters
    ----------
    board2cam_cv : array-like, shape (V, 4, 4)
        Board pose in the OpenCV camera frame per view (optical axis z).

    Returns
    -------
    int
    """
    T = np.asarray(board2cam_cv, dtype=float)
    return 1 if np.mean(T[:, 2, 2]) > 0 else -1


def measurement_frame(sign: int) -> np.ndarray:
    """``meas2board``: the renamed board frame in which the board plane is y = 0.

    Axes (columns of the rotation, in board coordinates): ``X = x``, ``Y = sign * z``,
    ``Z = X x Y = -sign * y``; origin at the board origin.

    Parameters
    ----------
    sign : +1 or -1
        :func:`board_frame_sign`.

    Returns
    -------
    ndarray, shape (4, 4)
    """
    if sign not in (1, -1):
        raise ValueError(f"sign: expected +1 or -1, got {sign!r}")
    R = np.column_stack([[1.0, 0.0, 0.0], [0.0, 0.0, sign], [0.0, -sign, 0.0]])
    return pt.transform_from(R, np.zeros(3))


def _locate(variant: str, K, dist, cam2flange, flange2frame, uv, uv_und, axis, value, f):
    """Corner points in the measurement frame (N, 3) by one variant; raises on a bad point."""
    formula, psi_zero, undistorted, _ = VARIANTS[variant]
    cam = estimated_camera(K, cam2flange, flange2frame, f)
    if formula == "opencv":
        return baselines.backproject_opencv(
            K, dist, cv_from_paper_pose(cam.cam2base), uv, axis, value
        )
    return paper.backproject(
        cam, uv_und if undistorted else uv, axis, value, formula, psi_zero=psi_zero
    )


class _Rows:
    """Collects tidy rows of one fold."""

    def __init__(self, dataset: str, view: int) -> None:
        self.dataset, self.view, self.rows = dataset, view, []

    def add(self, method: str, variant: str, metric: str, value=np.nan, reason: str = "") -> None:
        failed = bool(reason) or not np.isfinite(value)
        self.rows.append(
            (
                STUDY,
                self.dataset,
                0.0,
                method,
                variant,
                0,
                self.view,
                metric,
                np.nan if failed else float(value),
                failed,
                reason if failed else "",
            )
        )

    def fail_method(self, method: str, reason: str) -> None:
        for metric in _METHOD_METRICS:
            self.add(method, "", metric, reason=reason)
        for variant in VARIANTS:
            self.add(method, variant, MAIN_METRIC, reason=reason)


@dataclass(frozen=True)
class FoldCalibration:
    """What one fold (held-out view ``view``) calibrated from the other views.

    The intrinsic calibration (step 1) and the ``REPROJ(PARK)`` refinement of the mount and
    board pose; the arrays are None, and ``reason`` says why, when a step failed.

    Attributes
    ----------
    view : int
        The held-out view.
    reason : str
        ``""`` when both steps succeeded, else the failure (which step, the exception).
    K : ndarray, shape (3, 3), px, or None
    dist : ndarray, shape (5,) or (1, 5), or None
        OpenCV distortion ``k1 k2 p1 p2 k3`` (as :func:`eyebench.baselines.calibrate_opencv`).
    rms : float, px
        The calibration's reprojection RMS (NaN when it failed).
    board2cam : ndarray, shape (V - 1, 4, 4), mm, or None
        The board's pose in each training view (OpenCV camera frame), training views in order.
    cam2flange, board2base : ndarray, shape (4, 4), mm, or None
        The refined mount (paper camera frame) and board pose in base.
    cov : ndarray, shape (12, 12), or None
        The refinement's Gauss-Newton covariance (:attr:`RefinedHandEye.cov`).
    """

    view: int
    reason: str = ""
    K: np.ndarray | None = None
    dist: np.ndarray | None = None
    rms: float = np.nan
    board2cam: np.ndarray | None = None
    cam2flange: np.ndarray | None = None
    board2base: np.ndarray | None = None
    cov: np.ndarray | None = None

    @property
    def ok(self) -> bool:
        return not self.reason


def _fold(
    data: EyeInHandData, i: int, methods: Sequence[str]
) -> tuple[list[tuple], FoldCalibration]:
    out = _Rows(data.name, i)
    train = [j for j in range(data.n_views) if j != i]
    objs = [data.view_points(j)[0] for j in train]
    imgs = [data.uv[j] for j in train]
    try:
        calib = baselines.calibrate_opencv(objs, imgs, data.image_size, DISTORTION)
    except (RuntimeError, DegenerateGeometryError) as exc:
        for metric in _CALIB_METRICS:
            out.add(CALIBRATION, "", metric, reason=_reason(exc))
        for m in methods:
            out.fail_method(m, f"calibration failed: {_reason(exc)}")
        return out.rows, FoldCalibration(i, f"calibration failed: {_reason(exc)}")
    K, dist = calib.K, calib.dist
    for metric, value in zip(
        _CALIB_METRICS, (calib.rms, K[0, 0], K[1, 1], K[0, 2], K[1, 2]), strict=True
    ):
        out.add(CALIBRATION, "", metric, value)
    board2cam = np.array(
        [
            pt.transform_from(cv2.Rodrigues(r)[0], t)
            for r, t in zip(calib.rvecs, calib.tvecs, strict=True)
        ]
    )
    meas2board = measurement_frame(board_frame_sign(board2cam))
    obj_i, uv_i = data.view_points(i)
    xy, und_ok = undistort_to_normalised(K, dist, uv_i)
    uv_und = xy @ K[:2, :2].T + K[:2, 2]
    G = data.flange2base
    f = data.image_distance_mm

    def measure(m: str, cam2flange, board2base=None) -> None:
        """Every metric of view i through the chain of one hand-eye result (paper mount)."""
        cam2flange_cv = cv_from_paper_pose(cam2flange)
        chains = G[train] @ cam2flange_cv @ board2cam
        if board2base is None:
            board2base = mean_pose(chains)
        mm, deg = _scatter(chains, board2base)
        out.add(m, "", "board_scatter_mm", mm)
        out.add(m, "", "board_scatter_deg", deg)
        # view i through the chain: robot pose, mount and mean board pose, no image fit
        base2cam_cv = pt.invert_transform(G[i] @ cam2flange_cv)
        pred = base2cam_cv @ board2base
        uv_pred, _ = cv2.projectPoints(obj_i, cv2.Rodrigues(pred[:3, :3])[0], pred[:3, 3], K, dist)
        out.add(
            m, "", "chain_reproj_px", np.sqrt(np.mean(np.sum((uv_pred[:, 0] - uv_i) ** 2, axis=1)))
        )
        meas2base = board2base @ meas2board
        flange2meas = pt.invert_transform(meas2base) @ G[i]
        psi = np.rad2deg(estimated_camera(K, cam2flange, flange2meas, f).psi)
        out.add(m, "", "psi_deg", psi)
        out.add(m, "", "abs_psi_deg", abs(psi))
        out.add(m, "", "psi_base_deg", np.rad2deg(estimated_camera(K, cam2flange, G[i], f).psi))
        truth_board = obj_i
        truth_base = pt.transform(board2base, pt.vectors_to_points(obj_i))[:, :3]
        k_base = int(np.argmax(np.abs(board2base[:3, 2])))
        for variant, (_, _, undistorted, frame) in VARIANTS.items():
            if undistorted and not und_ok.all():
                out.add(
                    m,
                    variant,
                    MAIN_METRIC,
                    reason=(f"undistortion did not converge for {int(np.sum(~und_ok))} corner(s)"),
                )
                continue
            try:
                if frame == "board":
                    p = _locate(
                        variant, K, dist, cam2flange, flange2meas, uv_i, uv_und, "y", 0.0, f
                    )
                    err = pt.transform(meas2board, pt.vectors_to_points(p))[:, :3] - truth_board
                else:
                    p = _locate(
                        variant,
                        K,
                        dist,
                        cam2flange,
                        G[i],
                        uv_i,
                        uv_und,
                        "xyz"[k_base],
                        truth_base[:, k_base],
                        f,
                    )
                    err = p - truth_base
            except DegenerateGeometryError as exc:
                out.add(m, variant, MAIN_METRIC, reason=_reason(exc))
                continue
            out.add(m, variant, MAIN_METRIC, np.sqrt(np.mean(np.sum(err**2, axis=1))))

    fold = FoldCalibration(i, f"{REFINED} not run", K, dist, float(calib.rms), board2cam)
    closed_form = {}
    for m in methods:
        if m == REFINED:
            continue
        try:
            closed_form[m] = he = calibrate_hand_eye(G[train], board2cam, m)
        except (RuntimeError, DegenerateGeometryError) as exc:
            out.fail_method(m, _reason(exc))
            continue
        measure(m, he.cam2flange)
    if REFINED in methods:
        # the mount and board pose refined on the training views' corner reprojection error
        # (eyebench.handeye.refine), started from PARK, with the calibration's intrinsics
        start = closed_form.get(REFINE_START)
        if start is None:
            out.fail_method(REFINED, f"no {REFINE_START} result to start from")
            fold = replace(fold, reason=f"no {REFINE_START} result to start from")
        else:
            try:
                ref = refine_hand_eye(
                    G[train], objs, imgs, K, dist, start, board2cam, distortion=DISTORTION
                )
            except (RuntimeError, DegenerateGeometryError, ValueError) as exc:
                out.fail_method(REFINED, _reason(exc))
                fold = replace(fold, reason=f"{REFINED} failed: {_reason(exc)}")
            else:
                measure(REFINED, ref.cam2flange, ref.board2base)
                fold = replace(
                    fold, reason="", cam2flange=ref.cam2flange, board2base=ref.board2base,
                    cov=ref.cov,
                )  # fmt: skip
    return out.rows, fold


def leave_one_view_out(
    data: EyeInHandData,
    methods: Sequence[str] = HANDEYE_LABELS,
    views: Sequence[int] | None = None,
) -> pd.DataFrame:
    """Run the leave-one-view-out protocol (module docstring) on one data set.

    Parameters
    ----------
    data : EyeInHandData
        From :func:`eyebench.real.eye_in_hand_data.load_eye_in_hand`.
    methods : sequence of str
        Hand-eye methods, a subset of :data:`HANDEYE_LABELS` (the seven closed-form methods and
        ``REPROJ(PARK)``, which needs PARK in the list too).
    views : sequence of int or None
        Held-out views to run (folds); None: all.

    Returns
    -------
    pandas.DataFrame
        Tidy rows, columns :data:`COLUMNS` (module docstring).
    """
    return leave_one_view_out_with_folds(data, methods, views)[0]


def leave_one_view_out_with_folds(
    data: EyeInHandData,
    methods: Sequence[str] = HANDEYE_LABELS,
    views: Sequence[int] | None = None,
) -> tuple[pd.DataFrame, list[FoldCalibration]]:
    """:func:`leave_one_view_out`, and what each fold calibrated (for other studies to reuse).

    Returns
    -------
    rows : pandas.DataFrame
        As :func:`leave_one_view_out`.
    folds : list of FoldCalibration
        One per held-out view, in the order of ``views``; without ``REPROJ(PARK)`` in
        ``methods`` every fold's ``reason`` says the refinement did not run.
    """
    if not isinstance(data, EyeInHandData):
        raise ValueError(f"data: expected an EyeInHandData, got {type(data).__name__}")
    methods = list(methods)
    unknown = [m for m in methods if m not in HANDEYE_LABELS]
    if unknown or not methods:
        raise ValueError(
            f"methods: expected a non-empty subset of {list(HANDEYE_LABELS)}, got {methods}"
        )
    views = list(range(data.n_views)) if views is None else [int(v) for v in views]
    bad = [v for v in views if not 0 <= v < data.n_views]
    if bad:
        raise ValueError(f"views: {bad} outside 0 .. {data.n_views - 1}")
    results = [_fold(data, i, methods) for i in views]
    rows = [r for fold_rows, _ in results for r in fold_rows]
    df = pd.DataFrame(rows, columns=list(COLUMNS))
    df = df.astype(
        {"x": "float64", "chunk": "int64", "trial": "int64", "value": "float64", "failed": "bool"}
    )
    return df, [fold for _, fold in results]
