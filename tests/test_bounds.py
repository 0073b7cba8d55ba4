"""Cramer-Rao bounds: Jacobians against finite differences, and Monte Carlo at small noise.

At sigma = 0.05 px the maximum-likelihood estimators (Hartley-Sturm triangulation, the
gold-standard DLT, the exact two-equation back-projection) are unbiased and efficient to first
order, so their empirical mean squared errors must match the bounds: trace ratios within
[0.9, 1.1] (the issue's acceptance band). The trial counts put the Monte-Carlo standard error of
each ratio at <= 2 %, so the band is five standard errors or more wide.
"""

import numpy as np
import pytest
from pytransform3d.transformations import invert_transform, transform_from

import eyebench
import eyebench.baselines as bl
import eyebench.bounds as bd
from eyebench.paper import PaperCamera, locate_with_known, opencv_from_paper, projection_matrix

K = np.array([[1000.0, 0.0, 640.0], [0.0, 1000.0, 512.0], [0.0, 0.0, 1.0]])
SIGMA = 0.05


def cv_cam2base(eye, target):
    """Pose of an OpenCV camera (z forward, y down) at eye looking at target, base z up."""
    z = np.subtract(target, eye, dtype=float)
    z /= np.linalg.norm(z)
    x = np.cross(z, [0.0, 0.0, 1.0])
    x /= np.linalg.norm(x)
    return transform_from(np.column_stack([x, np.cross(z, x), z]), np.asarray(eye, float))


def P_at(eye, target=(0.0, 0.0, 0.0)):
    return K @ invert_transform(cv_cam2base(eye, target))[:3]


def project(P, X):
    x = np.column_stack([X, np.ones(len(X))]) @ P.T
    return x[:, :2] / x[:, 2:]


def mse_ratio(errors, cov):
    """Pooled trace ratio: sum over points of the mean squared error over sum of traces."""
    mse = np.einsum("tni,tni->n", errors, errors) / errors.shape[0]
    return mse.sum() / np.trace(cov, axis1=-2, axis2=-1).sum()


def whitened(errors, cov):
    """Mean of e^T C^-1 e / dim: 1 when the whole covariance (not only its trace) matches."""
    return (
        np.einsum("tni,nij,tnj->", errors, np.linalg.inv(cov), errors)
        / errors[..., 0].size
        / cov.shape[-1]
    )


@pytest.mark.parametrize("n", [1, 7])
def test_jacobians_match_finite_differences(n):
    rng = np.random.default_rng(n)
    P = P_at((300.0, -800.0, 500.0)) * 0.37
    X = rng.uniform(-150.0, 150.0, (n, 3))
    h = 1e-3
    fd = np.stack(
        [(project(P, X + h * e) - project(P, X - h * e)) / (2 * h) for e in np.eye(3)], axis=-1
    )
    np.testing.assert_allclose(bd.jacobian_point(P, X), fd, rtol=1e-7, atol=1e-12)
    a = (P / P[2, 3]).ravel()[:11]
    fd = []
    for i in range(11):
        step = 1e-6 * max(abs(a[i]), 1e-6)
        ap, am = a.copy(), a.copy()
        ap[i] += step
        am[i] -= step
        Pp, Pm = np.append(ap, 1.0).reshape(3, 4), np.append(am, 1.0).reshape(3, 4)
        fd.append((project(Pp, X) - project(Pm, X)) / (2 * step))
    fd = np.stack(fd, axis=-1)
    np.testing.assert_allclose(bd.jacobian_dlt(P, X), fd, rtol=1e-6, atol=1e-9 * np.abs(fd).max())


def test_triangulation_bound_by_monte_carlo():
    rng = np.random.default_rng(100)
    P1, P2 = P_at((-300.0, -900.0, 600.0)), P_at((300.0, -900.0, 600.0))
    n, trials = 40, 400
    X = rng.uniform(-150.0, 150.0, (n, 3))
    uv1 = project(P1, X) + rng.normal(0.0, SIGMA, (trials, n, 2))
    uv2 = project(P2, X) + rng.normal(0.0, SIGMA, (trials, n, 2))
    est = bl.triangulate_optimal(P1, P2, uv1.reshape(-1, 2), uv2.reshape(-1, 2)).reshape(
        trials, n, 3
    )
    cov = bd.crlb_triangulation(P1, P2, X, SIGMA)
    assert cov.shape == (n, 3, 3)
    ratio, white = mse_ratio(est - X, cov), whitened(est - X, cov)
    assert 0.9 <= ratio <= 1.1
    assert 0.9 <= white <= 1.1
    # the efficiency helper pools the same way
    rmse = np.sqrt(np.mean(np.sum((est - X) ** 2, axis=-1)))
    assert bd.efficiency(rmse, cov) == pytest.approx(np.sqrt(ratio), rel=1e-12)


