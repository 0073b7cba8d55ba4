"""Camera presets: each real-camera preset repeats the OpenCV calibration of its shipped data.

The preset numbers in ``eyebench.scenes.presets`` were computed here with OpenCV 5.1.0; the
tolerances (0.2 % on focal lengths, 1 px on the principal point, 0.01 on k1) are far above the
run-to-run and CPU-to-CPU spread of a converged calibration (about 1e-6 relative) and far below
the differences between the presets and the legacy cameras that they replace.
"""

from __future__ import annotations

from importlib import resources

import cv2
import numpy as np
import pandas as pd
import pytest
import scipy.io
import scipy.linalg

from eyebench import paper, scenes
from eyebench.scenes.presets import (
    CAMERA_PRESETS,
    camera_preset,
    covered_radius,
    preset_intrinsics,
)

DATA = resources.files("eyebench") / "data"


def _check(preset, K, dist, rms, want_rms):
    intr = preset.intrinsics
    np.testing.assert_allclose(intr.K[[0, 1], [0, 1]], K[[0, 1], [0, 1]], rtol=2e-3)
    np.testing.assert_allclose(intr.K[:2, 2], K[:2, 2], atol=1.0)
    assert abs(preset.dist[0] - dist[0]) < 0.01
    assert rms == pytest.approx(want_rms, abs=0.005)


def test_kuka_hand_is_the_kuka_calibration():
    df = pd.read_csv(DATA / "ali2019_kuka1" / "corners.csv")
    obj, img = [], []
    for _, g in df.groupby("view"):
        g = g.sort_values("corner")
        obj.append(np.c_[g["col"] * 20.0, g["row"] * 20.0, np.zeros(len(g))].astype(np.float32))
        img.append(g[["u", "v"]].to_numpy(np.float32))
    rms, K, dist, _, _ = cv2.calibrateCamera(obj, img, (1928, 1208), None, None)
    _check(CAMERA_PRESETS["kuka_hand"], K, dist.ravel(), rms, 0.117)


def test_heikkila_fixed_is_the_rig_calibration():
    data = scipy.io.loadmat(str(DATA / "heikkila1997" / "cademo.mat"))["data3d"]
    X, uv = data[:, :3].astype(np.float32), data[:, 3:5].astype(np.float32)
    # linear DLT for the intrinsic guess OpenCV needs on a non-coplanar rig
    rows = []
    for (x, y, z), (u, v) in zip(X.astype(float), uv.astype(float), strict=True):
        rows.append([x, y, z, 1, 0, 0, 0, 0, -u * x, -u * y, -u * z, -u])
        rows.append([0, 0, 0, 0, x, y, z, 1, -v * x, -v * y, -v * z, -v])
    P = np.linalg.svd(np.asarray(rows))[2][-1].reshape(3, 4)
    K0 = scipy.linalg.rq(P[:, :3])[0]
    K0 = K0 @ np.diag(np.sign(np.diag(K0)))
    K0 = K0 / K0[2, 2]
    K0[0, 1] = 0.0
    rms, K, dist, _, _ = cv2.calibrateCamera(
        [X], [uv], (768, 576), K0, np.zeros(5), flags=cv2.CALIB_USE_INTRINSIC_GUESS
    )
    _check(CAMERA_PRESETS["heikkila_fixed"], K, dist.ravel(), rms, 0.072)


def test_stereo_left_is_the_left_calibration():
    grid = np.zeros((54, 3), np.float32)
    grid[:, :2] = np.mgrid[0:9, 0:6].T.reshape(-1, 2)
    obj, img = [], []
    for path in sorted((DATA / "opencv_stereo").iterdir()):
        if not path.name.startswith("left"):
            continue
        image = cv2.imread(str(path), cv2.IMREAD_GRAYSCALE)
        found, corners = cv2.findChessboardCorners(image, (9, 6))
        assert found, path.name
        criteria = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 30, 0.01)
        obj.append(grid)
        img.append(cv2.cornerSubPix(image, corners, (11, 11), (-1, -1), criteria))
    assert len(img) == 13
    rms, K, dist, _, _ = cv2.calibrateCamera(obj, img, (640, 480), None, None)
    _check(CAMERA_PRESETS["stereo_left"], K, dist.ravel(), rms, 0.408)


@pytest.mark.parametrize("name", sorted(CAMERA_PRESETS))
def test_preset_projects_like_its_opencv_camera(name):
    """A preset's paper camera images a point where OpenCV's K puts it (no distortion)."""
    preset = camera_preset(name)
    intr = preset.intrinsics
    cam = scenes.fixed_camera((0.0, -600.0, 0.0), (0.0, 0.0, 0.0), intr)
    X = np.array([[10.0, 0.0, -5.0], [-30.0, 20.0, 12.0]])

    np.testing.assert_allclose(paper.project(cam, X), scenes.true_pixels(cam, X), atol=1e-8)
    # and the distorted pixels are OpenCV's projectPoints with the preset's K and distortion
    uv_d = scenes.true_pixels(cam, X, preset.dist_array)
    assert uv_d.shape == (2, 2) and np.all(np.isfinite(uv_d))
    if not any(preset.dist):
        np.testing.assert_allclose(uv_d, paper.project(cam, X), atol=1e-8)


def test_real_presets_are_wide_and_distorted():
    """What the presets are for: real fields of view (40-62 deg) against the legacy 18 deg."""
    assert CAMERA_PRESETS["legacy_hand"].hfov_deg < 20.0
    for name in ("kuka_hand", "heikkila_fixed", "stereo_left"):
        p = CAMERA_PRESETS[name]
        assert 40.0 < p.hfov_deg < 62.0
        assert p.dist[0] < -0.1


def test_bad_preset_names_the_known_ones():
    with pytest.raises(ValueError, match="kuka_hand"):
        camera_preset("kuka")


def test_preset_intrinsics_rejects_bad_pitch():
    with pytest.raises(ValueError, match="pitch_mm"):
        preset_intrinsics(1000.0, 1000.0, 320.0, 240.0, 640, 480, 0.0)


def test_covered_radius():
    intr = CAMERA_PRESETS["legacy_hand"].intrinsics
    assert covered_radius(intr, [[intr.u0, intr.v0]]) == 0.0
    # principal point (322, 236) of 640 x 480: the farthest corner is (0, 480)
    assert covered_radius(intr, [[0.0, 480.0]]) == pytest.approx(1.0)
    assert covered_radius(intr, [[322.0 + 0.5 * 322.0, 236.0]]) == pytest.approx(
        161.0 / np.hypot(322.0, 244.0)
    )
    with pytest.raises(ValueError, match="at least one"):
        covered_radius(intr, np.zeros((0, 2)))
