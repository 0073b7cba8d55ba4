"""The eye-in-hand weld-seam scene, and reproducibility of every scene generator."""

import dataclasses

import numpy as np
import pytest

from eyebench import DegenerateGeometryError, paper
from eyebench.scenes import (
    CAM2FLANGE_DEFAULT,
    FIXED_INTRINSICS,
    HAND_INTRINSICS,
    PUMA560,
    add_pixel_noise,
    camera_points,
    chessboard_views,
    eye_in_hand_scene,
    fixed_camera,
    hand_camera,
    in_view,
    joint_noise,
    optical_axis,
    perturb,
    random_planar_seam,
    rig_3d,
    seam_spatial,
)

# fov_side of HAND_INTRINSICS: the smaller side of the field of view per mm of distance
FOV_SIDE = min(640 / 120.0, 480 / 125.0) / HAND_INTRINSICS.f


@pytest.mark.parametrize("seed", range(8))
def test_scene_is_consistent_and_realistic(seed):
    rng = np.random.default_rng(seed)
    s = eye_in_hand_scene(rng, n=15)
    assert s.points.shape == (15, 3) and s.uv.shape == (15, 2) and s.q.shape == (6,)
    # the seam is at its known height, inside the default range (-200, 100) mm
    np.testing.assert_array_equal(s.points[:, 2], s.height)
    assert -200.0 <= s.height <= 100.0
    # the true camera is the robot's hand camera at q, the joints within the PUMA's limits
    cam = hand_camera(PUMA560, s.q, CAM2FLANGE_DEFAULT, HAND_INTRINSICS)
    np.testing.assert_allclose(s.camera.cam2base, cam.cam2base, atol=1e-9)
    assert PUMA560.within_limits(s.q)
    # true pixels: the paper's projection, all inside the image with the 5 px margin
    np.testing.assert_allclose(s.uv, paper.project(s.camera, s.points), atol=1e-9)
    assert np.all(in_view(s.camera, s.points, HAND_INTRINSICS, margin=5.0))
    # looking down within 30 degrees of vertical
    assert optical_axis(s.camera)[2] <= -np.cos(np.pi / 6) + 1e-9
    # seam centre 300-600 mm along the axis; a seam of size <= 0.6 FOV_SIDE d on a plane
    # tilted <= 30 degrees changes the depth by at most 0.3 FOV_SIDE d sin(30 deg)
    depth = camera_points(s.camera, s.points)[:, 1]
    slack = 0.3 * FOV_SIDE * np.sin(np.pi / 6)
    assert depth.min() >= 300.0 * (1 - slack) and depth.max() <= 600.0 * (1 + slack)


def test_scene_with_a_precomputed_q_keeps_the_pose():
    rng = np.random.default_rng(10)
    first = eye_in_hand_scene(rng)
    for _ in range(5):
        s = eye_in_hand_scene(rng, q=first.q, heights=(-200.0, 100.0))
        np.testing.assert_array_equal(s.q, first.q)
        np.testing.assert_allclose(s.camera.cam2base, first.camera.cam2base, atol=0)
        np.testing.assert_array_equal(s.points[:, 2], s.height)
        assert -200.0 <= s.height <= 100.0
        assert np.all(in_view(s.camera, s.points, HAND_INTRINSICS, margin=5.0))
        np.testing.assert_allclose(s.uv, paper.project(s.camera, s.points), atol=1e-9)


def test_scene_is_frozen():
    s = eye_in_hand_scene(np.random.default_rng(0), n=4)
    with pytest.raises(dataclasses.FrozenInstanceError):
        s.height = 0.0
    with pytest.raises(ValueError, match="read-only"):
        s.points[0, 0] = 1.0


def test_joint_noise_moves_the_believed_camera():
    s = eye_in_hand_scene(np.random.default_rng(1))
    q_believed = joint_noise(s.q, 1e-3, np.random.default_rng(2))
    cam = hand_camera(PUMA560, q_believed, s.cam2flange, s.intr)
    shift = np.linalg.norm(cam.lens_array - s.camera.lens_array)
    # 1 mrad on six joints of a ~1 m arm moves the camera by millimetres, not metres
    assert 0.0 < shift < 10.0


def test_q_that_looks_up_is_degenerate():
    q_up = np.zeros(6)  # tool axis straight up
    with pytest.raises(DegenerateGeometryError, match="q"):
        eye_in_hand_scene(np.random.default_rng(0), q=q_up)


def test_q_whose_axis_misses_the_height_range_is_degenerate():
    s = eye_in_hand_scene(np.random.default_rng(3))
    with pytest.raises(DegenerateGeometryError, match="height"):
        eye_in_hand_scene(np.random.default_rng(0), q=s.q, heights=(5000.0, 6000.0))


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"n": 1}, "n"),
        ({"q": np.zeros(5)}, "q"),
        ({"heights": (100.0, -100.0)}, "heights"),
        ({"distances": (0.0, 100.0)}, "distances"),
        ({"tilts": (0.0, 2.0)}, "tilts"),
        ({"kind": "circle"}, "kind"),
        ({"robot": None}, "robot"),
        ({"intr": None}, "intr"),
        ({"cam2flange": np.zeros((4, 4))}, "cam2flange"),
    ],
)
def test_bad_input_raises_value_error_naming_the_argument(kwargs, name):
    with pytest.raises(ValueError, match=rf"^{name}\b"):
        eye_in_hand_scene(np.random.default_rng(0), **kwargs)


_FIXED = fixed_camera([0.0, -1000.0, 800.0], [0.0, 0.0, 0.0], FIXED_INTRINSICS)

GENERATORS = {
    "random_planar_seam": lambda rng: random_planar_seam(rng, [500.0, 0.0], 100.0, -50.0, 10),
    "seam_spatial": lambda rng: seam_spatial(12, rng),
    "seam_spatial_saddle": lambda rng: seam_spatial(12, rng, kind="saddle"),
    "rig_3d": lambda rng: rig_3d(rng, 10, [0.0, 0.0, 0.0], 200.0),
    "chessboard_views": lambda rng: np.stack(
        chessboard_views(rng, _FIXED, 3, 5, 7, 25.0, intr=FIXED_INTRINSICS)
    ),
    "add_pixel_noise": lambda rng: add_pixel_noise(np.zeros((5, 2)), 0.5, rng),
    "perturb": lambda rng: perturb(np.zeros(4), 0.5, rng),
    "joint_noise": lambda rng: joint_noise(np.zeros(6), 1e-3, rng),
    "eye_in_hand_scene": lambda rng: eye_in_hand_scene(rng, n=5).uv,
}


@pytest.mark.parametrize("name", sorted(GENERATORS))
def test_generators_are_reproducible_with_a_seed_and_differ_with_another(name):
    gen = GENERATORS[name]
    a = gen(np.random.default_rng(123))
    b = gen(np.random.default_rng(123))
    c = gen(np.random.default_rng(124))
    np.testing.assert_array_equal(a, b)
    assert a.shape == c.shape and not np.array_equal(a, c)


def test_zero_roll_scenes_have_the_papers_psi_zero():
    rng = np.random.default_rng(21)
    for _ in range(3):
        s = eye_in_hand_scene(rng, rolls=(0.0, 0.0))
        # the IK meets the requested pose to 1e-9 rad, so psi = -roll = 0 to that order
        np.testing.assert_allclose(s.camera.psi, 0.0, atol=1e-8)
