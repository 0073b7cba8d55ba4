"""Pixel noise, radial distortion, error in the known coordinate, joint noise (scenes.noise)."""

import cv2
import numpy as np
import pytest

from eyebench import paper
from eyebench.scenes import (
    FIXED_INTRINSICS,
    add_pixel_noise,
    distort_radial,
    fixed_camera,
    joint_noise,
    perturb,
    true_pixels,
)


def scene(n, seed):
    rng = np.random.default_rng(seed)
    cam = fixed_camera([200.0, -900.0, 600.0], [0.0, 0.0, 0.0], FIXED_INTRINSICS, roll=0.25)
    pts = rng.uniform(-200.0, 200.0, (n, 3))
    return cam, pts


@pytest.mark.parametrize("n", [1, 10, 200])
@pytest.mark.parametrize(("k1", "k2"), [(-0.25, 0.0), (0.1, -0.05), (-0.3, 0.12)])
def test_distort_radial_matches_cv2_project_points(n, k1, k2):
    cam, pts = scene(n, n)
    K, cam2base_cv = paper.opencv_from_paper(cam)
    base2cam_cv = np.linalg.inv(cam2base_cv)
    rvec, _ = cv2.Rodrigues(base2cam_cv[:3, :3])
    dist = np.array([k1, k2, 0.0, 0.0])
    expected, _ = cv2.projectPoints(pts.reshape(-1, 1, 3), rvec, base2cam_cv[:3, 3], K, dist)
    expected = expected.reshape(-1, 2)
    uv = true_pixels(cam, pts)
    for cam_or_K in (cam, FIXED_INTRINSICS, K):
        np.testing.assert_allclose(distort_radial(cam_or_K, uv, k1, k2), expected, atol=1e-9)
    np.testing.assert_allclose(true_pixels(cam, pts, dist_coeffs=dist), expected, atol=1e-9)


def test_distort_radial_leaves_the_principal_point_and_zero_coefficients_alone():
    cam, pts = scene(30, 3)
    uv = true_pixels(cam, pts)
    np.testing.assert_allclose(distort_radial(cam, uv, 0.0, 0.0), uv, atol=1e-12)
    pp = np.array([[cam.u0, cam.v0]])
    np.testing.assert_allclose(distort_radial(cam, pp, -0.4, 0.2), pp, atol=1e-12)
    # batched input keeps its shape
    assert distort_radial(cam, np.stack([uv, uv]), -0.1).shape == (2, 30, 2)


@pytest.mark.parametrize("sigma", [0.1, 1.0, 3.0])
def test_add_pixel_noise_has_zero_mean_and_standard_deviation_sigma(sigma):
    rng = np.random.default_rng(5)
    uv = rng.uniform(0, 1000, (20000, 2))
    noise = add_pixel_noise(uv, sigma, rng) - uv
    # 40000 draws: the std estimate has relative sd 1/sqrt(2 * 40000) = 0.35 %; allow 5 sd
    np.testing.assert_allclose(noise.std(), sigma, rtol=0.018)
    assert abs(noise.mean()) < 5 * sigma / np.sqrt(noise.size)
    np.testing.assert_array_equal(add_pixel_noise(uv, 0.0, rng), uv)


def test_perturb_scalar_and_array():
    rng = np.random.default_rng(6)
    z = perturb(-150.0, 0.5, rng)
    assert isinstance(z, float) and z != -150.0
    values = np.full(20000, 10.0)
    out = perturb(values, 2.0, rng)
    assert out.shape == values.shape
    np.testing.assert_allclose((out - values).std(), 2.0, rtol=0.025)  # 5 sd of the estimate
    assert perturb(3.0, 0.0, rng) == 3.0


def test_joint_noise_scalar_and_per_joint_sigma():
    rng = np.random.default_rng(7)
    q = np.zeros((5000, 6))
    sigma = np.array([0.0, 1e-3, 2e-3, 0.0, 5e-3, 1e-2])
    dq = joint_noise(q, sigma, rng) - q
    np.testing.assert_array_equal(dq[:, [0, 3]], 0.0)
    # 5000 draws per joint: relative sd of the std estimate 1 %; allow 5 sd
    np.testing.assert_allclose(dq[:, [1, 2, 4, 5]].std(axis=0), sigma[[1, 2, 4, 5]], rtol=0.05)
    assert joint_noise(np.zeros(6), 1e-3, rng).shape == (6,)


@pytest.mark.parametrize(
    ("call", "name"),
    [
        (lambda rng: add_pixel_noise(np.zeros((4, 3)), 1.0, rng), "uv"),
        (lambda rng: add_pixel_noise(np.zeros((4, 2)), -1.0, rng), "sigma"),
        (lambda rng: add_pixel_noise(np.zeros((4, 2)), 1.0, 0), "rng"),
        (lambda rng: distort_radial(np.eye(2), np.zeros((4, 2)), 0.1), "cam_or_K"),
        (lambda rng: distort_radial(np.zeros((3, 3)), np.zeros((4, 2)), 0.1), "cam_or_K"),
        (lambda rng: distort_radial(np.eye(3), np.zeros((4, 2)), np.nan), "k1"),
        (lambda rng: distort_radial(np.eye(3), np.zeros((4, 2)), 0.1, "x"), "k2"),
        (lambda rng: perturb(1.0, -0.1, rng), "sigma"),
        (lambda rng: perturb(np.inf, 0.1, rng), "value"),
        (lambda rng: joint_noise(np.zeros(6), [0.1, 0.2], rng), "sigma"),
        (lambda rng: joint_noise(np.zeros(6), -0.1, rng), "sigma"),
        (lambda rng: joint_noise(np.full(6, np.nan), 0.1, rng), "q"),
    ],
)
def test_bad_input_raises_value_error_naming_the_argument(call, name):
    with pytest.raises(ValueError, match=rf"^{name}\b"):
        call(np.random.default_rng(0))
