"""The DLT baselines: zero-noise recovery, agreement with the paper's DLT, conventions, failures."""

import cv2
import numpy as np
import pytest
from pytransform3d.transformations import invert_transform, transform_from

import eyebench
import eyebench.baselines as bl
from eyebench.baselines._common import project
from eyebench.bounds import jacobian_dlt
from eyebench.paper import dlt_calibrate

K = np.array([[1200.0, 0.0, 640.0], [0.0, 1180.0, 512.0], [0.0, 0.0, 1.0]])


def cv_cam2base(eye, target):
    """Pose of an OpenCV camera (z forward, y down) at eye looking at target, base z up."""
    z = np.subtract(target, eye, dtype=float)
    z /= np.linalg.norm(z)
    x = np.cross(z, [0.0, 0.0, 1.0])
    x /= np.linalg.norm(x)
    return transform_from(np.column_stack([x, np.cross(z, x), z]), np.asarray(eye, float))


def camera(eye=(400.0, -900.0, 700.0), target=(0.0, 0.0, 0.0)):
    base2cam = invert_transform(cv_cam2base(eye, target))
    rvec = cv2.Rodrigues(base2cam[:3, :3])[0].ravel()
    return rvec, base2cam[:3, 3]


def rig(rng, n):
    return rng.uniform(-200.0, 200.0, (n, 3))


def pixels(rvec, tvec, points, dist=None):
    return cv2.projectPoints(points, rvec, tvec, K, dist)[0][:, 0, :]


@pytest.mark.parametrize("n", [6, 20, 200])
@pytest.mark.parametrize("method", [bl.dlt_normalized, bl.dlt_gold_standard])
def test_dlt_recovers_truth_at_zero_noise(n, method):
    rng = np.random.default_rng(10 + n)
    rvec, tvec = camera()
    X = rig(rng, n)
    P_true = bl.projection_from_calibration(K, rvec, tvec)
    P = method(X, pixels(rvec, tvec, X))
    assert P[2, 3] == 1.0
    np.testing.assert_allclose(P, P_true, rtol=0, atol=1e-9 * np.abs(P_true).max())
    X_test = rig(rng, 50)
    assert bl.reprojection_error(P, X_test, pixels(rvec, tvec, X_test)).max() < 1e-8


@pytest.mark.parametrize("n", [6, 30])
def test_normalized_dlt_agrees_with_the_papers_dlt_at_zero_noise(n):
    rng = np.random.default_rng(20 + n)
    rvec, tvec = camera(eye=(-500.0, -800.0, 900.0), target=(50.0, 20.0, -10.0))
    X = rig(rng, n)
    uv = pixels(rvec, tvec, X)
    P_ours, P_paper = bl.dlt_normalized(X, uv), dlt_calibrate(X, uv)
    np.testing.assert_allclose(P_ours, P_paper, rtol=0, atol=1e-9 * np.abs(P_paper).max())


def test_dlt_normalized_is_batched_over_trials():
    rng = np.random.default_rng(3)
    rvec, tvec = camera()
    X = rig(rng, 12)
    uv = pixels(rvec, tvec, X) + rng.normal(0.0, 0.5, (4, 12, 2))
    batched = bl.dlt_normalized(X, uv)
    assert batched.shape == (4, 3, 4)
    for t in range(4):
        np.testing.assert_allclose(batched[t], bl.dlt_normalized(X, uv[t]), rtol=1e-12, atol=1e-15)
    gold = bl.dlt_gold_standard(X, uv[:2])
    np.testing.assert_allclose(gold[1], bl.dlt_gold_standard(X, uv[1]), rtol=1e-12, atol=1e-15)


