"""Tests of the eye-in-hand calibration chain (eyebench.handeye).

Scenes are synthesised with seeded generators; recovered parameters are compared with the
true mount ``scenes.CAM2FLANGE_DEFAULT``, the true intrinsics ``scenes.HAND_INTRINSICS`` and
the true seam points.
"""

from __future__ import annotations

import cv2
import numpy as np
import pandas as pd
import pytest
from scipy.spatial.transform import Rotation

from eyebench import DegenerateGeometryError, paper, scenes
from eyebench.handeye import (
    METHODS,
    board_pose,
    calibrate_camera_views,
    calibrate_hand_eye,
    calibration_poses,
    check_motion_set,
    cv_from_paper_pose,
    locate_seam,
    paper_from_cv_pose,
    pose_error,
    rms_flagged,
    rotation_spread,
)
from eyebench.handeye.budget import BUDGETS, budget_table
from eyebench.study import handeye as he_study
from eyebench.study.tidy import COLUMNS, check_frame

ROWS, COLS, SQUARE = 8, 11, 8.0
CORNERS = scenes.chessboard(ROWS, COLS, SQUARE)
BOARD2BASE = board_pose([450.0, -150.0, -200.0], 0.0, ROWS, COLS, SQUARE)
INTR = scenes.HAND_INTRINSICS
TRUE_X = scenes.CAM2FLANGE_DEFAULT

SECTION = {
    # the machinery at the first synthetic camera (no distortion); the real-lens camera below
    "camera": "legacy_hand",
    "trials": 4,
    "chunks": 2,
    "board_rows": ROWS,
    "board_cols": COLS,
    "square_mm": SQUARE,
    "board_center_mm": [450.0, -150.0, -200.0],
    "view_distance_mm": 450.0,
    "n_meas_poses": 2,
    "n_points": 10,
    "distortion": "k1k2",
    "rms_factor": 2.0,
    "max_f_deviation": 0.2,
    "nominal": {
        "calib_sigma_px": 0.2,
        "meas_sigma_px": 0.5,
        "joint_sigma_deg": 0.01,
        "n_poses": 8.0,
        "rot_spread_deg": 30.0,
        "jitter_mm": 30.0,
        "known_error_mm": 0.2,
        "psi_deg": 5.0,
    },
    "sweeps": {"calib_sigma_px": [0.0, 0.2], "rot_spread_deg": [0.3, 30.0], "budget": [0.0]},
}
ZERO_NOISE = {
    "calib_sigma_px": 0.0,
    "meas_sigma_px": 0.0,
    "joint_sigma_deg": 0.0,
    "known_error_mm": 0.0,
}


def _zero_noise_section() -> dict:
    section = dict(SECTION)
    section["nominal"] = {**SECTION["nominal"], **ZERO_NOISE}
    return section


def _views(seed: int, n_poses: int, spread_deg: float, jitter: float = 30.0):
    rng = np.random.default_rng(seed)
    poses = calibration_poses(
        rng,
        n_poses,
        np.deg2rad(spread_deg),
        board2base=BOARD2BASE,
        corners=CORNERS,
        distance=450.0,
        jitter=jitter,
    )
    return poses, rng


# ---------------------------------------------------------------- frames and helpers


def test_cv_pose_conversion_matches_the_paper_module():
    rng = np.random.default_rng(1)
    for _ in range(5):
        R = Rotation.random(random_state=rng.integers(1 << 31)).as_matrix()
        cam = scenes.camera_from_pose(
            np.block([[R, rng.normal(size=(3, 1)) * 100], [0, 0, 0, 1]]), INTR
        )
        _, cam2base_cv = paper.opencv_from_paper(cam)
        np.testing.assert_allclose(cv_from_paper_pose(cam.cam2base), cam2base_cv, atol=1e-12)
        np.testing.assert_allclose(paper_from_cv_pose(cam2base_cv), cam.cam2base, atol=1e-12)


def test_pose_error_of_a_known_perturbation():
    delta = np.eye(4)
    delta[:3, :3] = Rotation.from_rotvec([0.0, 0.0, 0.01]).as_matrix()
    T = TRUE_X.copy()
    T[:3, :3] = T[:3, :3] @ delta[:3, :3]
    T[:3, 3] += [3.0, 4.0, 0.0]
    rot, trans = pose_error(T, TRUE_X)
    assert rot == pytest.approx(0.01, abs=1e-12)
    assert trans == pytest.approx(5.0, abs=1e-12)


