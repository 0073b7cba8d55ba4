"""Predicted uncertainty (eyebench.uncertainty) against known answers and its own Monte Carlo.

- The coverage computation on a case with a known answer: Gaussian noise through a linear
  estimator, where the predicted covariance ``H Sigma H^T`` is exact and the NEES is exactly
  chi-square, so the 95 % region covers 95 % of the trials, and a covariance scaled by c covers
  ``chi2.cdf(c q95)``.
- Each propagated covariance against a Monte Carlo of its own estimator in a small seeded scene,
  at sigma = 0.3 px where the first-order propagation is accurate: square roots of the
  eigenvalues within 10 % and the major axis within 10 degrees (where the ellipse is elongated).
  With T = 2000 trials the relative standard error of an empirical sqrt-eigenvalue is about
  ``1 / sqrt(2 T)`` = 1.6 %, so 10 % is six standard errors and room for the first-order error.
- The analytic Jacobians against central differences of the estimators themselves.
- The CRLB prediction equal to the existing bounds of :mod:`eyebench.bounds`.
"""

import numpy as np
import pytest
from scipy import stats

import eyebench.uncertainty as U
from eyebench import baselines, bounds, paper, scenes
from eyebench.baselines._common import project

SIGMA = 0.3
TRIALS = 2000
SQRT_EIG_TOL = 0.10
AXIS_TOL_DEG = 10.0
# the major axis is compared only when it is this much longer than the second axis
MIN_ANISOTROPY = 1.5


def check_spread(err, cov_mean):
    """Every point: sqrt-eigenvalues within SQRT_EIG_TOL, the major axis within AXIS_TOL_DEG."""
    for i in range(err.shape[1]):
        cmp = U.compare_spread(err[:, i], cov_mean[i])
        kept = cmp.predicted > 1e-6 * cmp.predicted[0]
        np.testing.assert_allclose(cmp.ratio[kept], 1.0, atol=SQRT_EIG_TOL)
        if cmp.anisotropy > MIN_ANISOTROPY:
            assert cmp.major_axis_deg < AXIS_TOL_DEG


def check_coverage(err, cov, rng):
    """The 95 % region covers 0.95 within 4 binomial standard errors of the trial count."""
    v, d = U.nees(err, cov)
    c = U.coverage(v, d, rng)
    se = np.sqrt(0.95 * 0.05 / c.n_trials)
    assert abs(c.coverage - 0.95) < 4 * se
    return c


# ------------------------------------------------------------------------- known answers


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_coverage_of_exact_linear_gaussian_prediction_is_95_percent(seed):
    rng = np.random.default_rng(seed)
    H = rng.normal(size=(3, 5))
    L = rng.normal(size=(5, 5))
    Sigma = L @ L.T + 0.1 * np.eye(5)
    T = 20000
    y = rng.multivariate_normal(np.zeros(5), Sigma, size=T)
    err = y @ H.T  # estimate minus truth of the linear estimator X = H y
    C = H @ Sigma @ H.T
    v, d = U.nees(err, C)
    assert np.all(d == 3)
    c = U.coverage(v, d, rng, n_boot=2000)
    # the interval is a 95 % interval around an unbiased estimate: it holds 0.95 unless the
    # seed is a 1-in-20 draw; the 4-standard-error check is the seed-proof statement
    assert c.lo <= 0.95 <= c.hi
    assert abs(c.coverage - 0.95) < 4 * np.sqrt(0.95 * 0.05 / T)
    # the bootstrap interval of a proportion is about +-1.96 binomial standard errors
    se = np.sqrt(c.coverage * (1 - c.coverage) / T)
    assert (c.hi - c.lo) == pytest.approx(2 * 1.96 * se, rel=0.15)
    assert c.mean_nees_over_dof == pytest.approx(1.0, abs=4 * np.sqrt(2 / 3 / T))


@pytest.mark.parametrize("scale", [0.5, 2.0])
def test_coverage_of_scaled_prediction_matches_chi_square(scale):
    rng = np.random.default_rng(7)
    C = np.array([[4.0, 1.0], [1.0, 1.0]])
    T = 20000
    err = rng.multivariate_normal(np.zeros(2), C, size=T)
    v, d = U.nees(err, scale * C)
    c = U.coverage(v, d, rng)
    expected = stats.chi2.cdf(scale * stats.chi2.ppf(0.95, 2), 2)
    assert abs(c.coverage - expected) < 4 * np.sqrt(expected * (1 - expected) / T)


