"""Intrinsics, look_at, fixed cameras, stereo rigs and visibility (eyebench.scenes.cameras)."""

import warnings

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from eyebench import DegenerateGeometryError, paper
from eyebench.scenes import (
    FIXED_INTRINSICS,
    HAND_INTRINSICS,
    Intrinsics,
    camera_from_pose,
    camera_points,
    fixed_camera,
    in_view,
    look_at,
    optical_axis,
    stereo_rig,
    true_pixels,
)


def random_view(rng):
    eye = rng.uniform(-800, 800, 3)
    target = rng.uniform(-300, 300, 3)
    return eye, target


@pytest.mark.parametrize("seed", range(5))
def test_look_at_puts_the_target_at_the_principal_point(seed):
    rng = np.random.default_rng(seed)
    eye, target = random_view(rng)
    cam = fixed_camera(eye, target, FIXED_INTRINSICS, roll=rng.uniform(-np.pi, np.pi))
    uv = true_pixels(cam, target[None])
    np.testing.assert_allclose(uv[0], [cam.u0, cam.v0], atol=1e-9)
    np.testing.assert_allclose(paper.project(cam, target[None])[0], [cam.u0, cam.v0], atol=1e-9)
    np.testing.assert_allclose(cam.lens_array, eye, atol=1e-12)
    d = np.linalg.norm(target - eye)
    np.testing.assert_allclose(camera_points(cam, target[None])[0], [0.0, d, 0.0], atol=1e-9)


@pytest.mark.parametrize("roll", [-3.0, -1.0, -0.2, 0.4, 1.5, 3.0])
def test_roll_rotates_about_the_optical_axis(roll):
    rng = np.random.default_rng(7)
    eye, target = random_view(rng)
    T0 = look_at(eye, target)
    T = look_at(eye, target, roll)
    np.testing.assert_allclose(T[:3, 1], T0[:3, 1], atol=1e-12)  # same optical axis
    np.testing.assert_allclose(T[:3, 3], T0[:3, 3], atol=0)
    # an active rotation by roll about the optical axis, built independently with scipy
    spin = Rotation.from_rotvec(roll * T0[:3, 1])
    np.testing.assert_allclose(T[:3, :3], spin.as_matrix() @ T0[:3, :3], atol=1e-12)
    # the paper's psi is minus the roll (T3 turns about Y by -psi), theta and phi unchanged
    th0, ph0, ps0 = paper.paper_angles_from_matrix(T0[:3, :3])
    th, ph, ps = paper.paper_angles_from_matrix(T[:3, :3])
    np.testing.assert_allclose([th, ph], [th0, ph0], atol=1e-9)
    np.testing.assert_allclose(ps0, 0.0, atol=1e-12)
    np.testing.assert_allclose(np.angle(np.exp(1j * (ps + roll))), 0.0, atol=1e-9)


def test_look_at_level_camera_has_horizontal_x_and_z_up():
    rng = np.random.default_rng(2)
    for _ in range(10):
        eye, target = random_view(rng)
        R = look_at(eye, target)[:3, :3]
        np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
        np.testing.assert_allclose(np.linalg.det(R), 1.0, atol=1e-12)
        np.testing.assert_allclose(R[2, 0], 0.0, atol=1e-12)
        assert R[2, 2] > 0


def test_look_at_straight_down_is_a_valid_rotation():
    T = look_at([100.0, 50.0, 500.0], [100.0, 50.0, 0.0])
    R = T[:3, :3]
    np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
    np.testing.assert_allclose(R[:, 1], [0.0, 0.0, -1.0], atol=1e-12)
    # straight down is the paper angles' gimbal lock (phi = -pi/2): eyebench silences scipy's
    # warning, and scipy picks theta, psi with the same rotation
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        cam = camera_from_pose(T, HAND_INTRINSICS)
    np.testing.assert_allclose(cam.cam2base, T, atol=1e-12)
    np.testing.assert_allclose(
        true_pixels(cam, [[100.0, 50.0, 0.0]])[0], [cam.u0, cam.v0], atol=1e-9
    )