def test_gold_standard_lowers_the_reprojection_error_of_the_normalized_dlt():
    rng = np.random.default_rng(4)
    rvec, tvec = camera()
    X = rig(rng, 25)
    uv = pixels(rvec, tvec, X) + rng.normal(0.0, 1.0, (25, 2))
    e_lin = bl.reprojection_error(bl.dlt_normalized(X, uv), X, uv)
    P_gold = bl.dlt_gold_standard(X, uv)
    e_gold = bl.reprojection_error(P_gold, X, uv)
    assert (e_gold**2).sum() < (e_lin**2).sum()
    # at the minimum a further Gauss-Newton step over the 11 free parameters gains nothing
    J = jacobian_dlt(P_gold, X).reshape(-1, 11)
    r = (project(P_gold, X) - uv).reshape(-1)
    step = np.linalg.lstsq(J, -r, rcond=None)[0]
    assert np.linalg.norm(r) - np.linalg.norm(r + J @ step) < 1e-12 * np.linalg.norm(r)


@pytest.mark.parametrize("method", [bl.dlt_normalized, bl.dlt_gold_standard])
def test_coplanar_points_raise(method):
    rng = np.random.default_rng(5)
    rvec, tvec = camera()
    X = rig(rng, 20)
    X[:, 2] = 30.0
    with pytest.raises(eyebench.DegenerateGeometryError, match="coplanar"):
        method(X, pixels(rvec, tvec, X))


def test_too_few_points_and_bad_shapes_raise():
    rng = np.random.default_rng(6)
    rvec, tvec = camera()
    X = rig(rng, 5)
    with pytest.raises(eyebench.DegenerateGeometryError, match="at least 6"):
        bl.dlt_normalized(X, pixels(rvec, tvec, X))
    X = rig(rng, 8)
    with pytest.raises(ValueError, match=r"uv: expected shape \(\.\.\., N, 2\)"):
        bl.dlt_normalized(X, np.zeros((8, 3)))
    with pytest.raises(ValueError, match="point counts differ"):
        bl.dlt_normalized(X, np.zeros((7, 2)))
    with pytest.raises(ValueError, match="NaN"):
        bl.dlt_normalized(X, np.full((8, 2), np.nan))


def test_decompose_projection_matches_the_pose_of_pytransform3d():
    eye, target = (300.0, -700.0, 500.0), (10.0, 0.0, 20.0)
    cam2base = cv_cam2base(eye, target)
    rvec, tvec = camera(eye, target)
    Ks = K.copy()
    Ks[0, 1] = 0.7  # a skewed K survives the decomposition
    P = Ks @ invert_transform(cam2base)[:3]
    for scale in (1.0, -2.5):  # P and -P are the same camera
        K2, R, t = bl.decompose_projection(scale * P)
        np.testing.assert_allclose(K2, Ks, rtol=1e-12, atol=1e-9)
        np.testing.assert_allclose(R, invert_transform(cam2base)[:3, :3], atol=1e-12)
        np.testing.assert_allclose(t, tvec, atol=1e-9)
        np.testing.assert_allclose(-R.T @ t, eye, atol=1e-9)
    with pytest.raises(eyebench.DegenerateGeometryError, match="singular"):
        bl.decompose_projection(np.hstack([np.ones((3, 3)), np.ones((3, 1))]))


