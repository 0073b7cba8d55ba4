"""One test per entry of docs/failure-modes.md: the degenerate input, how eyebench detects it,
and what the user sees (the exception class and the words of its message, or the flagged row).

The test of entry ``<id>`` is ``test_<id with - as _>``; :func:`test_every_entry_has_a_test`
keeps the document and this file in step.
"""

import re
import warnings
from pathlib import Path

import cv2
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from eyebench import DegenerateGeometryError, baselines, bounds, handeye, paper, scenes
from eyebench.study import dlt as dlt_study
from eyebench.study.aggregate import summarize_tidy
from eyebench.study.stats import summarize

DOC = Path(__file__).resolve().parents[1] / "docs" / "failure-modes.md"
INTR = scenes.FIXED_INTRINSICS
CAM1 = scenes.fixed_camera((0.0, -800.0, 600.0), (0.0, 0.0, 0.0), INTR)
CAM2 = scenes.fixed_camera((300.0, -800.0, 600.0), (0.0, 0.0, 0.0), INTR)
P1, P2 = paper.projection_matrix(CAM1), paper.projection_matrix(CAM2)
K1, CAM2BASE_CV1 = paper.opencv_from_paper(CAM1)
TRIANGULATORS = [
    paper.triangulate,
    baselines.triangulate_opencv,
    baselines.triangulate_midpoint,
    baselines.triangulate_optimal,
]


def rig(n: int, seed: int = 0) -> np.ndarray:
    """n points (non-coplanar for n >= 4) in a 200 mm box at the base origin, seen by both."""
    return scenes.rig_3d(np.random.default_rng(seed), max(n, 6), (0.0, 0.0, 0.0), 200.0)[:n]


def pixels(P: np.ndarray, X: np.ndarray) -> np.ndarray:
    x = np.column_stack([X, np.ones(len(X))]) @ P.T
    return x[:, :2] / x[:, 2:]


def horizontal_camera(z: float) -> paper.PaperCamera:
    """A paper camera at height z whose optical axis (+Y) is horizontal (R = I)."""
    return paper.PaperCamera(0.0, 0.0, 0.0, (0.0, -800.0, z), 16.0, 90.0, -95.0, 320.0, 240.0)


def down_camera(z: float) -> paper.PaperCamera:
    """A paper camera at height z looking straight down (phi = -pi/2)."""
    return paper.PaperCamera(0.0, -np.pi / 2, 0.0, (0.0, 0.0, z), 16.0, 90.0, -95.0, 320.0, 240.0)


def assert_masked(result, bad_rows):
    out, ok = result
    bad_rows = np.asarray(bad_rows, dtype=bool)
    np.testing.assert_array_equal(~ok, bad_rows)
    assert np.all(np.isnan(out[bad_rows])) and np.all(np.isfinite(out[~bad_rows]))


# ---- the paper, fixed camera (section 3) -------------------------------------------------------


@pytest.mark.parametrize("n", [0, 1, 5])
def test_dlt_too_few_points(n):
    X = rig(6)[:n]
    uv = pixels(P1, X)
    for fn in (paper.dlt_calibrate, baselines.dlt_normalized, baselines.dlt_gold_standard):
        with pytest.raises(DegenerateGeometryError, match="at least 6 points"):
            fn(X, uv)
    # a batch with too few points fails as a whole even under errors="mask"
    with pytest.raises(DegenerateGeometryError, match="at least 6 points"):
        paper.dlt_calibrate(X, uv, errors="mask")


@pytest.mark.parametrize("normal", [(0.0, 0.0, 1.0), (0.3, -0.5, 0.8)])
def test_dlt_coplanar(normal):
    rng = np.random.default_rng(1)
    normal = np.asarray(normal) / np.linalg.norm(normal)
    a = np.cross(normal, [1.0, 0.0, 0.0])
    a /= np.linalg.norm(a)
    b = np.cross(normal, a)
    X = rng.uniform(-100.0, 100.0, (30, 1)) * a + rng.uniform(-100.0, 100.0, (30, 1)) * b
    uv = pixels(P1, X)
    with pytest.raises(DegenerateGeometryError, match="coplanar"):
        paper.dlt_calibrate(X, uv)
    with pytest.raises(DegenerateGeometryError, match="coplanar"):
        baselines.dlt_normalized(X, uv)
    P, ok = paper.dlt_calibrate(
        np.stack([X, rig(30)]), np.stack([uv, pixels(P1, rig(30))]), errors="mask"
    )
    np.testing.assert_array_equal(ok, [False, True])
    assert np.all(np.isnan(P[0])) and np.all(np.isfinite(P[1]))


