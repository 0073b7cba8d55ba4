"""calibrate_opencv: zero-noise recovery (planar views and a single non-coplanar rig), failures."""

import cv2
import numpy as np
import pytest

import eyebench
import eyebench.baselines as bl

K = np.array([[820.0, 0.0, 330.0], [0.0, 815.0, 235.0], [0.0, 0.0, 1.0]])
SIZE = (640, 480)
DISTS = {
    "none": np.zeros(5),
    "k1k2": np.array([-0.22, 0.15, 0.0, 0.0, 0.0]),
    "k1k2p1p2k3": np.array([-0.2, 0.1, 0.002, -0.001, 0.02]),
}
# OpenCV iterates; with eps = DBL_EPSILON it reaches ~1e-14 relative at zero noise here, so
# the 1e-9 relative holds (distortion coefficients: 1e-9 absolute)
RTOL_K = 1e-9


def board(rows=7, cols=9, square=25.0):
    i, j = np.meshgrid(np.arange(rows), np.arange(cols), indexing="ij")
    xy = np.column_stack([j.ravel(), i.ravel()]) * square
    return np.column_stack([xy - xy.mean(axis=0), np.zeros(rows * cols)])


def board_poses(rng, n):
    """Board-to-camera poses: tilted up to ~35 degrees, 0.5-0.7 m in front of the camera."""
    rvecs = rng.uniform(-0.6, 0.6, (n, 3)) * [1.0, 1.0, 0.5]
    tvecs = np.column_stack(
        [rng.uniform(-40, 40, n), rng.uniform(-30, 30, n), rng.uniform(500, 700, n)]
    )
    return rvecs, tvecs


def pixels(points, rvec, tvec, dist):
    return cv2.projectPoints(points, rvec, tvec, K, dist)[0][:, 0, :]


@pytest.mark.parametrize("distortion", list(DISTS))
@pytest.mark.parametrize("n_views", [3, 8])
def test_planar_views_recover_truth_at_zero_noise(distortion, n_views):
    rng = np.random.default_rng(n_views)
    obj = board()
    rvecs, tvecs = board_poses(rng, n_views)
    dist = DISTS[distortion]
    imgs = [pixels(obj, r, t, dist) for r, t in zip(rvecs, tvecs, strict=True)]
    res = bl.calibrate_opencv([obj] * n_views, imgs, SIZE, distortion)
    assert res.converged and res.rms < 1e-9
    np.testing.assert_allclose(res.K, K, rtol=RTOL_K)
    np.testing.assert_allclose(res.dist, dist, rtol=0, atol=1e-9)
    np.testing.assert_allclose(res.rvecs, rvecs, rtol=0, atol=1e-9)
    np.testing.assert_allclose(res.tvecs, tvecs, rtol=1e-9)
    assert res.per_view_errors.shape == (n_views,) and res.std_intrinsics.shape == (9,)
    # the calibrated pinhole part reprojects like cv2.projectPoints without the distortion
    P = bl.projection_from_calibration(res.K, res.rvecs[0], res.tvecs[0])
    np.testing.assert_allclose(
        bl.reprojection_error(P, obj, pixels(obj, rvecs[0], tvecs[0], None)), 0.0, atol=1e-6
    )


@pytest.mark.parametrize("distortion", ["none", "k1k2"])
@pytest.mark.parametrize("n", [30, 120])
def test_single_non_coplanar_view_is_initialised_from_the_dlt(distortion, n):
    rng = np.random.default_rng(n)
    rig = rng.uniform(-150.0, 150.0, (n, 3))
    rvec, tvec = np.array([0.3, -0.2, 0.1]), np.array([10.0, -5.0, 800.0])
    dist = DISTS[distortion] * 0.5
    res = bl.calibrate_opencv([rig], [pixels(rig, rvec, tvec, dist)], SIZE, distortion)
    assert res.converged and res.rms < 1e-9
    np.testing.assert_allclose(res.K, K, rtol=RTOL_K)
    np.testing.assert_allclose(res.dist, dist, rtol=0, atol=1e-9)
    # OpenCV by itself refuses a non-planar rig without an intrinsic guess
    with pytest.raises(cv2.error):
        cv2.calibrateCamera([rig], [pixels(rig, rvec, tvec, dist)], SIZE, None, None)


