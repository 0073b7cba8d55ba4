"""Issue 13: hand-eye results that were silently wrong are now refused, with the cause named.

Every case is built from the project's own scenes: PUMA 560 poses (``scenes.PUMA560``) around
``scenes.PUMA560_Q_DOWN`` turning one joint, two joints with parallel axes, or the wrist joints
only, the true mount ``scenes.CAM2FLANGE_DEFAULT`` and the board of the hand-eye study. Noise as
in the issue: the robot reports its joints with 0.03 degrees of noise (``scenes.joint_noise``);
the board poses carry 0.1 degrees of rotation noise and 0.1 mm of translation noise per axis.
"""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from eyebench import DegenerateGeometryError, handeye, scenes
from eyebench.handeye import consistency as cons

TRUE_X = scenes.CAM2FLANGE_DEFAULT
BOARD2BASE = handeye.board_pose([450.0, -150.0, -200.0], 0.0, 8, 11, 8.0)
Q_DOWN = scenes.PUMA560_Q_DOWN


def board2cam_of(G):
    """Noise-free board poses in the OpenCV camera frame seen from flange poses G."""
    return np.linalg.inv(handeye.cv_from_paper_pose(G @ TRUE_X)) @ BOARD2BASE


def noisy_views(q, rng, joint_deg=0.03, cam_deg=0.1, cam_mm=0.1):
    """Reported flange poses and measured board poses of true joints q (V, 6)."""
    B = board2cam_of(scenes.PUMA560.fk(q))
    V = len(q)
    B[:, :3, :3] = (
        Rotation.from_rotvec(rng.normal(0.0, np.deg2rad(cam_deg), (V, 3))).as_matrix()
        @ (B[:, :3, :3])
    )
    B[:, :3, 3] += rng.normal(0.0, cam_mm, (V, 3))
    G = scenes.PUMA560.fk(scenes.joint_noise(q, np.deg2rad(joint_deg), rng))
    return G, B


def turning(joints, V, amplitude, rng):
    """V poses turning ``joints`` by uniform(-amplitude, amplitude) rad about Q_DOWN."""
    q = np.tile(Q_DOWN, (V, 1))
    q[:, joints] += rng.uniform(-amplitude, amplitude, (V, len(joints)))
    return q


# ---- (a) TSAI's other silent failures ---------------------------------------------------------


@pytest.mark.parametrize(
    "joints, cause",
    [
        ([[0] * 6, [0] * 6, [1] * 6, [1, 0, 0, 0, 0, 0]], "repeated pose"),
        ([[0] * 6, [3, 0, 0, 0, 0, 0], [3, 1, 0, 2, 0, 0], [0] * 6], "singular at 180"),
    ],
    ids=["repeated-pose", "near-180"],
)
def test_tsai_wrong_translation_is_refused_with_its_cause(joints, cause):
    G = scenes.PUMA560.fk(np.array(joints, float))
    B = board2cam_of(G)
    # what OpenCV returns: TSAI 80 mm / 24 mm off (the issue), without a sign
    R, t = __import__("cv2").calibrateHandEye(
        list(G[:, :3, :3]), list(G[:, :3, 3:]), list(B[:, :3, :3]), list(B[:, :3, 3:])
    )
    X_cv = np.eye(4)
    X_cv[:3, :3], X_cv[:3, 3] = R, t.ravel()
    _, trans = handeye.pose_error(handeye.paper_from_cv_pose(X_cv), TRUE_X)
    assert trans > 10.0
    with pytest.raises(RuntimeError, match=rf"TSAI: the result contradicts the data.*{cause}"):
        handeye.calibrate_hand_eye(G, B, "TSAI")
    with pytest.raises(RuntimeError, match="#24871"):
        handeye.calibrate_hand_eye(G, B, "TSAI")
    # exact data: the others are right, and pass the same check
    for method in ("PARK", "HORAUD", "DANIILIDIS", "SHAH", "LI"):
        rot, trans = handeye.pose_error(handeye.calibrate_hand_eye(G, B, method).cam2flange, TRUE_X)
        assert rot < 1e-8 and trans < 1e-6, method