@pytest.mark.parametrize("n_poses", [3, 10])
def test_calibration_poses_see_the_board_and_respect_the_spread(n_poses):
    poses, _ = _views(2, n_poses, 20.0)
    assert poses.q.shape == (n_poses, 6)
    assert np.all(scenes.PUMA560.within_limits(poses.q))
    np.testing.assert_allclose(poses.cam2base, poses.flange2base @ TRUE_X, atol=1e-9)
    assert np.all((poses.uv >= 10.0) & (poses.uv <= [INTR.width - 10.0, INTR.height - 10.0]))
    # each pose is within 20 deg of the reference, so any two are within 40 deg
    assert rotation_spread(poses.flange2base) <= np.deg2rad(40.0)


# ---------------------------------------------------------------- zero noise: exact recovery


@pytest.mark.parametrize("n_poses", [4, 10])
def test_zero_noise_every_method_recovers_the_mount(n_poses):
    poses, _ = _views(3, n_poses, 30.0)
    calib = calibrate_camera_views(CORNERS, poses.uv, (INTR.width, INTR.height), 0.0)
    np.testing.assert_allclose(calib.K, INTR.K, rtol=1e-8)
    for method in METHODS:
        est = calibrate_hand_eye(poses.flange2base, calib.board2cam_cv, method)
        rot, trans = pose_error(est.cam2flange, TRUE_X)
        assert rot < 1e-6, method
        # 1e-6 mm absolute, stricter than 1e-6 relative to the 100 mm mount offset
        assert trans < 1e-6, method
        if est.board2base is not None:
            rot, trans = pose_error(est.board2base, BOARD2BASE)
            assert rot < 1e-6 and trans < 1e-6, method


def test_zero_noise_end_to_end_seam_error():
    df = he_study.run_chunk(
        _zero_noise_section(), "calib_sigma_px", 0.0, 0, 2, np.random.default_rng(4)
    )
    check_frame(df)
    assert not df["failed"].any(), df.loc[df["failed"], "reason"].unique()
    he = df[df["metric"].isin(["he_rot_deg", "he_trans_mm"])]
    assert set(he["method"]) == {*METHODS, *he_study.REFINED}
    assert (df.loc[df["metric"] == "he_rot_deg", "value"] < np.rad2deg(1e-6)).all()
    assert (df.loc[df["metric"] == "he_trans_mm", "value"] < 1e-6).all()
    seam = df[df["metric"] == "seam_mm"]
    for variant in ("corrected", "opencv"):
        assert (seam.loc[seam["variant"] == variant, "value"] < 1e-6).all(), variant
    # the model errors stay: psi = 0 with psi up to 5 deg, and the printed formula
    assert (seam.loc[seam["variant"] == "printed", "value"] > 1.0).all()


def test_real_lens_zero_noise_opencv_exact_and_the_paper_biased():
    """kuka_hand (real distortion), the default board, no noise: the full 5-coefficient
    calibration recovers the lens, so the OpenCV route is exact (1e-6 mm: the iterative
    calibration and undistortion converge to ~1e-9 relative); the paper's corrected formula,
    with no lens model, is off by the distortion; the budget's lens source carries it."""
    import yaml

    default = yaml.safe_load(open("configs/default.yaml"))["handeye"]
    section = {**default, "n_points": 10, "nominal": {**default["nominal"], **ZERO_NOISE}}
    assert he_study.distortion_model(section, he_study.study_camera(section)) == "k1k2p1p2k3"
    df = he_study.run_chunk(section, "calib_sigma_px", 0.0, 0, 2, np.random.default_rng(4))
    assert not df["failed"].any(), df.loc[df["failed"], "reason"].unique()
    seam = df[(df["metric"] == "seam_mm") & (df["method"] == "PARK")]
    assert (seam.loc[seam["variant"] == "opencv", "value"] < 1e-6).all()
    assert (seam.loc[seam["variant"] == "corrected", "value"] > 0.05).all()
    reach = df[df["metric"] == "covered_radius"].set_index("method")["value"]
    assert (reach > 0.4).all() and (reach <= 1.0).all()
    budget = he_study.run_chunk(section, "budget", 0.0, 0, 2, np.random.default_rng(4))
    table = budget_table(budget)
    oracle = table[(table["method"] == "oracle") & (table["budget"] == "noise")].set_index("source")
    # no noise: the lens is the whole of the oracle's error
    assert oracle.loc["lens", "share"] == pytest.approx(1.0, abs=1e-9)