def test_noisy_calibration_is_close_to_truth():
    rng = np.random.default_rng(11)
    obj = board()
    rvecs, tvecs = board_poses(rng, 10)
    dist = DISTS["k1k2"]
    imgs = [
        pixels(obj, r, t, dist) + rng.normal(0.0, 0.2, (len(obj), 2))
        for r, t in zip(rvecs, tvecs, strict=True)
    ]
    res = bl.calibrate_opencv([obj] * 10, imgs, SIZE, "k1k2")
    # least squares: E rms^2 = sigma^2 (2N - p) / N for 2N residuals and p = 6 + 6 V parameters
    n_res, n_par = 2 * 10 * len(obj), 6 + 6 * 10
    expected = 0.2 * np.sqrt((n_res - n_par) / (n_res / 2))
    assert abs(res.rms / expected - 1.0) < 0.05
    # within 5 of OpenCV's own standard deviations
    est = np.array([res.K[0, 0], res.K[1, 1], res.K[0, 2], res.K[1, 2], *res.dist[:2]])
    truth = np.array([K[0, 0], K[1, 1], K[0, 2], K[1, 2], *dist[:2]])
    std = res.std_intrinsics[[0, 1, 2, 3, 4, 5]]
    assert np.all(np.abs(est - truth) < 5.0 * std)


def test_non_convergence_raises_or_is_flagged():
    rng = np.random.default_rng(12)
    obj = board()
    rvecs, tvecs = board_poses(rng, 5)
    imgs = [pixels(obj, r, t, DISTS["k1k2"]) for r, t in zip(rvecs, tvecs, strict=True)]
    with pytest.raises(RuntimeError, match="did not converge within 1 iterations"):
        bl.calibrate_opencv([obj] * 5, imgs, SIZE, "k1k2", max_iter=1)
    res, ok = bl.calibrate_opencv([obj] * 5, imgs, SIZE, "k1k2", max_iter=1, errors="mask")
    assert not ok and not res.converged and res.gn_gain > 1e-3
    assert np.isnan(res.K).all() and np.isnan(res.rms)
    res, ok = bl.calibrate_opencv([obj] * 5, imgs, SIZE, "k1k2", errors="mask")
    assert ok and res.converged and res.gn_gain <= 1e-9


def test_opencv_errors_become_runtime_errors():
    rng = np.random.default_rng(13)
    obj = board()
    rvecs, tvecs = board_poses(rng, 2)
    imgs = [pixels(obj, r, t, None) for r, t in zip(rvecs, tvecs, strict=True)]
    # a non-planar rig whose DLT start is fine but a planar view of too few points for OpenCV
    with pytest.raises(eyebench.DegenerateGeometryError, match="at least 4 points"):
        bl.calibrate_opencv([obj[:3], obj], [imgs[0][:3], imgs[1]], SIZE)
    # every image point the same pixel: OpenCV's homography initialisation fails
    flat = [np.full_like(imgs[0], 300.0), np.full_like(imgs[1], 200.0)]
    with pytest.raises(RuntimeError, match="calibrate_opencv"):
        bl.calibrate_opencv([obj] * 2, flat, SIZE)
    res, ok = bl.calibrate_opencv([obj] * 2, flat, SIZE, errors="mask")
    assert not ok and np.isnan(res.K).all()


def test_input_is_validated():
    obj = board()
    with pytest.raises(ValueError, match="distortion"):
        bl.calibrate_opencv([obj], [obj[:, :2]], SIZE, "k1")
    with pytest.raises(ValueError, match="same non-zero number of views"):
        bl.calibrate_opencv([obj, obj], [obj[:, :2]], SIZE)
    with pytest.raises(ValueError, match="object points against"):
        bl.calibrate_opencv([obj], [obj[:-1, :2]], SIZE)
    with pytest.raises(ValueError, match="image_size"):
        bl.calibrate_opencv([obj], [obj[:, :2]], (640, 0))
    with pytest.raises(ValueError, match=r"image_points\[0\]"):
        bl.calibrate_opencv([obj], [obj], SIZE)
