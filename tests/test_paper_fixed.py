"""The paper's fixed-camera models (section 3): DLT (3-1), one-image location, eq. (3-2)."""

import numpy as np
import pytest

from eyebench import DegenerateGeometryError, paper

RTOL = 1e-9


def fixed_camera(theta=0.4, phi=-0.6, psi=0.05, lens=(-300.0, -1500.0, 900.0)):
    return paper.PaperCamera(theta, phi, psi, lens, 16.0, 90.0, -95.0, 320.0, 240.0)


def rig(rng, n, centre=(0.0, 0.0, 0.0), extent=300.0):
    return np.asarray(centre) + rng.uniform(-extent, extent, (n, 3))


def assert_same_up_to_scale(P_est, P_true, rtol):
    a = P_est / np.linalg.norm(P_est)
    b = P_true / np.linalg.norm(P_true)
    b = b * np.sign(np.sum(a * b))
    np.testing.assert_allclose(a, b, atol=rtol)


@pytest.mark.parametrize("n", [6, 7, 20, 200])
def test_dlt_recovers_P_up_to_scale(n):
    rng = np.random.default_rng(n)
    cam = fixed_camera()
    X = rig(rng, n)
    uv = paper.project(cam, X)
    P = paper.dlt_calibrate(X, uv)
    assert P[2, 3] == 1.0
    assert_same_up_to_scale(P, paper.projection_matrix(cam), 1e-9)
    Xh = np.column_stack([X, np.ones(n)])
    reproj = Xh @ P.T
    np.testing.assert_allclose(reproj[:, :2] / reproj[:, 2:], uv, atol=1e-7)


def test_dlt_batched_equals_unbatched():
    rng = np.random.default_rng(1)
    cam = fixed_camera()
    X = rig(rng, 30 * 4).reshape(4, 30, 3)
    uv = paper.project(cam, X.reshape(-1, 3)).reshape(4, 30, 2)
    uv = uv + rng.normal(0, 0.5, uv.shape)
    batched = paper.dlt_calibrate(X, uv)
    assert batched.shape == (4, 3, 4)
    for i in range(4):
        np.testing.assert_allclose(
            batched[i], paper.dlt_calibrate(X[i], uv[i]), rtol=1e-10, atol=1e-12
        )
    # the same as numpy's own least squares on the same (unnormalised) system
    A = []
    b = []
    for (x, y, z), (u, v) in zip(X[0], uv[0], strict=True):
        A.append([x, y, z, 1, 0, 0, 0, 0, -u * x, -u * y, -u * z])
        A.append([0, 0, 0, 0, x, y, z, 1, -v * x, -v * y, -v * z])
        b += [u, v]
    a = np.linalg.lstsq(np.array(A), np.array(b), rcond=None)[0]
    np.testing.assert_allclose(batched[0].ravel()[:11], a, rtol=1e-8)


def test_dlt_too_few_points():
    rng = np.random.default_rng(2)
    X = rig(rng, 5)
    with pytest.raises(DegenerateGeometryError, match="at least 6 points, got 5"):
        paper.dlt_calibrate(X, paper.project(fixed_camera(), X))


def test_dlt_coplanar_points():
    rng = np.random.default_rng(3)
    X = rig(rng, 40)
    X[:, 2] = 50.0
    with pytest.raises(DegenerateGeometryError, match="coplanar"):
        paper.dlt_calibrate(X, paper.project(fixed_camera(), X))
    # a tilted plane is just as degenerate
    X = rig(rng, 40)
    X[:, 2] = 0.3 * X[:, 0] - 0.2 * X[:, 1] + 10
    P, ok = paper.dlt_calibrate(X, paper.project(fixed_camera(), X), errors="mask")
    assert not ok and np.isnan(P).all()


def test_dlt_origin_on_principal_plane():
    """a34 = 0 when the world origin lies on the camera's principal plane."""
    rng = np.random.default_rng(4)
    cam = fixed_camera(lens=(0.0, 0.0, 0.0))
    base = cam.lens_array + np.array([[0, 1000.0, 0]]) @ cam.R.T  # 1 m in front
    X = base + rng.uniform(-200, 200, (40, 3))
    # move the lens so that the origin lies on the principal plane (camera-Y = 0)
    offset = cam.R @ np.array([300.0, 0.0, 100.0])  # in the lens plane
    cam = paper.PaperCamera(
        cam.theta, cam.phi, cam.psi, tuple(-offset), 16.0, 90.0, -95.0, 320.0, 240.0
    )
    X = X - offset
    assert abs(((np.zeros(3) - cam.lens_array) @ cam.R)[1]) < 1e-9
    uv = paper.project(cam, X)
    with pytest.raises(DegenerateGeometryError, match="principal"):
        paper.dlt_calibrate(X, uv)