# ---- (b) parallel axes under realistic noise --------------------------------------------------

PARALLEL = {"joint 6": [5], "joint 1": [0], "joints 2 and 3": [1, 2]}


@pytest.mark.parametrize("case", list(PARALLEL))
@pytest.mark.parametrize("V", [10, 30, 100])
def test_parallel_axes_within_noise_are_refused(case, V):
    rng = np.random.default_rng(V)
    G, B = noisy_views(turning(PARALLEL[case], V, 0.5, rng), rng)
    # the fixed-tolerance test alone passes: noise spreads the measured axes beyond 1e-3
    handeye.check_motion_set(G)
    with pytest.raises(DegenerateGeometryError, match="parallel within the measurement noise"):
        handeye.check_motion_set(G, board2cam_cv=B)
    for method in handeye.METHODS:
        with pytest.raises(DegenerateGeometryError, match="not determined beyond the noise"):
            handeye.calibrate_hand_eye(G, B, method)


@pytest.mark.parametrize("V", [10, 30, 100])
def test_axes_that_spread_beyond_the_noise_are_accepted(V):
    # the wrist joints turned by up to 23 degrees: the mount is determined
    rng = np.random.default_rng(V + 1)
    G, B = noisy_views(turning([3, 4, 5], V, 0.4, rng), rng)
    handeye.check_motion_set(G, board2cam_cv=B)
    spread = cons.axis_spread(G, cons.fit_views(G, B))
    assert spread.ratio > 10 * cons.NOISE_SPREAD_FACTOR  # measured 55-95
    rot, trans = handeye.pose_error(handeye.calibrate_hand_eye(G, B, "PARK").cam2flange, TRUE_X)
    # 0.1 deg camera noise over 10 views: ~0.2 deg and ~1 mm (measured 0.14 deg, 0.6 mm)
    assert np.rad2deg(rot) < 1.0 and trans < 5.0


def test_noise_free_parallel_spread_ratio_stays_near_one_for_10_to_100_poses():
    # the statistic the test rests on: for parallel true axes it is noise over noise
    for V in (10, 30, 100):
        ratios = []
        for seed in range(5):
            rng = np.random.default_rng(1000 * V + seed)
            G, B = noisy_views(turning([5], V, 0.5, rng), rng)
            ratios.append(cons.axis_spread(G, cons.fit_views(G, B)).ratio)
        # E[ratio] <= 1 (the module docstring); the robot's share of the noise is smaller
        # than the camera's here, so the ratio is well below 1 (measured 0.16-0.35)
        assert max(ratios) < 1.0, (V, ratios)


# ---- (c) single methods far off where the others agree ----------------------------------------


@pytest.mark.parametrize("V", [10, 30, 100])
@pytest.mark.parametrize("amplitude_deg", [2.5, 5.0])
def test_no_returned_result_is_far_off_on_small_wrist_rotations(V, amplitude_deg):
    refused = dict.fromkeys(handeye.METHODS, 0)
    worst = dict.fromkeys(handeye.METHODS, (0.0, 0.0))
    for seed in range(8):
        rng = np.random.default_rng(seed)
        G, B = noisy_views(turning([3, 4, 5], V, np.deg2rad(amplitude_deg), rng), rng)
        for method in handeye.METHODS:
            try:
                est = handeye.calibrate_hand_eye(G, B, method)
            except (RuntimeError, DegenerateGeometryError):
                refused[method] += 1
                continue
            rot, trans = handeye.pose_error(est.cam2flange, TRUE_X)
            worst[method] = max(worst[method][0], np.rad2deg(rot)), max(worst[method][1], trans)
    # the issue: DANIILIDIS, ANDREFF and LI return results 10-150 degrees or hundreds of mm
    # off here (LI up to 180 degrees and 690 mm in these seeds). At 20 standard deviations of
    # the fit the check lets through at most 10.2 degrees, 16 mm (DANIILIDIS, V = 30): with
    # 2.5-degree motions the data fix the mount only to about 1 degree (PARK errs by up to 2.7
    # degrees), so 10 degrees is 10-20 of the fit's deviations. Bound: 15 degrees, 100 mm.
    for method, (rot, trans) in worst.items():
        assert rot < 15.0 and trans < 100.0, (method, rot, trans)
    # PARK and HORAUD are never refused; LI (20-180 degrees off here) in most trials
    # (DANIILIDIS in 3-8 of the 8, depending on V and the amplitude)
    assert refused["PARK"] == refused["HORAUD"] == 0
    assert refused["LI"] >= 6, refused


