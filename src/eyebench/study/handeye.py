"""Eye-in-hand end to end: calibrate the hand camera, then measure weld seams with it.

One trial (:func:`run_trial`):

1. The PUMA 560 puts the hand camera (true mount :data:`eyebench.scenes.CAM2FLANGE_DEFAULT`,
   true intrinsics and lens distortion of the preset ``camera`` of
   :mod:`eyebench.scenes.presets`: ``kuka_hand`` by default, the real KUKA camera with its
   k1 k2 p1 p2 k3; ``legacy_hand`` the first synthetic camera, no distortion) at
   ``n_poses`` poses over a chessboard lying on the table
   (:func:`eyebench.handeye.poses.calibration_poses`: rotations of up to ``rot_spread_deg``
   about the board centre, IK for the joints). The board corners are imaged through the
   lens distortion with Gaussian noise ``calib_sigma_px``; the robot reports its joints with
   Gaussian noise ``joint_sigma_deg`` per joint.
2. Intrinsics from :func:`eyebench.baselines.calibrate_opencv` on those views (model
   ``distortion``; ``auto``: the full ``k1k2p1p2k3`` for a camera with distortion, ``k1k2``
   for the distortion-free legacy one); a calibration whose RMS is far above the injected
   noise, or whose focal
   lengths are more than ``max_f_deviation`` from the datasheet values, is flagged and the
   trial fails for every method.
3. The mount from each of OpenCV's hand-eye methods (:data:`eyebench.handeye.METHODS`), fed
   with the forward kinematics of the reported joints and the board poses of step 2, each
   checked against the data (:func:`eyebench.handeye.check_result`, and the motion set within
   the noise, :func:`eyebench.handeye.check_motion_set`); and ``REPROJ(PARK)``
   (:data:`REFINED`): PARK's mount and board pose refined on the corners' reprojection error
   (:func:`eyebench.handeye.refine_hand_eye`, intrinsics held). Sweep ``axis_cone_deg``
   draws the calibration rotations about axes within that half-angle of
   :data:`eyebench.handeye.poses.CONE_AXIS` (180: uniform on the sphere, the other sweeps).
4. ``n_meas_poses`` measurement poses (:func:`eyebench.handeye.poses.measurement_pose`, the
   camera 350-500 mm above a planar seam of ``n_points`` points, tilted 10-30 degrees, paper
   angle psi uniform in +-``psi_deg``; seam size ``seam_size`` times the smaller side of the
   field of view). The seam pixels are imaged through the lens distortion and carry noise
   ``meas_sigma_px``, the joints
   ``joint_sigma_deg``, and the known height a per-trial error ``known_error_mm``
   (a systematic error, e.g. a wrong table height). Each method's estimated mount and the
   estimated intrinsics give the seam points by each variant of
   :data:`eyebench.variants.SWEPT` (``printed``, ``corrected``, ``corrected_psi0``,
   ``opencv``): the paper's formulas take the distorted pixels as they are (they have no lens
   model), ``opencv`` undistorts them with the estimated distortion. Method ``oracle`` uses the
   true intrinsics, distortion and mount (measurement errors only).

The section's optional ``methods`` (:data:`METHOD_LABELS`) restricts steps 3-4 to those
methods; the hand-eye methods draw nothing from the generator, so the others' numbers do not
change.

Tidy rows (the study contract of :mod:`eyebench.study`), per trial:

- ``calibration//calib_rms_px``: reprojection RMS of the intrinsic calibration, px;
  ``calibration//rot_spread_deg``: RMS rotation between the calibration poses, degrees;
  ``calibration//covered_radius``: how far the board corners reach in the calibration views
  (:func:`eyebench.scenes.presets.covered_radius`, 1 = an image corner);
- ``scene//covered_radius``: the same for the measured seam pixels of the trial;
- ``<method>//he_rot_deg``, ``he_trans_mm``: error of the estimated mount (rotation angle,
  degrees; translation, mm);
- ``SHAH|LI|REPROJ(PARK)//board_rot_deg``, ``board_trans_mm``: error of the board pose they
  also estimate;
- ``<method>/<variant>/seam_mm``: RMS over all seam points of all measurement poses of the 3D
  error, mm;
- sweep ``budget`` only (x = 0, the nominal condition): ``<method>/<source>/budget_mm``, the
  seam RMS error with one error source switched on alone (see :data:`BUDGET`), all on together
  with the paper's complete recipe (``all``: printed formula with psi = 0), all noise on
  with the corrected formula (``all_noise``) and with the corrected formula and psi = 0
  (``all_psi0``). :mod:`eyebench.handeye.budget` turns them into
  shares.

Failures are rows with ``failed=True`` and the reason: the flagged calibration, degenerate
motion sets, OpenCV raising, TSAI's silent ``R = I, t = 0``, and degenerate seam points.

Cost: about 60-100 ms a trial (IK of the poses 5 ms each, the calibration 20-70 ms).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from eyebench import DegenerateGeometryError, scenes
from eyebench.handeye.calibrate import (
    METHODS,
    CameraCalibration,
    calibrate_camera_views,
    calibrate_hand_eye,
    pose_error,
)
from eyebench.handeye.chain import estimated_camera, locate_seam_with
from eyebench.handeye.poses import board_pose, calibration_poses, measurement_pose, rotation_spread
from eyebench.handeye.refine import refine_hand_eye, refined_label
from eyebench.scenes.presets import CameraPreset, camera_preset, covered_radius
from eyebench.scenes.setups import SEAM_SIZE
from eyebench.study import _common
from eyebench.study._common import (
    Rows,
    deg,
    failure_reason,
    first_trial,
    selected_methods,
    trial_rms,
)
from eyebench.variants import SWEPT

if TYPE_CHECKING:
    import pandas as pd

STUDY = "handeye"
#: Variants of the sweep rows.
SEAM_VARIANTS = SWEPT
# every source of error off (the true intrinsics and mount, exact joints, pixels and height,
# the pinhole image); each budget entry switches some on and names its formula
_NOTHING = dict(K=False, X=False, joints=False, pixels=False, height=False, lens=False)
_EVERYTHING = dict.fromkeys(_NOTHING, True)
#: Error budget: source -> what is switched on. ``K``/``X``: estimated intrinsics / mount
#: (else the truth), ``joints``/``pixels``/``height``: noisy measurement joints / seam pixels
#: / known height, ``lens``: seam pixels imaged through the lens distortion (else the pinhole
#: image; the paper's formulas have no lens model), ``variant``: the formula (see
#: :data:`eyebench.variants.VARIANTS`).
BUDGET = {
    "calib_px": {**_NOTHING, "K": True, "variant": "corrected"},
    "handeye": {**_NOTHING, "X": True, "variant": "corrected"},
    "joint": {**_NOTHING, "joints": True, "variant": "corrected"},
    "meas_px": {**_NOTHING, "pixels": True, "variant": "corrected"},
    "known_height": {**_NOTHING, "height": True, "variant": "corrected"},
    "psi_zero": {**_NOTHING, "variant": "corrected_psi0"},
    "lens": {**_NOTHING, "lens": True, "variant": "corrected"},
    "printed": {**_NOTHING, "variant": "printed"},
    "all": {**_EVERYTHING, "variant": "printed_psi0"},
    "all_noise": {**_EVERYTHING, "variant": "corrected"},
    "all_psi0": {**_EVERYTHING, "variant": "corrected_psi0"},
}
ORACLE = "oracle"
#: Refined methods: label -> the closed-form method they start from.
REFINED = {refined_label("PARK"): "PARK"}
#: What ``methods`` in the config may select: OpenCV's hand-eye methods, the refined ones and
#: the oracle (the true intrinsics and mount, which bounds what a calibration can give).
METHOD_LABELS = (*METHODS, *REFINED, ORACLE)
METRICS = (
    "calib_rms_px",
    "rot_spread_deg",
    "he_rot_deg",
    "he_trans_mm",
    "board_rot_deg",
    "board_trans_mm",
    "seam_mm",
    "budget_mm",
    "covered_radius",
)
#: Measurement poses drawn before giving up on finding one with a seam fully in view.
MEASUREMENT_TRIES = 10
BUDGET_SWEEP = "budget"
#: Pseudo-method of the rows that describe the scene (``covered_radius`` of the seams).
SCENE = "scene"


def study_camera(section: Mapping) -> CameraPreset:
    """The hand camera of a section: the preset its ``camera`` names (default ``kuka_hand``)."""
    return camera_preset(section.get("camera", "kuka_hand"))


def distortion_model(section: Mapping, preset: CameraPreset) -> str:
    """The calibration's distortion model: ``distortion``, with ``auto`` resolved.

    ``auto`` (the default): ``k1k2p1p2k3`` when the camera has lens distortion, else ``k1k2``.
    """
    model = str(section.get("distortion", "auto"))
    if model == "auto":
        return "k1k2p1p2k3" if np.any(preset.dist_array) else "k1k2"
    return model


@dataclass(frozen=True)
class Condition:
    """The parameters of one sweep point in the units of a trial (angles in rad)."""

    calib_sigma_px: float
    meas_sigma_px: float
    joint_sigma: float  # rad
    n_poses: int
    rot_spread: float  # rad
    jitter_mm: float
    known_error_mm: float
    psi: float  # rad
    axis_cone: float | None = None  # rad; None: rotation axes uniform on the sphere


def condition(section: Mapping, sweep: str, x: float) -> Condition:
    """The nominal condition of the config section with the swept parameter set to ``x``.

    :func:`eyebench.study._common.condition` (the ``budget`` sweep is the nominal condition
    itself) in the units the trial uses (rad).

    Parameters
    ----------
    section : mapping
        The ``handeye`` config section.
    sweep : str
        A key of ``section["nominal"]``, or ``"budget"``.
    x : float
        Value of the swept parameter in its config unit (px, deg, mm, count).
    """
    nominal = _common.condition(section, sweep, x, extra_sweeps=(BUDGET_SWEEP,))
    n_poses = float(nominal["n_poses"])
    if n_poses != int(n_poses):
        raise ValueError(f"n_poses: expected a whole number, got {n_poses}")
    return Condition(
        calib_sigma_px=float(nominal["calib_sigma_px"]),
        meas_sigma_px=float(nominal["meas_sigma_px"]),
        joint_sigma=deg(nominal["joint_sigma_deg"]),
        n_poses=int(n_poses),
        rot_spread=deg(nominal["rot_spread_deg"]),
        jitter_mm=float(nominal["jitter_mm"]),
        known_error_mm=float(nominal["known_error_mm"]),
        psi=deg(nominal["psi_deg"]),
        # 180 degrees (the default) is the sphere: the draws of the other sweeps, unchanged
        axis_cone=(
            None
            if float(nominal.get("axis_cone_deg", 180.0)) >= 180.0
            else deg(nominal["axis_cone_deg"])
        ),
    )


@dataclass(frozen=True, eq=False)
class Measurement:
    """The measurement part of a trial: true and reported poses, seams, pixels, heights."""

    flange2base: np.ndarray  # (P, 4, 4) true
    flange2base_meas: np.ndarray  # (P, 4, 4) from the noisy joints
    points: np.ndarray  # (P, N, 3)
    uv: np.ndarray  # (P, N, 2) noise-free, through the lens
    uv_meas: np.ndarray  # (P, N, 2) noisy, through the lens
    height: np.ndarray  # (P,) true
    height_meas: np.ndarray  # (P,) with the known-height error
    uv_pin: np.ndarray  # (P, N, 2) noise-free pinhole image (uv itself without distortion)
    uv_pin_meas: np.ndarray  # (P, N, 2) the pinhole image with the same noise


def _measurement(section: Mapping, cond: Condition, rng: np.random.Generator) -> Measurement:
    robot = scenes.PUMA560
    preset = study_camera(section)
    dist = preset.dist_array if np.any(preset.dist_array) else None
    seam_size = tuple(section.get("seam_size", SEAM_SIZE))
    keys = ("G", "Gm", "X", "uv", "uvm", "h", "hm", "pin", "pinm")
    out = {k: [] for k in keys}
    for _ in range(int(section["n_meas_poses"])):
        for attempt in range(MEASUREMENT_TRIES):
            q = measurement_pose(rng, rng.uniform(-cond.psi, cond.psi))
            try:
                scene = scenes.eye_in_hand_scene(
                    rng,
                    n=int(section["n_points"]),
                    q=q,
                    intr=preset.intrinsics,
                    seam_size=seam_size,
                )
                break
            except DegenerateGeometryError:
                # no seam fully in view from this pose: draw another pose
                if attempt == MEASUREMENT_TRIES - 1:
                    raise
        out["G"].append(robot.fk(q))
        out["Gm"].append(robot.fk(scenes.joint_noise(q, cond.joint_sigma, rng)))
        # the seam imaged through the lens (scene.uv is the pinhole image)
        uv = scene.uv if dist is None else scenes.true_pixels(scene.camera, scene.points, dist)
        uvm = scenes.add_pixel_noise(uv, cond.meas_sigma_px, rng)
        out["X"].append(np.asarray(scene.points))
        out["uv"].append(np.asarray(uv))
        out["uvm"].append(uvm)
        out["pin"].append(np.asarray(scene.uv))
        out["pinm"].append(uvm if dist is None else scene.uv + (uvm - uv))
        out["h"].append(scene.height)
        out["hm"].append(scenes.perturb(scene.height, cond.known_error_mm, rng))
    return Measurement(*(np.array(out[k]) for k in keys))


def _seam_error(
    K, dist, cam2flange, meas: Measurement, variant: str, noisy: Mapping, f: float, cameras=None
) -> np.ndarray:
    """Per-point 3D error (P * N,), mm, NaN where a point failed (``f``: image distance, mm).

    ``cameras`` (a dict kept per trial and method) holds the estimated camera of each
    (intrinsics, mount, joints) choice and pose, shared by the variants that measure with it.
    """
    cameras = {} if cameras is None else cameras
    errs = []
    for p in range(meas.points.shape[0]):
        G = meas.flange2base_meas[p] if noisy["joints"] else meas.flange2base[p]
        if noisy.get("lens", True):
            uv = meas.uv_meas[p] if noisy["pixels"] else meas.uv[p]
        else:
            uv = meas.uv_pin_meas[p] if noisy["pixels"] else meas.uv_pin[p]
        h = meas.height_meas[p] if noisy["height"] else meas.height[p]
        key = (noisy["K"], noisy["X"], noisy["joints"], p)
        if key not in cameras:
            cameras[key] = estimated_camera(K, cam2flange, G, f)
        X, _ = locate_seam_with(cameras[key], K, dist, uv, h, variant)
        errs.append(np.linalg.norm(X - meas.points[p], axis=1))
    return np.concatenate(errs)


@dataclass(frozen=True, eq=False)
class Trial:
    """Everything one trial produced (see the module docstring).

    Attributes
    ----------
    calibration : CameraCalibration or None
    calib_uv : ndarray, shape (V, M, 2), px
        The noisy corner pixels the intrinsics were calibrated from.
    calib_failure : str
        "" when the intrinsic calibration succeeded.
    spread : float, rad
        RMS rotation between the reported calibration poses.
    estimates : dict
        method -> HandEyeEstimate or the failure reason (str).
    measurement : Measurement
    """

    calibration: CameraCalibration | None
    calib_uv: np.ndarray
    calib_failure: str
    spread: float
    estimates: dict
    measurement: Measurement


def _board2base(section: Mapping) -> np.ndarray:
    rows, cols, square = (
        int(section["board_rows"]),
        int(section["board_cols"]),
        float(section["square_mm"]),
    )
    return board_pose(section["board_center_mm"], 0.0, rows, cols, square)


def run_trial(
    section: Mapping, cond: Condition, rng: np.random.Generator, methods=METHODS
) -> Trial:
    """Calibrate the hand camera with every method and draw the measurement of one trial.

    Parameters
    ----------
    section : mapping
        The ``handeye`` config section (board, distances, counts, distortion model).
    cond : Condition
    rng : numpy.random.Generator
    methods : sequence of str
        The hand-eye methods to run (they draw nothing from ``rng``).

    Returns
    -------
    Trial
    """
    corners = scenes.chessboard(
        int(section["board_rows"]), int(section["board_cols"]), float(section["square_mm"])
    )
    board2base = _board2base(section)
    preset = study_camera(section)
    intr = preset.intrinsics
    poses = calibration_poses(
        rng,
        cond.n_poses,
        cond.rot_spread,
        board2base=board2base,
        corners=corners,
        distance=float(section["view_distance_mm"]),
        jitter=cond.jitter_mm,
        intr=intr,
        dist=preset.dist_array if np.any(preset.dist_array) else None,
        axis_cone=cond.axis_cone,
    )
    uv = scenes.add_pixel_noise(poses.uv, cond.calib_sigma_px, rng)
    G = scenes.PUMA560.fk(scenes.joint_noise(poses.q, cond.joint_sigma, rng))
    meas = _measurement(section, cond, rng)
    try:
        calib = calibrate_camera_views(
            corners,
            uv,
            (intr.width, intr.height),
            cond.calib_sigma_px,
            distortion_model(section, preset),
            float(section["rms_factor"]),
            K_nominal=intr.K,
            max_f_deviation=float(section["max_f_deviation"]),
        )
    except (RuntimeError, DegenerateGeometryError) as exc:
        return Trial(None, uv, failure_reason(exc), rotation_spread(G), {}, meas)
    estimates = {}
    starts = {REFINED[m] for m in methods if m in REFINED}
    for method in (m for m in METHODS if m in methods or m in starts):
        try:
            estimates[method] = calibrate_hand_eye(G, calib.board2cam_cv, method)
        except (RuntimeError, DegenerateGeometryError) as exc:
            estimates[method] = failure_reason(exc)
    for label in (m for m in methods if m in REFINED):
        start = estimates[REFINED[label]]
        if isinstance(start, str):
            estimates[label] = f"{label}: its start failed: {start}"
            continue
        try:
            estimates[label] = refine_hand_eye(
                G,
                corners,
                uv,
                calib.K,
                calib.dist,
                start,
                calib.board2cam_cv,
                distortion=distortion_model(section, preset),
            )
        except (RuntimeError, DegenerateGeometryError) as exc:
            estimates[label] = failure_reason(exc)
    estimates = {m: estimates[m] for m in methods}
    return Trial(calib, uv, "", rotation_spread(G), estimates, meas)


def run_rows(
    config: Mapping, sweep: str, x: float, chunk: int, n_trials: int, rng: np.random.Generator
) -> Rows:
    """Run ``n_trials`` end-to-end trials at one sweep point (the study contract).

    Parameters
    ----------
    config : mapping
        The ``handeye`` config section.
    sweep : str
        Swept parameter (a key of ``config["nominal"]``) or ``"budget"``.
    x : float
        Its value (unused for ``"budget"``).
    chunk : int
    n_trials : int
    rng : numpy.random.Generator

    Returns
    -------
    pandas.DataFrame
        Tidy rows (see the module docstring).
    """
    cond = condition(config, sweep, x)
    budget = sweep == BUDGET_SWEEP
    true_X = scenes.CAM2FLANGE_DEFAULT
    preset = study_camera(config)
    intr = preset.intrinsics
    true_K, true_dist = intr.K, preset.dist_array
    board_true = _board2base(config)
    run = selected_methods(config, METHOD_LABELS)
    methods = tuple(m for m in METHOD_LABELS if m in run)
    solvers = tuple(m for m in METHOD_LABELS if m in run and m != ORACLE)
    names = BUDGET if budget else {v: None for v in SEAM_VARIANTS}
    n_seam = int(config["n_meas_poses"]) * int(config["n_points"])
    nan = np.full(n_trials, np.nan)
    calib_rms, spread = nan.copy(), nan.copy()
    board_reach, seam_reach = nan.copy(), nan.copy()
    he = {(m, k): nan.copy() for m in solvers for k in ("he_rot_deg", "he_trans_mm")}
    board = {
        (m, k): nan.copy()
        for m in ("SHAH", "LI", *REFINED)
        if m in run
        for k in ("board_rot_deg", "board_trans_mm")
    }
    seam = {(m, v): np.full((n_trials, n_seam), np.nan) for m in methods for v in names}
    reasons = {m: np.full(n_trials, "", dtype=object) for m in methods}
    calib_reason = np.full(n_trials, "", dtype=object)

    for t in range(n_trials):
        trial = run_trial(config, cond, rng, solvers)
        spread[t] = np.rad2deg(trial.spread)
        board_reach[t] = covered_radius(intr, trial.calib_uv)
        seam_reach[t] = covered_radius(intr, trial.measurement.uv_meas)
        if trial.calibration is None:
            calib_reason[t] = trial.calib_failure
            for m in solvers:
                reasons[m][t] = trial.calib_failure
        else:
            calib_rms[t] = trial.calibration.result.rms
        for m in methods:
            if m == ORACLE:
                K, dist, X_est = true_K, true_dist, true_X
            elif trial.calibration is None:
                continue
            else:
                est = trial.estimates[m]
                if isinstance(est, str):
                    reasons[m][t] = est
                    continue
                K, dist, X_est = trial.calibration.K, trial.calibration.dist, est.cam2flange
                rot, trans = pose_error(X_est, true_X)
                he[m, "he_rot_deg"][t], he[m, "he_trans_mm"][t] = np.rad2deg(rot), trans
                if est.board2base is not None:
                    rot, trans = pose_error(est.board2base, board_true)
                    board[m, "board_rot_deg"][t], board[m, "board_trans_mm"][t] = (
                        np.rad2deg(rot),
                        trans,
                    )
            cameras: dict = {}  # this trial's and method's estimated cameras
            for name in names:
                spec = (
                    BUDGET[name]
                    if budget
                    else dict(
                        K=True,
                        X=True,
                        joints=True,
                        pixels=True,
                        height=True,
                        lens=True,
                        variant=name,
                    )
                )
                seam[m, name][t] = _seam_error(
                    K if spec["K"] else true_K,
                    dist if spec["K"] else true_dist,
                    X_est if spec["X"] else true_X,
                    trial.measurement,
                    spec["variant"],
                    spec,
                    intr.f,
                    cameras,
                )

    rows = Rows(STUDY, sweep, x, chunk, first_trial(config, chunk))
    rows.add("calibration", "", "calib_rms_px", calib_rms, calib_reason != "", calib_reason)
    rows.add("calibration", "", "rot_spread_deg", spread)
    rows.add("calibration", "", "covered_radius", board_reach)
    rows.add(SCENE, "", "covered_radius", seam_reach)
    for (m, metric), value in {**he, **board}.items():
        rows.add(m, "", metric, value, reasons[m] != "", reasons[m])
    metric = "budget_mm" if budget else "seam_mm"
    for (m, name), err in seam.items():
        value, bad = trial_rms(err)
        reason = np.where(
            reasons[m] != "",
            reasons[m],
            f"{m}/{name}: degenerate seam point (ray parallel to or behind the plane)",
        )
        rows.add(m, name, metric, value, bad, reason)
    return rows


def run_chunk(
    config: Mapping, sweep: str, x: float, chunk: int, n_trials: int, rng: np.random.Generator
) -> pd.DataFrame:
    """:func:`run_rows` as a tidy frame (the study contract, :mod:`eyebench.study.registry`)."""
    return run_rows(config, sweep, x, chunk, n_trials, rng).frame()
