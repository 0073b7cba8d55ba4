"""Weld seams and calibration targets (eyebench.scenes.workpieces)."""

import cv2
import numpy as np
import pytest
import pytransform3d.transformations as pt

from eyebench import DegenerateGeometryError, paper
from eyebench.scenes import (
    FIXED_INTRINSICS,
    SEAM_KINDS,
    chessboard,
    chessboard_views,
    fixed_camera,
    in_view,
    optical_axis,
    random_planar_seam,
    rig_3d,
    seam_arc,
    seam_line,
    seam_spatial,
    seam_spline,
    true_pixels,
)


def plane_deviation(points):
    """Largest distance of the points from their least-squares plane, mm."""
    c = points - points.mean(axis=0)
    normal = np.linalg.svd(c)[2][-1]
    return np.abs(c @ normal).max()


@pytest.mark.parametrize("n", [2, 5, 101])
def test_seam_line_is_evenly_spaced_between_the_ends(n):
    start, end = np.array([400.0, -50.0, -120.0]), np.array([520.0, 40.0, -120.0])
    pts = seam_line(start, end, n)
    assert pts.shape == (n, 3)
    np.testing.assert_allclose(pts[[0, -1]], [start, end], atol=1e-12)
    np.testing.assert_allclose(pts[:, 2], -120.0, atol=1e-12)
    steps = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    np.testing.assert_allclose(steps, np.linalg.norm(end - start) / (n - 1), rtol=1e-12)


@pytest.mark.parametrize("n", [2, 9, 64])
def test_seam_arc_lies_on_the_circle_at_its_height(n):
    pts = seam_arc([450.0, 30.0], 80.0, 0.3, -1.2, n, height=-75.0)
    assert pts.shape == (n, 3)
    np.testing.assert_array_equal(pts[:, 2], -75.0)
    np.testing.assert_allclose(np.hypot(pts[:, 0] - 450.0, pts[:, 1] - 30.0), 80.0, rtol=1e-12)
    ang = np.arctan2(pts[:, 1] - 30.0, pts[:, 0] - 450.0)
    np.testing.assert_allclose(ang[[0, -1]], [0.3, -1.2], atol=1e-12)


@pytest.mark.parametrize("n", [2, 30])
def test_seam_spline_runs_from_first_to_last_control_point_at_its_height(n):
    ctrl = np.array([[400.0, 0.0], [430.0, 15.0], [470.0, 10.0], [500.0, -20.0], [540.0, 0.0]])
    pts = seam_spline(ctrl, n, height=40.0)
    assert pts.shape == (n, 3)
    np.testing.assert_array_equal(pts[:, 2], 40.0)
    np.testing.assert_allclose(pts[[0, -1], :2], ctrl[[0, -1]], atol=1e-9)


def test_seam_spline_through_two_points_is_the_segment():
    pts = seam_spline([[0.0, 0.0], [30.0, 40.0]], 11, height=5.0)
    np.testing.assert_allclose(pts, seam_line([0.0, 0.0, 5.0], [30.0, 40.0, 5.0], 11), atol=1e-12)


@pytest.mark.parametrize("kind", SEAM_KINDS)
@pytest.mark.parametrize("seed", range(4))
def test_random_planar_seam_lies_at_its_height_with_the_requested_size(kind, seed):
    rng = np.random.default_rng(seed)
    size = 120.0
    pts = random_planar_seam(rng, [480.0, -20.0], size, -150.0, 25, kind=kind)
    assert pts.shape == (25, 3)
    np.testing.assert_array_equal(pts[:, 2], -150.0)
    ends = np.linalg.norm(pts[-1] - pts[0])
    if kind in ("line", "arc"):  # the segment, or the arc's chord, is `size` long
        np.testing.assert_allclose(ends, size, rtol=1e-12)
    else:  # ends size apart along the main direction, each laterally within 0.15 size
        assert size - 1e-9 <= ends <= size * np.sqrt(1 + 0.3**2) + 1e-9
    if kind == "line":
        np.testing.assert_allclose(pts.mean(axis=0)[:2], [480.0, -20.0], atol=1e-9)


