"""Held-out eye-in-hand corners against their error bars (eyebench.study.uncertainty).

:func:`eyebench.study.uncertainty.heldout_eye_in_hand` on a synthetic eye-in-hand set written
by the project's own scene code in the real-data format (as tests/test_real_eye_in_hand.py's
``_synthetic_set``) with Gaussian pixel noise only, where the error bars must hold, and on the
shipped KUKA set, where they do not (pinned).
"""

from __future__ import annotations

import dataclasses
from importlib.resources import files
from pathlib import Path

import numpy as np
import pytest
import pytransform3d.transformations as pt

from eyebench import scenes
from eyebench.handeye import board_pose, calibration_poses
from eyebench.real.eye_in_hand_data import load_eye_in_hand, write_eye_in_hand
from eyebench.study import uncertainty as S

SHIPPED = Path(str(files("eyebench").joinpath("data", "ali2019_kuka1")))
ROWS, COLS, SQUARE = 6, 9, 10.0
INTR = scenes.HAND_INTRINSICS


def _noisy_set(directory: Path, seed: int, n_views: int, sigma: float) -> Path:
    """PUMA 560 hand camera over a board (no distortion, exact robot poses), pixel noise sigma."""
    rng = np.random.default_rng(seed)
    corners = scenes.chessboard(ROWS, COLS, SQUARE)
    board2base = board_pose([450.0, -150.0, -200.0], 0.3, ROWS, COLS, SQUARE)
    poses = calibration_poses(
        rng,
        n_views,
        np.deg2rad(30.0),
        board2base=board2base,
        corners=corners,
        distance=450.0,
        jitter=30.0,
    )
    base = pt.transform(board2base, pt.vectors_to_points(corners))[:, :3]
    uv = [
        scenes.true_pixels(scenes.camera_from_pose(c, INTR), base)
        + sigma * rng.standard_normal((corners.shape[0], 2))
        for c in poses.cam2base
    ]
    return write_eye_in_hand(
        directory, f"noisy_{seed}", (INTR.width, INTR.height), ROWS, COLS, SQUARE,
        poses.flange2base, uv,
    )  # fmt: skip


#: 16 views of 54 corners, 0.3 px noise: 864 held-out corners. The coverage's binomial standard
#: error is sqrt(0.95 * 0.05 / 864) = 0.0074; corners of one view share its calibration, and the
#: intrinsics' error is in neither error bar, so the tolerance is 4 standard errors, 0.03.
N_VIEWS, SIGMA_PX, COVERAGE_TOL = 16, 0.3, 0.03
#: sigma from the calibration's RMS (no degrees-of-freedom correction: ~3 % low for 15 views)
#: and the intrinsics' error left out: the whitened RMS error within 10 % of 1.
EXCESS_TOL = 0.1


@pytest.fixture(scope="module")
def noisy(tmp_path_factory):
    return load_eye_in_hand(
        _noisy_set(tmp_path_factory.mktemp("eih") / "set", 5, N_VIEWS, SIGMA_PX)
    )


def test_pixel_noise_only_the_error_bars_hold(noisy):
    t = S.heldout_eye_in_hand(noisy, np.random.default_rng(1), n_boot=200).set_index("method")
    assert list(t.index) == list(S.EIH_METHODS)
    for r in t.itertuples():
        assert r.folds == N_VIEWS and r.n == N_VIEWS * ROWS * COLS
        assert abs(r.coverage_95 - 0.95) < COVERAGE_TOL, r.Index
        assert r.coverage_lo <= r.coverage_95 <= r.coverage_hi
        assert r.excess == pytest.approx(1.0, abs=EXCESS_TOL), r.Index
        assert r.sigma_hat == pytest.approx(SIGMA_PX, rel=0.1)
        assert r.rms_error_mm / r.rms_predicted_mm == pytest.approx(1.0, abs=EXCESS_TOL)
    # the mount and board pose's covariance only adds: the full error bar is the larger
    assert t.loc[S.EIH_METHODS[1], "rms_predicted_mm"] > t.loc[S.EIH_METHODS[0], "rms_predicted_mm"]


def test_robot_pose_error_is_the_excess(tmp_path, noisy):
    """Reported robot poses rotated by 0.05 degrees (an error the model leaves out): the
    errors exceed the error bars and the coverage drops below its floor."""
    from scipy.spatial.transform import Rotation

    from eyebench.real.eye_in_hand_data import EyeInHandData

    rng = np.random.default_rng(7)
    G = noisy.flange2base.copy()
    for g in G:
        g[:3, :3] = Rotation.from_rotvec(rng.normal(0, np.deg2rad(0.05), 3)).as_matrix() @ g[:3, :3]
    bad = dataclasses.replace(noisy, flange2base=G)
    assert isinstance(bad, EyeInHandData)
    t = S.heldout_eye_in_hand(bad, np.random.default_rng(1), n_boot=0, views=range(8))
    assert (t["coverage_95"] < S.COVERAGE_MIN).all()
    assert (t["excess"] > 2.0).all()


def test_noise_free_set_is_located_exactly(tmp_path):
    data = load_eye_in_hand(_noisy_set(tmp_path / "set", 6, 6, 0.0))
    t = S.heldout_eye_in_hand(data, np.random.default_rng(1), n_boot=0, views=[0, 3])
    # exact pixels: OpenCV's LM to ~1e-13 px, the closed forms to ~1e-10 mm (as
    # tests/test_real_eye_in_hand.py's EXACT_MM)
    assert (t["rms_error_mm"] < 1e-6).all() and (t["n"] == 2 * ROWS * COLS).all()


def test_bad_arguments(noisy):
    with pytest.raises(ValueError, match="EyeInHandData"):
        S.heldout_eye_in_hand("kuka", np.random.default_rng(0))
    with pytest.raises(ValueError, match="views"):
        S.heldout_eye_in_hand(noisy, np.random.default_rng(0), views=[N_VIEWS])


#: The shipped KUKA set, every one of its 30 folds (about 45 s of one core), from this function
#: with OpenCV 5.1.0 (2026-12-14). 1 % relative: far above floating-point differences between
#: CPUs (OpenCV's LM stops at a relative RMS gain of 1e-4), far below the excess itself.
PINNED_KUKA = {
    "reproj_park/pixel": dict(excess=23.47, rms_error_mm=1.848, rms_predicted_mm=0.0781),
    "reproj_park/pixel_mount_board": dict(
        excess=21.63, rms_error_mm=1.848, rms_predicted_mm=0.0859
    ),
}


def test_kuka_errors_exceed_the_error_bars():
    data = load_eye_in_hand(SHIPPED)
    t = S.heldout_eye_in_hand(data, np.random.default_rng(0), n_boot=200).set_index("method")
    assert (t["n"] == 30 * 476).all() and (t["folds"] == 30).all()
    for method, pinned in PINNED_KUKA.items():
        for col, value in pinned.items():
            assert t.loc[method, col] == pytest.approx(value, rel=0.01), (method, col)
    assert (t["coverage_hi"] < S.COVERAGE_MIN).all()
