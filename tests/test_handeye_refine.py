"""Hand-eye refinement on the corners' reprojection error (issue 13, part 2).

Scenes: the hand-eye study's calibration poses (:func:`eyebench.handeye.calibration_poses`,
PUMA 560, 8 x 11 board at 450 mm, 10 views turned by up to 30 degrees) with the true mount
``scenes.CAM2FLANGE_DEFAULT``; intrinsics from :func:`eyebench.handeye.calibrate_camera_views`.
"""

import cv2
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from eyebench import handeye, scenes
from eyebench.handeye.calibrate import HandEyeEstimate
from eyebench.handeye.refine import _project, project_views, refine_hand_eye, refined_label

TRUE_X = scenes.CAM2FLANGE_DEFAULT
CORNERS = scenes.chessboard(8, 11, 8.0)
BOARD = handeye.board_pose((450.0, -150.0, -200.0), 0.0, 8, 11, 8.0)
INTR = scenes.HAND_INTRINSICS


def views(rng, n_poses=10, joint_deg=0.0, px=0.2):
    poses = handeye.calibration_poses(
        rng, n_poses, np.deg2rad(30.0), board2base=BOARD, corners=CORNERS, distance=450.0
    )
    G = scenes.PUMA560.fk(scenes.joint_noise(poses.q, np.deg2rad(joint_deg), rng))
    uv = scenes.add_pixel_noise(poses.uv, px, rng)
    cal = handeye.calibrate_camera_views(
        CORNERS, uv, (INTR.width, INTR.height), px, "k1k2", K_nominal=INTR.K
    )
    return G, uv, cal


def errors(T):
    rot, trans = handeye.pose_error(T, TRUE_X)
    return np.rad2deg(rot), trans


def test_projection_equals_opencv():
    rng = np.random.default_rng(0)
    K = np.array([[1500.0, 0.5, 640.0], [0.0, 1480.0, 500.0], [0.0, 0.0, 1.0]])
    dist = np.array([-0.2, 0.05, 1e-3, -2e-3, 0.01])
    T = np.tile(np.eye(4), (3, 1, 1))
    T[:, :3, :3] = Rotation.from_rotvec(rng.normal(0, 0.3, (3, 3))).as_matrix()
    T[:, :3, 3] = [[10.0, -20.0, 450.0], [-30.0, 5.0, 500.0], [0.0, 0.0, 400.0]]
    ours = project_views(K, dist, T, CORNERS)
    for i in range(3):
        cv = cv2.projectPoints(CORNERS, cv2.Rodrigues(T[i, :3, :3])[0], T[i, :3, 3], K, dist)[0]
        np.testing.assert_allclose(ours[i], cv[:, 0], rtol=0, atol=1e-9)


def test_blocked_projection_equals_the_per_point_one():
    # views in blocks of M corners (the same board in every view): the rotation broadcast per
    # view gives the projection of the per-point gather (same products; 1e-9 px allows another
    # matrix kernel on another CPU)
    rng = np.random.default_rng(3)
    K = np.array([[1500.0, 0.0, 640.0], [0.0, 1480.0, 500.0], [0.0, 0.0, 1.0]])
    dist = np.array([-0.2, 0.05, 1e-3, -2e-3, 0.01])
    V, M = 4, CORNERS.shape[0]
    T = np.tile(np.eye(4), (V, 1, 1))
    T[:, :3, :3] = Rotation.from_rotvec(rng.normal(0, 0.3, (V, 3))).as_matrix()
    T[:, :3, 3] = rng.uniform(-30.0, 30.0, (V, 3)) + [0.0, 0.0, 450.0]
    points = rng.normal(0.0, 40.0, (V * M, 3))
    view = np.repeat(np.arange(V), M)
    blocked = _project(K, dist, T, points, view, block=M)
    gathered = _project(K, dist, T, points, view)
    np.testing.assert_allclose(blocked, gathered, rtol=0, atol=1e-9)


@pytest.mark.parametrize("intrinsics", [False, True])
def test_exact_at_zero_noise_from_a_perturbed_start(intrinsics):
    G, uv, cal = views(np.random.default_rng(1), px=0.0)
    start = handeye.calibrate_hand_eye(G, cal.board2cam_cv, "PARK").cam2flange.copy()
    start[:3, :3] = Rotation.from_rotvec([0.02, -0.01, 0.015]).as_matrix() @ start[:3, :3]
    start[:3, 3] += [5.0, -3.0, 2.0]  # 1.6 degrees and 6 mm off
    ref = refine_hand_eye(
        G,
        CORNERS,
        uv,
        cal.K,
        cal.dist,
        HandEyeEstimate("PARK", start),
        cal.board2cam_cv,
        intrinsics=intrinsics,
    )
    assert ref.method == refined_label("PARK") == "REPROJ(PARK)"
    assert ref.rms_start > 1.0 and ref.rms < 1e-8
    rot, trans = errors(ref.cam2flange)
    assert rot < 1e-8 and trans < 1e-6
    rot, trans = handeye.pose_error(ref.board2base, BOARD)
    assert rot < 1e-10 and trans < 1e-6


def test_starts_from_the_board_pose_of_a_robot_world_method():
    G, uv, cal = views(np.random.default_rng(2), px=0.0)
    est = handeye.calibrate_hand_eye(G, cal.board2cam_cv, "SHAH")
    ref = refine_hand_eye(G, CORNERS, uv, cal.K, cal.dist, est)  # no board2cam needed
    assert ref.method == "REPROJ(SHAH)" and ref.rms < 1e-8