def test_nees_leaves_out_an_exact_coordinate_and_flags_errors_along_it():
    C = np.diag([4.0, 1.0, 0.0])  # z known exactly
    v, d = U.nees(np.array([[2.0, 1.0, 0.0], [0.0, 0.0, 0.1], [np.nan, 0.0, 0.0]]), C)
    assert d.tolist() == [2, 2, 2]
    assert v[0] == pytest.approx(2.0)
    assert np.isinf(v[1])  # the prediction says z has no error: outside every region
    assert np.isnan(v[2])
    c = U.coverage(v, d, np.random.default_rng(0), n_boot=0)
    assert c.n == 2 and c.coverage == pytest.approx(0.5)


def test_nees_does_not_depend_on_the_units_of_the_parameters():
    rng = np.random.default_rng(3)
    L = rng.normal(size=(4, 4))
    C = L @ L.T
    e = rng.normal(size=(10, 4))
    D = np.diag([1e4, 1.0, 1e-6, 1e-3])  # e.g. px, mm and 1/mm
    v1, _ = U.nees(e, C)
    v2, d2 = U.nees(e @ D, D @ C @ D)
    np.testing.assert_allclose(v2, v1, rtol=1e-9)
    assert np.all(d2 == 4)


def test_compare_spread_recovers_a_known_covariance_and_its_axis():
    rng = np.random.default_rng(4)
    a = np.radians(30.0)
    R = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
    C = R @ np.diag([9.0, 1.0]) @ R.T
    err = rng.multivariate_normal(np.zeros(2), C, size=TRIALS)
    cmp = U.compare_spread(err, C)
    np.testing.assert_allclose(cmp.predicted, [3.0, 1.0])
    np.testing.assert_allclose(cmp.ratio, 1.0, atol=4 / np.sqrt(2 * TRIALS))
    assert cmp.major_axis_deg < 3.0
    assert cmp.anisotropy == pytest.approx(3.0)
    # a bias counts against the error bar about the truth, not about the mean
    biased = err + np.array([3.0, 0.0])
    assert U.compare_spread(biased, C).ratio[0] > 1.2
    np.testing.assert_allclose(
        U.compare_spread(biased, C, center="mean").ratio, 1.0, atol=4 / np.sqrt(2 * TRIALS)
    )


def test_bad_input_raises_naming_the_argument():
    with pytest.raises(ValueError, match="errors and cov"):
        U.nees(np.zeros((4, 3)), np.eye(2))
    with pytest.raises(ValueError, match="rng"):
        U.coverage(np.zeros(3), 2, rng=1)
    with pytest.raises(ValueError, match="level"):
        U.inside(np.zeros(3), 2, level=1.5)
    with pytest.raises(ValueError, match="errors and predicted"):
        U.compare_spread(np.zeros((4, 3)), np.eye(2))
    with pytest.raises(ValueError, match="sigma"):
        U.cov_dlt_paper(np.zeros((8, 3)), np.zeros((8, 2)), -1.0)


# ------------------------------------------------------------------------------- scenes


def stereo(convergence_deg=30.0, distance=1000.0):
    baseline = 2.0 * distance * np.tan(np.radians(convergence_deg) / 2.0)
    c1, c2 = scenes.stereo_rig(baseline, None, distance, scenes.FIXED_INTRINSICS)
    return c1, c2, paper.projection_matrix(c1), paper.projection_matrix(c2)


def fixed():
    return scenes.fixed_camera((0.0, -800.0, 600.0), (0.0, 0.0, 0.0), scenes.FIXED_INTRINSICS)


def noisy(rng, uv, T=TRIALS, sigma=SIGMA):
    return uv + sigma * rng.standard_normal((T, *uv.shape))


# --------------------------------------------------------------- propagation vs Monte Carlo


TRIANGULATORS = {
    "paper": paper.triangulate,
    "opencv": baselines.triangulate_opencv,
    "midpoint": baselines.triangulate_midpoint,
    "optimal": baselines.triangulate_optimal,
}