def test_dlt_bad_input():
    with pytest.raises(ValueError, match=r"points: expected shape \(\.\.\., N, 3\)"):
        paper.dlt_calibrate(np.zeros((10, 2)), np.zeros((10, 2)))
    with pytest.raises(ValueError, match="row counts differ"):
        paper.dlt_calibrate(np.ones((10, 3)), np.zeros((9, 2)))
    with pytest.raises(ValueError, match="NaN"):
        X = np.random.default_rng(0).normal(size=(10, 3))
        X[3, 1] = np.nan
        paper.dlt_calibrate(X, np.zeros((10, 2)))


@pytest.mark.parametrize("axis", ["x", "y", "z"])
@pytest.mark.parametrize("n", [1, 50])
def test_locate_with_known_recovers_truth(axis, n):
    rng = np.random.default_rng(10 + n)
    cam = fixed_camera()
    X = rig(rng, n)
    k = "xyz".index(axis)
    uv = paper.project(cam, X)
    P = paper.projection_matrix(cam) * 3.7  # any scale
    np.testing.assert_allclose(paper.locate_with_known(P, uv, axis, X[:, k]), X, atol=RTOL * 2000)
    np.testing.assert_allclose(paper.locate_with_known(-P, uv, axis, X[:, k]), X, atol=RTOL * 2000)


def test_locate_with_known_agrees_with_eye_in_hand_backprojection():
    """Section 3.2 with P of a camera equals section 2's corrected back-projection."""
    rng = np.random.default_rng(20)
    cam = fixed_camera()
    uv = rng.uniform(0, 640, (100, 2))
    a, ok_a = paper.locate_with_known(paper.projection_matrix(cam), uv, "z", 10.0, errors="mask")
    b, ok_b = paper.backproject(cam, uv, "z", 10.0, "corrected", errors="mask")
    np.testing.assert_array_equal(ok_a, ok_b)
    np.testing.assert_allclose(a[ok_a], b[ok_b], rtol=1e-9)


def test_locate_with_known_degenerate():
    cam = paper.PaperCamera(0.0, 0.0, 0.0, (0.0, 0.0, 100.0), 16.0, 100.0, -100.0, 320.0, 240.0)
    P = paper.projection_matrix(cam)
    with pytest.raises(DegenerateGeometryError, match="parallel"):
        paper.locate_with_known(P, [[300.0, 240.0]], "z", 0.0)
    with pytest.raises(DegenerateGeometryError, match="behind"):
        paper.locate_with_known(P, [[300.0, 100.0]], "z", 0.0)


@pytest.mark.parametrize("n", [1, 10, 1000])
def test_triangulate_recovers_truth(n):
    rng = np.random.default_rng(30 + n)
    c1 = fixed_camera(theta=0.3, lens=(-400.0, -1500.0, 900.0))
    c2 = fixed_camera(theta=-0.3, lens=(500.0, -1500.0, 900.0))
    X = rig(rng, n)
    P1, P2 = paper.projection_matrix(c1), paper.projection_matrix(c2)
    got = paper.triangulate(P1, P2, paper.project(c1, X), paper.project(c2, X))
    np.testing.assert_allclose(got, X, rtol=0, atol=RTOL * np.abs(X).max())


def test_triangulate_equals_generic_lstsq_of_eq_3_2():
    rng = np.random.default_rng(40)
    c1 = fixed_camera(theta=0.3, lens=(-400.0, -1500.0, 900.0))
    c2 = fixed_camera(theta=-0.3, lens=(500.0, -1500.0, 900.0))
    X = rig(rng, 20)
    A, B = paper.projection_matrix(c1), paper.projection_matrix(c2)
    uv1 = paper.project(c1, X) + rng.normal(0, 1, (20, 2))
    uv2 = paper.project(c2, X) + rng.normal(0, 1, (20, 2))
    got = paper.triangulate(A, B, uv1, uv2)
    for i in range(20):
        (x1, y1), (x2, y2) = uv1[i], uv2[i]
        M = np.array(
            [
                A[0, :3] - A[2, :3] * x1,
                A[1, :3] - A[2, :3] * y1,
                B[0, :3] - B[2, :3] * x2,
                B[1, :3] - B[2, :3] * y2,
            ]
        )
        F = np.array(
            [
                A[2, 3] * x1 - A[0, 3],
                A[2, 3] * y1 - A[1, 3],
                B[2, 3] * x2 - B[0, 3],
                B[2, 3] * y2 - B[1, 3],
            ]
        )
        np.testing.assert_allclose(got[i], np.linalg.lstsq(M, F, rcond=None)[0], rtol=1e-8)


def test_triangulate_zero_baseline():
    cam = fixed_camera()
    X = rig(np.random.default_rng(5), 4)
    P = paper.projection_matrix(cam)
    uv = paper.project(cam, X)
    with pytest.raises(DegenerateGeometryError, match="parallel"):
        paper.triangulate(P, P, uv, uv)
    out, ok = paper.triangulate(P, 2 * P, uv, uv, errors="mask")
    assert not ok.any() and np.isnan(out).all()