def test_locate_seam_with_true_parameters_matches_the_truth():
    rng = np.random.default_rng(5)
    scene = scenes.eye_in_hand_scene(rng, n=15)
    G = scenes.PUMA560.fk(scene.q)
    for variant in ("corrected", "opencv"):
        X, ok = locate_seam(INTR.K, np.zeros(5), TRUE_X, G, scene.uv, scene.height, variant, INTR.f)
        assert ok.all()
        np.testing.assert_allclose(X, scene.points, atol=1e-8)


# ---------------------------------------------------------------- failure modes


def test_tsai_identity_on_small_rotations_is_detected():
    poses, _ = _views(6, 8, 0.3)
    calib = calibrate_camera_views(CORNERS, poses.uv, (INTR.width, INTR.height), 0.0)
    G, B = poses.flange2base, calib.board2cam_cv
    # OpenCV itself: no exception, R = I and t = 0
    R, t = cv2.calibrateHandEye(
        list(G[:, :3, :3]),
        list(G[:, :3, 3:]),
        list(B[:, :3, :3]),
        list(B[:, :3, 3:]),
        method=cv2.CALIB_HAND_EYE_TSAI,
    )
    assert np.array_equal(R, np.eye(3)) and not np.any(t)
    with pytest.raises(RuntimeError, match=r"R = I, t = 0"):
        calibrate_hand_eye(G, B, "TSAI")
    # the same small motions still determine the mount for HORAUD
    rot, trans = pose_error(calibrate_hand_eye(G, B, "HORAUD").cam2flange, TRUE_X)
    assert rot < 1e-6 and trans < 1e-3


def test_tsai_failure_is_counted_in_the_spread_sweep():
    section = _zero_noise_section()
    df = he_study.run_chunk(section, "rot_spread_deg", 0.3, 0, 2, np.random.default_rng(7))
    tsai = df[(df["method"] == "TSAI") & (df["metric"] == "he_rot_deg")]
    assert len(tsai) == 2 and tsai["failed"].all()
    assert tsai["reason"].str.contains("R = I, t = 0").all()
    # a failed method is a failed row in every metric and variant, never a dropped row
    seam = df[(df["method"] == "TSAI") & (df["metric"] == "seam_mm")]
    assert len(seam) == 2 * len(he_study.SEAM_VARIANTS) and seam["failed"].all()


def test_fewer_than_three_poses_is_degenerate():
    poses, _ = _views(8, 2, 30.0)
    with pytest.raises(DegenerateGeometryError, match="at least 3 poses"):
        check_motion_set(poses.flange2base)
    with pytest.raises(DegenerateGeometryError, match="at least 3 poses"):
        calibrate_hand_eye(poses.flange2base, np.tile(np.eye(4), (2, 1, 1)), "PARK")


@pytest.mark.parametrize("n_poses", [3, 6])
def test_rotations_about_parallel_axes_are_degenerate(n_poses):
    # turning only the last joint: every relative rotation is about the tool axis
    q = np.tile(scenes.PUMA560_Q_DOWN, (n_poses, 1))
    q[:, 5] += np.linspace(0.0, 1.0, n_poses)
    G = scenes.PUMA560.fk(q)
    with pytest.raises(DegenerateGeometryError, match="parallel axes"):
        check_motion_set(G)
    board2cam_cv = np.linalg.inv(cv_from_paper_pose(G @ TRUE_X)) @ BOARD2BASE
    for method in METHODS:
        with pytest.raises(DegenerateGeometryError, match="parallel axes"):
            calibrate_hand_eye(G, board2cam_cv, method)


def test_pure_translations_are_degenerate():
    G = np.tile(scenes.PUMA560.fk(scenes.PUMA560_Q_DOWN), (4, 1, 1))
    G[:, :3, 3] += np.arange(4)[:, None] * [10.0, 5.0, 0.0]
    with pytest.raises(DegenerateGeometryError, match="motions with a rotation"):
        check_motion_set(G)