def triangulation_cov(name, P1, P2, uv1, uv2, X):
    if name == "paper":
        return U.cov_triangulation_paper(P1, P2, uv1, uv2, SIGMA, X)
    if name == "optimal":
        return U.cov_triangulation_gauss_newton(P1, P2, X, SIGMA)
    fn = TRIANGULATORS[name]
    return U.cov_per_point_numerical(lambda a, b: fn(P1, P2, a, b), [uv1, uv2], [SIGMA, SIGMA])


@pytest.mark.parametrize("name", list(TRIANGULATORS))
def test_triangulation_covariance_at_the_estimate_matches_its_monte_carlo(name):
    rng = np.random.default_rng(11)
    # a narrow rig: the depth error dominates, the ellipse is elongated along the rays
    c1, c2, P1, P2 = stereo(convergence_deg=10.0)
    X = rng.uniform(-100.0, 100.0, size=(4, 3))
    U1 = noisy(rng, scenes.true_pixels(c1, X)).reshape(-1, 2)
    U2 = noisy(rng, scenes.true_pixels(c2, X)).reshape(-1, 2)
    Xh = TRIANGULATORS[name](P1, P2, U1, U2)
    C = triangulation_cov(name, P1, P2, U1, U2, Xh).reshape(TRIALS, 4, 3, 3)
    err = Xh.reshape(TRIALS, 4, 3) - X
    check_spread(err, C.mean(axis=0))
    check_coverage(err, C, rng)


def test_paper_triangulation_jacobian_equals_central_differences_and_exceeds_the_bound():
    rng = np.random.default_rng(12)
    # the paper's rows are weighted by P[2] . (X, 1): with a34 = 1 in both images that is about
    # 1 near the base origin (nearly efficient), so the second image is given at another scale
    # (a34 = 4) to make the weights unequal and the estimator inefficient
    cam1 = scenes.fixed_camera((0.0, -500.0, 400.0), (0.0, 0.0, 0.0), scenes.FIXED_INTRINSICS)
    cam2 = scenes.fixed_camera((900.0, -1500.0, 900.0), (0.0, 0.0, 0.0), scenes.FIXED_INTRINSICS)
    P1, P2 = paper.projection_matrix(cam1), 4.0 * paper.projection_matrix(cam2)
    X = rng.uniform(-100.0, 100.0, size=(6, 3))
    uv1 = scenes.true_pixels(cam1, X) + SIGMA * rng.standard_normal((6, 2))
    uv2 = scenes.true_pixels(cam2, X) + SIGMA * rng.standard_normal((6, 2))
    C = U.cov_triangulation_paper(P1, P2, uv1, uv2, SIGMA)
    Cn = U.cov_per_point_numerical(
        lambda a, b: paper.triangulate(P1, P2, a, b), [uv1, uv2], [SIGMA, SIGMA]
    )
    np.testing.assert_allclose(C, Cn, rtol=1e-6, atol=1e-9 * np.abs(C).max())
    # at the truth (noise-free pixels) the sandwich is at least the bound (Gauss-Markov), and
    # strictly more in trace for these unequal depths
    exact = U.cov_triangulation_paper(
        P1, P2, scenes.true_pixels(cam1, X), scenes.true_pixels(cam2, X), SIGMA, X
    )
    crlb = U.crlb_triangulation(P1, P2, X, SIGMA)
    excess = np.linalg.eigvalsh(exact - crlb)
    assert np.all(excess > -1e-9 * np.linalg.eigvalsh(crlb).max())
    ratio = np.trace(exact, axis1=1, axis2=2) / np.trace(crlb, axis1=1, axis2=2)
    assert ratio.mean() > 1.01


def eye_in_hand_scene(rng, n=5):
    scene = scenes.eye_in_hand_scene(rng, n=n)
    return scene.camera, np.asarray(scene.points)


