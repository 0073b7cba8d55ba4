"""DH kinematics of the PUMA 560, numerical IK and the hand camera (eyebench.scenes.robot)."""

import numpy as np
import pytest
import pytransform3d.rotations as pr
import pytransform3d.transformations as pt
from scipy.spatial.transform import Rotation

from eyebench.scenes import (
    CAM2FLANGE_DEFAULT,
    HAND_INTRINSICS,
    PUMA560,
    PUMA560_Q_DOWN,
    PUMA560_QN,
    DHRobot,
    hand_camera,
    look_at,
    place_hand_camera,
)

# The published table (Corke, mdl_puma560, after Corke & Armstrong-Helouvry 1994), mm.
A2, A3, D3, D4 = 431.8, 20.3, 150.05, 431.8


def textbook_dh(a, alpha, d, theta):
    """The standard DH link matrix as printed in textbooks (Spong, Corke)."""
    ct, st, ca, sa = np.cos(theta), np.sin(theta), np.cos(alpha), np.sin(alpha)
    return np.array(
        [
            [ct, -st * ca, st * sa, a * ct],
            [st, ct * ca, -ct * sa, a * st],
            [0.0, sa, ca, d],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


def random_q_in_limits(rng, n):
    """Joint angles inside the PUMA limits, away from the wrist (q5 = 0) and elbow singularities."""
    lo, hi = PUMA560.qlim[:, 0], PUMA560.qlim[:, 1]
    out = []
    while len(out) < n:
        q = rng.uniform(lo, hi)
        # Elbow singularity: forearm (angle atan2(d4, a3) off link 3's x axis) in line with
        # the upper arm, i.e. q3 near -pi/2 + atan2(a3, d4) (mod pi).
        elbow = np.abs(np.sin(q[2] + np.pi / 2 - np.arctan2(A3, D4)))
        if abs(np.sin(q[4])) > 0.2 and elbow > 0.2:
            out.append(q)
    return np.array(out)


def test_fk_zero_pose_matches_hand_derivation():
    # At q = 0 every link rotation is about x: Rx(pi/2) Rx(0) Rx(-pi/2) Rx(pi/2) Rx(-pi/2) = I.
    # In frame 1 the flange sits at (a2 + a3, d4, d3) (d4 along z3 = y1, d3 along z2 = z1);
    # Rx(pi/2) maps (x, y, z) to (x, -z, y).
    T = PUMA560.fk(np.zeros(6))
    np.testing.assert_allclose(T[:3, :3], np.eye(3), atol=1e-15)
    np.testing.assert_allclose(T[:3, 3], [A2 + A3, -D3, D4], atol=1e-12)


def test_fk_ready_pose_matches_hand_derivation():
    # qr = (0, pi/2, -pi/2, 0, 0, 0): upper arm and forearm point straight up, so the
    # flange is a2 + d4 above the shoulder, a3 forward and d3 to the side, unrotated.
    T = PUMA560.fk([0.0, np.pi / 2, -np.pi / 2, 0.0, 0.0, 0.0])
    np.testing.assert_allclose(T[:3, :3], np.eye(3), atol=1e-15)
    np.testing.assert_allclose(T[:3, 3], [A3, -D3, A2 + D4], atol=1e-12)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_fk_matches_pytransform3d_composition_and_textbook_matrix(seed):
    rng = np.random.default_rng(seed)
    q = rng.uniform(-np.pi, np.pi, (4, 3, 6))
    T = PUMA560.fk(q)
    assert T.shape == (4, 3, 4, 4)
    for idx in np.ndindex(4, 3):
        chain = np.eye(4)
        textbook = np.eye(4)
        for (a, alpha, d, offset), qi in zip(PUMA560.dh, q[idx], strict=True):
            # Rz(theta) Tz(d) Tx(a) Rx(alpha), composed with pytransform3d (A2B then B2C).
            rz = pt.transform_from(pr.active_matrix_from_angle(2, qi + offset), np.zeros(3))
            tz = pt.transform_from(np.eye(3), [0.0, 0.0, d])
            tx = pt.transform_from(np.eye(3), [a, 0.0, 0.0])
            rx = pt.transform_from(pr.active_matrix_from_angle(0, alpha), np.zeros(3))
            link = pt.concat(pt.concat(pt.concat(rx, tx), tz), rz)
            chain = pt.concat(link, chain)
            textbook = textbook @ textbook_dh(a, alpha, d, qi + offset)
        np.testing.assert_allclose(T[idx], chain, atol=1e-10)
        np.testing.assert_allclose(T[idx], textbook, atol=1e-10)


def test_jacobian_matches_finite_differences():
    rng = np.random.default_rng(3)
    for q in random_q_in_limits(rng, 5):
        J = PUMA560.jacobian(q)
        h = 1e-6
        J_num = np.zeros((6, 6))
        for i in range(6):
            e = np.zeros(6)
            e[i] = h
            Tp, Tm = PUMA560.fk(q + e), PUMA560.fk(q - e)
            J_num[:3, i] = (Tp[:3, 3] - Tm[:3, 3]) / (2 * h)
            J_num[3:, i] = Rotation.from_matrix(Tp[:3, :3] @ Tm[:3, :3].T).as_rotvec() / (2 * h)
        # central differences: truncation ~ h^2 * |d3T| ~ 1e-9 mm, rounding ~ 1e-16 * 1e3 / h
        np.testing.assert_allclose(J[:3], J_num[:3], atol=1e-6)
        np.testing.assert_allclose(J[3:], J_num[3:], atol=1e-8)


@pytest.mark.parametrize("seed", range(6))
def test_ik_round_trip_random_reachable_targets(seed):
    rng = np.random.default_rng(seed)
    for q_true in random_q_in_limits(rng, 3):
        target = PUMA560.fk(q_true)
        q0 = q_true + rng.normal(0.0, 0.2, 6)
        q = PUMA560.ik(target, q0)
        T = PUMA560.fk(q)
        np.testing.assert_allclose(T[:3, 3], target[:3, 3], atol=1e-8, rtol=0)
        np.testing.assert_allclose(T[:3, :3], target[:3, :3], atol=1e-8, rtol=0)
        # a seed in the basin of q_true gives q_true back (same arm configuration)
        np.testing.assert_allclose((q - q_true + np.pi) % (2 * np.pi) - np.pi, 0.0, atol=1e-7)


def test_ik_from_a_distant_seed_uses_restarts_and_converges():
    rng = np.random.default_rng(11)
    q_true = random_q_in_limits(rng, 1)[0]
    target = PUMA560.fk(q_true)
    q = PUMA560.ik(target, PUMA560_QN)
    T = PUMA560.fk(q)
    np.testing.assert_allclose(T, target, atol=1e-8, rtol=0)


def test_ik_unreachable_raises_runtime_error_naming_the_residual():
    target = pt.transform_from(np.eye(3), [2000.0, 0.0, 0.0])
    with pytest.raises(RuntimeError, match="residual"):
        PUMA560.ik(target, PUMA560_QN, restarts=1, max_nfev=50)


def test_wrap_to_limits_keeps_the_pose():
    rng = np.random.default_rng(4)
    q = random_q_in_limits(rng, 8)
    shifted = q + 2 * np.pi * rng.integers(-2, 3, q.shape)
    wrapped = PUMA560.wrap_to_limits(shifted)
    assert np.all(PUMA560.within_limits(wrapped))
    np.testing.assert_allclose(PUMA560.fk(wrapped), PUMA560.fk(q), atol=1e-9)


def test_q_down_seed_points_the_tool_straight_down_within_limits():
    T = PUMA560.fk(PUMA560_Q_DOWN)
    np.testing.assert_allclose(T[:3, 2], [0.0, 0.0, -1.0], atol=1e-12)
    assert PUMA560.within_limits(PUMA560_Q_DOWN)


def test_default_cam2flange_looks_along_the_tool_axis_tilted_5_degrees():
    R = CAM2FLANGE_DEFAULT[:3, :3]
    # the optical axis (camera +Y) makes 5 degrees with the tool axis (flange +z),
    # tilted towards it (the camera sits on the +y side)
    angle = np.arccos(np.clip(R[:, 1] @ [0.0, 0.0, 1.0], -1, 1))
    np.testing.assert_allclose(angle, np.deg2rad(5.0), atol=1e-12)
    assert R[1, 1] < 0 and CAM2FLANGE_DEFAULT[1, 3] > 0
    np.testing.assert_allclose(R[:, 0], [1.0, 0.0, 0.0], atol=1e-15)


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_place_hand_camera_puts_the_camera_at_the_requested_pose(seed):
    rng = np.random.default_rng(seed)
    target = np.array([rng.uniform(400, 550), rng.uniform(-150, 150), rng.uniform(-150, 0)])
    eye = target + [rng.uniform(-50, 50), rng.uniform(-50, 50), 400.0]
    cam2base = look_at(eye, target, rng.uniform(-np.pi, np.pi))
    q = place_hand_camera(PUMA560, cam2base, CAM2FLANGE_DEFAULT, PUMA560_Q_DOWN)
    cam = hand_camera(PUMA560, q, CAM2FLANGE_DEFAULT, HAND_INTRINSICS)
    np.testing.assert_allclose(cam.cam2base, cam2base, atol=1e-8, rtol=0)
    np.testing.assert_allclose(cam.cam2base, PUMA560.fk(q) @ CAM2FLANGE_DEFAULT, atol=1e-10, rtol=0)


@pytest.mark.parametrize(
    ("call", "name"),
    [
        (lambda: DHRobot(np.zeros((6, 3))), "dh"),
        (lambda: DHRobot(np.zeros((2, 4)), qlim=[[1, 0], [0, 1]]), "qlim"),
        (lambda: PUMA560.fk(np.zeros(5)), "q"),
        (lambda: PUMA560.fk([0, 0, 0, np.nan, 0, 0]), "q"),
        (lambda: PUMA560.ik(np.eye(4) * 2, PUMA560_QN), "flange2base_target"),
        (lambda: PUMA560.ik(np.eye(4), np.zeros(3)), "q0"),
        (lambda: hand_camera(PUMA560, np.zeros(6), np.ones((4, 4))), "cam2flange"),
        (lambda: hand_camera("puma", np.zeros(6)), "robot"),
        (lambda: place_hand_camera(PUMA560, np.zeros((3, 3))), "cam2base_target"),
    ],
)
def test_bad_input_raises_value_error_naming_the_argument(call, name):
    with pytest.raises(ValueError, match=rf"^{name}\b"):
        call()


@pytest.mark.parametrize("seed", [0, 1])
def test_generic_planar_two_link_arm(seed):
    # a 2R planar arm: x = a1 cos q1 + a2 cos(q1 + q2), y = a1 sin q1 + a2 sin(q1 + q2)
    arm = DHRobot([[300.0, 0.0, 0.0, 0.0], [200.0, 0.0, 0.0, 0.0]])
    rng = np.random.default_rng(seed)
    q = rng.uniform(-np.pi, np.pi, (7, 2))
    T = arm.fk(q)
    x = 300.0 * np.cos(q[:, 0]) + 200.0 * np.cos(q.sum(axis=1))
    y = 300.0 * np.sin(q[:, 0]) + 200.0 * np.sin(q.sum(axis=1))
    np.testing.assert_allclose(T[:, :3, 3], np.column_stack([x, y, np.zeros(7)]), atol=1e-10)
    np.testing.assert_allclose(T[:, 2, :3], np.tile([0.0, 0.0, 1.0], (7, 1)), atol=1e-15)
    q_ik = arm.ik(T[0], q[0] + 0.1)
    np.testing.assert_allclose(arm.fk(q_ik), T[0], atol=1e-8)