@pytest.mark.parametrize("intrinsics", [False, True])
def test_at_least_as_good_as_its_start_on_median_under_pixel_noise(intrinsics):
    # pixel noise 0.2 px, exact joints: the refinement is the maximum-likelihood estimate
    # (measured medians over these seeds: PARK 0.16 deg, 2.2 mm; refined 0.11 deg, 1.1 mm;
    # with the intrinsics 0.05 deg, 0.4 mm). Required: no worse than PARK on either median.
    park, ref = [], []
    for seed in range(12):
        G, uv, cal = views(np.random.default_rng(10 + seed))
        est = handeye.calibrate_hand_eye(G, cal.board2cam_cv, "PARK")
        r = refine_hand_eye(
            G, CORNERS, uv, cal.K, cal.dist, est, cal.board2cam_cv, intrinsics=intrinsics
        )
        park.append(errors(est.cam2flange))
        ref.append(errors(r.cam2flange))
    park, ref = np.median(park, axis=0), np.median(ref, axis=0)
    assert ref[0] <= park[0] and ref[1] <= park[1], (park, ref)


def test_covariance_with_the_intrinsics_matches_the_errors():
    # the mount's normalised squared error e^T cov^-1 e is chi-square with 6 degrees of freedom
    # when the covariance is right: mean 6 (measured 7.0 over 30 seeds; the standard error of a
    # 20-seed mean is 0.8, and the intrinsic calibration's own bias shifts it a little)
    z2 = []
    for seed in range(20):
        G, uv, cal = views(np.random.default_rng(50 + seed))
        est = handeye.calibrate_hand_eye(G, cal.board2cam_cv, "PARK")
        r = refine_hand_eye(G, CORNERS, uv, cal.K, cal.dist, est, cal.board2cam_cv, intrinsics=True)
        e = np.r_[
            Rotation.from_matrix(r.cam2flange[:3, :3] @ TRUE_X[:3, :3].T).as_rotvec(),
            r.cam2flange[:3, 3] - TRUE_X[:3, 3],
        ]
        z2.append(e @ np.linalg.solve(r.cov_mount, e))
    assert 4.0 < np.mean(z2) < 9.0, np.mean(z2)
    assert r.names[:6] == ("w_X1", "w_X2", "w_X3", "t_X1", "t_X2", "t_X3")
    assert r.cov.shape == (18, 18)  # 12 pose parameters, fx fy cx cy, k1 k2


def test_robust_loss_resists_outlier_corners():
    G, uv, cal = views(np.random.default_rng(3))
    est = handeye.calibrate_hand_eye(G, cal.board2cam_cv, "PARK")
    bad = uv.copy()
    rng = np.random.default_rng(4)
    idx = rng.choice(bad.shape[1], 8, replace=False)
    bad[:, idx] += rng.normal(0.0, 25.0, (bad.shape[0], 8, 2))  # 8 of 88 corners 25 px off
    plain = refine_hand_eye(G, CORNERS, bad, cal.K, cal.dist, est, cal.board2cam_cv)
    robust = refine_hand_eye(
        G, CORNERS, bad, cal.K, cal.dist, est, cal.board2cam_cv, loss="soft_l1", f_scale=1.0
    )
    clean = refine_hand_eye(G, CORNERS, uv, cal.K, cal.dist, est, cal.board2cam_cv)
    d_plain = handeye.pose_error(plain.cam2flange, clean.cam2flange)
    d_robust = handeye.pose_error(robust.cam2flange, clean.cam2flange)
    assert d_robust[0] < 0.5 * d_plain[0] and d_robust[1] < 0.5 * d_plain[1]


def test_views_with_subsets_of_the_corners_give_the_same_refinement():
    # real detections see a subset of the corners per view: drop a different quarter in each
    G, uv, cal = views(np.random.default_rng(6))
    est = handeye.calibrate_hand_eye(G, cal.board2cam_cv, "PARK")
    rng = np.random.default_rng(7)
    keep = [np.sort(rng.choice(len(CORNERS), 66, replace=False)) for _ in range(len(G))]
    full = refine_hand_eye(G, CORNERS, uv, cal.K, cal.dist, est, cal.board2cam_cv)
    part = refine_hand_eye(
        G,
        [CORNERS[k] for k in keep],
        [uv[i, k] for i, k in enumerate(keep)],
        cal.K,
        cal.dist,
        est,
        cal.board2cam_cv,
    )
    # three quarters of the same corners: the same mount to within 3 of its standard deviations
    rot, trans = handeye.pose_error(part.cam2flange, full.cam2flange)
    s_rot, s_trans = full.std_mount
    assert rot < 3 * s_rot and trans < 3 * s_trans
    with pytest.raises(ValueError, match=r"uv_views\[0\]"):
        refine_hand_eye(
            G, [CORNERS] * len(G), [uv[0, :5]] * len(G), cal.K, cal.dist, est, cal.board2cam_cv
        )


def test_bad_input_is_named():
    G, uv, cal = views(np.random.default_rng(5), n_poses=4, px=0.0)
    est = handeye.calibrate_hand_eye(G, cal.board2cam_cv, "PARK")
    with pytest.raises(ValueError, match="has no board pose"):
        refine_hand_eye(G, CORNERS, uv, cal.K, cal.dist, est)
    with pytest.raises(ValueError, match="uv_views"):
        refine_hand_eye(G, CORNERS, uv[:, :5], cal.K, cal.dist, est, cal.board2cam_cv)
    with pytest.raises(ValueError, match="loss"):
        refine_hand_eye(G, CORNERS, uv, cal.K, cal.dist, est, cal.board2cam_cv, loss="l1")
    with pytest.raises(ValueError, match="start"):
        refine_hand_eye(G, CORNERS, uv, cal.K, cal.dist, "PARK", cal.board2cam_cv)