@pytest.mark.parametrize("known_sigma", [0.0, 0.5])
def test_backprojection_covariance_matches_its_monte_carlo(known_sigma):
    rng = np.random.default_rng(13)
    cam, X = eye_in_hand_scene(rng)
    UV = noisy(rng, scenes.true_pixels(cam, X)).reshape(-1, 2)
    Z = (X[:, 2] + known_sigma * rng.standard_normal((TRIALS, X.shape[0]))).reshape(-1)
    Xh = paper.backproject(cam, UV, "z", Z, "corrected")
    C = U.cov_backprojection(cam, UV, "z", Z, SIGMA, known_sigma)
    C = C.reshape(TRIALS, -1, 3, 3)
    err = Xh.reshape(TRIALS, -1, 3) - X
    check_spread(err, C.mean(axis=0))
    c = check_coverage(err, C, rng)
    assert c.n == err.shape[0] * err.shape[1]  # every case defined: z exact gives 2 dof
    # the same covariance through the projection matrix (section 3.2's route)
    C2 = U.cov_located(paper.projection_matrix(cam), UV, "z", Z, SIGMA, known_sigma)
    np.testing.assert_allclose(C2.reshape(C.shape), C, rtol=1e-8, atol=1e-12 * np.abs(C).max())


def test_backprojection_jacobian_equals_central_differences():
    rng = np.random.default_rng(14)
    cam, X = eye_in_hand_scene(rng)
    uv = scenes.true_pixels(cam, X)
    z = X[:, 2:]
    C = U.cov_backprojection(cam, uv, "z", z[:, 0], SIGMA, 0.4)
    Cn = U.cov_per_point_numerical(
        lambda a, b: paper.backproject(cam, a, "z", b[:, 0], "corrected"), [uv, z], [SIGMA, 0.4]
    )
    np.testing.assert_allclose(C, Cn, rtol=1e-6, atol=1e-9 * np.abs(C).max())


def dlt_trials(rng, n_cal=12, n_test=5):
    cam = fixed()
    Xc = rng.uniform(-150.0, 150.0, size=(n_cal, 3))
    Xt = rng.uniform(-150.0, 150.0, size=(n_test, 3))
    UV = noisy(rng, scenes.true_pixels(cam, Xc))
    return cam, Xc, Xt, UV


def test_dlt_jacobian_equals_central_differences_of_dlt_calibrate():
    rng = np.random.default_rng(15)
    _, Xc, _, UV = dlt_trials(rng)
    uv = UV[0]
    P = paper.dlt_calibrate(Xc, uv)
    G = U.dlt_jacobian_paper(Xc, uv, P)

    def params(flat):
        return paper.dlt_calibrate(Xc, flat.reshape(-1, 2)).reshape(12)[:11]

    h = 1e-4
    eye = np.eye(uv.size)
    Gn = np.column_stack(
        [(params(uv.ravel() + h * e) - params(uv.ravel() - h * e)) / (2 * h) for e in eye]
    )
    # columns of mixed units: each row (parameter) to its own scale
    scale = np.abs(G).max(axis=1, keepdims=True)
    np.testing.assert_allclose(G / scale, Gn / scale, atol=1e-6)


def test_dlt_covariances_match_their_monte_carlo():
    """Paper DLT (3-1): its parameters, its reprojections and the points located with it."""
    rng = np.random.default_rng(16)
    cam, Xc, Xt, UV = dlt_trials(rng, n_cal=30)
    Ph = paper.dlt_calibrate(np.broadcast_to(Xc, (TRIALS, *Xc.shape)), UV)
    Ca = np.array([U.cov_dlt_paper(Xc, UV[t], SIGMA, Ph[t]) for t in range(TRIALS)])
    a_true = paper.projection_matrix(cam).reshape(12)[:11]
    err_a = Ph.reshape(TRIALS, 12)[:, :11] - a_true
    # sqrt-eigenvalues of an 11-parameter covariance in mixed units are not comparable; the
    # standard deviations parameter by parameter are
    sd_pred = np.sqrt(np.diagonal(Ca.mean(axis=0)))
    np.testing.assert_allclose(err_a.std(axis=0) / sd_pred, 1.0, atol=SQRT_EIG_TOL)
    check_coverage(err_a, Ca, rng)
    # reprojected held-out pixels
    uvt = scenes.true_pixels(cam, Xt)
    rep = np.array([project(Ph[t], Xt) for t in range(TRIALS)]) - uvt
    Cr = np.array([U.cov_reprojection(Ph[t], Ca[t], Xt) for t in range(TRIALS)])
    check_spread(rep, Cr.mean(axis=0))
    check_coverage(rep, Cr, rng)
    # held-out points located with their exact pixels and z (calibration error only)
    loc = np.array([paper.locate_with_known(Ph[t], uvt, "z", Xt[:, 2]) for t in range(TRIALS)])
    Cl = np.array(
        [U.cov_located(Ph[t], None, "z", None, 0.0, 0.0, Ca[t], X=loc[t]) for t in range(TRIALS)]
    )
    check_spread(loc - Xt, Cl.mean(axis=0))
    check_coverage(loc - Xt, Cl, rng)