@pytest.mark.parametrize("seed", range(4))
def test_seam_spatial_spline_is_not_planar(seed):
    pts = seam_spatial(40, np.random.default_rng(seed), center=(500, 0, -100), size=100, depth=30)
    assert pts.shape == (40, 3)
    assert plane_deviation(pts) > 1.0


@pytest.mark.parametrize("seed", range(4))
def test_seam_spatial_saddle_lies_on_the_branch_pipe(seed):
    center = np.array([480.0, 60.0, -120.0])
    pts = seam_spatial(48, np.random.default_rng(seed), center=center, size=80.0, kind="saddle")
    np.testing.assert_allclose(np.hypot(*(pts[:, :2] - center[:2]).T), 40.0, rtol=1e-12)
    assert np.all(pts[:, 2] <= center[2] + 1e-12)
    np.testing.assert_allclose(pts[0, 2], center[2], atol=1e-12)  # t = 0: on the main pipe's top
    # main pipe radius <= 2 * 40 mm: the seam dips at least 80 - sqrt(80^2 - 40^2) mm
    assert center[2] - pts[:, 2].min() >= 80.0 - np.sqrt(80.0**2 - 40.0**2) - 1e-9
    assert plane_deviation(pts) > 1.0


@pytest.mark.parametrize("n", [6, 12, 100])
def test_rig_3d_is_non_coplanar_inside_the_box_and_calibrates_the_dlt(n):
    rng = np.random.default_rng(n)
    center, extent = np.array([500.0, 0.0, -100.0]), np.array([200.0, 150.0, 100.0])
    pts = rig_3d(rng, n, center, extent)
    assert pts.shape == (n, 3)
    assert np.all(np.abs(pts - center) <= extent / 2)
    assert plane_deviation(pts) > 0.01 * extent.min()
    cam = fixed_camera([500.0, -900.0, 500.0], center, FIXED_INTRINSICS)
    P = paper.dlt_calibrate(pts, true_pixels(cam, pts))
    P_true = paper.projection_matrix(cam)
    # noise-free: the DLT returns P to rounding, relative to its largest entry
    np.testing.assert_allclose(P, P_true, rtol=0, atol=1e-11 * np.abs(P_true).max())


def test_chessboard_corner_layout():
    corners = chessboard(3, 4, 25.0)
    assert corners.shape == (12, 3)
    np.testing.assert_array_equal(corners[:, 2], 0.0)
    np.testing.assert_array_equal(corners[:4, 0], [0.0, 25.0, 50.0, 75.0])  # column fastest
    np.testing.assert_array_equal(corners[::4, 1], [0.0, 25.0, 50.0])


@pytest.mark.parametrize("n_views", [1, 8])
def test_chessboard_views_are_fully_visible_and_tilted(n_views):
    rng = np.random.default_rng(n_views)
    intr = FIXED_INTRINSICS
    cam = fixed_camera([0.0, -1000.0, 800.0], [0.0, 0.0, 0.0], intr, roll=0.1)
    corners = chessboard(6, 9, 25.0)
    views = chessboard_views(rng, cam, n_views, 6, 9, 25.0, intr=intr, margin=10.0)
    assert len(views) == n_views
    for board2base in views:
        pts = pt.transform(board2base, pt.vectors_to_points(corners))[:, :3]
        uv = true_pixels(cam, pts)
        assert np.all(in_view(cam, pts, intr, margin=10.0))
        assert np.all((uv >= 10.0) & (uv < np.array([intr.width, intr.height]) - 10.0))
        normal = board2base[:3, 2]
        tilt = np.arccos(abs(normal @ optical_axis(cam)))
        assert np.deg2rad(20.0) - 1e-12 <= tilt <= np.deg2rad(45.0) + 1e-12


def test_chessboard_views_take_the_image_size_of_a_default_camera():
    cam = fixed_camera([0.0, -1000.0, 800.0], [0.0, 0.0, 0.0], FIXED_INTRINSICS)
    a = chessboard_views(np.random.default_rng(5), cam, 2, 5, 7, 25.0)
    b = chessboard_views(np.random.default_rng(5), cam, 2, 5, 7, 25.0, intr=FIXED_INTRINSICS)
    np.testing.assert_array_equal(a, b)
    odd = paper.PaperCamera(cam.theta, cam.phi, cam.psi, cam.lens, 10.0, 100.0, -100.0, 1, 2)
    with pytest.raises(ValueError, match="^intr"):
        chessboard_views(np.random.default_rng(5), odd, 2, 5, 7, 25.0)


