"""Lee & Civera's mid2 / wmid2 and Lindstrom's niter2 triangulators, and mrcal's as reference.

The reference numbers are mrcal 2.5.2's own routines (``mrcal.triangulate_leecivera_mid2``,
``_wmid2``, ``triangulate_lindstrom``) and Hartley-Sturm's exact correction
(``cv2.correctMatches``), on the study's stereo rigs (:func:`eyebench.study.triangulation.rig`).
"""

import cv2
import numpy as np
import pytest

import eyebench
import eyebench.baselines as bl
from eyebench import paper, scenes
from eyebench.baselines import mrcal_triangulation as mt
from eyebench.scenes.presets import camera_preset
from eyebench.scenes.setups import converging_rig as rig

OURS = [bl.triangulate_mid2, bl.triangulate_wmid2, bl.triangulate_lindstrom]
MRCAL = [mt.triangulate_mrcal_mid2, mt.triangulate_mrcal_wmid2, mt.triangulate_mrcal_lindstrom]
# the triangulation study's camera and the sweeps of configs/default.yaml
INTR = camera_preset("stereo_left").intrinsics
CONVERGENCES = [2.0, 5.0, 10.0, 20.0, 30.0, 60.0, 90.0, 120.0]
DISTANCES = [750.0, 1000.0, 1500.0, 2000.0, 3000.0, 4000.0]


def scene(convergence, distance, sigma, n, rng, intr=INTR):
    cam1, cam2 = rig({"convergence_deg": convergence, "distance_mm": distance}, intr)
    X = rng.uniform(-100.0, 100.0, (n, 3))
    uv1 = scenes.add_pixel_noise(scenes.true_pixels(cam1, X), sigma, rng)
    uv2 = scenes.add_pixel_noise(scenes.true_pixels(cam2, X), sigma, rng)
    return paper.projection_matrix(cam1), paper.projection_matrix(cam2), uv1, uv2, X


@pytest.mark.parametrize("method", OURS + MRCAL, ids=lambda f: f.__name__)
@pytest.mark.parametrize("convergence", [2.0, 30.0, 120.0])
@pytest.mark.parametrize("n", [1, 50])
def test_exact_at_zero_noise(method, convergence, n):
    P1, P2, uv1, uv2, X = scene(convergence, 1000.0, 0.0, n, np.random.default_rng(n))
    # 1e-9 of the ~1 m working distance: rounding of the pixels and of the ray algebra
    np.testing.assert_allclose(method(P1, P2, uv1, uv2), X, rtol=0, atol=1e-6)


@pytest.mark.parametrize("method", OURS, ids=lambda f: f.__name__)
def test_exact_with_any_scale_and_sign_of_the_projection_matrices(method):
    P1, P2, uv1, uv2, X = scene(30.0, 1000.0, 0.0, 40, np.random.default_rng(4))
    np.testing.assert_allclose(method(-3.0 * P1, 1e-4 * P2, uv1, uv2), X, rtol=0, atol=1e-6)


@pytest.mark.parametrize("convergence", CONVERGENCES)
@pytest.mark.parametrize("distance", [750.0, 1000.0, 4000.0])
@pytest.mark.parametrize("sigma", [0.5, 2.0])
def test_lindstrom_equals_the_optimal_method_in_the_study_scenes(convergence, distance, sigma):
    P1, P2, uv1, uv2, _ = scene(convergence, distance, sigma, 500, np.random.default_rng(7))
    lind = bl.triangulate_lindstrom(P1, P2, uv1, uv2)
    opt = bl.triangulate_optimal(P1, P2, uv1, uv2)
    # niter2 stops after two steps; what is left is of second order in the correction: measured
    # at most 9e-5 mm (120 deg, 750 mm, 2 px), so 0.5 um is "well under a micrometre"
    assert np.abs(lind - opt).max() < 5e-4