def test_located_points_with_calibration_pixel_and_known_coordinate_error():
    """Section 3.2 with every source on: calibration, test-pixel noise and a noisy z."""
    rng = np.random.default_rng(17)
    cam, Xc, Xt, UV = dlt_trials(rng, n_cal=20)
    Ph = paper.dlt_calibrate(np.broadcast_to(Xc, (TRIALS, *Xc.shape)), UV)
    uvt = noisy(rng, scenes.true_pixels(cam, Xt))
    zt = Xt[:, 2] + 0.5 * rng.standard_normal((TRIALS, Xt.shape[0]))
    loc = np.array([paper.locate_with_known(Ph[t], uvt[t], "z", zt[t]) for t in range(TRIALS)])
    Cl = np.array(
        [
            U.cov_located(
                Ph[t], uvt[t], "z", zt[t], SIGMA, 0.5, U.cov_dlt_paper(Xc, UV[t], SIGMA, Ph[t])
            )
            for t in range(TRIALS)
        ]
    )
    check_spread(loc - Xt, Cl.mean(axis=0))
    check_coverage(loc - Xt, Cl, rng)


def test_gold_standard_gauss_newton_covariance_matches_its_monte_carlo():
    rng = np.random.default_rng(18)
    T = 400  # the gold standard loops over trials (~5 ms each)
    cam, Xc, Xt, UV = dlt_trials(rng, n_cal=15)
    UV = UV[:T]
    Ph = baselines.dlt_gold_standard(np.broadcast_to(Xc, (T, *Xc.shape)), UV)
    uvt = scenes.true_pixels(cam, Xt)
    rep = np.array([project(Ph[t], Xt) for t in range(T)]) - uvt
    Cr = np.array(
        [U.cov_reprojection(Ph[t], U.cov_dlt_gauss_newton(Ph[t], Xc, SIGMA), Xt) for t in range(T)]
    )
    # 400 trials: standard error of a sqrt-eigenvalue 3.5 %, so 15 % (four of them)
    for i in range(Xt.shape[0]):
        cmp = U.compare_spread(rep[:, i], Cr[:, i].mean(axis=0))
        np.testing.assert_allclose(cmp.ratio, 1.0, atol=0.15)
    check_coverage(rep, Cr, rng)


def test_opencv_standard_deviations_of_the_intrinsics_match_their_monte_carlo():
    rng = np.random.default_rng(19)
    T = 400
    cam = fixed()
    Xc = rng.uniform(-150.0, 150.0, size=(20, 3))
    uv = scenes.true_pixels(cam, Xc)
    intr = scenes.FIXED_INTRINSICS
    est, sd = [], []
    for _ in range(T):
        res = baselines.calibrate_opencv(
            [Xc], [uv + SIGMA * rng.standard_normal(uv.shape)], (intr.width, intr.height), "none"
        )
        est.append(res.K[[0, 1, 0, 1], [0, 1, 2, 2]])
        sd.append(res.std_intrinsics[:4])
    est, sd = np.array(est), np.array(sd)
    # 400 trials: standard error of an empirical standard deviation 3.5 %; 15 % is four of them
    np.testing.assert_allclose(est.std(axis=0) / sd.mean(axis=0), 1.0, atol=0.15)


# ------------------------------------------------------------------------------- the bounds


