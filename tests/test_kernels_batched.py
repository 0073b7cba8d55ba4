"""The batched kernels agree with their unbatched forms (correctness only, nothing is timed).

- eyebench.paper.triangulate / backproject on N points at once against one point at a time, and
  against the truth at zero noise;
- eyebench.paper.dlt_calibrate on a batch of trials (one call) against one call per trial and
  against np.linalg.lstsq per trial; baselines.dlt_normalized batched against per trial;
- the fast kernels of eyebench.paper._kernels against the readable forms of the equations that
  the public functions hold (eyebench.paper.fixed.dlt_equations, triangulation_equations,
  eye_in_hand.corrected_ray_cut), including their failure masks and messages: each public
  function is run twice on the same input, once forced onto each path (``_paths.on_path``);
  the C kernels of eyebench.paper._small are tested in tests/test_kernels_small.py;
- the paths that the fast kernels take for some items only, against the readable form and
  against the general path: the closed-form coplanarity test near its tolerance, the
  median-depth test of the DLT, fewer than 12 DLT points, batches mixing well- and
  ill-conditioned trials, the rays of the scalar-plane back-projection that its bound does not
  clear, and its fallbacks;
- the benchmark harness: its peers compute the same thing, its table has the promised columns,
  and the study timing skips cleanly without a Snakefile.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from _paths import fast, on_path, readable

from eyebench import DegenerateGeometryError, baselines, bench, paper, scenes
from eyebench.paper import _kernels, fixed

# The tolerance between the readable and the fast path: both solve the same
# least-squares problems by backward-stable methods, so they differ by ~cond * 1e-16; the
# conditioning swept here (world origin 5 mm from the principal plane, metres) stays below ~1e6.
REL = 1e-9


@pytest.fixture
def fast_path():
    """The test's calls of the public functions take the fast kernels (``readable`` inside)."""
    with on_path("fast"):
        yield


TOLS = (fixed.COPLANAR_TOL, fixed.ORIGIN_DEPTH_TOL, fixed.RANK_TOL)


def _rel(a, b) -> float:
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))