def test_triangulate_bad_input():
    P = paper.projection_matrix(fixed_camera())
    with pytest.raises(ValueError, match=r"P2: expected shape \(3, 4\)"):
        paper.triangulate(P, P[:, :3], np.zeros((2, 2)), np.zeros((2, 2)))
    with pytest.raises(ValueError, match="row counts differ"):
        paper.triangulate(P, P, np.zeros((2, 2)), np.zeros((3, 2)))


def test_errors_overloads_give_the_return_types():
    # the typed overloads of errors= (for type checkers): "raise" -> ndarray, "mask" -> tuple
    import typing

    for fn in (paper.dlt_calibrate, paper.triangulate, paper.locate_with_known):
        hints = [typing.get_type_hints(o) for o in typing.get_overloads(fn)]
        assert [h["errors"] for h in hints] == [
            typing.Literal["raise"],
            typing.Literal["mask"],
        ], fn.__name__
        assert hints[0]["return"] is np.ndarray
        assert hints[1]["return"] == tuple[np.ndarray, np.ndarray]


def test_dlt_equations_are_the_least_squares_of_eq_3_1():
    # the readable form against numpy's lstsq of the system typed row by row (as in the paper)
    from eyebench.paper import fixed

    rng = np.random.default_rng(41)
    cam = fixed_camera()
    X = rig(rng, 25)
    uv = paper.project(cam, X) + rng.normal(0, 0.5, (25, 2))
    P, failures = fixed.dlt_equations(X, uv)
    assert failures == (False, False, False, False)
    A, b = [], []
    for (x, y, z), (xp, yp) in zip(X, uv, strict=True):
        A.append([x, y, z, 1, 0, 0, 0, 0, -x * xp, -y * xp, -z * xp])
        A.append([0, 0, 0, 0, x, y, z, 1, -x * yp, -y * yp, -z * yp])
        b += [xp, yp]
    a = np.linalg.lstsq(np.array(A), np.array(b), rcond=None)[0]
    # raw mm and px coordinates: cond(A) ~ 1e7, so two backward-stable solvers (QR here, SVD in
    # lstsq) agree per entry to ~cond * eps ~ 1e-9; 1e-8 as in test_dlt_batched_equals_unbatched
    np.testing.assert_allclose(P.ravel()[:11], a, rtol=1e-8)
    assert P[2, 3] == 1.0


def test_triangulation_equations_are_the_least_squares_of_eq_3_2():
    from eyebench.paper import fixed

    rng = np.random.default_rng(42)
    c1 = fixed_camera(theta=0.3, lens=(-400.0, -1500.0, 900.0))
    c2 = fixed_camera(theta=-0.3, lens=(500.0, -1500.0, 900.0))
    X = rig(rng, 15)
    A, B = paper.projection_matrix(c1), paper.projection_matrix(c2)
    uv1 = paper.project(c1, X) + rng.normal(0, 1, (15, 2))
    uv2 = paper.project(c2, X) + rng.normal(0, 1, (15, 2))
    V, parallel = fixed.triangulation_equations(A, B, uv1, uv2)
    assert not parallel.any()
    for i in range(15):
        (x1, y1), (x2, y2) = uv1[i], uv2[i]
        M = np.array([A[0, :3] - A[2, :3] * x1, A[1, :3] - A[2, :3] * y1,
                      B[0, :3] - B[2, :3] * x2, B[1, :3] - B[2, :3] * y2])  # fmt: skip
        F = np.array([A[2, 3] * x1 - A[0, 3], A[2, 3] * y1 - A[1, 3],
                      B[2, 3] * x2 - B[0, 3], B[2, 3] * y2 - B[1, 3]])  # fmt: skip
        np.testing.assert_allclose(V[i], np.linalg.lstsq(M, F, rcond=None)[0], rtol=1e-9)


def test_each_fact_once_in_the_source():
    # issue 12: one paper-to-OpenCV frame matrix and one MIN_DLT_POINTS in the package
    from pathlib import Path

    import eyebench

    sources = [p.read_text() for p in Path(eyebench.__file__).parent.rglob("*.py")]
    frame = "[[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]]"
    assert sum(s.count(frame) for s in sources) == 1
    assert sum(s.count("\nMIN_DLT_POINTS = ") for s in sources) == 1
    from eyebench import baselines, bounds, handeye

    assert baselines.dlt.MIN_DLT_POINTS is paper.fixed.MIN_DLT_POINTS is bounds.MIN_DLT_POINTS
    assert handeye.cv_from_paper_pose is paper.cv_from_paper_pose
    assert handeye.paper_from_cv_pose is paper.paper_from_cv_pose