def test_chessboard_views_calibrate_the_camera_with_opencv():
    rng = np.random.default_rng(42)
    intr = FIXED_INTRINSICS
    cam = fixed_camera([100.0, -1000.0, 700.0], [0.0, 0.0, -50.0], intr, roll=-0.2)
    corners = chessboard(6, 8, 30.0)
    views = chessboard_views(rng, cam, 10, 6, 8, 30.0, intr=intr)
    obj = [corners] * len(views)
    img = [true_pixels(cam, pt.transform(T, pt.vectors_to_points(corners))[:, :3]) for T in views]
    rms, K, dist, _, _ = cv2.calibrateCamera(obj, img, (intr.width, intr.height), None, None)
    # noise-free float64 corners: a well-posed calibration returns the truth to rounding
    assert rms < 1e-9
    np.testing.assert_allclose(K, intr.K, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(dist, 0.0, atol=1e-9)


@pytest.mark.parametrize(
    ("call", "name"),
    [
        (lambda rng: seam_line([0, 0, 0], [0, 0], 5), "end"),
        (lambda rng: seam_line([0, 0, 0], [1, 0, 0], 1), "n"),
        (lambda rng: seam_line([0, 0, 0], [1, 0, 0], 2.5), "n"),
        (lambda rng: seam_arc([0, 0, 0], 10.0, 0.0, 1.0, 5, 0.0), "center"),
        (lambda rng: seam_arc([0, 0], -1.0, 0.0, 1.0, 5, 0.0), "radius"),
        (lambda rng: seam_arc([0, 0], 1.0, 0.0, 1.0, 5, np.nan), "height"),
        (lambda rng: seam_spline([[0, 0]], 5, 0.0), "control_xy"),
        (lambda rng: seam_spline([[0, 0], [0, 0], [1, 1]], 5, 0.0), "control_xy"),
        (lambda rng: random_planar_seam(rng, [0, 0], 0.0, 0.0, 5), "size"),
        (lambda rng: random_planar_seam(rng, [0, 0], 10.0, 0.0, 5, kind="zigzag"), "kind"),
        (lambda rng: random_planar_seam(42, [0, 0], 10.0, 0.0, 5), "rng"),
        (lambda rng: seam_spatial(3, rng), "n"),
        (lambda rng: seam_spatial(10, rng, kind="helix"), "kind"),
        (lambda rng: rig_3d(rng, 5, [0, 0, 0], 100.0), "n"),
        (lambda rng: rig_3d(rng, 10, [0, 0, 0], [100.0, 0.0, 100.0]), "extent"),
        (lambda rng: chessboard(1, 5, 10.0), "rows"),
        (lambda rng: chessboard(5, 5, 0.0), "square"),
        (
            lambda rng: chessboard_views(
                rng, fixed_camera([0, -900, 0], [0, 0, 0], FIXED_INTRINSICS), 2, 5, 6, 20.0,
                intr=FIXED_INTRINSICS, tilt=(0.5, 0.2)
            ),
            "tilt",
        ),
        (lambda rng: chessboard_views(rng, "cam", 2, 5, 6, 20.0, intr=FIXED_INTRINSICS), "cam"),
    ],
)  # fmt: skip
def test_bad_input_raises_value_error_naming_the_argument(call, name):
    with pytest.raises(ValueError, match=rf"^{name}\b"):
        call(np.random.default_rng(0))


def test_chessboard_views_impossible_fill_is_degenerate():
    cam = fixed_camera([0.0, -1000.0, 0.0], [0.0, 0.0, 0.0], FIXED_INTRINSICS)
    with pytest.raises(DegenerateGeometryError, match="corners"):
        chessboard_views(
            np.random.default_rng(0), cam, 1, 6, 9, 25.0, intr=FIXED_INTRINSICS,
            fill=(1.0, 1.0), margin=300.0, max_tries=20,
        )  # fmt: skip