@pytest.mark.parametrize("n", [1, 7, 300])
def test_triangulate_batch_equals_one_at_a_time_and_truth(n):
    rng = np.random.default_rng(n)
    d = bench.stereo_scene(n, rng)
    X = paper.triangulate(d["P1"], d["P2"], d["uv1"], d["uv2"])
    assert X.shape == (n, 3)
    assert _rel(X, d["points"]) < REL
    one = np.vstack(
        [
            paper.triangulate(d["P1"], d["P2"], d["uv1"][i : i + 1], d["uv2"][i : i + 1])
            for i in range(min(n, 20))
        ]
    )
    np.testing.assert_allclose(X[: len(one)], one, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("n", [1, 5, 400])
def test_backproject_batch_equals_one_at_a_time_and_truth(n):
    rng = np.random.default_rng(100 + n)
    d = bench.plane_scene(n, rng)
    X = paper.backproject(d["cam"], d["uv"], "z", 0.0, "corrected")
    np.testing.assert_allclose(X, d["points"], atol=1e-9 * 1000.0)
    one = np.vstack(
        [
            paper.backproject(d["cam"], d["uv"][i : i + 1], "z", 0.0, "corrected")
            for i in range(min(n, 20))
        ]
    )
    np.testing.assert_allclose(X[: len(one)], one, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize(
    ("n_trials", "n_points", "sigma"), [(1, 6, 0.0), (40, 12, 0.5), (25, 100, 1.0)]
)
def test_dlt_batch_equals_per_trial_and_lstsq(n_trials, n_points, sigma):
    rng = np.random.default_rng(7 * n_trials + n_points)
    d = bench.dlt_scene(n_trials, rng, n_points)
    uv = scenes.add_pixel_noise(d["uv"].reshape(-1, 2), sigma, rng).reshape(d["uv"].shape)
    P = paper.dlt_calibrate(d["points"], uv)
    assert P.shape == (n_trials, 3, 4)
    per_trial = np.stack([paper.dlt_calibrate(d["points"][t], uv[t]) for t in range(n_trials)])
    np.testing.assert_allclose(P, per_trial, rtol=1e-12, atol=1e-12 * np.abs(P).max())
    assert _rel(P, bench.dlt_loop(d["points"], uv)) < REL
    if sigma == 0.0:
        assert _rel(P, np.broadcast_to(d["P"], P.shape)) < REL


def test_dlt_batch_axes_and_masked_failures():
    rng = np.random.default_rng(3)
    d = bench.dlt_scene(6, rng, 10)
    points, uv = d["points"].copy(), d["uv"].copy()
    points[4, :, 2] = 5.0  # a coplanar trial fails alone
    P, ok = paper.dlt_calibrate(points.reshape(2, 3, 10, 3), uv.reshape(2, 3, 10, 2), errors="mask")
    assert P.shape == (2, 3, 3, 4) and ok.shape == (2, 3)
    assert ok.reshape(-1).tolist() == [True, True, True, True, False, True]
    assert np.all(np.isnan(P.reshape(6, 3, 4)[4]))
    good = [t for t in range(6) if t != 4]
    np.testing.assert_allclose(
        P.reshape(6, 3, 4)[good],
        paper.dlt_calibrate(points[good], uv[good]),
        rtol=1e-12,
        atol=1e-12,
    )


def test_dlt_normalized_batch_equals_per_trial():
    rng = np.random.default_rng(11)
    d = bench.dlt_scene(15, rng, 20)
    uv = scenes.add_pixel_noise(d["uv"].reshape(-1, 2), 0.5, rng).reshape(d["uv"].shape)
    P = baselines.dlt_normalized(d["points"], uv)
    per_trial = np.stack([baselines.dlt_normalized(d["points"][t], uv[t]) for t in range(15)])
    np.testing.assert_allclose(P, per_trial, rtol=1e-10, atol=1e-10 * np.abs(P).max())


# --- the fast kernels against the direct reference implementations -----------------------


@pytest.mark.parametrize("convergence_deg", [None, 2.0, 90.0])
@pytest.mark.parametrize("sigma", [0.0, 1.0])
def test_fast_triangulate_equals_readable(convergence_deg, sigma):
    rng = np.random.default_rng(5)
    conv = None if convergence_deg is None else np.deg2rad(convergence_deg)
    cam1, cam2 = scenes.stereo_rig(300.0, conv, 2000.0, scenes.FIXED_INTRINSICS)
    X = rng.uniform(-100.0, 100.0, (500, 3))
    P1, P2 = paper.projection_matrix(cam1), paper.projection_matrix(cam2)
    uv1 = scenes.add_pixel_noise(scenes.true_pixels(cam1, X), sigma, rng)
    uv2 = scenes.add_pixel_noise(scenes.true_pixels(cam2, X), sigma, rng)
    ours = fast(paper.triangulate, P1, P2, uv1, uv2)
    theirs = readable(paper.triangulate, P1, P2, uv1, uv2)
    assert _rel(ours, theirs) < REL
    if sigma == 0.0:
        assert _rel(ours, X) < REL


def test_fast_triangulate_parallel_rays_fail_like_readable():
    rng = np.random.default_rng(9)
    d = bench.stereo_scene(10, rng)
    P = d["P1"]
    for path in (readable, fast):
        with pytest.raises(DegenerateGeometryError, match="parallel"):
            path(paper.triangulate, P, P, d["uv1"], d["uv1"])
        X, ok = path(paper.triangulate, P, P, d["uv1"], d["uv1"], errors="mask")
        assert not ok.any() and np.all(np.isnan(X))
        assert path(paper.triangulate, P, P, np.zeros((0, 2)), np.zeros((0, 2))).shape == (0, 3)


@pytest.mark.parametrize("axis", ["x", "y", "z"])
def test_fast_backproject_equals_readable(axis):
    rng = np.random.default_rng(21)
    cam = scenes.fixed_camera(
        (50.0, -800.0, 600.0), (0.0, 0.0, 0.0), scenes.FIXED_INTRINSICS, roll=0.1
    )
    uv = rng.uniform(0.0, 1280.0, (300, 2))
    value = rng.uniform(-50.0, 50.0, 300)
    ours, ok1 = fast(paper.backproject, cam, uv, axis, value, "corrected", errors="mask")
    theirs, ok2 = readable(paper.backproject, cam, uv, axis, value, "corrected", errors="mask")
    np.testing.assert_array_equal(ok1, ok2)
    assert ok1.any()
    np.testing.assert_allclose(ours[ok1], theirs[ok2], rtol=1e-10, atol=1e-9)
    a, ok_a = fast(paper.backproject, cam, uv, axis, value, "corrected", True, errors="mask")
    b, ok_b = readable(paper.backproject, cam, uv, axis, value, "corrected", True, errors="mask")
    np.testing.assert_array_equal(ok_a, ok_b)
    np.testing.assert_allclose(a[ok_a], b[ok_b], rtol=1e-10, atol=1e-9)


def test_fast_backproject_failures_match_readable():
    cam = scenes.fixed_camera((0.0, -800.0, 600.0), (0.0, 0.0, 0.0), scenes.FIXED_INTRINSICS)
    uv = np.array([[cam.u0, cam.v0], [10.0, 10.0]])
    # the plane z = 2000 is above the camera, which looks down: behind along every ray
    for fn in (
        lambda e: fast(paper.backproject, cam, uv, "z", 2000.0, "corrected", errors=e),
        lambda e: readable(paper.backproject, cam, uv, "z", 2000.0, "corrected", errors=e),
    ):
        with pytest.raises(DegenerateGeometryError, match="behind"):
            fn("raise")
        X, ok = fn("mask")
        assert not ok.any() and np.all(np.isnan(X))


@pytest.mark.parametrize("depth", [1000.0, 5.0, 0.0])
@pytest.mark.parametrize("scale", [1.0, 1e-3])
def test_fast_dlt_equals_readable(depth, scale):
    rng = np.random.default_rng(int(depth) + 3)
    d = bench.dlt_scene(30, rng, 12)
    cam = scenes.fixed_camera((0.0, -800.0, 600.0), (0.0, 0.0, 0.0), scenes.FIXED_INTRINSICS)
    origin = cam.lens_array + depth * scenes.optical_axis(cam)
    world = scale * (d["points"] - origin)
    uv = scenes.add_pixel_noise(d["uv"].reshape(-1, 2), 0.5, rng).reshape(d["uv"].shape)
    ours, ok1 = fast(paper.dlt_calibrate, world, uv, errors="mask")
    theirs, ok2 = readable(paper.dlt_calibrate, world, uv, errors="mask")
    np.testing.assert_array_equal(ok1, ok2)
    if ok1.any():
        assert _rel(ours[ok1], theirs[ok2]) < REL


def test_fast_dlt_coplanar_and_too_few_points_fail_like_readable():
    rng = np.random.default_rng(4)
    d = bench.dlt_scene(3, rng, 10)
    d["points"][..., 2] = 7.0
    for path in (readable, fast):
        with pytest.raises(DegenerateGeometryError, match="coplanar"):
            path(paper.dlt_calibrate, d["points"], d["uv"])
        with pytest.raises(DegenerateGeometryError, match="at least 6"):
            path(paper.dlt_calibrate, d["points"][:, :5], d["uv"][:, :5])


# --- the harness ---------------------------------------------------------------------------------


def test_peers_compute_the_same_as_eyebench():
    rng = np.random.default_rng(1)
    s = bench.stereo_scene(200, rng)
    assert _rel(bench.triangulate_cv(s["P1"], s["P2"], s["uv1"], s["uv2"]), s["points"]) < REL
    p = bench.plane_scene(200, rng)
    X = bench.backproject_cv(p["K"], p["cam2base_cv"], p["uv"], "z", 0.0)
    np.testing.assert_allclose(X, p["points"], atol=1e-9 * 1000.0)
    X2 = baselines.backproject_opencv(p["K"], None, p["cam2base_cv"], p["uv"], "z", 0.0)
    np.testing.assert_allclose(X, X2, atol=1e-9 * 1000.0)


def test_bench_kernels_table():
    table = bench.bench_kernels(
        np.random.default_rng(2), sizes=[200], repeats=1, log=lambda _: None
    )
    assert list(table.columns) == bench.KERNEL_COLUMNS
    assert set(table["kernel"]) == {"triangulate", "backproject", "dlt_calibrate", "lindstrom"}
    np.testing.assert_allclose(table["ratio"], table["eyebench_s"] / table["peer_s"])
    assert (table["max_abs_diff"] < 1e-6).all()
    dlt = table[table["kernel"] == "dlt_calibrate"]
    assert dlt["n"].item() == 200 // bench.DLT_POINTS and dlt["points"].item() == 200
    targets = bench.check_targets(table)
    assert set(targets["kernel"]) == set(table["kernel"])
    assert set(targets["scope"]) == {"largest n", "every n"}


def test_bench_small_sizes_time_one_dlt_of_all_points():
    # below DLT_POINTS points a DLT item is one trial of all the points (at least 6)
    assert bench._dlt_items(10) == (1, 10)
    assert bench._dlt_items(3) == (1, 6)
    assert bench._dlt_items(300) == (3, 300)
    table = bench.bench_kernels(np.random.default_rng(5), sizes=[10], repeats=1, log=lambda _: None)
    assert (table["points"] == 10).all() and (table["n"] == [10, 10, 1, 10]).all()
    assert (table["max_abs_diff"] < 1e-6).all()


def test_time_pair_reports_seconds_per_call():
    calls = []
    t_f, t_g = bench.time_pair(lambda: calls.append("f"), lambda: calls.append("g"), 3)
    # fast calls are repeated within a run, the same number of times for both sides
    assert calls.count("f") == calls.count("g") > 3
    assert 0 < t_f < bench.MIN_RUN_S and 0 < t_g < bench.MIN_RUN_S


def test_time_study_skips_without_snakefile(tmp_path):
    messages = []
    assert bench.time_study(tmp_path, log=messages.append) is None
    assert "no Snakefile" in messages[0]


def test_main_writes_the_table_and_the_figure(tmp_path):
    out = tmp_path / "bench"
    args = ["--out", str(out), "--sizes", "100", "300", "--repeats", "1", "--no-study"]
    assert bench.main([*args, "--kernels", "triangulate", "backproject"]) == 0
    table = pd.read_csv(out / "kernels.csv")
    assert list(table.columns) == bench.KERNEL_COLUMNS
    assert sorted(set(table["kernel"])) == ["backproject", "triangulate"]
    assert (out / "kernels_throughput.png").stat().st_size > 0


def test_fast_dlt_blocks_and_shapes():
    rng = np.random.default_rng(12)
    d = bench.dlt_scene(_kernels.DLT_BLOCK + 37, rng, 8)
    uv = scenes.add_pixel_noise(d["uv"].reshape(-1, 2), 0.3, rng).reshape(d["uv"].shape)
    ours = paper.dlt_calibrate(d["points"], uv)  # more than SMALL_TRIALS: the fast kernel
    assert _rel(ours, readable(paper.dlt_calibrate, d["points"], uv)) < REL
    one = fast(paper.dlt_calibrate, d["points"][0], uv[0])
    assert one.shape == (3, 4)
    assert _rel(one, ours[0]) < 1e-12
    P, ok = fast(
        paper.dlt_calibrate,
        d["points"][:4].reshape(2, 2, 8, 3),
        uv[:4].reshape(2, 2, 8, 2),
        errors="mask",
    )
    assert P.shape == (2, 2, 3, 4) and ok.shape == (2, 2) and ok.all()


# --- the paths that the fast kernels take for some items only --------------------------------


def _points_with_singular_values(rng, n, ratio):
    """n points whose centred coordinates have singular values 100, 60 and 100 * ratio."""
    G = rng.normal(size=(n, 3))
    U, _ = np.linalg.qr(G - G.mean(axis=0))
    V, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    return U @ np.diag([100.0, 60.0, 100.0 * ratio]) @ V.T + rng.uniform(-20.0, 20.0, 3)


def test_fast_dlt_coplanarity_near_the_tolerance_like_svd():
    # the ratios 3e-9 .. 5e-10 fall in the band where the Frobenius bounds do not decide and the
    # closed-form singular values do; one batch, mixed with clear cases on both sides
    rng = np.random.default_rng(31)
    ratios = [1e-2, 1e-6, 3e-9, 1.001e-9, 0.999e-9, 5e-10, 1e-12, 0.0]
    X = np.stack([_points_with_singular_values(rng, 20, r) for r in ratios])
    cam = scenes.fixed_camera((0.0, -800.0, 600.0), (0.0, 0.0, 0.0), scenes.FIXED_INTRINSICS)
    uv = scenes.true_pixels(cam, X.reshape(-1, 3)).reshape(len(ratios), 20, 2)
    uv = uv + rng.normal(0.0, 0.3, uv.shape)
    sv = np.linalg.svd(X - X.mean(axis=1, keepdims=True), compute_uv=False)
    svd_coplanar = sv[:, 2] <= fixed.COPLANAR_TOL * sv[:, 0]
    assert svd_coplanar.tolist() == [False] * 4 + [True] * 4
    _, (coplanar, *_) = _kernels.dlt_block(X, uv, *TOLS)
    np.testing.assert_array_equal(coplanar, svd_coplanar)
    ours, ok1 = fast(paper.dlt_calibrate, X, uv, errors="mask")
    theirs, ok2 = readable(paper.dlt_calibrate, X, uv, errors="mask")
    np.testing.assert_array_equal(ok1, ok2)
    assert _rel(ours[:2], theirs[:2]) < REL  # the well-conditioned ones
    for path in (readable, fast):
        with pytest.raises(DegenerateGeometryError, match="coplanar"):
            path(paper.dlt_calibrate, X[4], uv[4])


@pytest.mark.parametrize("depth", [1e-9, 1e-7])
def test_fast_dlt_origin_on_principal_plane_in_a_mixed_batch(depth):
    # exact pixels, world origin within ~1e-8 of the principal plane: the median-depth test
    # (computed only for the trials that the bound does not clear) flags every other trial
    rng = np.random.default_rng(32)
    d = bench.dlt_scene(8, rng, 15)
    cam = scenes.fixed_camera((0.0, -800.0, 600.0), (0.0, 0.0, 0.0), scenes.FIXED_INTRINSICS)
    world = d["points"].copy()
    near = cam.lens_array + depth * scenes.optical_axis(cam)
    world[1::2] -= near
    _, masks = _kernels.dlt_block(world, d["uv"], *TOLS)
    coplanar, rank_deficient, origin_on_plane, overflow = masks
    assert origin_on_plane[1::2].all() and not origin_on_plane[::2].any()
    assert not (coplanar | rank_deficient | overflow).any()
    ours, ok1 = fast(paper.dlt_calibrate, world, d["uv"], errors="mask")
    theirs, ok2 = readable(paper.dlt_calibrate, world, d["uv"], errors="mask")
    np.testing.assert_array_equal(ok1, ok2)
    assert _rel(ours[ok1], theirs[ok2]) < REL
    for path in (readable, fast):
        with pytest.raises(DegenerateGeometryError, match="principal plane"):
            path(paper.dlt_calibrate, world, d["uv"])


@pytest.mark.parametrize("n_points", [6, 7, 8, 11])
@pytest.mark.parametrize(("depth", "scale"), [(1000.0, 1.0), (5.0, 1.0), (1000.0, 1e-3)])
def test_fast_dlt_few_points_equals_readable(n_points, depth, scale):
    # fewer than 12 points: LAPACK's R of the N x 12 matrix is trapezoidal
    rng = np.random.default_rng(n_points)
    d = bench.dlt_scene(40, rng, n_points)
    cam = scenes.fixed_camera((0.0, -800.0, 600.0), (0.0, 0.0, 0.0), scenes.FIXED_INTRINSICS)
    world = scale * (d["points"] - (cam.lens_array + depth * scenes.optical_axis(cam)))
    uv = scenes.add_pixel_noise(d["uv"].reshape(-1, 2), 0.5, rng).reshape(d["uv"].shape)
    ours, ok1 = fast(paper.dlt_calibrate, world, uv, errors="mask")
    theirs, ok2 = readable(paper.dlt_calibrate, world, uv, errors="mask")
    np.testing.assert_array_equal(ok1, ok2)
    assert ok1.all()
    assert _rel(ours, theirs) < REL


def test_fast_dlt_mixed_conditioning_in_one_batch():
    # well- and ill-conditioned trials (world origin 1000, 5 and 0 mm from the principal plane,
    # mm and m) in one call: each as in its own call, and as the reference
    rng = np.random.default_rng(34)
    cam = scenes.fixed_camera((0.0, -800.0, 600.0), (0.0, 0.0, 0.0), scenes.FIXED_INTRINSICS)
    worlds, pixels = [], []
    for depth in (1000.0, 5.0, 0.0):
        for scale in (1.0, 1e-3):
            d = bench.dlt_scene(5, rng, 12)
            worlds.append(
                scale * (d["points"] - (cam.lens_array + depth * scenes.optical_axis(cam)))
            )
            pixels.append(
                scenes.add_pixel_noise(d["uv"].reshape(-1, 2), 0.5, rng).reshape(5, 12, 2)
            )
    world, uv = np.concatenate(worlds), np.concatenate(pixels)
    order = rng.permutation(len(world))
    world, uv = world[order], uv[order]
    ours, ok1 = fast(paper.dlt_calibrate, world, uv, errors="mask")
    theirs, ok2 = readable(paper.dlt_calibrate, world, uv, errors="mask")
    np.testing.assert_array_equal(ok1, ok2)
    assert _rel(ours[ok1], theirs[ok2]) < REL
    for t in range(len(world)):
        one, ok = fast(paper.dlt_calibrate, world[t], uv[t], errors="mask")
        assert ok == ok1[t]
        if ok:
            np.testing.assert_allclose(one, ours[t], rtol=1e-12, atol=1e-12 * np.abs(one).max())


def _backproject_cases(rng, count):
    """Random cameras, pixels (also outside the image), axes and planes, some behind."""
    for c in range(count):
        eye = (*rng.uniform(-500.0, 500.0, 2), rng.uniform(100.0, 900.0))
        cam = scenes.fixed_camera(
            eye,
            tuple(rng.uniform(-100.0, 100.0, 3)),
            scenes.FIXED_INTRINSICS,
            roll=rng.uniform(-1, 1),
        )
        n = int(rng.integers(1, 300))
        yield cam, rng.uniform(-2000.0, 3000.0, (n, 2)), "xyz"[c % 3], float(rng.uniform(-300, 300))


def _message(*args, **kwargs):
    """The message of the DegenerateGeometryError of ``paper.backproject`` (None: no error)."""
    try:
        paper.backproject(*args, **kwargs)
    except DegenerateGeometryError as exc:
        return str(exc)
    return None


def test_fast_backproject_scalar_plane_equals_array_path_and_readable(fast_path):
    # a scalar value takes the homography path; the same plane as an (N,) array the ray path
    rng = np.random.default_rng(33)
    for cam, uv, axis, value in _backproject_cases(rng, 60):
        full = np.full(len(uv), value)
        for psi_zero in (False, True):
            a, ok_a = paper.backproject(cam, uv, axis, value, "corrected", psi_zero, errors="mask")
            b, ok_b = paper.backproject(cam, uv, axis, full, "corrected", psi_zero, errors="mask")
            c, ok_c = readable(
                paper.backproject, cam, uv, axis, value, "corrected", psi_zero, errors="mask"
            )
            np.testing.assert_array_equal(ok_a, ok_b)
            np.testing.assert_array_equal(ok_a, ok_c)
            np.testing.assert_allclose(a[ok_a], b[ok_b], rtol=1e-10, atol=1e-9)
            np.testing.assert_allclose(a[ok_a], c[ok_c], rtol=1e-10, atol=1e-9)
            assert np.all(a[ok_a][:, "xyz".index(axis)] == value)
            assert _message(cam, uv, axis, value, "corrected", psi_zero) == _message(
                cam, uv, axis, full, "corrected", psi_zero
            )


def test_fast_backproject_scalar_plane_near_parallel_rays(fast_path):
    # a horizontal camera and pixels on and near the horizon of the plane z = value: the rays
    # that the bound does not clear get the tests of the ray path
    cam = paper.PaperCamera(0.0, 0.0, 0.0, (0.0, -800.0, 100.0), 16.0, 90.0, -95.0, 320.0, 240.0)
    dv = np.concatenate([np.linspace(-1e-6, 1e-6, 41), [0.0, 1e-9, -1e-9, 1e-11], [-50.0, 50.0]])
    uv = np.column_stack([np.linspace(0.0, 640.0, dv.size), 240.0 + dv])
    for value in (0.0, 200.0):
        a, ok_a = paper.backproject(cam, uv, "z", value, "corrected", errors="mask")
        b, ok_b = paper.backproject(
            cam, uv, "z", np.full(len(uv), value), "corrected", errors="mask"
        )
        c, ok_c = readable(paper.backproject, cam, uv, "z", value, "corrected", errors="mask")
        np.testing.assert_array_equal(ok_a, ok_b)
        np.testing.assert_array_equal(ok_a, ok_c)
        assert 0 < ok_a.sum() < len(uv) // 2  # the lower half of the image sees z = 0, and so on
        np.testing.assert_allclose(a[ok_a], b[ok_b], rtol=1e-10, atol=1e-9)
        # the readable form computes the direction as A (u, v, 1), as the kernels do, so it
        # agrees also on the nearly parallel rays (cut up to ~1e12 mm away)
        np.testing.assert_allclose(a[ok_a], c[ok_c], rtol=1e-10, atol=1e-9)
        with pytest.raises(DegenerateGeometryError, match="ray parallel to the known plane z"):
            paper.backproject(cam, uv, "z", value, "corrected")
    # the plane through the lens: every ray that is not parallel is cut behind (t = 0)
    X, ok = paper.backproject(cam, uv, "z", 100.0, "corrected", errors="mask")
    assert not ok.any() and np.isnan(X).all()


def test_fast_backproject_scalar_value_checks_and_fallbacks(fast_path):
    cam = scenes.fixed_camera((0.0, -800.0, 600.0), (0.0, 0.0, 0.0), scenes.FIXED_INTRINSICS)
    uv = np.array([[300.0, 200.0], [640.0, 480.0], [10.0, 900.0]])
    # the messages of the broadcast (N,) array, as before
    with pytest.raises(ValueError, match=r"value: contains 3 NaN or infinite value\(s\)"):
        paper.backproject(cam, uv, "z", np.nan, "corrected")
    with pytest.raises(ValueError, match="value: expected real numbers"):
        paper.backproject(cam, uv, "z", 1 + 2j, "corrected")
    for value in (np.float32(3.0), np.array(3.0), 3, True):
        got = paper.backproject(cam, uv, "z", value, "corrected")
        np.testing.assert_array_equal(
            got, paper.backproject(cam, uv, "z", float(value), "corrected")
        )
        np.testing.assert_allclose(
            got, paper.backproject(cam, uv, "z", np.full(3, float(value)), "corrected"), rtol=1e-12
        )
    # pixels or planes too large for the homography's bounds take the ray path
    for big_uv, value in ((uv * 1e120, 0.0), (uv, 1e250)):
        a, ok_a = paper.backproject(cam, big_uv, "z", value, "corrected", errors="mask")
        b, ok_b = paper.backproject(cam, big_uv, "z", np.full(3, value), "corrected", errors="mask")
        np.testing.assert_array_equal(ok_a, ok_b)
        np.testing.assert_array_equal(a, b)
    assert paper.backproject(cam, np.zeros((0, 2)), "z", 0.0, "corrected").shape == (0, 3)