@pytest.mark.parametrize("sigma", [0.5, 2.0])
def test_lindstrom_correction_matches_hartley_sturm_and_meets_the_epipolar_constraint(sigma):
    P1, P2, uv1, uv2, _ = scene(60.0, 1000.0, sigma, 300, np.random.default_rng(8))
    F = bl.fundamental_from_projections(P1, P2)
    c1, c2, real = bl.lindstrom_niter2(F, uv1, uv2)
    assert real.all()
    o1, o2 = cv2.correctMatches(F, uv1[None], uv2[None])
    # the same minimiser to 1e-3 px (measured 2e-5 px at 2 px noise)
    np.testing.assert_allclose(c1, o1[0], rtol=0, atol=1e-3)
    np.testing.assert_allclose(c2, o2[0], rtol=0, atol=1e-3)
    h1, h2 = np.column_stack([c1, np.ones(300)]), np.column_stack([c2, np.ones(300)])
    before = np.abs(
        np.einsum(
            "ni,ij,nj->n",
            np.column_stack([uv2, np.ones(300)]),
            F,
            np.column_stack([uv1, np.ones(300)]),
        )
    )
    after = np.abs(np.einsum("ni,ij,nj->n", h2, F, h1))
    assert np.median(after) < 1e-6 * np.median(before)


@pytest.mark.parametrize(
    "ours, theirs", list(zip(OURS[:2], MRCAL[:2], strict=True)), ids=["mid2", "wmid2"]
)
@pytest.mark.parametrize("convergence", CONVERGENCES)
@pytest.mark.parametrize("distance", [750.0, 4000.0])
def test_lee_civera_methods_agree_with_mrcal(ours, theirs, convergence, distance):
    P1, P2, uv1, uv2, _ = scene(convergence, distance, 2.0, 400, np.random.default_rng(9))
    a, ok_a = ours(P1, P2, uv1, uv2, errors="mask")
    b, ok_b = theirs(P1, P2, uv1, uv2, errors="mask")
    # same formula, different order of operations: 1e-12 mm measured, 1e-8 mm allowed
    np.testing.assert_array_equal(ok_a, ok_b)
    np.testing.assert_allclose(a[ok_a], b[ok_b], rtol=0, atol=1e-8)


def test_lee_civera_cheirality_refusals_agree_with_mrcal():
    # points 4 m away under 0.05 degrees of parallax (a 3.5 mm baseline) with 2 px noise
    # (0.9 mrad of ray angle at f = 2308 px): a fair share of the ray pairs diverge
    P1, P2, uv1, uv2, _ = scene(0.05, 4000.0, 2.0, 2000, np.random.default_rng(10))
    for ours, theirs in zip(OURS[:2], MRCAL[:2], strict=True):
        _, ok_a = ours(P1, P2, uv1, uv2, errors="mask")
        _, ok_b = theirs(P1, P2, uv1, uv2, errors="mask")
        assert 0 < np.count_nonzero(~ok_a) < 2000
        np.testing.assert_array_equal(ok_a, ok_b)


@pytest.mark.parametrize("convergence", [5.0, 30.0, 120.0])
def test_lindstrom_agrees_with_mrcal(convergence):
    # mrcal works in normalised coordinates; the study's cameras have square pixels and equal
    # intrinsics, where that is the same problem. mrcal's second niter2 step rescales lam by
    # (n.n + n'.n') / (2 d), ours by 2 d / (n.n + n'.n'); both leave an error of second order
    # in the normalised noise. The 1 um bound holds for the narrow legacy camera (fx 2308 px,
    # 1.2e-4 mm measured); the study's stereo_left camera (fx 536 px) has 4.3 times the
    # normalised noise and the two variants part by 6.8e-3 mm at 120 deg, 2 px: the second
    # assertion below (ours is the closer to the optimal method) is what holds on both.
    P1, P2, uv1, uv2, _ = scene(
        convergence, 1000.0, 2.0, 400, np.random.default_rng(11), scenes.FIXED_INTRINSICS
    )
    ours = bl.triangulate_lindstrom(P1, P2, uv1, uv2)
    theirs = mt.triangulate_mrcal_lindstrom(P1, P2, uv1, uv2)
    opt = bl.triangulate_optimal(P1, P2, uv1, uv2)
    assert np.abs(ours - theirs).max() < 1e-3  # 1 um; measured 1.2e-4 mm at 120 deg
    assert np.abs(ours - opt).max() <= np.abs(theirs - opt).max() + 1e-9