def test_rms_flag():
    assert not rms_flagged(np.sqrt(2.0) * 0.5, 0.5)
    assert rms_flagged(3.0 * np.sqrt(2.0) * 0.5, 0.5)
    assert rms_flagged(0.05, 0.0)
    assert not rms_flagged(1e-10, 0.0)
    assert rms_flagged(np.nan, 1.0)


def test_unmodelled_distortion_flags_the_calibration():
    poses, rng = _views(9, 10, 30.0)
    uv = scenes.add_pixel_noise(scenes.distort_radial(INTR.K, poses.uv, -1.0), 0.1, rng)
    size = (INTR.width, INTR.height)
    with pytest.raises(RuntimeError, match="calibration flagged"):
        calibrate_camera_views(CORNERS, uv, size, 0.1, distortion="none")
    # the matching model is not flagged
    calib = calibrate_camera_views(CORNERS, uv, size, 0.1, distortion="k1k2")
    assert calib.result.rms < 2.0 * np.sqrt(2.0) * 0.1


def test_views_too_alike_flag_the_focal_length():
    poses, rng = _views(12, 10, 0.25)
    uv = scenes.add_pixel_noise(poses.uv, 0.2, rng)
    size = (INTR.width, INTR.height)
    calib = calibrate_camera_views(CORNERS, uv, size, 0.2)  # the RMS alone does not show it
    assert abs(calib.K[0, 0] / INTR.K[0, 0] - 1.0) > 0.2
    with pytest.raises(RuntimeError, match="datasheet"):
        calibrate_camera_views(CORNERS, uv, size, 0.2, K_nominal=INTR.K)
    # well-spread views pass the same check
    poses, rng = _views(12, 10, 30.0)
    uv = scenes.add_pixel_noise(poses.uv, 0.2, rng)
    calib = calibrate_camera_views(CORNERS, uv, size, 0.2, K_nominal=INTR.K)
    assert abs(calib.K[0, 0] / INTR.K[0, 0] - 1.0) < 0.05


# ---------------------------------------------------------------- study contract and budget


def test_run_chunk_keeps_the_contract():
    df = he_study.run_chunk(SECTION, "calib_sigma_px", 0.2, 1, 2, np.random.default_rng(10))
    assert list(df.columns) == list(COLUMNS)
    assert (df["study"] == "handeye").all() and (df["chunk"] == 1).all()
    assert sorted(df["trial"].unique()) == [2, 3]
    seam = df[df["metric"] == "seam_mm"]
    assert set(seam["method"]) == {*METHODS, *he_study.REFINED, "oracle"}
    assert set(seam["variant"]) == set(he_study.SEAM_VARIANTS)
    assert (df.loc[df["failed"], "reason"] != "").all()
    # the oracle (true calibration) is more accurate than any calibrated method on average
    ok = seam[~seam["failed"] & (seam["variant"] == "corrected")]
    by = ok.groupby("method")["value"].mean()
    assert by["oracle"] < by.drop("oracle").min()


def test_budget_sweep_and_table():
    df = he_study.run_chunk(SECTION, "budget", 0.0, 0, 2, np.random.default_rng(11))
    rows = df[df["metric"] == "budget_mm"]
    assert set(rows["variant"]) == set(he_study.BUDGET)
    table = budget_table(df)
    for (budget, method), g in table.groupby(["budget", "method"]):
        assert list(g["source"]) == list(BUDGETS[budget][0])
        if g["n_failed"].iloc[0] < g["n"].iloc[0]:
            assert g["share"].sum() == pytest.approx(1.0, rel=1e-12), (budget, method)
    oracle = table[(table["method"] == "oracle") & (table["budget"] == "noise")].set_index("source")
    # the oracle has the true calibration: no intrinsic and no hand-eye share
    assert oracle.loc["calib_px", "share"] < 1e-20 and oracle.loc["handeye", "share"] < 1e-20