def test_li_far_off_is_refused_with_the_distance_named():
    rng = np.random.default_rng(0)
    G, B = noisy_views(turning([3, 4, 5], 10, np.deg2rad(2.5), rng), rng)
    X_li = handeye.calibrate_hand_eye(G, B, "LI", max_mahalanobis=np.inf).cam2flange
    rot, _ = handeye.pose_error(X_li, TRUE_X)
    assert np.rad2deg(rot) > 10.0  # what OpenCV's LI returns here
    with pytest.raises(RuntimeError, match=r"LI: the result contradicts the data: it is .* "):
        handeye.calibrate_hand_eye(G, B, "LI")


def test_the_checks_accept_the_nominal_study_trials_of_the_accurate_methods():
    # the hand-eye study's nominal condition: PARK, HORAUD, TSAI, SHAH pass the checks
    from pathlib import Path

    import yaml

    from eyebench.study.handeye import condition, run_trial

    root = Path(__file__).resolve().parents[1]
    section = yaml.safe_load((root / "configs" / "default.yaml").read_text())["handeye"]
    cond = condition(section, "budget", 0.0)
    for seed in range(6):
        trial = run_trial(section, cond, np.random.default_rng(seed), ("TSAI", "PARK", "HORAUD"))
        for method, est in trial.estimates.items():
            assert not isinstance(est, str), (seed, method, est)


# ---- the statistics ---------------------------------------------------------------------------


def test_fit_recovers_the_mount_and_board_from_exact_data():
    rng = np.random.default_rng(3)
    G = scenes.PUMA560.fk(turning([3, 4, 5], 12, 0.4, rng))
    fit = cons.fit_views(G, board2cam_of(G))
    rot, trans = handeye.pose_error(handeye.paper_from_cv_pose(fit.X), TRUE_X)
    assert rot < 1e-10 and trans < 1e-8
    rot, trans = handeye.pose_error(fit.Z, BOARD2BASE)
    assert rot < 1e-10 and trans < 1e-8
    assert fit.s_rot == cons.ROT_FLOOR  # exact data: the floor


def test_mahalanobis_distance_of_the_truth_is_chi_square_6_under_isotropic_noise():
    # the consistency statistic itself: with independent isotropic pose noise, the truth's
    # squared distance from the fit averages about 6 (chi-square, 6 degrees of freedom)
    d2 = []
    for seed in range(40):
        rng = np.random.default_rng(seed)
        q = turning([3, 4, 5], 30, 0.4, rng)
        G_true = scenes.PUMA560.fk(q)
        B = board2cam_of(G_true)
        B[:, :3, :3] = Rotation.from_rotvec(rng.normal(0, 1e-3, (30, 3))).as_matrix() @ B[:, :3, :3]
        B[:, :3, 3] += rng.normal(0, 0.2, (30, 3))
        fit = cons.fit_views(G_true, B)
        d2.append(
            cons.consistency(G_true, B, handeye.cv_from_paper_pose(TRUE_X), fit).mahalanobis ** 2
        )
    # 40 draws of chi^2_6: mean 6 with standard error 0.55; the translation noise is
    # isotropic only in the camera frame, hence the wider band
    assert 3.0 < np.mean(d2) < 10.0, np.mean(d2)
