"""backproject_opencv: zero-noise recovery through lens distortion, conventions, failures."""

import cv2
import numpy as np
import pytest
from pytransform3d.transformations import invert_transform, transform_from

import eyebench
import eyebench.baselines as bl
from eyebench.baselines.backprojection import undistort_to_normalised
from eyebench.paper import PaperCamera, backproject, opencv_from_paper, project

K = np.array([[800.0, 0.0, 640.0], [0.0, 805.0, 512.0], [0.0, 0.0, 1.0]])
DIST = np.array([-0.25, 0.08, 0.001, -0.0005, 0.0])


def cv_cam2base(eye, target):
    """Pose of an OpenCV camera (z forward, y down) at eye looking at target, base z up."""
    z = np.subtract(target, eye, dtype=float)
    z /= np.linalg.norm(z)
    x = np.cross(z, [0.0, 0.0, 1.0])
    x /= np.linalg.norm(x)
    return transform_from(np.column_stack([x, np.cross(z, x), z]), np.asarray(eye, float))


def pixels(cam2base, X, dist=DIST):
    """cv2.projectPoints of base points; its rvec/tvec is base2cam = inverse of cam2base."""
    base2cam = invert_transform(cam2base)
    rvec = cv2.Rodrigues(base2cam[:3, :3])[0]
    return cv2.projectPoints(X, rvec, base2cam[:3, 3], K, dist)[0][:, 0, :]


def seam(rng, n, axis, value):
    X = rng.uniform(-150.0, 150.0, (n, 3))
    X[:, "xyz".index(axis)] = value
    return X


@pytest.mark.parametrize("n", [1, 25, 400])
@pytest.mark.parametrize("axis, value", [("z", 0.0), ("z", 35.0), ("x", -20.0), ("y", 10.0)])
def test_backproject_recovers_truth_at_zero_noise(n, axis, value):
    rng = np.random.default_rng(n)
    cam2base = cv_cam2base((250.0, -600.0, 500.0), (0.0, 0.0, 0.0))
    X = seam(rng, n, axis, value)
    est = bl.backproject_opencv(K, DIST, cam2base, pixels(cam2base, X), axis, value)
    # the undistortion iterates to 1e-12 (normalised units): 1e-9 of the ~0.8 m range
    np.testing.assert_allclose(est, X, rtol=0, atol=1e-9 * 800.0)


def test_per_point_known_values_and_no_distortion():
    rng = np.random.default_rng(1)
    cam2base = cv_cam2base((0.0, -500.0, 700.0), (10.0, 0.0, 0.0))
    X = rng.uniform(-100.0, 100.0, (30, 3))
    est = bl.backproject_opencv(K, None, cam2base, pixels(cam2base, X, None), "z", X[:, 2])
    np.testing.assert_allclose(est, X, rtol=0, atol=1e-9)


def test_tight_criteria_beat_opencvs_default_five_iterations():
    rng = np.random.default_rng(2)
    cam2base = cv_cam2base((0.0, -400.0, 300.0), (0.0, 0.0, 0.0))
    X = seam(rng, 200, "z", 0.0)
    uv = pixels(cam2base, X)
    base2cam = invert_transform(cam2base)
    Xc = X @ base2cam[:3, :3].T + base2cam[:3, 3]
    truth = Xc[:, :2] / Xc[:, 2:]
    tight, ok = undistort_to_normalised(K, DIST, uv)
    default = cv2.undistortPoints(uv[:, None, :], K, DIST)[:, 0, :]
    assert ok.all()
    assert np.abs(tight - truth).max() < 1e-11
    assert np.abs(default - truth).max() > 1e3 * np.abs(tight - truth).max()


def test_agrees_with_the_papers_corrected_backprojection():
    cam = PaperCamera(0.4, -0.9, 0.1, (100.0, -400.0, 450.0), 16.5, 100.0, -100.0, 640.0, 512.0)
    K_cam, cam2base_cv = opencv_from_paper(cam)
    rng = np.random.default_rng(3)
    X = seam(rng, 50, "z", 12.0)
    uv = project(cam, X)
    # pytransform3d's view of the same camera: cv2.projectPoints at base2cam gives the same pixels
    base2cam = invert_transform(cam2base_cv)
    uv_cv = cv2.projectPoints(X, cv2.Rodrigues(base2cam[:3, :3])[0], base2cam[:3, 3], K_cam, None)[
        0
    ]
    np.testing.assert_allclose(uv_cv[:, 0, :], uv, rtol=0, atol=1e-9)
    ours = bl.backproject_opencv(K_cam, None, cam2base_cv, uv, "z", 12.0)
    np.testing.assert_allclose(
        ours, backproject(cam, uv, "z", 12.0, "corrected"), rtol=0, atol=1e-9
    )
    np.testing.assert_allclose(ours, X, rtol=0, atol=1e-9)


