"""The paper's eye-in-hand models (section 2): zero-noise recovery, eq. (2-1), the printed
variant against the corrected one, and bad input."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from pytransform3d.rotations import active_matrix_from_angle
from scipy.spatial.transform import Rotation

from eyebench import DegenerateGeometryError, paper

RTOL = 1e-9  # zero-noise recovery, relative to the scene size


def random_camera(rng, psi=None, lens=None) -> paper.PaperCamera:
    theta, phi = rng.uniform(-np.pi, np.pi), rng.uniform(-1.4, 1.4)
    psi = rng.uniform(-0.5, 0.5) if psi is None else psi
    lens = rng.uniform(-800, 800, 3) if lens is None else lens
    return paper.PaperCamera(theta, phi, psi, tuple(lens), 16.0, 90.0, -95.0, 320.0, 240.0)


def points_in_front(rng, cam, n, depth=(300.0, 1500.0)):
    pc = (
        np.column_stack([rng.uniform(-0.3, 0.3, n), np.ones(n), rng.uniform(-0.25, 0.25, n)])
        * rng.uniform(*depth, n)[:, None]
    )
    return cam.lens_array + pc @ cam.R.T


def test_rotation_is_T1_T2_T3_against_pytransform3d():
    rng = np.random.default_rng(1)
    for _ in range(20):
        th, ph, ps = rng.uniform(-np.pi, np.pi, 3)
        expected = (
            active_matrix_from_angle(2, th)
            @ active_matrix_from_angle(0, ph)
            @ active_matrix_from_angle(1, -ps)  # T3 as printed rotates about Y by -psi
        )
        np.testing.assert_allclose(paper.rotation(th, ph, ps), expected, atol=1e-15)


def test_paper_angles_round_trip_against_scipy():
    rng = np.random.default_rng(2)
    for R in Rotation.random(50, random_state=3).as_matrix():
        th, ph, ps = paper.paper_angles_from_matrix(R)
        np.testing.assert_allclose(paper.matrix_from_paper_angles(th, ph, ps), R, atol=1e-12)
    th, ph, ps = rng.uniform(-1, 1, 3)
    np.testing.assert_allclose(
        paper.paper_angles_from_matrix(paper.rotation(th, ph, ps)), (th, ph, ps), atol=1e-12
    )


def test_camera_frame_convention():
    """Optical axis +Y, x' along X, z' along Z, image plane at f in front of the lens."""
    cam = paper.PaperCamera(0.0, 0.0, 0.0, (0.0, 0.0, 0.0), 16.0, 100.0, 100.0, 320.0, 240.0)
    # on the optical axis -> principal point
    np.testing.assert_allclose(paper.project(cam, [[0.0, 1000.0, 0.0]]), [[320.0, 240.0]])
    # +X -> u grows by Ku f X / Y, +Z -> v grows by Kv f Z / Y
    np.testing.assert_allclose(
        paper.project(cam, [[10.0, 1000.0, 20.0]]),
        [[320.0 + 100 * 16 * 0.01, 240.0 + 100 * 16 * 0.02]],
        atol=1e-12,
    )
    # the image point of (u, v) is (x', f, z') in the camera frame
    p0 = paper.image_point_in_base(cam, [[420.0, 140.0]])
    np.testing.assert_allclose(p0, [[1.0, 16.0, -1.0]], atol=1e-15)
    # a point behind the lens is rejected
    with pytest.raises(DegenerateGeometryError, match="behind"):
        paper.project(cam, [[0.0, -1000.0, 0.0]])


def test_image_distance():
    assert paper.image_distance(16.0, 0.0) == 16.0
    assert paper.image_distance(16.0, 0.05) == pytest.approx(16.8)
    with pytest.raises(ValueError, match="F"):
        paper.image_distance(-1.0, 0.1)
    with pytest.raises(ValueError, match="magnification"):
        paper.image_distance(16.0, -0.5)


def test_pixel_to_base_matrix_is_lens_plus_R_of_image_point():
    rng = np.random.default_rng(4)
    cam = random_camera(rng)
    uv = rng.uniform(0, 640, (10, 2))
    xp = (uv[:, 0] - cam.u0) / cam.Ku
    zp = (uv[:, 1] - cam.v0) / cam.Kv
    expected = cam.lens_array + np.column_stack([xp, np.full(10, cam.f), zp]) @ cam.R.T
    np.testing.assert_allclose(paper.image_point_in_base(cam, uv), expected, atol=1e-12)
    M = paper.pixel_to_base_matrix(cam)
    np.testing.assert_allclose(M[3], [0, 0, 0, 1])


@pytest.mark.parametrize("seed", range(5))
def test_eq_2_1_entry_by_entry(seed):
    """With psi = 0 the general product mu T1 T2 T3 D equals eq. (2-1) as typed."""
    rng = np.random.default_rng(seed)
    cam = random_camera(rng, psi=0.0)
    full = paper.pixel_to_base_matrix(cam, psi_zero=False)
    typed = paper.pixel_to_base_matrix(cam, psi_zero=True)
    for i in range(4):
        for j in range(4):
            assert full[i, j] == pytest.approx(typed[i, j], rel=1e-12, abs=1e-12), (i, j)


def test_psi_zero_simplification_error_is_measured_not_assumed():
    """For psi != 0 the psi = 0 matrix moves the image point by ~|psi| times its image radius."""
    rng = np.random.default_rng(5)
    uv = rng.uniform(0, 640, (200, 2))
    errs = []
    for psi in (0.0, np.radians(5), np.radians(20)):
        cam = random_camera(np.random.default_rng(6), psi=psi)
        diff = paper.image_point_in_base(cam, uv, psi_zero=True) - paper.image_point_in_base(
            cam, uv
        )
        errs.append(np.abs(diff).max())
        # psi rotates the image plane about the optical axis: the offset is a rotation of
        # (x', z') by psi, of size 2 sin(psi / 2) r
        r = np.hypot((uv[:, 0] - cam.u0) / cam.Ku, (uv[:, 1] - cam.v0) / cam.Kv)
        np.testing.assert_allclose(
            np.linalg.norm(diff, axis=1), 2 * np.sin(psi / 2) * r, atol=1e-12
        )
    assert errs[0] < 1e-12  # rounding only: same rotation, two orders of products
    assert 0 < errs[1] < errs[2]


@pytest.mark.parametrize("axis", ["x", "y", "z"])
@pytest.mark.parametrize("n", [1, 7, 200])
def test_corrected_backprojection_recovers_truth(axis, n):
    rng = np.random.default_rng(10 + n)
    cam = random_camera(rng)
    X = points_in_front(rng, cam, n)
    k = "xyz".index(axis)
    got = paper.backproject(cam, paper.project(cam, X), axis, X[:, k], "corrected")
    np.testing.assert_allclose(got, X, rtol=0, atol=RTOL * 1500)


@pytest.mark.parametrize("axis", ["x", "y", "z"])
def test_corrected_backprojection_value_zero(axis):
    """Points on the plane axis = 0 (value exactly 0) are recovered too."""
    rng = np.random.default_rng(20)
    k = "xyz".index(axis)
    lens = np.zeros(3)
    lens[k] = 900.0
    # optical axis R (0, 1, 0) = (-s th c ph, c th c ph, s ph) pointing towards -axis
    theta, phi = {"x": (np.pi / 2, 0.1), "y": (np.pi + 0.1, 0.1), "z": (0.3, -1.1)}[axis]
    cam = paper.PaperCamera(theta, phi, 0.2, tuple(lens), 16.0, 90.0, -95.0, 320.0, 240.0)
    # sample pixels, keep those whose ray reaches the plane in front of the camera
    uv = rng.uniform(0, 640, (500, 2))
    X, ok = paper.backproject(cam, uv, axis, 0.0, "corrected", errors="mask")
    assert ok.sum() > 50
    assert np.all(X[ok, k] == 0.0)
    np.testing.assert_allclose(paper.project(cam, X[ok]), uv[ok], atol=1e-9)


def test_printed_equals_corrected_when_lens_at_base_origin():
    """Derived condition: printed == corrected iff the ray passes through the base origin;
    for every pixel iff the lens is at the base origin."""
    rng = np.random.default_rng(30)
    cam = random_camera(rng, lens=(0.0, 0.0, 0.0))
    for k, axis in enumerate("xyz"):
        X = points_in_front(rng, cam, 100)
        X = X[np.abs(X[:, k]) > 1.0]
        uv = paper.project(cam, X)
        printed = paper.backproject(cam, uv, axis, X[:, k], "printed")
        corrected = paper.backproject(cam, uv, axis, X[:, k], "corrected")
        np.testing.assert_allclose(printed, corrected, atol=1e-9 * 1500)
        np.testing.assert_allclose(printed, X, atol=1e-9 * 1500)


def test_printed_minus_corrected_closed_form():
    """printed - corrected = (value / p0_k - 1) * Q, with Q where the true ray crosses the plane
    axis = 0 through the base origin (docs/paper-errata.md, E8)."""
    rng = np.random.default_rng(31)
    for k, axis in enumerate("xyz"):
        cam = random_camera(rng)
        X = points_in_front(rng, cam, 300)
        uv = paper.project(cam, X)
        p0 = paper.image_point_in_base(cam, uv)
        L = cam.lens_array
        d = p0 - L
        Q = L - (L[k] / d[:, k])[:, None] * d
        diff = paper.backproject(cam, uv, axis, X[:, k], "printed") - paper.backproject(
            cam, uv, axis, X[:, k], "corrected"
        )
        expected = (X[:, k] / p0[:, k] - 1)[:, None] * Q
        np.testing.assert_allclose(diff, expected, atol=1e-7 * np.abs(expected).max())


def test_printed_differs_measurably_elsewhere():
    rng = np.random.default_rng(32)
    cam = random_camera(rng, lens=(300.0, 200.0, 500.0))
    X = points_in_front(rng, cam, 100)
    uv = paper.project(cam, X)
    err = np.linalg.norm(paper.backproject(cam, uv, "z", X[:, 2], "printed") - X, axis=1)
    # 0.58 m of lens offset, 0.3-1.5 m of depth: errors of tens of centimetres and more
    assert np.median(err) > 100.0


def test_printed_zero_case_is_the_image_point():
    """For value == 0 the paper's separate case returns the image point's other coordinates."""
    rng = np.random.default_rng(33)
    cam = random_camera(rng)
    uv = rng.uniform(0, 640, (20, 2))
    p0 = paper.image_point_in_base(cam, uv)
    for k, axis in enumerate("xyz"):
        got = paper.backproject(cam, uv, axis, 0.0, "printed")
        expected = p0.copy()
        expected[:, k] = 0.0
        np.testing.assert_array_equal(got, expected)
        # and it is discontinuous: value -> 0 in eqs (2-3)..(2-8) tends to the base origin
        near = paper.backproject(cam, uv, axis, 1e-9, "printed")
        assert np.abs(near).max() < 1e-6


def test_printed_zero_case_agrees_only_on_the_plane():
    """The zero case is exact iff the image point itself lies on the plane (p0_k = 0)."""
    rng = np.random.default_rng(34)
    cam = paper.PaperCamera(0.4, -1.0, 0.0, (100.0, -50.0, 400.0), 16.0, 90.0, -95.0, 320.0, 240.0)
    # pixels whose image point has z0 = 0: solve the linear v for each u
    M = paper.pixel_to_base_matrix(cam)
    u = rng.uniform(0, 640, 5)
    v = -(M[2, 0] * u + M[2, 1] * cam.f + M[2, 3]) / M[2, 2]
    uv = np.column_stack([u, v])
    np.testing.assert_allclose(
        paper.backproject(cam, uv, "z", 0.0, "printed"),
        paper.backproject(cam, uv, "z", 0.0, "corrected"),
        atol=1e-9,
    )


def test_psi_zero_backprojection_exact_when_psi_is_zero():
    rng = np.random.default_rng(40)
    cam = random_camera(rng, psi=0.0)
    X = points_in_front(rng, cam, 50)
    uv = paper.project(cam, X)
    got = paper.backproject(cam, uv, "z", X[:, 2], "corrected", psi_zero=True)
    np.testing.assert_allclose(got, X, atol=RTOL * 1500)


def test_degenerate_backprojection():
    # camera looking along base +Y, horizontal: rays through the horizon are parallel to z = c
    cam = paper.PaperCamera(0.0, 0.0, 0.0, (0.0, 0.0, 100.0), 16.0, 100.0, -100.0, 320.0, 240.0)
    with pytest.raises(DegenerateGeometryError, match="parallel"):
        paper.backproject(cam, [[300.0, 240.0]], "z", 0.0, "corrected")
    # a pixel above the horizon sees z = 0 behind the camera
    with pytest.raises(DegenerateGeometryError, match="behind"):
        paper.backproject(cam, [[300.0, 100.0]], "z", 0.0, "corrected")
    X, ok = paper.backproject(
        cam, [[300.0, 240.0], [300.0, 300.0]], "z", 0.0, "corrected", errors="mask"
    )
    assert ok.tolist() == [False, True]
    assert np.isnan(X[0]).all() and np.isfinite(X[1]).all()
    # printed: the image point lies on the plane through the origin -> division by zero
    cam0 = paper.PaperCamera(0.0, 0.0, 0.0, (0.0, 0.0, 0.0), 16.0, 100.0, -100.0, 320.0, 240.0)
    with pytest.raises(DegenerateGeometryError, match="divides by zero"):
        paper.backproject(cam0, [[300.0, 240.0]], "z", 50.0, "printed")


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(uv=[[1.0, 2.0, 3.0]]), r"uv: expected shape \(N, 2\)"),
        (dict(uv=[[np.nan, 2.0]]), "NaN"),
        (dict(uv=[[np.inf, 2.0]]), "NaN or infinite"),
        (dict(axis="w"), "axis"),
        (dict(variant="exact"), "variant"),
        (dict(value=[1.0, 2.0]), "value"),
        (dict(uv=[["a", "b"]]), "dtype"),
        (dict(errors="ignore"), "errors"),
    ],
)
def test_bad_input(kwargs, match):
    cam = paper.PaperCamera(0.0, -1.0, 0.0, (0.0, 0.0, 500.0), 16.0, 100.0, -100.0, 320.0, 240.0)
    args = dict(uv=[[300.0, 200.0]], axis="z", value=0.0, variant="corrected")
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        paper.backproject(cam, **args)


@pytest.mark.parametrize(
    "field, bad",
    [("f", 0.0), ("f", -1.0), ("Ku", 0.0), ("theta", np.nan), ("lens", (1.0, 2.0)), ("u0", "a")],
)
def test_camera_validation(field, bad):
    args = dict(
        theta=0.0, phi=0.0, psi=0.0, lens=(0.0, 0.0, 0.0), f=16.0, Ku=1.0, Kv=1.0, u0=0.0, v0=0.0
    )
    args[field] = bad
    with pytest.raises(ValueError, match=field):
        paper.PaperCamera(**args)


def test_opencv_conversion_matches_projectpoints():
    import cv2

    rng = np.random.default_rng(50)
    cam = random_camera(rng)
    X = points_in_front(rng, cam, 40)
    K, cam2base_cv = paper.opencv_from_paper(cam)
    base2cv = np.linalg.inv(cam2base_cv)
    rvec, _ = cv2.Rodrigues(base2cv[:3, :3])
    uv_cv, _ = cv2.projectPoints(X, rvec, base2cv[:3, 3], K, None)
    np.testing.assert_allclose(uv_cv[:, 0], paper.project(cam, X), atol=1e-9)
    assert K[1, 1] > 0  # Kv < 0: v grows downward, OpenCV's fy is positive
    back = paper.paper_from_opencv(K, cam2base_cv, cam.f)
    np.testing.assert_allclose(back.cam2base, cam.cam2base, atol=1e-12)
    np.testing.assert_allclose(
        [back.Ku, back.Kv, back.u0, back.v0], [cam.Ku, cam.Kv, cam.u0, cam.v0]
    )


@settings(max_examples=60, deadline=None)
@given(
    theta=st.floats(-np.pi, np.pi),
    phi=st.floats(-1.5, 1.5),
    psi=st.floats(-np.pi / 2, np.pi / 2),
    lens=st.tuples(*[st.floats(-2000, 2000)] * 3),
    u=st.floats(0, 640),
    v=st.floats(0, 480),
    depth=st.floats(50, 5000),
)
def test_property_project_backproject_round_trip(theta, phi, psi, lens, u, v, depth):
    cam = paper.PaperCamera(theta, phi, psi, lens, 16.0, 90.0, -95.0, 320.0, 240.0)
    p0 = paper.image_point_in_base(cam, [[u, v]])
    X = cam.lens_array + (p0 - cam.lens_array) * depth / cam.f
    np.testing.assert_allclose(paper.project(cam, X), [[u, v]], atol=1e-7)
    d = (p0 - cam.lens_array)[0]
    k = int(np.argmax(np.abs(d)))  # cut the ray with its best-conditioned plane
    got = paper.backproject(cam, [[u, v]], "xyz"[k], X[0, k], "corrected")
    np.testing.assert_allclose(got, X, atol=1e-9 * (np.abs(X).max() + 1))


def test_frame_converter_round_trip_and_opencv_pose():
    # cv_from_paper_pose is the one paper -> OpenCV converter: it maps the paper's optical axis
    # (+Y) to OpenCV's z, and paper_from_cv_pose undoes it, for a batch of poses
    rng = np.random.default_rng(7)
    cams = [
        paper.PaperCamera(*rng.uniform(-1, 1, 3), tuple(rng.uniform(-500, 500, 3)), 16.0, 90.0,
                          -95.0, 320.0, 240.0)
        for _ in range(5)
    ]  # fmt: skip
    T = np.stack([c.cam2base for c in cams])
    T_cv = paper.cv_from_paper_pose(T)
    np.testing.assert_allclose(T_cv[:, :3, 2], T[:, :3, 1], atol=1e-15)  # optical axes
    np.testing.assert_allclose(T_cv[:, :3, 1], -T[:, :3, 2], atol=1e-15)  # image down
    np.testing.assert_array_equal(T_cv[:, :, 3], T[:, :, 3])
    np.testing.assert_allclose(paper.paper_from_cv_pose(T_cv), T, atol=1e-15)
    for c, t in zip(cams, T_cv, strict=True):
        np.testing.assert_array_equal(paper.opencv_from_paper(c)[1], t)
    with pytest.raises(ValueError, match=r"T_paper: expected shape \(\.\.\., 4, 4\)"):
        paper.cv_from_paper_pose(np.eye(3))


@pytest.mark.parametrize("axis", ["x", "y", "z"])
def test_printed_line_cut_is_eqs_2_3_to_2_8(axis):
    # x = z x0 / z0, y = z y0 / z0 (2-3, 2-4) and the other two pairs; value 0: the image point
    from eyebench.paper import eye_in_hand

    rng = np.random.default_rng(8)
    p0 = rng.uniform(-500.0, 500.0, (6, 3))
    k = "xyz".index(axis)
    value = np.array([120.0, -40.0, 0.0, 7.0, 0.0, 300.0])
    X, undefined = eye_in_hand.printed_line_cut(p0, k, value)
    assert not undefined.any()
    for i in range(6):
        expect = p0[i] if value[i] == 0 else value[i] / p0[i, k] * p0[i]
        expect = expect.copy()
        expect[k] = value[i]
        np.testing.assert_allclose(X[i], expect, rtol=1e-15)


def test_camera_pose_is_built_once_and_handed_out_as_copies():
    cam = paper.PaperCamera(0.3, -0.8, 0.2, (100.0, -50.0, 400.0), 8.0, 120.0, -120.0, 640, 512)
    expected = paper.rotation(0.3, -0.8, 0.2)
    np.testing.assert_array_equal(cam.R, expected)  # the same product, once
    T = cam.cam2base
    np.testing.assert_array_equal(T[:3, :3], expected)
    np.testing.assert_array_equal(T[:3, 3], [100.0, -50.0, 400.0])
    np.testing.assert_array_equal(T[3], [0.0, 0.0, 0.0, 1.0])
    T[:] = 0.0
    R = cam.R
    R[:] = 0.0  # callers own what they get: the camera is unchanged
    np.testing.assert_array_equal(cam.R, expected)
    np.testing.assert_array_equal(cam.cam2base[:3, :3], expected)
    assert cam == paper.PaperCamera(
        0.3, -0.8, 0.2, (100.0, -50.0, 400.0), 8.0, 120.0, -120.0, 640, 512
    )