def test_crlb_predictions_equal_the_bounds():
    rng = np.random.default_rng(20)
    c1, c2, P1, P2 = stereo()
    X = rng.uniform(-100.0, 100.0, size=(5, 3))
    np.testing.assert_array_equal(
        U.crlb_triangulation(P1, P2, X, SIGMA), bounds.crlb_triangulation(P1, P2, X, SIGMA)
    )
    P = paper.projection_matrix(fixed())
    Xc = rng.uniform(-150.0, 150.0, size=(12, 3))
    tight = {"rtol": 1e-10, "atol": 1e-14}
    np.testing.assert_allclose(
        U.crlb_located(P, X, "z", SIGMA), bounds.crlb_backprojection(P, X, "z", SIGMA), **tight
    )
    for pixel in (True, False):
        np.testing.assert_allclose(
            U.crlb_located(P, X, "z", SIGMA, points_cal=Xc, include_pixel_noise=pixel),
            bounds.crlb_dlt_location(P, Xc, X, "z", SIGMA, include_pixel_noise=pixel),
            **tight,
        )
    # a noisy known coordinate: its variance appears in z and nowhere is the bound smaller
    noisy_z = U.crlb_located(P, X, "z", SIGMA, known_sigma=0.5)
    np.testing.assert_allclose(noisy_z[:, 2, 2], 0.25)
    assert np.all(
        np.linalg.eigvalsh(noisy_z - bounds.crlb_backprojection(P, X, "z", SIGMA)) > -1e-12
    )


def test_propagated_covariances_of_efficient_estimators_approach_the_bound():
    """At an estimate near the truth, the Gauss-Newton covariances are the bound's formula."""
    rng = np.random.default_rng(21)
    c1, c2, P1, P2 = stereo()
    X = rng.uniform(-100.0, 100.0, size=(5, 3))
    np.testing.assert_allclose(
        U.cov_triangulation_gauss_newton(P1, P2, X, SIGMA),
        bounds.crlb_triangulation(P1, P2, X, SIGMA),
        rtol=1e-12,
    )
    cam = fixed()
    P = paper.projection_matrix(cam)
    Xc = rng.uniform(-150.0, 150.0, size=(12, 3))
    np.testing.assert_allclose(
        U.cov_dlt_gauss_newton(P, Xc, SIGMA), bounds.crlb_dlt(P, Xc, SIGMA), rtol=1e-12
    )
    # noise-free data: the paper's DLT has zero residuals, its sandwich equals the bound
    # only if its weights w_i are equal; they are not, so it is at least the bound
    Cp = U.cov_dlt_paper(Xc, scenes.true_pixels(cam, Xc), SIGMA, P)
    Cb = bounds.crlb_dlt(P, Xc, SIGMA)
    d = np.sqrt(np.diag(Cb))
    assert np.linalg.eigvalsh((Cp - Cb) / np.outer(d, d)).min() > -1e-8


def test_residual_sigma_estimates_the_pixel_noise():
    rng = np.random.default_rng(22)
    cam = fixed()
    Xc = rng.uniform(-150.0, 150.0, size=(400, 3))
    uv = scenes.true_pixels(cam, Xc) + SIGMA * rng.standard_normal((400, 2))
    P = baselines.dlt_gold_standard(Xc, uv)
    # the estimate of sigma from 789 residual degrees of freedom: relative SE 2.5 %
    assert U.residual_sigma(P, Xc, uv) == pytest.approx(SIGMA, rel=0.1)


def test_heldout_residual_covariance_with_estimated_sigma_covers_the_measured_pixels():
    """The leave-one-out check of real data, on synthetic data where the noise model holds."""
    rng = np.random.default_rng(23)
    cam = fixed()
    Xc = rng.uniform(-150.0, 150.0, size=(40, 3))
    Xt = rng.uniform(-150.0, 150.0, size=(3, 3))
    T = 1000
    UV = noisy(rng, scenes.true_pixels(cam, Xc), T=T)
    uvt = noisy(rng, scenes.true_pixels(cam, Xt), T=T)
    Ph = paper.dlt_calibrate(np.broadcast_to(Xc, (T, *Xc.shape)), UV)
    res, C = [], []
    for t in range(T):
        s = U.residual_sigma(Ph[t], Xc, UV[t])
        Ca = U.cov_dlt_paper(Xc, UV[t], s, Ph[t])
        res.append(project(Ph[t], Xt) - uvt[t])
        C.append(U.cov_heldout_residual(Ph[t], Ca, Xt, s))
    check_coverage(np.array(res), np.array(C), rng)