def test_wmid2_leans_to_the_near_camera():
    # one camera at 300 mm, the other at 1500 mm: wmid2 puts the point nearer the near ray
    P1 = np.hstack([np.diag([1000.0, 1000.0, 1.0]) @ np.eye(3), np.zeros((3, 1))])
    P1[:2, 2] = 500.0
    R = cv2.Rodrigues(np.array([0.0, -0.6, 0.0]))[0]
    C2 = np.array([900.0, 0.0, -700.0])
    P2 = P1[:, :3] @ np.hstack([R, (-R @ C2)[:, None]])
    rng = np.random.default_rng(12)
    X = np.column_stack([rng.uniform(-20, 20, (200, 2)), rng.uniform(290, 310, 200)])
    uv1 = cv2.projectPoints(X, np.zeros(3), np.zeros(3), P1[:, :3], None)[0][:, 0]
    uv2 = X @ P2[:, :3].T + P2[:, 3]
    uv2 = uv2[:, :2] / uv2[:, 2:]
    uv1 = uv1 + rng.normal(0.0, 1.0, uv1.shape)
    uv2 = uv2 + rng.normal(0.0, 1.0, uv2.shape)
    mid2 = bl.triangulate_mid2(P1, P2, uv1, uv2)
    wmid2 = bl.triangulate_wmid2(P1, P2, uv1, uv2)
    # distance of each estimate to the near camera's ray (through the origin)
    d1 = np.linalg.solve(P1[:, :3], np.column_stack([uv1, np.ones(200)]).T).T
    d1 /= np.linalg.norm(d1, axis=1, keepdims=True)

    def off_ray(Y):
        return np.linalg.norm(Y - np.sum(Y * d1, axis=1, keepdims=True) * d1, axis=1)

    assert np.median(off_ray(wmid2)) < np.median(off_ray(mid2))


@pytest.mark.parametrize("method", OURS[:2], ids=lambda f: f.__name__)
def test_rays_meeting_behind_the_cameras_fail_lee_civeras_cheirality_test(method):
    P1, P2, uv1, uv2, X = scene(30.0, 1000.0, 0.0, 3, np.random.default_rng(13))
    # point 1 replaced by the pixels of a point behind both cameras (mirrored through the
    # midpoint of the centres): the forward rays diverge, their lines meet behind the cameras
    C = [np.linalg.solve(P[:, :3], -P[:, 3]) for P in (P1, P2)]
    behind = 2.0 * (C[0] + C[1]) / 2.0 - X[1]
    uv1, uv2 = uv1.copy(), uv2.copy()
    for P, uv in ((P1, uv1), (P2, uv2)):
        h = P @ np.append(behind, 1.0)
        assert h[2] * np.linalg.det(P[:, :3]) < 0  # behind this camera
        uv[1] = h[:2] / h[2]
    with pytest.raises(eyebench.DegenerateGeometryError, match="cheirality"):
        method(P1, P2, uv1, uv2)
    est, ok = method(P1, P2, uv1, uv2, errors="mask")
    assert ok.tolist() == [True, False, True]
    assert np.isnan(est[1]).all()
    np.testing.assert_allclose(est[[0, 2]], X[[0, 2]], rtol=0, atol=1e-6)


@pytest.mark.parametrize("method", OURS + MRCAL, ids=lambda f: f.__name__)
def test_parallel_rays_and_zero_baseline_are_refused(method):
    P1, P2, uv1, uv2, _ = scene(30.0, 1000.0, 0.0, 4, np.random.default_rng(14))
    with pytest.raises(eyebench.DegenerateGeometryError, match="baseline"):
        method(P1, P1, uv1, uv1)
    # point 0 seen by camera 2 at the vanishing point of camera 1's ray: parallel rays
    d1 = np.linalg.solve(P1[:, :3], np.append(uv1[0], 1.0))
    h = P2[:, :3] @ d1
    uv2 = uv2.copy()
    uv2[0] = h[:2] / h[2]
    with pytest.raises(eyebench.DegenerateGeometryError):
        method(P1, P2, uv1, uv2)
    est, ok = method(P1, P2, uv1, uv2, errors="mask")
    assert ok.tolist() == [False, True, True, True]
    assert np.isnan(est[0]).all()


@pytest.mark.parametrize("method", OURS + MRCAL, ids=lambda f: f.__name__)
def test_bad_input_is_a_value_error_naming_it(method):
    P1, P2, uv1, uv2, _ = scene(30.0, 1000.0, 0.0, 4, np.random.default_rng(15))
    with pytest.raises(ValueError, match="uv1"):
        method(P1, P2, uv1[:, :1], uv2)
    with pytest.raises(ValueError, match="errors"):
        method(P1, P2, uv1, uv2, errors="ignore")