def test_camera_centre_on_the_known_plane_raises():
    cam2base = cv_cam2base((0.0, -500.0, 300.0), (0.0, 0.0, 0.0))
    uv = np.array([[600.0, 500.0], [700.0, 550.0]])
    with pytest.raises(
        eyebench.DegenerateGeometryError, match="camera centre lies on the known plane"
    ):
        bl.backproject_opencv(K, DIST, cam2base, uv, "z", 300.0)
    est, ok = bl.backproject_opencv(K, DIST, cam2base, uv, "z", [300.0, 0.0], errors="mask")
    np.testing.assert_array_equal(ok, [False, True])
    assert np.isnan(est[0]).all() and np.isfinite(est[1]).all()


def test_ray_parallel_to_the_plane_and_plane_behind_the_camera_are_flagged():
    # horizontal optical axis at height 300: the principal ray is parallel to z = 0, rays
    # above it meet z = 0 behind the camera
    cam2base = cv_cam2base((0.0, -500.0, 300.0), (0.0, 0.0, 300.0))
    uv = np.array([[640.0, 512.0], [640.0, 700.0], [640.0, 300.0]])  # level, down, up
    est, ok = bl.backproject_opencv(K, None, cam2base, uv, "z", 0.0, errors="mask")
    np.testing.assert_array_equal(ok, [False, True, False])
    with pytest.raises(eyebench.DegenerateGeometryError, match="parallel"):
        bl.backproject_opencv(K, None, cam2base, uv[:1], "z", 0.0)
    with pytest.raises(eyebench.DegenerateGeometryError, match="behind the camera"):
        bl.backproject_opencv(K, None, cam2base, uv[2:], "z", 0.0)


def test_undistortion_beyond_the_distortion_fold_is_flagged():
    # k1 = -0.3 folds the image at r = 0.61: corner pixels have no undistorted preimage
    dist = np.array([-0.3, 0.0, 0.0, 0.0, 0.0])
    Kw = np.array([[500.0, 0.0, 640.0], [0.0, 500.0, 512.0], [0.0, 0.0, 1.0]])
    cam2base = cv_cam2base((0.0, -500.0, 400.0), (0.0, 0.0, 0.0))
    uv = np.array([[650.0, 522.0], [1140.0, 1012.0]])
    est, ok = bl.backproject_opencv(Kw, dist, cam2base, uv, "z", 0.0, errors="mask")
    np.testing.assert_array_equal(ok, [True, False])
    with pytest.raises(eyebench.DegenerateGeometryError, match="undistortPoints did not converge"):
        bl.backproject_opencv(Kw, dist, cam2base, uv, "z", 0.0)


def test_input_is_validated():
    cam2base = cv_cam2base((0.0, -500.0, 400.0), (0.0, 0.0, 0.0))
    uv = np.array([[600.0, 500.0]])
    with pytest.raises(ValueError, match="dist"):
        bl.backproject_opencv(K, [0.1, 0.2, 0.3], cam2base, uv, "z", 0.0)
    skewed = K.copy()
    skewed[0, 1] = 0.5
    with pytest.raises(ValueError, match="no skew"):
        bl.backproject_opencv(skewed, None, cam2base, uv, "z", 0.0)
    with pytest.raises(ValueError, match="axis"):
        bl.backproject_opencv(K, None, cam2base, uv, "w", 0.0)
    bad = cam2base.copy()
    bad[:3, :3] *= 2.0
    with pytest.raises(ValueError):
        bl.backproject_opencv(K, None, bad, uv, "z", 0.0)
    with pytest.raises(ValueError, match="value"):
        bl.backproject_opencv(K, None, cam2base, uv, "z", [1.0, 2.0])