def test_budget_table_shares_from_known_values(tmp_path):
    rms = {
        "calib_px": 1.0,
        "handeye": 2.0,
        "joint": 0.0,
        "meas_px": 2.0,
        "known_height": 4.0,
        "lens": 3.0,
        "psi_zero": 0.5,
        "printed": 10.0,
        "all": 11.0,
        "all_noise": 5.0,
        "all_psi0": 5.5,
    }
    rows = []
    for trial in range(3):
        for source, v in rms.items():
            failed = trial == 2 and source == "handeye"
            rows.append(
                {
                    "study": "handeye",
                    "sweep": "budget",
                    "x": 0.0,
                    "method": "PARK",
                    "variant": source,
                    "chunk": 0,
                    "trial": trial,
                    "metric": "budget_mm",
                    "value": np.nan if failed else v,
                    "failed": failed,
                    "reason": "PARK failed" if failed else "",
                }
            )
    table = budget_table(check_frame(pd.DataFrame(rows))).set_index(["budget", "source"])
    noise_sum = 1.0 + 4.0 + 0.0 + 4.0 + 16.0 + 9.0
    assert table.loc[("noise", "known_height"), "share"] == pytest.approx(16.0 / noise_sum)
    assert table.loc[("noise", "handeye"), "rmse_mm"] == pytest.approx(2.0)
    assert table.loc[("noise", "handeye"), "total_rmse_mm"] == pytest.approx(5.0)
    assert table.loc[("noise", "handeye"), "rss_mm"] == pytest.approx(np.sqrt(noise_sum))
    assert table.loc[("paper", "printed"), "share"] == pytest.approx(100.0 / (noise_sum + 100.25))
    assert (table["n"] == 3).all() and (table["n_failed"] == 1).all()
    from eyebench.study.figures import budget_figure

    path = tmp_path / "budget.png"
    budget_figure(table.reset_index(), path)
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_condition_rejects_unknown_sweeps_and_fractional_pose_counts():
    with pytest.raises(ValueError, match="sweep"):
        he_study.condition(SECTION, "nonsense", 1.0)
    with pytest.raises(ValueError, match="n_poses"):
        he_study.condition(SECTION, "n_poses", 4.5)
    assert he_study.condition(SECTION, "n_poses", 5.0).n_poses == 5


# ---------------------------------------------------------------- the cached motion-set check


def _parallel_set(n_poses: int = 4) -> np.ndarray:
    q = np.tile(scenes.PUMA560_Q_DOWN, (n_poses, 1))
    q[:, 5] += np.linspace(0.0, 1.0, n_poses)
    return scenes.PUMA560.fk(q)


def test_cached_motion_check_raises_a_new_error_with_the_same_message_every_time():
    G = _parallel_set()
    errors = []
    for _ in range(3):
        with pytest.raises(DegenerateGeometryError, match="parallel axes") as info:
            check_motion_set(G)
        errors.append(info.value)
    assert len({id(e) for e in errors}) == 3  # a fresh exception each time
    assert {type(e) for e in errors} == {DegenerateGeometryError}
    assert len({str(e) for e in errors}) == 1


def test_cached_motion_check_serves_no_stale_verdict():
    poses, _ = _views(21, 6, 30.0)
    good = poses.flange2base
    bad = _parallel_set()
    check_motion_set(good)  # passes
    with pytest.raises(DegenerateGeometryError, match="parallel axes"):
        check_motion_set(bad)
    check_motion_set(good)  # passes again after a failure
    # a tolerance is part of the question: the same poses fail with a tolerance above their
    # axis spread, right after passing with the default
    with pytest.raises(DegenerateGeometryError, match="parallel axes"):
        check_motion_set(good, parallel_tol=0.999)
    check_motion_set(good)
    # so are the board poses: the noise-aware test runs only with them
    B = np.linalg.inv(cv_from_paper_pose(good @ TRUE_X)) @ BOARD2BASE
    check_motion_set(good, board2cam_cv=B)
    with pytest.raises(DegenerateGeometryError, match="within the measurement noise"):
        check_motion_set(good, board2cam_cv=B, noise_factor=1e12)
    # a modified copy of the same array is another motion set
    moved = good.copy()
    moved[1:] = moved[0]
    with pytest.raises(DegenerateGeometryError, match="motions with a rotation"):
        check_motion_set(moved)


def test_calibrate_hand_eye_and_check_motion_set_give_the_same_verdict():
    G = _parallel_set()
    board2cam_cv = np.linalg.inv(cv_from_paper_pose(G @ TRUE_X)) @ BOARD2BASE
    with pytest.raises(DegenerateGeometryError) as direct:
        check_motion_set(G, board2cam_cv=board2cam_cv)
    for method in ("PARK", "SHAH"):
        with pytest.raises(DegenerateGeometryError) as through:
            calibrate_hand_eye(G, board2cam_cv, method)
        assert str(through.value) == str(direct.value)