@pytest.mark.parametrize(
    "M",
    [
        [[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],  # a camera along the base axes
        [[0.0, 1.0, 1.0], [1.0, 1.0, 1.0], [1.0, 0.0, 1.0]],
    ],
)
def test_decompose_projection_of_blocks_with_exact_zeros(M):
    """Found by the hostile test: cv2.decomposeProjectionMatrix put a 0 on K's diagonal here."""
    P = np.hstack([np.asarray(M), [[4.5e15], [1.0], [1.0]]])
    K2, R, t = bl.decompose_projection(P)
    assert np.all(np.diag(K2) > 0) and K2[2, 2] == 1.0 and np.allclose(np.tril(K2, -1), 0)
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
    assert np.linalg.det(R) == pytest.approx(1.0)
    back = K2 @ np.hstack([R, t[:, None]])  # P up to a positive scale (det of the block > 0)
    want = np.sign(np.linalg.det(P[:, :3])) * P
    np.testing.assert_allclose(
        back / np.linalg.norm(back), want / np.linalg.norm(want), rtol=1e-12, atol=1e-15
    )


def test_decompose_projection_agrees_with_opencv_on_a_generic_camera():
    rng = np.random.default_rng(5)
    P = rng.normal(size=(3, 4))
    P *= np.sign(np.linalg.det(P[:, :3]))
    K2, R, t = bl.decompose_projection(P)
    Kc, Rc, C = cv2.decomposeProjectionMatrix(P)[:3]
    D = np.diag(np.sign(np.diag(Kc)))
    Kc, Rc = Kc @ D, D @ Rc
    np.testing.assert_allclose(K2, Kc / Kc[2, 2], rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(R, Rc, atol=1e-12)
    np.testing.assert_allclose(-R.T @ t, C[:3, 0] / C[3, 0], rtol=1e-10)


def test_projection_from_calibration_agrees_with_cv2_project_points():
    rng = np.random.default_rng(7)
    rvec, tvec = camera()
    X = rig(rng, 40)
    P = bl.projection_from_calibration(K, rvec, tvec)
    assert P[2, 3] == 1.0
    x = np.column_stack([X, np.ones(40)]) @ P.T
    np.testing.assert_allclose(x[:, :2] / x[:, 2:], pixels(rvec, tvec, X), rtol=0, atol=1e-9)


def test_reprojection_error_is_the_euclidean_pixel_distance():
    rng = np.random.default_rng(8)
    rvec, tvec = camera()
    X = rig(rng, 10)
    P = bl.projection_from_calibration(K, rvec, tvec)
    offset = rng.normal(0.0, 2.0, (10, 2))
    e = bl.reprojection_error(P, X, pixels(rvec, tvec, X) + offset)
    np.testing.assert_allclose(e, np.linalg.norm(offset, axis=1), rtol=1e-9)


@pytest.mark.parametrize("n", [6, 25])
def test_gold_standard_equals_least_squares_lm(n):
    # dlt_gold_standard calls MINPACK's lmder through scipy.optimize.leastsq; least_squares'
    # method "lm" is the same routine with the same arguments: the same camera (1e-12 of the
    # unit-peak entries allows another BLAS on another CPU; the paths share every operation)
    from scipy.optimize import least_squares

    from eyebench.baselines import dlt as dlt_module

    rng = np.random.default_rng(40 + n)
    rvec, tvec = camera()
    X = rig(rng, n)
    uv = pixels(rvec, tvec, X) + rng.normal(0.0, 1.0, (n, 2))
    Pn, TX, Tuv = dlt_module._normalised_dlt(X, uv)
    Xh = bl._common.homogeneous(dlt_module._apply(TX, X))
    xn = dlt_module._apply(Tuv, uv)
    p0 = Pn.reshape(12) / np.linalg.norm(Pn)
    B = np.linalg.svd(p0[None, :])[2][1:].T
    sol = least_squares(
        lambda d: dlt_module._residuals_and_jacobian(p0 + B @ d, Xh, xn)[0],
        np.zeros(11),
        jac=lambda d: dlt_module._residuals_and_jacobian(p0 + B @ d, Xh, xn)[1] @ B,
        method="lm",
        xtol=1e-14,
        ftol=1e-14,
        gtol=1e-14,
        max_nfev=200,
    )
    reference = dlt_module._denormalise((p0 + B @ sol.x).reshape(3, 4), TX, Tuv)
    P = bl.dlt_gold_standard(X, uv)
    np.testing.assert_allclose(P / np.abs(P).max(), reference / np.abs(reference).max(), atol=1e-12)


def test_gold_standard_budget_exhausted_is_named():
    rng = np.random.default_rng(44)
    rvec, tvec = camera()
    X = rig(rng, 12)
    uv = pixels(rvec, tvec, X) + rng.normal(0.0, 5.0, (12, 2))
    with pytest.raises(RuntimeError, match="did not converge .*maximum number of function"):
        bl.dlt_gold_standard(X, uv, max_nfev=1)