@pytest.mark.parametrize("seed", range(4))
def test_camera_from_pose_round_trip(seed):
    rng = np.random.default_rng(seed)
    T = np.eye(4)
    T[:3, :3] = Rotation.random(rng=rng).as_matrix()
    T[:3, 3] = rng.uniform(-500, 500, 3)
    cam = camera_from_pose(T, HAND_INTRINSICS)
    np.testing.assert_allclose(cam.cam2base, T, atol=1e-12)
    assert (cam.f, cam.Ku, cam.Kv, cam.u0, cam.v0) == (
        HAND_INTRINSICS.f,
        HAND_INTRINSICS.Ku,
        HAND_INTRINSICS.Kv,
        HAND_INTRINSICS.u0,
        HAND_INTRINSICS.v0,
    )


@pytest.mark.parametrize("n", [1, 7, 50])
def test_true_pixels_agree_with_the_pinhole_model_and_the_paper(n):
    rng = np.random.default_rng(n)
    cam = fixed_camera([0.0, -900.0, 600.0], [0.0, 0.0, 0.0], FIXED_INTRINSICS, roll=0.3)
    pts = rng.uniform(-200, 200, (n, 3))
    uv = true_pixels(cam, pts)
    pc = camera_points(cam, pts)
    u = cam.u0 + cam.Ku * cam.f * pc[:, 0] / pc[:, 1]
    v = cam.v0 + cam.Kv * cam.f * pc[:, 2] / pc[:, 1]
    np.testing.assert_allclose(uv, np.column_stack([u, v]), atol=1e-9)
    np.testing.assert_allclose(uv, paper.project(cam, pts), atol=1e-9)


@pytest.mark.parametrize("convergence", [0.0, 0.1, 0.35, 0.8])
@pytest.mark.parametrize("baseline", [100.0, 400.0])
def test_stereo_rig_has_the_requested_baseline_and_convergence(baseline, convergence):
    center = np.array([500.0, 100.0, -150.0])
    c1, c2 = stereo_rig(baseline, convergence, 1000.0, FIXED_INTRINSICS, center=center)
    np.testing.assert_allclose(np.linalg.norm(c1.lens_array - c2.lens_array), baseline, rtol=1e-12)
    a1, a2 = optical_axis(c1), optical_axis(c2)
    angle = np.arctan2(np.linalg.norm(np.cross(a1, a2)), a1 @ a2)  # accurate near 0
    np.testing.assert_allclose(angle, convergence, atol=1e-12)
    mid = (c1.lens_array + c2.lens_array) / 2
    np.testing.assert_allclose(np.linalg.norm(center - mid), 1000.0, rtol=1e-12)
    # centre straight ahead of the midpoint along the default direction (0, 1, -1)/sqrt(2)
    np.testing.assert_allclose(
        (center - mid) / 1000.0, [0, 1 / np.sqrt(2), -1 / np.sqrt(2)], atol=1e-12
    )
    # camera 2 lies to the right in camera 1's image, both cameras level (psi = 0)
    assert (c2.lens_array - c1.lens_array) @ c1.R[:, 0] > 0
    np.testing.assert_allclose([c1.psi, c2.psi], 0.0, atol=1e-12)
    # the axes cross on the rig's forward axis at baseline / (2 tan(convergence / 2))
    if convergence > 0:
        fix = mid + (center - mid) / 1000.0 * baseline / (2 * np.tan(convergence / 2))
        for c in (c1, c2):
            np.testing.assert_allclose(true_pixels(c, fix[None])[0], [c.u0, c.v0], atol=1e-6)


def test_stereo_rig_without_convergence_looks_at_the_center():
    center = np.array([450.0, 0.0, -100.0])
    c1, c2 = stereo_rig(300.0, None, 900.0, FIXED_INTRINSICS, center=center, direction=(1, 0, -2))
    for c in (c1, c2):
        np.testing.assert_allclose(true_pixels(c, center[None])[0], [c.u0, c.v0], atol=1e-9)
    angle = np.arccos(optical_axis(c1) @ optical_axis(c2))
    np.testing.assert_allclose(angle, 2 * np.arctan(150.0 / 900.0), atol=1e-9)


