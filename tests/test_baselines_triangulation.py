"""Two-view triangulation baselines: zero-noise recovery and the detected failure modes."""

import cv2
import numpy as np
import pytest
from pytransform3d.transformations import invert_transform, transform_from

import eyebench
import eyebench.baselines as bl
import eyebench.baselines.triangulation as tri
from eyebench.paper import triangulate as paper_triangulate

K = np.array([[1000.0, 0.0, 640.0], [0.0, 1000.0, 512.0], [0.0, 0.0, 1.0]])
METHODS = [bl.triangulate_opencv, bl.triangulate_midpoint, bl.triangulate_optimal]


def cv_cam2base(eye, target):
    """Pose of an OpenCV camera (z forward, y down) at eye looking at target, base z up."""
    z = np.subtract(target, eye, dtype=float)
    z /= np.linalg.norm(z)
    x = np.cross(z, [0.0, 0.0, 1.0])
    x /= np.linalg.norm(x)
    return transform_from(np.column_stack([x, np.cross(z, x), z]), np.asarray(eye, float))


def P_at(eye, target=(0.0, 0.0, 0.0), scale=1.0):
    return scale * K @ invert_transform(cv_cam2base(eye, target))[:3]


def pixels(P, X):
    base2cam = np.linalg.inv(K) @ P / np.linalg.norm((np.linalg.inv(K) @ P)[2, :3])
    base2cam *= np.sign(np.linalg.det(base2cam[:, :3]))
    rvec = cv2.Rodrigues(base2cam[:, :3])[0]
    return cv2.projectPoints(X, rvec, base2cam[:, 3], K, None)[0][:, 0, :]


@pytest.fixture
def stereo():
    return P_at((-300.0, -900.0, 600.0)), P_at((300.0, -900.0, 600.0), scale=-3.0)


@pytest.mark.parametrize("n", [1, 10, 500])
@pytest.mark.parametrize("method", METHODS)
def test_triangulation_recovers_truth_at_zero_noise(stereo, method, n):
    P1, P2 = stereo
    X = np.random.default_rng(n).uniform(-200.0, 200.0, (n, 3))
    est = method(P1, P2, pixels(P1, X), pixels(P2, X))
    np.testing.assert_allclose(est, X, rtol=0, atol=1e-9 * 1000.0)  # 1e-9 of the 1 m range


@pytest.mark.parametrize("method", METHODS)
def test_baselines_agree_with_the_papers_triangulation_at_zero_noise(stereo, method):
    P1, P2 = stereo
    X = np.random.default_rng(1).uniform(-200.0, 200.0, (30, 3))
    uv1, uv2 = pixels(P1, X), pixels(P2, X)
    np.testing.assert_allclose(
        method(P1, P2, uv1, uv2), paper_triangulate(P1, P2, uv1, uv2), rtol=0, atol=1e-6
    )


@pytest.mark.parametrize("method", METHODS)
def test_noisy_triangulation_is_close_and_optimal_is_consistent(stereo, method):
    P1, P2 = stereo
    rng = np.random.default_rng(2)
    X = rng.uniform(-200.0, 200.0, (200, 3))
    uv1 = pixels(P1, X) + rng.normal(0.0, 0.3, (200, 2))
    uv2 = pixels(P2, X) + rng.normal(0.0, 0.3, (200, 2))
    est = method(P1, P2, uv1, uv2)
    # 0.3 px at f = 1000 px and ~1.2 m depth with a 0.5 rad parallax: about 1 mm
    assert np.sqrt(np.mean(np.sum((est - X) ** 2, axis=1))) < 2.0