@pytest.mark.parametrize("depth", [0.0, 1e-6])
def test_dlt_a34_origin_on_principal_plane(depth):
    X = rig(20)
    uv = pixels(P1, X)
    _, T = dlt_study.world_frame(CAM1, depth, 1.0)  # world origin at this depth on the axis
    W = X @ T[:3, :3].T + T[:3, 3]
    with pytest.raises(DegenerateGeometryError, match="principal plane"):
        paper.dlt_calibrate(W, uv)
    _, ok = paper.dlt_calibrate(W, uv, errors="mask")
    assert not ok
    # the homogeneous DLT does not impose a34 = 1 (it scales P to unit norm when a34 = 0):
    # it calibrates exactly
    P = baselines.dlt_normalized(W, uv)
    assert baselines.reprojection_error(P, W, uv).max() < 1e-6
    if depth == 0.0:
        assert np.isclose(np.linalg.norm(P), 1.0) and abs(P[2, 3]) < 1e-12
        with pytest.raises(DegenerateGeometryError, match="P\\[2, 3\\] = 0"):
            bounds.crlb_dlt(P, W, 0.5)
    # with noisy pixels the a34 = 1 system is no longer singular: the fit exists, it is only
    # poor (the study's origin_depth_mm sweep measures how poor), and nothing is flagged
    rng = np.random.default_rng(8)
    P_noisy = paper.dlt_calibrate(W, uv + rng.normal(0.0, 0.5, uv.shape))
    assert np.all(np.isfinite(P_noisy))
    # one millimetre away the a34 = 1 solve exists and is exact on noise-free pixels
    _, T = dlt_study.world_frame(CAM1, 1.0, 1.0)
    W1 = X @ T[:3, :3].T + T[:3, 3]
    assert baselines.reprojection_error(paper.dlt_calibrate(W1, uv), W1, uv).max() < 1e-6


def test_locate_ray_parallel_to_plane():
    P = paper.projection_matrix(horizontal_camera(0.0))
    uv = np.array([[320.0, 240.0], [320.0, 300.0]])  # the first ray is horizontal
    with pytest.raises(DegenerateGeometryError, match="ray parallel to the known plane"):
        paper.locate_with_known(P, uv, "z", 100.0)
    assert_masked(paper.locate_with_known(P, uv, "z", -100.0, errors="mask"), [True, False])


def test_locate_plane_behind_camera():
    P = paper.projection_matrix(down_camera(600.0))
    uv = np.array([[320.0, 240.0], [300.0, 200.0]])
    with pytest.raises(DegenerateGeometryError, match="behind the camera"):
        paper.locate_with_known(P, uv, "z", 1000.0)  # above a camera that looks down
    assert_masked(
        paper.locate_with_known(P, uv, "z", np.array([1000.0, 0.0]), errors="mask"), [True, False]
    )


@pytest.mark.parametrize("fn", TRIANGULATORS, ids=lambda f: f.__module__ + "." + f.__name__)
def test_triangulate_zero_baseline(fn):
    X = rig(5)
    uv = pixels(P1, X)
    if fn is paper.triangulate:
        with pytest.raises(DegenerateGeometryError, match="parallel \\(or the baseline is zero\\)"):
            fn(P1, 2.0 * P1, uv, uv)
        assert_masked(fn(P1, 2.0 * P1, uv, uv, errors="mask"), np.ones(5, bool))
    else:  # a property of the cameras, raised even under errors="mask"
        with pytest.raises(DegenerateGeometryError, match="camera centres coincide"):
            fn(P1, 2.0 * P1, uv, uv, errors="mask")