def test_in_view_front_and_image_bounds():
    intr = HAND_INTRINSICS
    cam = fixed_camera([0.0, 0.0, 500.0], [10.0, 20.0, 0.0], intr, roll=0.2)
    uv = np.array(
        [[1e-6, 1e-6], [intr.width - 1e-6, intr.height - 1e-6], [320.0, 240.0], [-1e-6, 100.0],
         [100.0, intr.height + 1e-6], [intr.width + 3.0, 10.0]]
    )  # fmt: skip
    expected = np.array([True, True, True, False, False, False])
    # pixels 1e-6 px inside or outside the border (rounding is ~1e-13 px), back-projected
    # to depth 400 in the camera frame
    x = (uv[:, 0] - cam.u0) / (cam.Ku * cam.f)
    z = (uv[:, 1] - cam.v0) / (cam.Kv * cam.f)
    pc = 400.0 * np.column_stack([x, np.ones(len(uv)), z])
    pts = pc @ cam.R.T + cam.lens_array
    np.testing.assert_array_equal(in_view(cam, pts, intr), expected)
    # mirrored through the lens: behind the camera, never in view (though its pixel is inside)
    behind = 2 * cam.lens_array - pts
    assert not np.any(in_view(cam, behind, intr))
    np.testing.assert_array_equal(
        in_view(cam, pts, intr, margin=2.0), [False, False, True] + [False] * 3
    )


def test_intrinsics_camera_matrix():
    intr = Intrinsics(f=10.0, Ku=100.0, Kv=-110.0, u0=300.5, v0=250.0, width=640, height=480)
    np.testing.assert_array_equal(intr.K, [[1000.0, 0.0, 300.5], [0.0, 1100.0, 250.0], [0, 0, 1]])
    for d in (HAND_INTRINSICS, FIXED_INTRINSICS):
        assert d.Kv < 0 and d.K[1, 1] > 0
        assert 0 < d.u0 < d.width and 0 < d.v0 < d.height


@pytest.mark.parametrize(
    ("call", "name"),
    [
        (lambda: Intrinsics(0.0, 100, -100, 320, 240, 640, 480), "f"),
        (lambda: Intrinsics(16.0, 0.0, -100, 320, 240, 640, 480), "Ku"),
        (lambda: Intrinsics(16.0, 100, -100, np.nan, 240, 640, 480), "u0"),
        (lambda: Intrinsics(16.0, 100, -100, 320, 240, 640.5, 480), "width"),
        (lambda: Intrinsics(16.0, 100, -100, 320, 240, 640, 0), "height"),
        (lambda: look_at([0, 0], [1, 1, 1]), "eye"),
        (lambda: look_at([0, 0, 0], [1, 1, np.inf]), "target"),
        (lambda: look_at([0, 0, 0], [1, 1, 1], roll="a"), "roll"),
        (lambda: camera_from_pose(np.eye(3), HAND_INTRINSICS), "cam2base"),
        (lambda: camera_from_pose(np.diag([1.0, 1.0, -1.0, 1.0]), HAND_INTRINSICS), "cam2base"),
        (lambda: camera_from_pose(np.eye(4), "intr"), "intr"),
        (lambda: stereo_rig(-1.0, 0.1, 1000.0, FIXED_INTRINSICS), "baseline"),
        (lambda: stereo_rig(100.0, 4.0, 1000.0, FIXED_INTRINSICS), "convergence"),
        (lambda: stereo_rig(100.0, 0.1, 0.0, FIXED_INTRINSICS), "distance"),
        (lambda: stereo_rig(100.0, 0.1, 500.0, FIXED_INTRINSICS, direction=(0, 0, 1)), "direction"),
        (lambda: in_view(None, np.zeros((1, 3)), HAND_INTRINSICS), "cam"),
        (
            lambda: true_pixels(fixed_camera([0, 0, 1], [0, 1, 0], HAND_INTRINSICS), [1, 2]),
            "points",
        ),
    ],
)
def test_bad_input_raises_value_error_naming_the_argument(call, name):
    with pytest.raises(ValueError, match=rf"^{name}\b"):
        call()


def test_coincident_eye_and_target_is_degenerate():
    with pytest.raises(DegenerateGeometryError, match="coincide"):
        look_at([1.0, 2.0, 3.0], [1.0, 2.0, 3.0])