@pytest.mark.parametrize("axis", ["z", "x"])
def test_backprojection_bound_by_monte_carlo(axis):
    # an eye-in-hand style paper camera looking down and a fixed camera give the same model
    cam = PaperCamera(0.3, -1.2, 0.05, (50.0, -350.0, 600.0), 16.0, 80.0, -80.0, 640.0, 512.0)
    P = projection_matrix(cam)
    K_cv, cam2base_cv = opencv_from_paper(cam)
    rng = np.random.default_rng(101)
    n, trials = 30, 600
    X = rng.uniform(-100.0, 100.0, (n, 3))
    k = "xyz".index(axis)
    uv = project(P, X) + rng.normal(0.0, SIGMA, (trials, n, 2))
    value = np.tile(X[:, k], trials)
    est = bl.backproject_opencv(K_cv, None, cam2base_cv, uv.reshape(-1, 2), axis, value)
    est = est.reshape(trials, n, 3)
    cov = bd.crlb_backprojection(P, X, axis, SIGMA)
    assert np.all(cov[:, k, :] == 0.0) and np.all(cov[:, :, k] == 0.0)
    keep = [c for c in range(3) if c != k]
    ratio = mse_ratio(est - X, cov)
    white = whitened((est - X)[..., keep], cov[:, keep][:, :, keep])
    assert 0.9 <= ratio <= 1.1
    assert 0.9 <= white <= 1.1


def test_dlt_bounds_by_monte_carlo():
    rng = np.random.default_rng(102)
    P = P_at((400.0, -900.0, 700.0))
    P = P / P[2, 3]
    n_cal, n_test, trials = 30, 20, 1200
    X_cal = rng.uniform(-150.0, 150.0, (n_cal, 3))
    X_test = rng.uniform(-150.0, 150.0, (n_test, 3))
    X_test[:, 2] = rng.uniform(-20.0, 20.0, n_test)
    uv_cal, uv_test = project(P, X_cal), project(P, X_test)
    a_true = P.ravel()[:11]
    params, reproj, located = [], [], []
    for _ in range(trials):
        Pt = bl.dlt_gold_standard(X_cal, uv_cal + rng.normal(0.0, SIGMA, uv_cal.shape))
        params.append(Pt.ravel()[:11] - a_true)
        reproj.append(project(Pt, X_test) - uv_test)
        noisy_test = uv_test + rng.normal(0.0, SIGMA, uv_test.shape)
        located.append(locate_with_known(Pt, noisy_test, "z", X_test[:, 2]) - X_test)
    params, reproj, located = np.array(params), np.array(reproj), np.array(located)

    C = bd.crlb_dlt(P, X_cal, SIGMA)
    assert C.shape == (11, 11)
    assert 0.9 <= np.trace(params.T @ params / trials) / np.trace(C) <= 1.1
    assert 0.9 <= np.mean(np.einsum("ti,ij,tj->t", params, np.linalg.inv(C), params)) / 11 <= 1.1

    rms_bound = bd.crlb_dlt_reprojection(P, X_cal, X_test, SIGMA)
    rms = np.sqrt(np.mean(np.sum(reproj**2, axis=-1)))
    assert 0.9 <= rms / rms_bound <= 1.1
    with_noise = bd.crlb_dlt_reprojection(P, X_cal, X_test, SIGMA, include_test_noise=True)
    assert with_noise == pytest.approx(np.sqrt(rms_bound**2 + 2 * SIGMA**2), rel=1e-12)

    cov = bd.crlb_dlt_location(P, X_cal, X_test, "z", SIGMA)
    assert cov.shape == (n_test, 3, 3) and np.all(cov[:, 2] == 0.0)
    assert 0.9 <= mse_ratio(located, cov) <= 1.1
    assert 0.9 <= whitened(located[..., :2], cov[:, :2, :2]) <= 1.1
    calib_only = bd.crlb_dlt_location(P, X_cal, X_test, "z", SIGMA, include_pixel_noise=False)
    assert np.all(np.trace(calib_only, axis1=1, axis2=2) < np.trace(cov, axis1=1, axis2=2))


def test_efficiency_shapes_and_semantics():
    cov = np.array([np.diag([1.0, 4.0, 4.0]), np.diag([4.0, 4.0, 1.0])])  # traces 9 and 9
    assert bd.efficiency(3.0, cov) == pytest.approx(1.0)
    np.testing.assert_allclose(bd.efficiency(np.array([3.0, 6.0]), cov), [1.0, 2.0])
    assert bd.efficiency(2.0, np.eye(11) * 4.0 / 11) == pytest.approx(1.0)
    with pytest.raises(ValueError, match="crlb_cov"):
        bd.efficiency(1.0, np.zeros((3, 2)))
    with pytest.raises(ValueError, match="per-point rmse"):
        bd.efficiency(np.ones(3), cov)


def test_singular_information_is_reported():
    P1 = P_at((0.0, -900.0, 600.0))
    X = np.array([[0.0, 0.0, 0.0], [50.0, 10.0, -20.0]])
    with pytest.raises(eyebench.DegenerateGeometryError, match="singular"):
        bd.crlb_triangulation(P1, P1, X, SIGMA)
    cov, ok = bd.crlb_triangulation(P1, P1, X, SIGMA, errors="mask")
    assert not ok.any() and np.isnan(cov).all()
    flat = np.random.default_rng(1).uniform(-100, 100, (20, 3))
    flat[:, 2] = 0.0
    with pytest.raises(eyebench.DegenerateGeometryError, match="singular"):
        bd.crlb_dlt(P1, flat, SIGMA)
    # a horizontal camera at z = 0 sees the plane z = 0 edge-on
    P_edge = P_at((0.0, -900.0, 0.0), (0.0, 0.0, 0.0))
    with pytest.raises(eyebench.DegenerateGeometryError, match="singular"):
        bd.crlb_backprojection(P_edge, X[:1], "z", SIGMA)
    with pytest.raises(ValueError, match="sigma"):
        bd.crlb_triangulation(P1, P_at((100.0, -900.0, 600.0)), X, 0.0)