def test_fundamental_matrix_and_optimality_of_the_optimal_method(stereo):
    P1, P2 = stereo
    rng = np.random.default_rng(3)
    X = rng.uniform(-200.0, 200.0, (50, 3))
    F = bl.fundamental_from_projections(P1, P2)
    uv1, uv2 = pixels(P1, X), pixels(P2, X)
    h1, h2 = np.column_stack([uv1, np.ones(50)]), np.column_stack([uv2, np.ones(50)])
    assert np.abs(np.einsum("ni,ij,nj->n", h2, F, h1)).max() < 1e-12 * np.abs(h1).max() ** 2
    # Hartley-Sturm minimises the summed squared reprojection error of the two views
    uv1 = uv1 + rng.normal(0.0, 1.0, (50, 2))
    uv2 = uv2 + rng.normal(0.0, 1.0, (50, 2))

    def geometric_error(est):
        e1 = bl.reprojection_error(P1, est, uv1)
        e2 = bl.reprojection_error(P2, est, uv2)
        return e1**2 + e2**2

    best = geometric_error(bl.triangulate_optimal(P1, P2, uv1, uv2))
    for method in (bl.triangulate_opencv, bl.triangulate_midpoint):
        assert np.all(best <= geometric_error(method(P1, P2, uv1, uv2)) * (1 + 1e-9) + 1e-12)


@pytest.mark.parametrize("method", METHODS)
def test_zero_baseline_raises(method):
    P1 = P_at((0.0, -900.0, 600.0))
    P2 = P_at((0.0, -900.0, 600.0), target=(100.0, 0.0, 0.0))  # rotated about the same centre
    X = np.random.default_rng(4).uniform(-200.0, 200.0, (5, 3))
    with pytest.raises(eyebench.DegenerateGeometryError, match="baseline"):
        method(P1, P2, pixels(P1, X), pixels(P2, X))


@pytest.mark.parametrize("method", METHODS)
def test_parallel_rays_are_detected(stereo, method):
    P1, P2 = stereo
    X = np.random.default_rng(5).uniform(-200.0, 200.0, (6, 3))
    uv1, uv2 = pixels(P1, X), pixels(P2, X)
    # rows 2 and 4: the images of a point at infinity, whose rays are parallel
    direction = np.array([[0.3, 1.0, -0.2, 0.0], [-0.1, 1.0, 0.1, 0.0]])
    for row, d in zip((2, 4), direction, strict=True):
        for P, uv in ((P1, uv1), (P2, uv2)):
            x = P @ d
            uv[row] = x[:2] / x[2]
    with pytest.raises(eyebench.DegenerateGeometryError, match="parallel"):
        method(P1, P2, uv1, uv2)
    est, ok = method(P1, P2, uv1, uv2, errors="mask")
    np.testing.assert_array_equal(ok, [True, True, False, True, False, True])
    assert np.isnan(est[~ok]).all()
    np.testing.assert_allclose(est[ok], X[ok], atol=1e-6)


@pytest.mark.parametrize("method", METHODS)
def test_points_behind_the_cameras_are_detected(stereo, method):
    P1, P2 = stereo
    X = np.random.default_rng(6).uniform(-200.0, 200.0, (4, 3))
    behind = np.array([[0.0, -3000.0, 2000.0]])  # behind both cameras, but images in both
    uv1, uv2 = pixels(P1, np.vstack([X, behind])), pixels(P2, np.vstack([X, behind]))
    for P, uv in ((P1, uv1), (P2, uv2)):
        x = P @ np.append(behind, 1.0)
        uv[-1] = x[:2] / x[2]
    est, ok = method(P1, P2, uv1, uv2, errors="mask")
    np.testing.assert_array_equal(ok, [True] * 4 + [False])
    with pytest.raises(eyebench.DegenerateGeometryError, match="behind a camera"):
        method(P1, P2, uv1, uv2)