@pytest.mark.parametrize("fn", TRIANGULATORS, ids=lambda f: f.__module__ + "." + f.__name__)
def test_triangulate_parallel_rays(fn):
    # camera 2 is camera 1 moved sideways: the same pixel gives parallel rays
    shifted = scenes.camera_from_pose(
        CAM1.cam2base @ np.array([[1, 0, 0, 200.0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]), INTR
    )
    Pb = paper.projection_matrix(shifted)
    X = rig(4)
    uv1 = pixels(P1, X)
    uv2 = pixels(Pb, X)
    uv2[0] = uv1[0]
    with pytest.raises(DegenerateGeometryError, match="parallel"):
        fn(P1, Pb, uv1, uv2)
    assert_masked(fn(P1, Pb, uv1, uv2, errors="mask"), np.array([True, False, False, False]))


def _behind_both():
    """Pixels of a point behind both cameras, and of one in front."""
    X = np.array([[0.0, -3000.0, 2000.0], [0.0, 0.0, 0.0]])  # behind: beyond the lenses
    return pixels(P1, X), pixels(P2, X)


@pytest.mark.parametrize("fn", TRIANGULATORS[1:], ids=lambda f: f.__name__)
def test_triangulate_behind_camera(fn):
    uv1, uv2 = _behind_both()
    with pytest.raises(DegenerateGeometryError, match="behind a camera"):
        fn(P1, P2, uv1, uv2)
    assert_masked(fn(P1, P2, uv1, uv2, errors="mask"), np.array([True, False]))


def test_triangulate_behind_camera_paper():
    uv1, uv2 = _behind_both()
    with pytest.raises(DegenerateGeometryError, match="behind"):
        paper.triangulate(P1, P2, uv1, uv2)


# ---- the paper, eye in hand (section 2) -------------------------------------------------------


def test_backproject_ray_parallel_to_plane():
    cam = horizontal_camera(500.0)
    uv = np.array([[320.0, 240.0], [320.0, 300.0]])  # v = v0: the ray is horizontal
    with pytest.raises(DegenerateGeometryError, match="ray parallel to the known plane"):
        paper.backproject(cam, uv, "z", 0.0, "corrected")
    assert_masked(paper.backproject(cam, uv, "z", 0.0, "corrected", errors="mask"), [True, False])


def test_backproject_plane_behind_camera():
    cam = down_camera(500.0)
    uv = np.array([[320.0, 240.0], [300.0, 250.0]])
    with pytest.raises(DegenerateGeometryError, match="behind the camera"):
        paper.backproject(cam, uv, "z", 800.0, "corrected")
    out = paper.backproject(cam, uv, "z", np.array([800.0, 0.0]), "corrected", errors="mask")
    assert_masked(out, [True, False])


def test_backproject_printed_divides_by_zero():
    # the printed line lambda (x0, y0, z0) runs through the base origin; an image point with
    # z0 = 0 never reaches z = value != 0
    cam = horizontal_camera(0.0)
    uv = np.array([[320.0, 240.0], [320.0, 200.0]])
    with pytest.raises(DegenerateGeometryError, match="printed formula divides by zero"):
        paper.backproject(cam, uv, "z", 50.0, "printed")
    assert_masked(paper.backproject(cam, uv, "z", 50.0, "printed", errors="mask"), [True, False])


def test_project_point_behind_camera():
    X = np.array([[0.0, 0.0, 0.0], [0.0, -2000.0, 1500.0], [0.0, -800.0, 600.0]])
    with pytest.raises(DegenerateGeometryError, match="behind the camera"):
        paper.project(CAM1, X)
    assert_masked(paper.project(CAM1, X, errors="mask"), [False, True, True])  # last: the lens


def test_paper_angles_gimbal_lock():
    T = scenes.look_at((100.0, 50.0, 700.0), (100.0, 50.0, 0.0), roll=0.4)  # straight down
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # scipy's "Gimbal lock detected"
        theta, phi, psi = paper.paper_angles_from_matrix(T[:3, :3])
        cam = scenes.camera_from_pose(T, INTR)
    assert np.isclose(phi, -np.pi / 2) and psi == 0.0  # theta carries theta - psi
    np.testing.assert_allclose(paper.rotation(theta, phi, psi), T[:3, :3], atol=1e-12)
    np.testing.assert_allclose(cam.cam2base, T, atol=1e-12)


def test_overflow_is_a_failure():
    # results beyond float64's range (1.8e308) whatever the order of evaluation: on a camera
    # with R = I the point is (1.5e308, 1, 0) mm in camera coordinates, exactly, so its pixel
    # is u0 + 1440 * 1.5e308 px; the second point's norm is 2.6e308 mm
    X = np.array([[0.0, 0.0, 0.0], [1.5e308, -799.0, 0.0]])
    with pytest.raises(DegenerateGeometryError, match="not finite"):
        paper.project(horizontal_camera(0.0), X)
    assert_masked(paper.project(horizontal_camera(0.0), X, errors="mask"), [False, True])
    X = np.array([[0.0, 0.0, 0.0], [1.5e308, 1.5e308, -1.5e308]])
    with pytest.raises(DegenerateGeometryError, match="too large"):
        bounds.jacobian_point(P1, X)


# ---- baselines -----------------------------------------------------------------------------------


def test_baseline_dlt_degenerate_points():
    X = np.tile([[10.0, 20.0, 30.0]], (8, 1))
    with pytest.raises(DegenerateGeometryError, match="all points coincide"):
        baselines.dlt_normalized(X, pixels(P1, rig(8)))
    line = np.linspace(0.0, 1.0, 8)[:, None] * [100.0, 50.0, 20.0]
    with pytest.raises(DegenerateGeometryError, match="coplanar or collinear"):
        baselines.dlt_normalized(line, pixels(P1, line))
    with pytest.raises(DegenerateGeometryError, match="all points coincide"):
        baselines.dlt_normalized(rig(8), np.tile([[5.0, 5.0]], (8, 1)))


def test_gold_standard_no_convergence():
    rng = np.random.default_rng(2)
    X = rig(20)
    uv = pixels(P1, X) + rng.normal(0.0, 1.0, (20, 2))
    with pytest.raises(
        RuntimeError, match="dlt_gold_standard: Levenberg-Marquardt did not converge"
    ):
        baselines.dlt_gold_standard(X, uv, max_nfev=1)
    assert baselines.dlt_gold_standard(X, uv).shape == (3, 4)


def test_opencv_nonplanar_rig_without_guess():
    X = rig(30)
    uv = scenes.true_pixels(CAM1, X)
    with pytest.raises(cv2.error, match="non-planar calibration rigs the initial intrinsic matrix"):
        cv2.calibrateCamera(
            [X.astype(np.float32)], [uv.astype(np.float32)], (1280, 1024), None, None
        )
    # eyebench starts OpenCV from the normalised DLT of the rig instead
    res = baselines.calibrate_opencv(X, uv, (1280, 1024), "none")
    np.testing.assert_allclose(res.K, K1, rtol=1e-6, atol=1e-3)


def _board_views(sigma: float):
    rng = np.random.default_rng(3)
    board = scenes.chessboard(6, 8, 25.0)
    views = scenes.chessboard_views(rng, CAM1, 4, 6, 8, 25.0)
    uv = [scenes.true_pixels(CAM1, board @ T[:3, :3].T + T[:3, 3]) for T in views]
    return [board] * 4, [scenes.add_pixel_noise(u, sigma, rng) for u in uv]


def test_opencv_calibration_no_convergence():
    objs, imgs = _board_views(0.5)
    with pytest.raises(RuntimeError, match="did not converge within 1 iterations"):
        baselines.calibrate_opencv(objs, imgs, (1280, 1024), "k1k2", max_iter=1)
    res, ok = baselines.calibrate_opencv(
        objs, imgs, (1280, 1024), "k1k2", max_iter=1, errors="mask"
    )
    assert not ok and not res.converged and np.all(np.isnan(res.K))
    assert baselines.calibrate_opencv(objs, imgs, (1280, 1024), "k1k2").converged


def test_opencv_calibration_too_few_points():
    objs, imgs = _board_views(0.0)
    with pytest.raises(DegenerateGeometryError, match="view 1: needs at least 4 points, got 3"):
        baselines.calibrate_opencv([objs[0], objs[1][:3]], [imgs[0], imgs[1][:3]], (1280, 1024))
    X = rig(5)
    with pytest.raises(DegenerateGeometryError, match="needs at least 6 points, got 5"):
        baselines.calibrate_opencv(X, scenes.true_pixels(CAM1, X), (1280, 1024))


def _stereo_for_correct_matches():
    """A rig and three correspondences; the middle one is the one cv2.correctMatches fails on."""
    K = np.array([[1000.0, 0.0, 640.0], [0.0, 1000.0, 512.0], [0.0, 0.0, 1.0]])
    Pa = K @ np.hstack([np.eye(3), np.zeros((3, 1))])
    Pb = K @ np.hstack([cv2.Rodrigues(np.array([0.0, 0.3, 0.0]))[0], [[-300.0], [0.0], [0.0]]])
    X = np.array([[50.0, -20.0, 900.0], [-80.0, 40.0, 1100.0]])
    uv1, uv2 = pixels(Pa, X), pixels(Pb, X)
    uv1 = np.vstack([uv1[:1], [[1.0, 1.0]], uv1[1:]])
    uv2 = np.vstack([uv2[:1], [[1.0, 1.0]], uv2[1:]])
    return Pa, Pb, X, uv1, uv2


def _failing_correct_matches(monkeypatch, how: str) -> None:
    """Make cv2.correctMatches (as eyebench calls it) fail on the correspondence (1, 1) px.

    ``how="nan"``: it returns NaN for that row; ``how="raise"``: it raises cv2.error for any
    batch holding that row, as OpenCV's polynomial solver does; ``how="behind"``: it returns the
    finite pixels of a point behind both cameras. Which of these OpenCV does for a given extreme
    input depends on the CPU's floating-point path, so the handling of each is tested on
    injected failures, the same on every machine.
    """
    real = cv2.correctMatches
    Pa, Pb, *_ = _stereo_for_correct_matches()
    behind = np.array([[0.0, 0.0, -1000.0]])  # z < 0: behind camera a, and behind b

    def fake(F, a, b):
        bad = np.all(a[0] == 1.0, axis=1)
        if how == "raise" and bad.any():
            raise cv2.error("injected: solvePoly did not converge")
        n1, n2 = real(F, a, b)
        n1[0, bad] = np.nan if how == "nan" else pixels(Pa, behind)
        n2[0, bad] = np.nan if how == "nan" else pixels(Pb, behind)
        return n1, n2

    monkeypatch.setattr(cv2, "correctMatches", fake)


@pytest.mark.parametrize("how", ["nan", "raise"], ids=["returns-NaN", "raises-cv2.error"])
def test_correct_matches_nan(how, monkeypatch):
    Pa, Pb, X, uv1, uv2 = _stereo_for_correct_matches()
    _failing_correct_matches(monkeypatch, how)
    with pytest.raises(DegenerateGeometryError, match="cv2.correctMatches returned NaN"):
        baselines.triangulate_optimal(Pa, Pb, uv1, uv2)
    out, ok = baselines.triangulate_optimal(Pa, Pb, uv1, uv2, errors="mask")
    np.testing.assert_array_equal(ok, [True, False, True])
    assert np.all(np.isnan(out[1]))
    np.testing.assert_allclose(out[ok], X, atol=1e-6)  # the others corrected as without it


def test_correct_matches_finite_point_behind_the_camera(monkeypatch):
    """What OpenCV does on some CPUs for a pixel at 1e50 px: a finite corrected pair whose point
    lies behind the cameras. It is caught by the behind-the-camera check."""
    Pa, Pb, X, uv1, uv2 = _stereo_for_correct_matches()
    _failing_correct_matches(monkeypatch, "behind")
    with pytest.raises(DegenerateGeometryError, match="behind a camera"):
        baselines.triangulate_optimal(Pa, Pb, uv1, uv2)
    out, ok = baselines.triangulate_optimal(Pa, Pb, uv1, uv2, errors="mask")
    np.testing.assert_array_equal(ok, [True, False, True])
    np.testing.assert_allclose(out[ok], X, atol=1e-6)


@pytest.mark.parametrize("far", [1e50, 1e200, 1e300])
def test_correct_matches_extreme_pixel_is_refused(far):
    """A pixel at ``far`` px: OpenCV returns NaN, raises, or (seen on AMD EPYC for 1e50) returns
    a finite point behind the camera; whichever, eyebench refuses it and keeps the other rows."""
    Pa, Pb, X, uv1, uv2 = _stereo_for_correct_matches()
    uv2[1] = [far, -far]
    with pytest.raises(DegenerateGeometryError, match="triangulate_optimal"):
        baselines.triangulate_optimal(Pa, Pb, uv1, uv2)
    out, ok = baselines.triangulate_optimal(Pa, Pb, uv1, uv2, errors="mask")
    assert ok[0] and ok[2]
    np.testing.assert_allclose(out[[0, 2]], X, atol=1e-6)


def test_backproject_opencv_centre_on_plane():
    uv = pixels(P1, rig(3))
    with pytest.raises(DegenerateGeometryError, match="camera centre lies on the known plane"):
        baselines.backproject_opencv(K1, None, CAM2BASE_CV1, uv, "z", 600.0)  # the lens height


def test_backproject_opencv_undistortion_diverges():
    uv = np.array([[0.0, 0.0], [640.0, 512.0]])  # a corner and the principal point
    with pytest.raises(DegenerateGeometryError, match="cv2.undistortPoints did not converge"):
        baselines.backproject_opencv(K1, [-2.0, 0.0, 0.0, 0.0], CAM2BASE_CV1, uv, "z", 0.0)
    out = baselines.backproject_opencv(
        K1, [-2.0, 0.0, 0.0, 0.0], CAM2BASE_CV1, uv, "z", 0.0, errors="mask"
    )
    assert_masked(out, [True, False])


def test_backproject_opencv_ray_parallel_or_behind():
    K, T = paper.opencv_from_paper(horizontal_camera(0.0))
    uv = np.array([[320.0, 240.0], [320.0, 300.0]])
    with pytest.raises(DegenerateGeometryError, match="parallel"):
        baselines.backproject_opencv(K, None, T, uv, "z", 100.0)
    with pytest.raises(DegenerateGeometryError, match="behind"):
        baselines.backproject_opencv(K, None, T, uv[1:], "z", 100.0)  # a ray looking down
    assert_masked(
        baselines.backproject_opencv(K, None, T, uv, "z", -100.0, errors="mask"), [True, False]
    )


# ---- bounds --------------------------------------------------------------------------------------


def test_crlb_singular_information():
    X = rig(3)
    with pytest.raises(DegenerateGeometryError, match="Fisher information is singular"):
        bounds.crlb_triangulation(P1, 3.0 * P1, X, 0.5)
    cov, ok = bounds.crlb_triangulation(P1, 3.0 * P1, X, 0.5, errors="mask")
    assert not ok.any() and np.all(np.isnan(cov))
    edge_on = paper.projection_matrix(horizontal_camera(0.0))
    with pytest.raises(DegenerateGeometryError, match="singular"):
        bounds.crlb_backprojection(edge_on, np.array([[0.0, 0.0, 0.0]]), "z", 0.5)
    # far from the origin the DLT information is badly scaled but not singular (equilibrated)
    far = rig(12) + [2000.0, 3000.0, 0.0]
    cam = scenes.fixed_camera((2000.0, 2200.0, 600.0), (2000.0, 3000.0, 0.0), INTR)
    C = bounds.crlb_dlt(paper.projection_matrix(cam), far, 0.5)
    assert np.all(np.isfinite(C)) and np.all(np.diag(C) > 0)


def test_crlb_dlt_too_few_points():
    with pytest.raises(DegenerateGeometryError, match="at least 6 calibration points, got 5"):
        bounds.crlb_dlt(P1, rig(5), 0.5)


def test_leecivera_cheirality():
    X = rig(3, seed=3)
    uv1, uv2 = pixels(P1, X), pixels(P2, X)
    # row 1: the pixels of a point behind both cameras (mirrored through the centres' midpoint)
    C1, C2 = (np.linalg.solve(P[:, :3], -P[:, 3]) for P in (P1, P2))
    behind = np.append(C1 + C2 - X[1], 1.0)
    uv1[1] = (P1 @ behind)[:2] / (P1 @ behind)[2]
    uv2[1] = (P2 @ behind)[:2] / (P2 @ behind)[2]
    for method in (baselines.triangulate_mid2, baselines.triangulate_wmid2):
        with pytest.raises(DegenerateGeometryError, match="Lee & Civera's cheirality test"):
            method(P1, P2, uv1, uv2)
        assert_masked(method(P1, P2, uv1, uv2, errors="mask"), [False, True, False])


def test_lindstrom_no_real_root():
    X = rig(3, seed=4)
    uv1, uv2 = pixels(P1, X), pixels(P2, X)
    uv1[2] = [1e200, -1e200]
    with pytest.raises(DegenerateGeometryError, match="no real solution"):
        baselines.triangulate_lindstrom(P1, P2, uv1, uv2)
    out = baselines.triangulate_lindstrom(P1, P2, uv1, uv2, errors="mask")
    assert_masked(out, [False, False, True])


# ---- hand-eye ----------------------------------------------------------------------------------


def _hand_eye_motions(spread_rad: float, n: int = 6):
    """Flange poses of the PUMA turning every joint by up to ``spread_rad``, exact board views."""
    rng = np.random.default_rng(4)
    q = scenes.PUMA560_Q_DOWN + rng.uniform(-spread_rad, spread_rad, (n, 6))
    G = scenes.PUMA560.fk(q)
    board2base = handeye.board_pose([450.0, -150.0, -200.0])
    cam2base_cv = handeye.cv_from_paper_pose(G @ scenes.CAM2FLANGE_DEFAULT)
    return G, np.linalg.inv(cam2base_cv) @ board2base


def _hand_eye_views(G: np.ndarray):
    """Exact board views (OpenCV camera frame) seen from flange poses G."""
    board2base = handeye.board_pose([450.0, -150.0, -200.0])
    cam2base_cv = handeye.cv_from_paper_pose(G @ scenes.CAM2FLANGE_DEFAULT)
    return G, np.linalg.inv(cam2base_cv) @ board2base


def test_handeye_tsai_identity():
    G, B = _hand_eye_motions(np.deg2rad(0.05))
    R, t = cv2.calibrateHandEye(
        list(G[:, :3, :3]),
        list(G[:, :3, 3:]),
        list(B[:, :3, :3]),
        list(B[:, :3, 3:]),
        method=cv2.CALIB_HAND_EYE_TSAI,
    )
    assert np.array_equal(R, np.eye(3)) and not np.any(t)  # OpenCV: no error, no warning
    with pytest.raises(RuntimeError, match="TSAI: OpenCV returned R = I, t = 0"):
        handeye.calibrate_hand_eye(G, B, "TSAI")
    est = handeye.calibrate_hand_eye(G, B, "PARK")  # the same motions suffice for PARK
    rot, trans = handeye.pose_error(est.cam2flange, scenes.CAM2FLANGE_DEFAULT)
    assert rot < 1e-6 and trans < 1e-3


def test_handeye_degenerate_motions():
    G, B = _hand_eye_motions(0.3)
    with pytest.raises(DegenerateGeometryError, match="at least 3 poses"):
        handeye.calibrate_hand_eye(G[:2], B[:2], "PARK")
    q = np.tile(scenes.PUMA560_Q_DOWN, (4, 1))
    q[:, 5] += np.linspace(0.0, 1.0, 4)  # only the last joint turns: parallel axes
    with pytest.raises(DegenerateGeometryError, match="parallel axes"):
        handeye.check_motion_set(scenes.PUMA560.fk(q))
    T = np.tile(G[0], (4, 1, 1))
    T[:, :3, 3] += np.arange(4)[:, None] * [10.0, 0.0, 5.0]
    with pytest.raises(DegenerateGeometryError, match="motions with a rotation"):
        handeye.check_motion_set(T)


def test_handeye_parallel_within_noise():
    rng = np.random.default_rng(6)
    q = np.tile(scenes.PUMA560_Q_DOWN, (10, 1))
    q[:, 5] += rng.uniform(-0.5, 0.5, 10)  # only the last joint turns
    G_true = scenes.PUMA560.fk(q)
    _, B = _hand_eye_views(G_true)
    B[:, :3, 3] += rng.normal(0.0, 0.1, (10, 3))
    B[:, :3, :3] = (
        Rotation.from_rotvec(rng.normal(0.0, np.deg2rad(0.1), (10, 3))).as_matrix() @ B[:, :3, :3]
    )
    G = scenes.PUMA560.fk(scenes.joint_noise(q, np.deg2rad(0.03), rng))
    handeye.check_motion_set(G)  # the fixed tolerance alone passes
    with pytest.raises(DegenerateGeometryError, match="parallel within the measurement noise"):
        handeye.calibrate_hand_eye(G, B, "PARK")


def test_handeye_result_contradicts_data():
    G = scenes.PUMA560.fk(np.array([[0.0] * 6, [0.0] * 6, [1.0] * 6, [1, 0, 0, 0, 0, 0]]))
    _, B = _hand_eye_views(G)
    with pytest.raises(RuntimeError, match="TSAI: the result contradicts the data.*#24871"):
        handeye.calibrate_hand_eye(G, B, "TSAI")
    est = handeye.calibrate_hand_eye(G, B, "PARK")
    rot, trans = handeye.pose_error(est.cam2flange, scenes.CAM2FLANGE_DEFAULT)
    assert rot < 1e-8 and trans < 1e-6


def test_handeye_calibration_flagged():
    assert handeye.rms_flagged(5.0 * np.sqrt(2.0) * 0.2, 0.2)
    assert not handeye.rms_flagged(np.sqrt(2.0) * 0.2, 0.2)
    assert handeye.rms_flagged(np.nan, 0.2)


# ---- scenes --------------------------------------------------------------------------------------


def test_scenes_look_at_coincident():
    with pytest.raises(DegenerateGeometryError, match="coincide"):
        scenes.look_at((1.0, 2.0, 3.0), (1.0, 2.0, 3.0))


def test_scenes_ik_unreachable():
    far = scenes.look_at((5000.0, 0.0, 500.0), (5000.0, 0.0, 0.0))
    with pytest.raises(RuntimeError, match="ik: no convergence"):
        scenes.place_hand_camera(scenes.PUMA560, far, restarts=1, max_nfev=30)


def test_scenes_no_view_found():
    rng = np.random.default_rng(5)
    with pytest.raises(DegenerateGeometryError, match="no view with all"):
        scenes.chessboard_views(
            rng, CAM1, 1, 6, 8, 25.0, fill=(1.0, 1.0), margin=300.0, max_tries=5
        )
    with pytest.raises(DegenerateGeometryError, match="no reachable, fully visible scene"):
        scenes.eye_in_hand_scene(rng, reach=(2000.0, 2100.0), max_tries=3)


# ---- the study -----------------------------------------------------------------------------------

DLT_SECTION = {
    "trials": 6,
    "chunks": 1,
    "n_test": 10,
    "nominal": {"n_points": 20, "sigma_px": 0.5, "origin_depth_mm": 1000.0, "unit_scale": 1.0},
    "sweeps": {"origin_depth_mm": [0.0, 1000.0], "n_points": [5.0, 20.0]},
}


@pytest.mark.parametrize(
    ("sweep", "x", "sigma", "failing"),
    [
        ("origin_depth_mm", 0.0, 0.0, {"paper"}),  # noisy pixels: see the a34 entry
        ("n_points", 5.0, 0.5, {"paper", "normalized", "gold", "opencv", "crlb"}),
    ],
)
def test_study_failure_is_a_counted_row(sweep, x, sigma, failing):
    section = {**DLT_SECTION, "nominal": {**DLT_SECTION["nominal"], "sigma_px": sigma}}
    df = dlt_study.run_chunk(section, sweep, x, 0, 6, np.random.default_rng(6))
    # every (method, metric) has a row for every trial: nothing dropped
    counts = df.groupby(["method", "metric"]).size()
    # two metrics per method and the bound, and the scene's covered_radius
    assert set(counts) == {6} and len(counts) == 2 * (len(dlt_study.METHODS) + 1) + 1
    bad = df[df["method"].isin(failing)]
    assert bad["failed"].all() and bad["value"].isna().all() and (bad["reason"] != "").all()
    good = df[~df["method"].isin(failing)]
    assert not good["failed"].any() and np.isfinite(good["value"]).all()
    summary = summarize_tidy(df, n_boot=20, level=0.9, base_seed=1)
    for _, row in summary.iterrows():
        assert row["n"] == 6
        if row["method"] in failing:
            assert row["failure_rate"] == 1.0 and np.isnan(row["rmse"]) and row["top_reason"]
        else:
            assert row["failure_rate"] == 0.0 and np.isfinite(row["rmse"])


def test_study_statistics_skip_failed_trials():
    rng = np.random.default_rng(7)
    values = np.array([1.0, np.nan, 3.0, np.nan])
    s = summarize(values, np.isnan(values), rng, 50, 0.9)
    assert s["n"] == 4 and s["n_failed"] == 2 and s["failure_rate"] == 0.5
    assert s["rmse"] == pytest.approx(np.sqrt(5.0))  # over the two successful trials only


# ---- the document --------------------------------------------------------------------------------


def test_every_entry_has_a_test():
    ids = re.findall(r"^### `([a-z0-9-]+)`", DOC.read_text(encoding="utf-8"), flags=re.M)
    assert len(ids) >= 25
    names = {n for n in globals() if n.startswith("test_")}
    missing = [i for i in ids if "test_" + i.replace("-", "_") not in names]
    assert not missing, f"entries of docs/failure-modes.md without a test: {missing}"