def test_correct_matches_nan_is_flagged(stereo, monkeypatch):
    P1, P2 = stereo
    X = np.random.default_rng(7).uniform(-200.0, 200.0, (5, 3))
    uv1, uv2 = pixels(P1, X), pixels(P2, X)
    real = cv2.correctMatches

    def nan_at_row_1(F, a, b):
        n1, n2 = real(F, a, b)
        if n1.shape[1] > 1:
            n1[0, 1] = np.nan
        return n1, n2

    monkeypatch.setattr(tri.cv2, "correctMatches", nan_at_row_1)
    with pytest.raises(eyebench.DegenerateGeometryError, match="correctMatches returned NaN"):
        bl.triangulate_optimal(P1, P2, uv1, uv2)
    est, ok = bl.triangulate_optimal(P1, P2, uv1, uv2, errors="mask")
    np.testing.assert_array_equal(ok, [True, False, True, True, True])
    np.testing.assert_allclose(est[ok], X[ok], atol=1e-6)


def test_correct_matches_errors_are_isolated_to_their_points(stereo, monkeypatch):
    """A cv2.error for a batch is bisected down to the points that cause it.

    The error is injected (any batch holding row 3 or row 5 raises), since whether OpenCV's
    polynomial solver raises for a given extreme pixel depends on the CPU's floating-point path.
    """
    P1, P2 = stereo
    X = np.random.default_rng(8).uniform(-200.0, 200.0, (7, 3))
    uv1, uv2 = pixels(P1, X), pixels(P2, X)
    real = cv2.correctMatches
    poisoned = uv1[[3, 5]]
    calls = []

    def raising(F, a, b):
        calls.append(a.shape[1])
        if (a[0][:, None, :] == poisoned[None]).all(axis=2).any():
            raise cv2.error("injected: solvePoly")
        return real(F, a, b)

    monkeypatch.setattr(tri.cv2, "correctMatches", raising)
    est, ok = bl.triangulate_optimal(P1, P2, uv1, uv2, errors="mask")
    np.testing.assert_array_equal(ok, [True, True, True, False, True, False, True])
    assert np.isnan(est[~ok]).all()
    np.testing.assert_allclose(est[ok], X[ok], atol=1e-6)
    assert calls[0] == 7 and calls.count(1) >= 2  # the whole batch first, then bisection
    with pytest.raises(eyebench.DegenerateGeometryError, match="2 of 7 points, first at index 3"):
        bl.triangulate_optimal(P1, P2, uv1, uv2)


def test_correct_matches_extreme_pixel_is_refused(stereo):
    """A coordinate of 1e300 px (OpenCV raises, returns NaN or garbage, by CPU): refused."""
    P1, P2 = stereo
    X = np.random.default_rng(8).uniform(-200.0, 200.0, (7, 3))
    uv1, uv2 = pixels(P1, X), pixels(P2, X)
    uv1[3] = [1e300, 0.0]
    with pytest.raises(eyebench.DegenerateGeometryError):
        bl.triangulate_optimal(P1, P2, uv1, uv2)
    est, ok = bl.triangulate_optimal(P1, P2, uv1, uv2, errors="mask")
    good = np.arange(7) != 3
    assert ok[good].all()
    np.testing.assert_allclose(est[good], X[good], atol=1e-6)


def test_input_is_validated(stereo):
    P1, P2 = stereo
    with pytest.raises(ValueError, match="row counts differ"):
        bl.triangulate_opencv(P1, P2, np.zeros((3, 2)), np.zeros((4, 2)))
    with pytest.raises(ValueError, match=r"P2: expected shape \(3, 4\)"):
        bl.triangulate_midpoint(P1, P2[:, :3], np.zeros((3, 2)), np.zeros((3, 2)))
    with pytest.raises(ValueError, match="errors"):
        bl.triangulate_optimal(P1, P2, np.zeros((3, 2)), np.zeros((3, 2)), errors="ignore")
    with pytest.raises(eyebench.DegenerateGeometryError, match="infinity"):
        bl.triangulate_opencv(
            P1, np.hstack([np.ones((3, 3)), np.ones((3, 1))]), np.zeros((1, 2)), np.zeros((1, 2))
        )
